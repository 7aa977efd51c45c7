#include "starfix/core/frame_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <type_traits>

#include "starfix/core/earth.hpp"
#include "starfix/core/fits.hpp"
#include "starfix/core/sky_direction.hpp"
#include "starfix/core/units.hpp"

namespace starfix {

namespace {

void check(int status, const std::string& path, const std::string& what) {
  fits::check<FrameFileError>(status, path, what);
}

void key(fitsfile* f, int type, const char* name, const void* value, const char* comment, int& status) {
  fits_write_key(f, type, name, const_cast<void*>(value), comment, &status);
}

const std::array<TruthColumn, 10> kTruthColumns{{
    {"X", "1D", "px", [](const TruthStar& t) { return t.x_px; }, [](TruthStar& t, double v) { t.x_px = v; }},
    {"Y", "1D", "px", [](const TruthStar& t) { return t.y_px; }, [](TruthStar& t, double v) { t.y_px = v; }},
    {"FLUX_E", "1D", "electron", [](const TruthStar& t) { return t.flux_e; },
     [](TruthStar& t, double v) { t.flux_e = v; }},
    {"VMAG", "1E", "mag", [](const TruthStar& t) { return t.vmag; }, [](TruthStar& t, double v) { t.vmag = v; }},
    {"FLAGS", "1J", "", [](const TruthStar& t) { return static_cast<double>(t.flags); },
     [](TruthStar& t, double v) {
       // A corrupt table can hold anything: out of range, the cast would be undefined (found by make fuzz).
       if (!(v >= 0.0 && v <= 4294967295.0)) throw std::out_of_range("not a set of flags (0 to 2^32 - 1)");
       t.flags = static_cast<std::uint32_t>(v);
     }},
    {"RA", "1D", "deg", [](const TruthStar& t) { return t.ra_deg; }, [](TruthStar& t, double v) { t.ra_deg = v; }},
    {"DEC", "1D", "deg", [](const TruthStar& t) { return t.dec_deg; }, [](TruthStar& t, double v) { t.dec_deg = v; }},
    {"REFRACTED", "1J", "", [](const TruthStar& t) { return t.refracted ? 1.0 : 0.0; },
     [](TruthStar& t, double v) { t.refracted = v != 0.0; }},
    {"H_G_KM", "1D", "km", [](const TruthStar& t) { return t.h_g_km; }, [](TruthStar& t, double v) { t.h_g_km = v; }},
    {"REFRACTION_ARCSEC", "1D", "arcsec", [](const TruthStar& t) { return t.refraction_arcsec; },
     [](TruthStar& t, double v) { t.refraction_arcsec = v; }},
}};

double ra_of(const Vec3& u) {
  return ra_deg_of(u);
}
double dec_of(const Vec3& u) {
  return dec_deg_of(u);
}

// Writes one keyword with the cfitsio type of its value.
void write_keyword(fitsfile* f, const FitsKeyword& k, int& status) {
  if (k.name == "COMMENT") {
    fits_write_comment(f, std::get<std::string>(k.value).c_str(), &status);
    return;
  }
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) {
          int b = v ? 1 : 0;
          key(f, TLOGICAL, k.name.c_str(), &b, k.comment.c_str(), status);
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          auto x = static_cast<LONGLONG>(v);
          key(f, TLONGLONG, k.name.c_str(), &x, k.comment.c_str(), status);
        } else if constexpr (std::is_same_v<T, std::uint64_t>) {
          auto x = static_cast<ULONGLONG>(v);
          key(f, TULONGLONG, k.name.c_str(), &x, k.comment.c_str(), status);
        } else if constexpr (std::is_same_v<T, double>) {
          key(f, TDOUBLE, k.name.c_str(), &v, k.comment.c_str(), status);
        } else {
          key(f, TSTRING, k.name.c_str(), v.c_str(), k.comment.c_str(), status);
        }
      },
      k.value);
}

// Placeholder cards, written with the header so that filling them in after the data never moves the data.
void reserve_checksums(fitsfile* f, int& status) {
  fits_write_key(f, TSTRING, "CHECKSUM", const_cast<char*>("0000000000000000"), "HDU checksum", &status);
  fits_write_key(f, TSTRING, "DATASUM", const_cast<char*>("0"), "data unit checksum", &status);
}

// The primary HDU's keywords as typed values (structural keywords and comment cards left out).
std::vector<FitsKeyword> read_keywords(fitsfile* f, const std::string& path) {
  static const char* structural[] = {"SIMPLE", "BITPIX", "EXTEND", "BZERO", "BSCALE", "END", "CHECKSUM", "DATASUM"};
  int n = 0, more = 0, status = 0;
  fits_get_hdrspace(f, &n, &more, &status);
  check(status, path, "header");
  std::vector<FitsKeyword> out;
  for (int i = 1; i <= n; ++i) {
    char name[FLEN_KEYWORD] = "", value[FLEN_VALUE] = "", comment[FLEN_COMMENT] = "";
    fits_read_keyn(f, i, name, value, comment, &status);
    check(status, path, "header card " + std::to_string(i));
    const std::string nm = name;
    if (nm.empty() || nm == "COMMENT" || nm == "HISTORY" || nm.rfind("NAXIS", 0) == 0 ||
        std::find(std::begin(structural), std::end(structural), nm) != std::end(structural) || value[0] == '\0')
      continue;
    FitsKeyword k{nm, std::string(), comment};
    char type = 'C';
    int ts = 0;
    fits_get_keytype(value, &type, &ts);
    if (type == 'L') {
      k.value = value[0] == 'T';
    } else if (type == 'I') {
      if (value[0] == '-') {
        k.value = static_cast<std::int64_t>(std::strtoll(value, nullptr, 10));
      } else {
        const unsigned long long u = std::strtoull(value, nullptr, 10);
        if (u <= static_cast<unsigned long long>(INT64_MAX))
          k.value = static_cast<std::int64_t>(u);
        else
          k.value = static_cast<std::uint64_t>(u);
      }
    } else if (type == 'F') {
      std::string v = value;
      std::replace(v.begin(), v.end(), 'D', 'E');  // FITS allows Fortran exponents
      k.value = std::strtod(v.c_str(), nullptr);
    } else {
      char text[FLEN_VALUE] = "";
      int s2 = 0;
      fits_read_key(f, TSTRING, name, text, nullptr, &s2);
      k.value = std::string(s2 == 0 ? text : value);
    }
    out.push_back(std::move(k));
  }
  return out;
}

}  // namespace

const std::array<TruthColumn, 10>& truth_columns() {
  return kTruthColumns;
}

std::vector<FitsKeyword> frame_keywords(const FrameHeader& h, const CameraModel& cam, int n_truth) {
  // WCS (TAN): (xi, eta) standard coordinates = CD (p - CRPIX). With M the 2x2 map from (east, north) at the
  // boresight to the sensor's (x, y) axes, pixel offsets are f M (xi, eta), so CD = (deg/rad) / f * M^T.
  const Mat3 C_i_s = h.q_i_s.normalized().toRotationMatrix();
  const Vec3 s_x = C_i_s.col(0), s_y = C_i_s.col(1), b = C_i_s.col(2);
  const double a0 = std::atan2(b.y(), b.x()), d0 = std::asin(std::clamp(b.z(), -1.0, 1.0));
  const Vec3 east(-std::sin(a0), std::cos(a0), 0.0);
  const Vec3 north(-std::sin(d0) * std::cos(a0), -std::sin(d0) * std::sin(a0), std::cos(d0));
  Eigen::Matrix2d M;
  M << s_x.dot(east), s_x.dot(north), s_y.dot(east), s_y.dot(north);
  const Eigen::Matrix2d CD = (kRadToDeg / cam.focal_px()) * M.transpose();
  using I = std::int64_t;
  using S = std::string;
  std::vector<FitsKeyword> k{
      {"WCSAXES", I{2}, ""},
      {"CTYPE1", S("RA---TAN"), "gnomonic projection"},
      {"CTYPE2", S("DEC--TAN"), ""},
      {"CUNIT1", S("deg"), ""},
      {"CUNIT2", S("deg"), ""},
      {"CRPIX1", cam.cx() + 1.0, "principal point (1-based)"},  // 0-based pixel convention -> FITS 1-based
      {"CRPIX2", cam.cy() + 1.0, ""},
      {"CRVAL1", ra_of(b), "[deg] apparent RA of the boresight"},
      {"CRVAL2", dec_of(b), "[deg] apparent Dec of the boresight"},
      {"CD1_1", CD(0, 0), ""},
      {"CD1_2", CD(0, 1), ""},
      {"CD2_1", CD(1, 0), ""},
      {"CD2_2", CD(1, 1), ""},
      {"RADESYS", S("ICRS"), "apparent places, ICRS axes"},
  };
  if (cam.has_distortion()) k.push_back({"COMMENT", S("Camera distortion is not represented in this WCS."), ""});
  k.push_back({"DATE-OBS", h.t_mid.plus_seconds(-0.5 * h.exposure_s).iso8601_utc(6), "UTC, start of exposure"});
  k.push_back({"DATE-AVG", h.t_mid.iso8601_utc(6), "UTC, mid-exposure (the pose epoch)"});
  k.push_back({"TIMESYS", S("UTC"), ""});
  k.push_back({"EXPTIME", h.exposure_s, "[s]"});
  k.push_back({"QW", h.q_i_s.w(), "attitude q_i_s (Hamilton), scalar part"});
  k.push_back({"QX", h.q_i_s.x(), "q_i_s vector part x"});
  k.push_back({"QY", h.q_i_s.y(), "q_i_s vector part y"});
  k.push_back({"QZ", h.q_i_s.z(), "q_i_s vector part z"});
  const char* pos[] = {"POS_X", "POS_Y", "POS_Z"};
  const char* vel[] = {"VEL_X", "VEL_Y", "VEL_Z"};
  for (int j = 0; j < 3; ++j) {
    k.push_back({pos[j], h.r_i[j], "[m] sensor position, inertial (GCRS axes)"});
    k.push_back({vel[j], h.v_i[j], "[m/s] sensor velocity, inertial"});
  }
  k.push_back({"SENSSEED", h.sensor_seed, "sensor seed (fixed patterns)"});
  k.push_back({"FRAMSEED", h.frame_seed, "frame seed (temporal noise)"});
  k.push_back({"PSFSIGMA", h.psf_sigma_px, "[px] Gaussian PSF sigma"});
  k.push_back({"NCOSMIC", I{h.cosmic_ray_hits}, "cosmic-ray hits"});
  k.push_back({"NTRUTH", I{n_truth}, "rows of the TRUTH table"});
  k.push_back({"COMMENT", S("starfix frame: pixel (x, y) 0-based = FITS pixel (x+1, y+1)."), ""});
  return k;
}

void write_frame_fits(const std::string& path, const FrameHeader& h, const CameraModel& cam,
                      const std::vector<std::uint16_t>& dn, const std::vector<TruthStar>& truth) {
  const int w = cam.width(), ht = cam.height();
  if (dn.size() != static_cast<std::size_t>(w) * ht) throw FrameFileError(path + ": image size differs from camera");
  fits::TempFile<FrameFileError> ff(path);
  const std::string& tmp = ff.tmp;
  {
    int status = 0;
    long naxes[2] = {w, ht};
    fits_create_img(ff.f, USHORT_IMG, 2, naxes, &status);  // BITPIX 16, BZERO 32768

    for (const FitsKeyword& k : frame_keywords(h, cam, static_cast<int>(truth.size()))) write_keyword(ff.f, k, status);
    reserve_checksums(ff.f, status);
    check(status, tmp, "primary header");
    fits_write_img(ff.f, TUSHORT, 1, static_cast<LONGLONG>(dn.size()), const_cast<std::uint16_t*>(dn.data()), &status);
    fits::write_checksums(ff.f, status);  // --resume and readers can tell a whole frame from a cut one
    check(status, tmp, "pixels");

    std::vector<char*> names, forms, units;
    names.push_back(const_cast<char*>("ID"));
    forms.push_back(const_cast<char*>("1K"));
    units.push_back(const_cast<char*>(""));
    for (const TruthColumn& c : kTruthColumns) {
      names.push_back(const_cast<char*>(c.name));
      forms.push_back(const_cast<char*>(c.form));
      units.push_back(const_cast<char*>(c.unit));
    }
    fits_create_tbl(ff.f, BINARY_TBL, 0, static_cast<int>(names.size()), names.data(), forms.data(), units.data(),
                    "TRUTH", &status);
    fits_write_comment(ff.f, "X, Y: 0-based pixel convention (centre of the top-left pixel is 0,0).", &status);
    fits_write_comment(ff.f, "FLAGS: 1 false star, 2 partly outside, 4 saturated.", &status);
    reserve_checksums(ff.f, status);
    const std::size_t n = truth.size();
    if (n > 0) {
      const auto nn = static_cast<LONGLONG>(n);
      std::vector<long long> id(n);
      for (std::size_t k = 0; k < n; ++k) id[k] = truth[k].id;
      fits_write_col(ff.f, TLONGLONG, 1, 1, 1, nn, id.data(), &status);
      std::vector<double> v(n);
      for (std::size_t c = 0; c < kTruthColumns.size(); ++c) {
        for (std::size_t k = 0; k < n; ++k) v[k] = kTruthColumns[c].get(truth[k]);
        // cfitsio converts to the column's type (1E, 1J): the values are exact there or rounded as a cast would.
        fits_write_col(ff.f, TDOUBLE, static_cast<int>(c) + 2, 1, 1, nn, v.data(), &status);
      }
    }
    fits::write_checksums(ff.f, status);
    check(status, tmp, "TRUTH table");
  }
  ff.commit();
}

FrameFile read_frame_fits(const std::string& path, bool with_truth, bool with_pixels) {
  if (!std::filesystem::exists(path)) throw FrameFileError(path + ": no such file");
  if (const std::string bad = fits::structure_problem(path); !bad.empty()) throw FrameFileError(path + ": " + bad);
  fits::File ff;
  int status = 0;
  fits_open_diskfile(&ff.f, path.c_str(), READONLY, &status);
  check(status, path, "open");
  if (const std::string cut = fits::truncation(ff.f, path); !cut.empty()) throw FrameFileError(path + ": " + cut);
  int naxis = 0;
  long naxes[3] = {0, 0, 0};
  fits_get_img_dim(ff.f, &naxis, &status);
  fits_get_img_size(ff.f, 3, naxes, &status);
  check(status, path, "image dimensions");
  if (naxis != 2 || naxes[0] <= 0 || naxes[1] <= 0) {
    throw FrameFileError(path + ": expected a 2-D image in the primary HDU, found NAXIS = " + std::to_string(naxis));
  }
  FrameFile out;
  out.path = path;
  out.keywords = read_keywords(ff.f, path);
  out.width = static_cast<int>(naxes[0]);
  out.height = static_cast<int>(naxes[1]);
  int anynul = 0;
  if (with_pixels) {
    out.dn.resize(static_cast<std::size_t>(out.width) * out.height);
    unsigned short nulval = 0;
    int bitpix = 0;
    fits_get_img_equivtype(ff.f, &bitpix, &status);
    if (bitpix == FLOAT_IMG || bitpix == DOUBLE_IMG) {
      // cfitsio would turn NaN into 0 DN without a word: a float image with non-finite pixels is refused, counted.
      std::vector<double> v(out.dn.size());
      fits_read_img(ff.f, TDOUBLE, 1, static_cast<LONGLONG>(v.size()), nullptr, v.data(), &anynul, &status);
      check(status, path, "pixels");
      const auto bad = std::count_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); });
      if (bad > 0)
        throw FrameFileError(path + ": " + std::to_string(bad) + " of " + std::to_string(v.size()) +
                             " pixels are NaN or infinite (a float image must hold finite values)");
    }
    // cfitsio converts any BITPIX to unsigned 16-bit (clipping out-of-range values).
    fits_read_img(ff.f, TUSHORT, 1, static_cast<LONGLONG>(out.dn.size()), &nulval, out.dn.data(), &anynul, &status);
    check(status, path, "pixels (truncated or corrupt file?)");
  }

  FrameHeader h;
  int s = 0;
  char date[FLEN_VALUE] = "";
  fits_read_key(ff.f, TSTRING, "DATE-AVG", date, nullptr, &s);
  if (s == 0) {
    double q[4] = {1, 0, 0, 0};
    const char* qn[] = {"QW", "QX", "QY", "QZ"};
    const char* pos[] = {"POS_X", "POS_Y", "POS_Z"};
    const char* vel[] = {"VEL_X", "VEL_Y", "VEL_Z"};
    for (int k = 0; k < 4; ++k) fits_read_key(ff.f, TDOUBLE, qn[k], &q[k], nullptr, &s);
    for (int k = 0; k < 3; ++k) {
      fits_read_key(ff.f, TDOUBLE, pos[k], &h.r_i[k], nullptr, &s);
      fits_read_key(ff.f, TDOUBLE, vel[k], &h.v_i[k], nullptr, &s);
    }
    fits_read_key(ff.f, TDOUBLE, "EXPTIME", &h.exposure_s, nullptr, &s);
    check(s, path, "pose keywords (QW..QZ, POS_*, VEL_*, EXPTIME)");
    // Optional keywords, each on its own: absent is fine, present and malformed is an error that names it.
    ULONGLONG sseed = 0, fseed = 0;
    auto optional = [&](const char* name, auto read) {
      int st = 0;
      read(st);
      if (st == KEY_NO_EXIST) return;
      check(st, path, std::string("keyword ") + name);
    };
    optional("SENSSEED", [&](int& st) { fits::read_int_key(ff.f, "SENSSEED", sseed, st); });
    optional("FRAMSEED", [&](int& st) { fits::read_int_key(ff.f, "FRAMSEED", fseed, st); });
    optional("PSFSIGMA", [&](int& st) { fits_read_key(ff.f, TDOUBLE, "PSFSIGMA", &h.psf_sigma_px, nullptr, &st); });
    optional("NCOSMIC", [&](int& st) { fits::read_int_key(ff.f, "NCOSMIC", h.cosmic_ray_hits, st); });
    h.sensor_seed = sseed;
    h.frame_seed = fseed;
    h.q_i_s = Quat(q[0], q[1], q[2], q[3]);
    if (!h.q_i_s.coeffs().allFinite() || std::abs(h.q_i_s.norm() - 1.0) > 1e-6) {
      throw FrameFileError(path + ": header quaternion QW..QZ is not a unit quaternion");
    }
    try {
      h.t_mid = Epoch::parse_utc(date);
    } catch (const std::invalid_argument& e) {
      throw FrameFileError(path + ": DATE-AVG: " + e.what());
    }
    if (const std::string bad = observer_state_problem(h.r_i, h.v_i); !bad.empty())
      throw FrameFileError(path + ": POS_*, VEL_*: " + bad);
    out.header = h;
  }

  if (with_truth) {
    int st = 0;
    fits_movnam_hdu(ff.f, BINARY_TBL, const_cast<char*>("TRUTH"), 0, &st);
    if (st == 0) {
      long nrows = 0;
      fits_get_num_rows(ff.f, &nrows, &st);
      check(st, path, "TRUTH rows");
      const auto n = static_cast<std::size_t>(nrows);
      auto col = [&](const char* name, int type, void* data) {
        int c = 0;
        fits_get_colnum(ff.f, CASEINSEN, const_cast<char*>(name), &c, &st);
        if (st) throw FrameFileError(path + ": TRUTH table has no column " + name);
        if (n > 0) fits_read_col(ff.f, type, c, 1, 1, static_cast<LONGLONG>(n), nullptr, data, &anynul, &st);
        check(st, path, std::string("TRUTH column ") + name);
      };
      out.truth.resize(n);
      std::vector<long long> id(n);
      col("ID", TLONGLONG, id.data());
      for (std::size_t k = 0; k < n; ++k) out.truth[k].id = id[k];
      std::vector<double> v(n);
      for (const TruthColumn& c : kTruthColumns) {
        col(c.name, TDOUBLE, v.data());
        for (std::size_t k = 0; k < n; ++k) {
          try {
            c.set(out.truth[k], v[k]);
          } catch (const std::out_of_range& e) {
            throw FrameFileError(path + ": TRUTH column " + c.name + ", row " + std::to_string(k + 1) + ": " +
                                 std::to_string(v[k]) + " is " + e.what());
          }
        }
      }
    }
  }
  return out;
}

FrameCheck check_frame_file(const std::string& path) {
  FrameCheck out;
  if (std::string bad = fits::structure_problem(path); !bad.empty()) {
    out.problem = bad;
    return out;
  }
  fits::File ff;
  int status = 0;
  fits_open_diskfile(&ff.f, path.c_str(), READONLY, &status);
  if (status) {
    out.problem = fits::describe(status);
    return out;
  }
  for (int hdu = 1; hdu <= 2; ++hdu) {
    fits_movabs_hdu(ff.f, hdu, nullptr, &status);
    const std::string where = hdu == 1 ? "image: " : "TRUTH table: ";
    if (status) {
      out.problem = where + fits::describe(status);
      return out;
    }
    if (std::string cut = fits::truncation(ff.f, path); !cut.empty()) {
      out.problem = where + cut;
      return out;
    }
    if (std::string bad = fits::checksum_problem(ff.f); !bad.empty()) {
      out.problem = where + bad;
      return out;
    }
  }
  fits_movabs_hdu(ff.f, 1, nullptr, &status);
  int n = 0;
  fits::read_int_key(ff.f, "NTRUTH", n, status);
  if (status) {
    out.problem = "NTRUTH: " + fits::describe(status);
    return out;
  }
  out.n_truth = n;
  return out;
}

}  // namespace starfix
