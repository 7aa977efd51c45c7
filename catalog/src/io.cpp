#include "starfix/catalog/io.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "starfix/core/csv.hpp"
#include "starfix/core/fits.hpp"

namespace starfix::catalog {

namespace {

[[noreturn]] void fail_at(const std::string& path, std::size_t line, const std::string& msg) {
  throw CatalogError(path + ":" + std::to_string(line) + ": " + msg);
}

bool parse_double(std::string_view text, double& out) {
  // Fixed-width fields are padded with blanks and may carry a leading '+'.
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

std::string field_text(std::string_view line, std::size_t pos, std::size_t len) {
  return std::string(line.substr(pos, len));
}

}  // namespace

Catalog read_kstars_dat(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CatalogError(path + ": cannot open KStars star file");
  Catalog cat;
  cat.source = "kstars-data stars.dat (Hipparcos/Tycho-derived, J2000)";
  cat.epoch_jyear = 2000.0;
  std::string line;
  std::size_t line_no = 0;
  std::int64_t data_row = 0;
  // Columns (0-based): RA hhmmss.ss [0,9), Dec +ddmmss.s [10,19), pmRA*cosDec [20,29), pmDec [29,38) mas/yr,
  // parallax [38,45) mas, V [45,51), B-V [51,56).
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    ++data_row;
    if (line.size() < 56) fail_at(path, line_no, "line too short for a KStars star record");
    double h = 0, m = 0, s = 0, d = 0, dm = 0, ds = 0;
    CatalogStar st;
    const char sign = line[10];
    const bool ok = parse_double(field_text(line, 0, 2), h) && parse_double(field_text(line, 2, 2), m) &&
                    parse_double(field_text(line, 4, 5), s) && (sign == '+' || sign == '-') &&
                    parse_double(field_text(line, 11, 2), d) && parse_double(field_text(line, 13, 2), dm) &&
                    parse_double(field_text(line, 15, 4), ds) &&
                    parse_double(field_text(line, 20, 9), st.pmra_cosdec_mas_yr) &&
                    parse_double(field_text(line, 29, 9), st.pmdec_mas_yr) &&
                    parse_double(field_text(line, 38, 7), st.parallax_mas) &&
                    parse_double(field_text(line, 45, 6), st.vmag) && parse_double(field_text(line, 51, 5), st.bv);
    // Seconds of 60.00 occur (rounding in the source): accepted, they carry into the next minute.
    if (!ok || h >= 24 || m >= 60 || s > 60 || d > 90 || dm >= 60 || ds > 60) {
      fail_at(path, line_no, "malformed star record '" + line.substr(0, 56) + "'");
    }
    st.id = data_row;
    st.ra_deg = 15.0 * (h + m / 60.0 + s / 3600.0);
    st.dec_deg = (sign == '-' ? -1.0 : 1.0) * (d + dm / 60.0 + ds / 3600.0);
    st.epoch_jyear = 2000.0;
    if (st.dec_deg > 90.0 || st.dec_deg < -90.0) fail_at(path, line_no, "declination out of range");
    cat.stars.push_back(st);
  }
  if (cat.stars.empty()) throw CatalogError(path + ": no star records found");
  return cat;
}

Catalog read_catalog_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CatalogError(path + ": cannot open CSV catalogue");
  if (in.peek() == std::ifstream::traits_type::eof())
    throw CatalogError(path + ":1: empty file (expected a header line)");
  CsvReader csv(in, path);
  std::map<std::string, int> col;
  for (std::size_t k = 0; k < csv.header().size(); ++k) col.emplace(csv.header()[k], static_cast<int>(k));
  for (const char* required : {"id", "ra_deg", "dec_deg", "vmag"}) {
    if (!col.count(required)) throw CatalogError(path + ":1: missing required column '" + std::string(required) + "'");
  }
  Catalog cat;
  cat.source = "csv:" + std::filesystem::path(path).filename().string();
  std::vector<std::string> f;
  while (csv.next(f)) {
    const std::size_t line_no = csv.line();
    auto get = [&](const char* name, double fallback, bool required) {
      const auto it = col.find(name);
      if (it == col.end()) return fallback;
      double v = 0.0;
      if (it->second >= static_cast<int>(f.size()) || !parse_double(f[it->second], v) || !std::isfinite(v)) {
        if (!required && (it->second >= static_cast<int>(f.size()) || f[it->second].empty())) return fallback;
        fail_at(path, line_no, std::string("column '") + name + "': not a finite number");
      }
      return v;
    };
    CatalogStar s;
    const double id = get("id", 0, true);
    if (id != std::floor(id)) fail_at(path, line_no, "column 'id': not an integer");
    s.id = static_cast<std::int64_t>(id);
    s.ra_deg = get("ra_deg", 0, true);
    s.dec_deg = get("dec_deg", 0, true);
    s.vmag = get("vmag", 0, true);
    s.epoch_jyear = get("epoch_jyear", 2000.0, false);
    s.pmra_cosdec_mas_yr = get("pmra_cosdec_mas_yr", 0, false);
    s.pmdec_mas_yr = get("pmdec_mas_yr", 0, false);
    s.parallax_mas = get("parallax_mas", 0, false);
    s.bv = get("bv", 0, false);
    if (s.ra_deg < 0 || s.ra_deg >= 360) fail_at(path, line_no, "column 'ra_deg': out of range [0, 360)");
    if (s.dec_deg < -90 || s.dec_deg > 90) fail_at(path, line_no, "column 'dec_deg': out of range [-90, 90]");
    cat.stars.push_back(s);
  }
  if (cat.stars.empty()) throw CatalogError(path + ": no star rows");
  cat.epoch_jyear = cat.stars.front().epoch_jyear;
  return cat;
}

namespace {

constexpr const char* kExtName = "CATALOG";

}  // namespace

void write_catalog_fits(const Catalog& c, const std::string& path) {
  if (const auto parent = std::filesystem::path(path).parent_path(); !parent.empty()) {
    std::filesystem::create_directories(parent);
  }
  fits::TempFile<CatalogError> ff(path);
  const std::string& tmp = ff.tmp;
  int status = 0;
  const char* names[] = {"ID", "RA", "DEC", "EPOCH", "PMRA", "PMDEC", "PARALLAX", "VMAG", "BV"};
  const char* forms[] = {"1K", "1D", "1D", "1D", "1D", "1D", "1D", "1E", "1E"};
  const char* units[] = {"", "deg", "deg", "yr", "mas/yr", "mas/yr", "mas", "mag", "mag"};
  fits_create_tbl(ff.f, BINARY_TBL, 0, 9, const_cast<char**>(names), const_cast<char**>(forms),
                  const_cast<char**>(units), kExtName, &status);
  int version = kFitsFormatVersion;
  double epoch = c.epoch_jyear, maglim = c.mag_limit;
  long nstars = static_cast<long>(c.stars.size());
  fits_write_key(ff.f, TINT, "SFXFMT", &version, "starfix catalogue format version", &status);
  fits_write_key(ff.f, TSTRING, "SOURCE", const_cast<char*>(c.source.c_str()), "origin of the data", &status);
  fits_write_key(ff.f, TDOUBLE, "EPOCH", &epoch, "reference epoch of positions (Julian year)", &status);
  fits_write_key(ff.f, TDOUBLE, "MAGLIM", &maglim, "V magnitude limit", &status);
  fits_write_key(ff.f, TLONG, "NSTARS", &nstars, "number of stars", &status);
  fits_write_key(ff.f, TSTRING, "RADESYS", const_cast<char*>("ICRS"), "positions are ICRS", &status);
  fits_write_comment(ff.f, "PMRA is the proper motion in RA times cos(Dec).", &status);
  fits::check<CatalogError>(status, tmp, "header");
  const std::size_t n = c.stars.size();
  std::vector<long long> id(n);
  std::vector<double> ra(n), dec(n), ep(n), pmra(n), pmdec(n), plx(n);
  std::vector<float> v(n), bv(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& s = c.stars[k];
    id[k] = s.id;
    ra[k] = s.ra_deg;
    dec[k] = s.dec_deg;
    ep[k] = s.epoch_jyear;
    pmra[k] = s.pmra_cosdec_mas_yr;
    pmdec[k] = s.pmdec_mas_yr;
    plx[k] = s.parallax_mas;
    v[k] = static_cast<float>(s.vmag);
    bv[k] = static_cast<float>(s.bv);
  }
  const auto nn = static_cast<LONGLONG>(n);
  fits_write_col(ff.f, TLONGLONG, 1, 1, 1, nn, id.data(), &status);
  fits_write_col(ff.f, TDOUBLE, 2, 1, 1, nn, ra.data(), &status);
  fits_write_col(ff.f, TDOUBLE, 3, 1, 1, nn, dec.data(), &status);
  fits_write_col(ff.f, TDOUBLE, 4, 1, 1, nn, ep.data(), &status);
  fits_write_col(ff.f, TDOUBLE, 5, 1, 1, nn, pmra.data(), &status);
  fits_write_col(ff.f, TDOUBLE, 6, 1, 1, nn, pmdec.data(), &status);
  fits_write_col(ff.f, TDOUBLE, 7, 1, 1, nn, plx.data(), &status);
  fits_write_col(ff.f, TFLOAT, 8, 1, 1, nn, v.data(), &status);
  fits_write_col(ff.f, TFLOAT, 9, 1, 1, nn, bv.data(), &status);
  fits_write_chksum(ff.f, &status);
  fits::check<CatalogError>(status, tmp, "write");
  ff.commit();
}

Catalog read_catalog_fits(const std::string& path) {
  if (!std::filesystem::exists(path)) throw CatalogError(path + ": no such catalogue file");
  if (const std::string bad = fits::structure_problem(path); !bad.empty()) throw CatalogError(path + ": " + bad);
  fits::File ff;
  int status = 0;
  fits_open_diskfile(&ff.f, path.c_str(), READONLY, &status);  // the name as it is (no cfitsio filename syntax)
  fits::check<CatalogError>(status, path, "open");
  fits_movnam_hdu(ff.f, BINARY_TBL, const_cast<char*>(kExtName), 0, &status);
  if (status) throw CatalogError(path + ": not a starfix catalogue (no binary table extension CATALOG)");
  int version = 0;
  fits::read_int_key(ff.f, "SFXFMT", version, status);
  if (status) throw CatalogError(path + ": missing header keyword SFXFMT (format version)");
  if (version != kFitsFormatVersion) {
    throw CatalogError(path + ": unknown catalogue format version " + std::to_string(version) +
                       " (this starfix reads " + std::to_string(kFitsFormatVersion) + ")");
  }
  Catalog c;
  char source[FLEN_VALUE] = "";
  fits_read_key(ff.f, TSTRING, "SOURCE", source, nullptr, &status);
  fits_read_key(ff.f, TDOUBLE, "EPOCH", &c.epoch_jyear, nullptr, &status);
  fits_read_key(ff.f, TDOUBLE, "MAGLIM", &c.mag_limit, nullptr, &status);
  fits::check<CatalogError>(status, path, "header keywords SOURCE/EPOCH/MAGLIM");
  c.source = source;
  long nrows = 0;
  fits_get_num_rows(ff.f, &nrows, &status);
  fits::check<CatalogError>(status, path, "row count");
  auto colnum = [&](const char* name) {
    int col = 0;
    int s = 0;
    fits_get_colnum(ff.f, CASEINSEN, const_cast<char*>(name), &col, &s);
    if (s) throw CatalogError(path + ": missing column '" + std::string(name) + "' in extension CATALOG");
    return col;
  };
  const std::size_t n = static_cast<std::size_t>(nrows);
  std::vector<long long> id(n);
  std::vector<double> ra(n), dec(n), ep(n), pmra(n), pmdec(n), plx(n), v(n), bv(n);
  const auto nn = static_cast<LONGLONG>(n);
  auto read = [&](const char* name, int type, void* data) {
    int anynul = 0;
    fits_read_col(ff.f, type, colnum(name), 1, 1, nn, nullptr, data, &anynul, &status);
    fits::check<CatalogError>(status, path, name);
  };
  read("ID", TLONGLONG, id.data());
  read("RA", TDOUBLE, ra.data());
  read("DEC", TDOUBLE, dec.data());
  read("EPOCH", TDOUBLE, ep.data());
  read("PMRA", TDOUBLE, pmra.data());
  read("PMDEC", TDOUBLE, pmdec.data());
  read("PARALLAX", TDOUBLE, plx.data());
  read("VMAG", TDOUBLE, v.data());
  read("BV", TDOUBLE, bv.data());
  c.stars.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::string row = path + ": row " + std::to_string(k + 1) + " (id " + std::to_string(id[k]) + "): ";
    if (!std::isfinite(ra[k]) || !std::isfinite(dec[k]) || ra[k] < 0 || ra[k] >= 360 || std::abs(dec[k]) > 90) {
      throw CatalogError(row + "invalid position RA=" + std::to_string(ra[k]) + " Dec=" + std::to_string(dec[k]));
    }
    if (!std::isfinite(v[k]) || !std::isfinite(ep[k]) || !std::isfinite(pmra[k]) || !std::isfinite(pmdec[k]) ||
        !std::isfinite(plx[k])) {
      throw CatalogError(row + "non-finite magnitude, epoch, proper motion or parallax");
    }
    c.stars[k] = {id[k], ra[k], dec[k], ep[k], pmra[k], pmdec[k], plx[k], v[k], std::isfinite(bv[k]) ? bv[k] : 0.0};
  }
  return c;
}

}  // namespace starfix::catalog
