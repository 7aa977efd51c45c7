#include "starfix/render/frame_renderer.hpp"

#include <fitsio.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <wcslib/wcs.h>
#include <wcslib/wcshdr.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <random>

#include "starfix/catalog/io.hpp"
#include "starfix/core/earth.hpp"
#include "starfix/core/earth_radiance.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/core/units.hpp"
#include "support/built_catalog.hpp"

namespace starfix::render {
namespace {

// A file name of this process's own: the test runs in two executables (with and without OSMesa) side by side.
std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("starfix_" + std::to_string(getpid()) + "_" + name)).string();
}

class FrameRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    catalog_ = &test_support::built_catalog();
    index_ = &test_support::built_sky_index();
  }
  // Boresight on Orion's belt, rolled 30 deg, from a moving observer in low orbit.
  static Pose orion_pose() {
    Pose p;
    p.t = Epoch::parse_utc("2015-01-01T00:10:00");
    const Vec3 b = catalog::unit_vector(84.0 * kDeg, -1.0 * kDeg);
    const Vec3 x = Vec3::UnitZ().cross(b).normalized();
    Mat3 C_i_s;
    C_i_s.col(0) = x;
    C_i_s.col(1) = b.cross(x);
    C_i_s.col(2) = b;
    p.q_i_s = Quat(C_i_s * Eigen::AngleAxisd(30.0 * kDeg, Vec3::UnitZ()).toRotationMatrix());
    p.r_i = Vec3(7.0e6, 0.0, 0.0);
    p.v_i = Vec3(0.0, 7500.0, 0.0);
    return p;
  }
  static const catalog::Catalog* catalog_;
  static const catalog::SkyIndex* index_;
};
const catalog::Catalog* FrameRendererTest::catalog_ = nullptr;
const catalog::SkyIndex* FrameRendererTest::index_ = nullptr;

TEST_F(FrameRendererTest, FitsWcsMapsTruthDirectionsToTruthPixels) {
  const SensorConfig sensor;
  FrameRenderer r(sensor, *index_, make_cpu_rasterizer(1024, 1024, sensor.optics.psf_sigma_px));
  const RenderedFrame f = r.render(orion_pose(), 3);
  ASSERT_GT(f.truth.size(), 30u);
  const std::string path = temp_path("wcs_test.fits");
  write_frame_fits(path, frame_header(f, sensor, sensor.sensor_seed), r.camera(), f.image.dn, f.truth);

  // wcslib parses the header we wrote and projects each truth star's apparent RA/Dec.
  fitsfile* ff = nullptr;
  int status = 0, nkeys = 0;
  char* header = nullptr;
  fits_open_file(&ff, path.c_str(), READONLY, &status);
  fits_hdr2str(ff, 1, nullptr, 0, &header, &nkeys, &status);
  fits_close_file(ff, &status);
  ASSERT_EQ(status, 0);
  int nreject = 0, nwcs = 0;
  wcsprm* wcs = nullptr;
  ASSERT_EQ(wcspih(header, nkeys, WCSHDR_all, 0, &nreject, &nwcs, &wcs), 0);
  ASSERT_EQ(nwcs, 1);
  ASSERT_EQ(wcsset(wcs), 0);
  double worst = 0.0;
  int checked = 0;
  for (const TruthStar& t : f.truth) {
    if (t.flags & kTruthPartlyOutside) continue;
    double world[2] = {t.ra_deg, t.dec_deg}, phi = 0, theta = 0, img[2], pix[2];
    int stat = 0;
    ASSERT_EQ(wcss2p(wcs, 1, 2, world, &phi, &theta, img, pix, &stat), 0);
    worst = std::max(worst, std::hypot(pix[0] - 1.0 - t.x_px, pix[1] - 1.0 - t.y_px));
    ++checked;
  }
  wcsvfree(&nwcs, &wcs);
  fits_free_memory(header, &status);
  EXPECT_GT(checked, 30);
  EXPECT_LT(worst, 0.01);
}

TEST_F(FrameRendererTest, FrameFileRoundTrip) {
  const SensorConfig sensor;
  FrameRenderer r(sensor, *index_, make_cpu_rasterizer(1024, 1024, sensor.optics.psf_sigma_px));
  RenderOptions o;
  o.false_stars = 5;
  const RenderedFrame f = r.render(orion_pose(), 4, o);
  const std::string path = temp_path("roundtrip_frame.fits");
  write_frame_fits(path, frame_header(f, sensor, 1), r.camera(), f.image.dn, f.truth);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const FrameFile back = read_frame_fits(path);
  EXPECT_EQ(back.width, 1024);
  EXPECT_EQ(back.dn, f.image.dn);
  ASSERT_TRUE(back.header);
  EXPECT_NEAR(back.header->t_mid.seconds_since(f.pose.t), 0.0, 1e-5);
  EXPECT_LT((back.header->q_i_s.coeffs() - f.pose.q_i_s.normalized().coeffs()).norm(), 1e-15);
  EXPECT_EQ(back.header->v_i, f.pose.v_i);
  EXPECT_EQ(back.header->frame_seed, 4u);
  ASSERT_EQ(back.truth.size(), f.truth.size());
  int false_stars = 0;
  for (std::size_t k = 0; k < f.truth.size(); ++k) {
    EXPECT_EQ(back.truth[k].id, f.truth[k].id);
    EXPECT_DOUBLE_EQ(back.truth[k].x_px, f.truth[k].x_px);
    EXPECT_EQ(back.truth[k].flags, f.truth[k].flags);
    false_stars += (back.truth[k].flags & kTruthFalseStar) != 0;
  }
  EXPECT_EQ(false_stars, 5);
  EXPECT_EQ(check_frame_file(path).n_truth, static_cast<int>(f.truth.size()));

  // The header read back keyword by keyword, typed: what frame_keywords says was written.
  std::vector<FitsKeyword> written;
  for (const FitsKeyword& k : frame_keywords(frame_header(f, sensor, 1), r.camera(), static_cast<int>(f.truth.size())))
    if (k.name != "COMMENT") written.push_back(k);
  ASSERT_EQ(back.keywords.size(), written.size());
  for (std::size_t k = 0; k < written.size(); ++k) {
    SCOPED_TRACE(written[k].name);
    EXPECT_EQ(back.keywords[k].name, written[k].name);
    EXPECT_EQ(back.keywords[k].comment, written[k].comment);
    if (const auto* d = std::get_if<double>(&written[k].value)) {
      ASSERT_TRUE(std::holds_alternative<double>(back.keywords[k].value));
      EXPECT_NEAR(std::get<double>(back.keywords[k].value), *d, 1e-14 * std::max(1.0, std::abs(*d)));
    } else if (const auto* u = std::get_if<std::uint64_t>(&written[k].value)) {
      ASSERT_TRUE(std::holds_alternative<std::int64_t>(back.keywords[k].value));  // small seeds read as int64
      EXPECT_EQ(static_cast<std::uint64_t>(std::get<std::int64_t>(back.keywords[k].value)), *u);
    } else {
      EXPECT_EQ(back.keywords[k].value, written[k].value);
    }
  }
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST_F(FrameRendererTest, AFrameCutShortOrChangedIsNotWhole) {
  const SensorConfig sensor;
  FrameRenderer r(sensor, *index_, make_cpu_rasterizer(1024, 1024, sensor.optics.psf_sigma_px));
  const RenderedFrame f = r.render(orion_pose(), 4);
  const std::string path = temp_path("whole_frame.fits"), cut = temp_path("cut_frame.fits");
  write_frame_fits(path, frame_header(f, sensor, 1), r.camera(), f.image.dn, f.truth);
  const std::string bytes = read_bytes(path);
  // The checksums, verified by cfitsio's own reader of the convention, and no time stamp in them: the same frame
  // is the same file.
  {
    fitsfile* ff = nullptr;
    int status = 0, data_ok = 0, hdu_ok = 0;
    fits_open_diskfile(&ff, path.c_str(), READONLY, &status);
    for (int hdu = 1; hdu <= 2; ++hdu) {
      fits_movabs_hdu(ff, hdu, nullptr, &status);
      fits_verify_chksum(ff, &data_ok, &hdu_ok, &status);
      EXPECT_EQ(data_ok, 1) << hdu;
      EXPECT_EQ(hdu_ok, 1) << hdu;
    }
    fits_close_file(ff, &status);
    EXPECT_EQ(status, 0);
  }
  write_frame_fits(path, frame_header(f, sensor, 1), r.camera(), f.image.dn, f.truth);
  EXPECT_EQ(read_bytes(path), bytes);
  EXPECT_EQ(check_frame_file(path).n_truth, static_cast<int>(f.truth.size()));
  EXPECT_EQ(check_frame_file(path).problem, "");

  // Cut inside the pixels and inside the table: the sizes say how much is missing.
  for (const std::size_t keep : {std::size_t{1000000}, bytes.size() - 2880}) {
    write_bytes(cut, bytes.substr(0, keep));
    const FrameCheck c = check_frame_file(cut);
    EXPECT_FALSE(c.n_truth);
    EXPECT_NE(c.problem.find("truncated: " + std::to_string(keep) + " bytes of the "), std::string::npos) << c.problem;
    if (keep < 2'100'000) {
      try {
        read_frame_fits(cut);
        ADD_FAILURE() << "read a cut frame";
      } catch (const FrameFileError& e) {
        EXPECT_NE(std::string(e.what()).find(": truncated: 1000000 bytes of the "), std::string::npos) << e.what();
      }
    }
  }
  // One pixel changed: the data no longer match their checksum.
  std::string changed = bytes;
  changed[2880 * 4 + 1001] ^= 0x10;
  write_bytes(cut, changed);
  EXPECT_EQ(check_frame_file(cut).problem, "image: the data differ from its DATASUM");
  // A malformed optional keyword: named (cfitsio 4.2.0's own integer conversion would abort on it).
  std::string bad_key = bytes;
  const std::size_t card = bad_key.find("FRAMSEED= ");
  ASSERT_NE(card, std::string::npos);
  bad_key.replace(card + 10, 6, "   (  ");
  write_bytes(cut, bad_key);
  try {
    read_frame_fits(cut);
    ADD_FAILURE() << "read a malformed FRAMSEED";
  } catch (const FrameFileError& e) {
    EXPECT_NE(std::string(e.what()).find("keyword FRAMSEED: a keyword's value is not a number"), std::string::npos)
        << e.what();
  }
  // A TRUTH table whose NAXIS2 is corrupt: refused from the header alone, before cfitsio allocates from it.
  std::string huge = bytes;
  const std::size_t table = huge.find("XTENSION= 'BINTABLE'");
  const std::size_t rows = huge.find("NAXIS2  = ", table);
  ASSERT_NE(rows, std::string::npos);
  huge.replace(rows + 10, 20, "    9999999999999999");
  write_bytes(cut, huge);
  EXPECT_NE(check_frame_file(cut).problem.find("HDU 2 (TRUTH): truncated: " + std::to_string(bytes.size()) +
                                               " bytes of the "),
            std::string::npos)
      << check_frame_file(cut).problem;
  // A card whose keyword is not one (bytes shifted by a bad copy).
  std::string shifted = bytes;
  shifted.insert(880, "abcd");  // inside the primary header's first block
  shifted.resize(bytes.size());
  write_bytes(cut, shifted);
  EXPECT_NE(check_frame_file(cut).problem.find("has no valid keyword"), std::string::npos)
      << check_frame_file(cut).problem;
  // Not a FITS file at all.
  write_bytes(cut, "frame,x,y\n");
  EXPECT_EQ(check_frame_file(cut).problem, "not a FITS file (it does not begin with SIMPLE  =)");
  write_bytes(cut, "");
  EXPECT_EQ(check_frame_file(cut).problem, "an empty file, not FITS");
  write_bytes(cut, "frame,x,y\n");
  try {
    read_frame_fits(cut);
    ADD_FAILURE() << "read a CSV file as a frame";
  } catch (const FrameFileError& e) {
    EXPECT_NE(std::string(e.what()).find("not a FITS file"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  std::filesystem::remove(cut);
}

TEST(FrameFile, AFloatImageWithNonFinitePixelsIsRefusedWithTheirCount) {
  const std::string path = temp_path("float_nan.fits");
  std::filesystem::remove(path);
  std::vector<float> px(64 * 32, 120.0f);
  px[5] = std::numeric_limits<float>::quiet_NaN();
  px[77] = std::numeric_limits<float>::infinity();
  px[100] = std::numeric_limits<float>::quiet_NaN();
  fitsfile* f = nullptr;
  int status = 0;
  long naxes[2] = {64, 32};
  fits_create_file(&f, path.c_str(), &status);
  fits_create_img(f, FLOAT_IMG, 2, naxes, &status);
  fits_write_img(f, TFLOAT, 1, static_cast<LONGLONG>(px.size()), px.data(), &status);
  fits_close_file(f, &status);
  ASSERT_EQ(status, 0);
  try {
    read_frame_fits(path);
    ADD_FAILURE() << "read NaN pixels";
  } catch (const FrameFileError& e) {
    EXPECT_NE(std::string(e.what()).find(": 3 of 2048 pixels are NaN or infinite"), std::string::npos) << e.what();
  }
  // The same image, finite: read, the values as they were.
  px[5] = px[77] = px[100] = 130.0f;
  std::filesystem::remove(path);
  fits_create_file(&f, path.c_str(), &status);
  fits_create_img(f, FLOAT_IMG, 2, naxes, &status);
  fits_write_img(f, TFLOAT, 1, static_cast<LONGLONG>(px.size()), px.data(), &status);
  fits_close_file(f, &status);
  const FrameFile back = read_frame_fits(path, false);
  EXPECT_EQ(back.dn[0], 120);
  EXPECT_EQ(back.dn[77], 130);
  std::filesystem::remove(path);
}

TEST_F(FrameRendererTest, DeterministicAndEachGlBackendMatchesCpu) {
  const SensorConfig sensor;
  FrameRenderer cpu(sensor, *index_, make_cpu_rasterizer(1024, 1024, sensor.optics.psf_sigma_px));
  Pose p = orion_pose();
  p.w_is_s = Vec3(0.002, -0.001, 0.01);  // slewing: smeared stars
  const RenderedFrame c = cpu.render(p, 11);
  int backends = 0;
  for (const char* name : {"osmesa", "egl"}) {
    if (!rasterizer_built(name)) continue;
    ++backends;
    FrameRenderer gl(sensor, *index_, make_rasterizer(name, 1024, 1024, sensor.optics.psf_sigma_px).rasterizer);
    const RenderedFrame a = gl.render(p, 11), b = gl.render(p, 11);
    EXPECT_EQ(a.image.dn, b.image.dn) << name;  // bit for bit
    double worst = 0.0;
    for (std::size_t k = 0; k < a.signal.e.size(); ++k) {
      if (c.signal.e[k] > 1.0f)
        worst = std::max(worst, static_cast<double>(std::abs(a.signal.e[k] - c.signal.e[k]) / c.signal.e[k]));
    }
    EXPECT_LT(worst, 1e-5) << name;
  }
  EXPECT_GT(backends, 0);
}

TEST_F(FrameRendererTest, SignalSumsToTheTruthFlux) {
  const SensorConfig sensor;
  FrameRenderer r(sensor, *index_, make_cpu_rasterizer(1024, 1024, sensor.optics.psf_sigma_px));
  RenderOptions o;
  o.noise = false;
  const RenderedFrame f = r.render(orion_pose(), 5, o);
  double truth_flux = 0.0, partial = 0.0;
  for (const auto& t : f.truth) (t.flags & kTruthPartlyOutside ? partial : truth_flux) += t.flux_e;
  double image_flux = 0.0;
  for (float v : f.signal.e) image_flux += v;
  EXPECT_GE(image_flux, truth_flux * (1 - 1e-6));
  EXPECT_LE(image_flux, (truth_flux + partial) * (1 + 1e-6));
  // Orion's belt stars are there: Alnilam (V 1.69) is the brightest within 1 deg of the boresight.
  EXPECT_LT(f.truth.front().vmag, 2.0);
}

// The Earth's disk and limb glow at 3000 random pixels of limb frames (a pinhole and a distorted camera) against the
// model evaluated independently: the closest approach of each pixel's ray to the sphere-scaled Earth (z times a/b)
// found by a golden-section search along the ray, the disk's level where the ray meets the Earth, the glow
// exp(-h / 8 km) up to 150 km, nothing above (where the renderer skips whole blocks). And the scaled height against
// the geodetic one of the ray's lowest point (core's tangent_point): within the flattening's part of h. The levels
// are the sensor's (core's earth_signal): the distorted camera has twice the aperture.
TEST_F(FrameRendererTest, EarthDiskAndGlowFollowEachRaysClosestApproach) {
  for (const double k1 : {0.0, -0.08}) {
    SensorConfig sensor;
    sensor.camera.k1 = k1;
    if (k1 != 0.0) sensor.optics.aperture_cm2 *= 2.0;
    FrameRenderer r(sensor, *index_, make_cpu_rasterizer(1024, 1024, sensor.optics.psf_sigma_px));
    Pose pose;
    pose.t = Epoch::parse_utc("2015-03-01T04:00:00");
    pose.r_i = Vec3(2.0e6, 3.0e6, 5.9e6).normalized() * (wgs84::kA + 800e3);  // high latitude: the flattening matters
    pose.v_i = pose.r_i.cross(Vec3::UnitZ()).normalized() * 7450.0;
    const Mat3 C_e_i_t = C_e_i(pose.t);
    pose.q_i_s = limb_pointing(pose.r_i, C_e_i_t, 0.7, 40e3, 0.0, r.camera());
    RenderOptions o;
    o.noise = false;
    o.mag_max = -30.0;  // no stars: the signal is the Earth alone
    const RenderedFrame f = r.render(pose, 1, o);
    ASSERT_TRUE(f.truth.empty());
    const EarthSignal earth = earth_signal(sensor, r.camera().focal_px(), o.earth_radiance);

    const Vec3 scale(1.0, 1.0, wgs84::kA / wgs84::kB);
    const Vec3 r_e = C_e_i_t * pose.r_i;
    const Mat3 C_i_s = pose.q_i_s.toRotationMatrix();
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> pixel(0.0, 1023.0);
    int disk = 0, glow = 0, sky = 0;
    for (int n = 0; n < 3000; ++n) {
      const int x = static_cast<int>(std::lround(pixel(rng))), y = static_cast<int>(std::lround(pixel(rng)));
      const Vec3 u_i = C_i_s * r.camera().unproject({double(x), double(y)});
      const Vec3 u_e = C_e_i_t * u_i;
      auto scaled_radius = [&](double s) { return (r_e + s * u_e).cwiseProduct(scale).norm(); };
      // Golden-section search for the minimum (the norm of an affine function of s is convex).
      double lo = 0.0, hi = 4.0 * r_e.norm();
      const double g = (std::sqrt(5.0) - 1.0) / 2.0;
      for (int it = 0; it < 120; ++it) {
        const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
        if (scaled_radius(a) < scaled_radius(b))
          hi = b;
        else
          lo = a;
      }
      const double h = scaled_radius(0.5 * (lo + hi)) - wgs84::kA;
      if (std::abs(h) < 1.0 || std::abs(h - 150e3) < 1.0) continue;  // on a boundary: either side is right
      const double expected = h <= 0.0 ? earth.disk_e : h < 150e3 ? earth.glow_e * std::exp(-h / 8000.0) : 0.0;
      const double got = f.signal.at(x, y);
      EXPECT_NEAR(got, expected, 2e-6 * expected + 1e-30) << "pixel " << x << "," << y << " h " << h << " k1 " << k1;
      (h <= 0.0 ? disk : h < 150e3 ? glow : sky)++;
      if (h > 0.0 && h < 150e3) {
        const TangentPoint tp = tangent_point(pose.r_i, u_i, C_e_i_t);
        EXPECT_NEAR(h, tp.height_m, 0.004 * h + 20.0) << "pixel " << x << "," << y;
      }
    }
    // The frame holds all three: disk below, glow across, sky above.
    EXPECT_GT(disk, 300);
    EXPECT_GT(glow, 300);
    EXPECT_GT(sky, 300);
  }
}

TEST_F(FrameRendererTest, VignettingDimsByCosineToTheNOfTheFieldAngle) {
  // A pinhole camera: the field angle at pixel (x, y) has cos = f / sqrt(f^2 + (x - cx)^2 + (y - cy)^2).
  SensorConfig sensor;
  sensor.camera.width_px = 1024;
  sensor.camera.height_px = 768;
  sensor.optics.vignetting_exponent = 6.0;
  FrameRenderer r(sensor, *index_, make_cpu_rasterizer(1024, 768, sensor.optics.psf_sigma_px));
  const double f = r.camera().focal_px(), cx = r.camera().cx(), cy = r.camera().cy();
  RenderOptions o;
  o.noise = false;
  o.earth = false;
  const RenderedFrame frame = r.render(orion_pose(), 5, o);
  ASSERT_GT(frame.truth.size(), 10u);
  double worst = 0.0;
  for (const auto& t : frame.truth) {
    if (t.flags & kTruthFalseStar) continue;
    const double c = f / std::sqrt(f * f + std::pow(t.x_px - cx, 2) + std::pow(t.y_px - cy, 2));
    worst = std::max(worst, std::abs(t.flux_e / (electrons_from_vmag(sensor, t.vmag) * std::pow(c, 6)) - 1.0));
  }
  EXPECT_LT(worst, 1e-9);
  // The image holds the vignetted fluxes: what the truth says (stars inside the image).
  double truth_flux = 0.0, partial = 0.0, image_flux = 0.0;
  for (const auto& t : frame.truth) (t.flags & kTruthPartlyOutside ? partial : truth_flux) += t.flux_e;
  for (float v : frame.signal.e) image_flux += v;
  EXPECT_GE(image_flux, truth_flux * (1 - 1e-4));
  EXPECT_LE(image_flux, (truth_flux + partial) * (1 + 1e-4));
  // The corner, 7.4 deg off axis for the default 12 deg lens: cos^6 = 0.950.
  const double corner = std::pow(f / std::sqrt(f * f + cx * cx + cy * cy), 6);
  EXPECT_NEAR(r.vignetting({0.0, 0.0}), corner, 1e-12);
  EXPECT_NEAR(corner, 0.9503, 1e-3);
}

TEST_F(FrameRendererTest, SkyBackgroundIsAPlaneOfTheGivenLevelAndGradient) {
  const SensorConfig sensor;
  FrameRenderer r(sensor, *index_, make_cpu_rasterizer(1024, 1024, sensor.optics.psf_sigma_px));
  RenderOptions o;
  o.noise = false;
  o.earth = false;
  o.mag_max = -5.0;  // no stars
  o.sky_background_e = 300.0;
  o.sky_gradient_e = 200.0;
  const RenderedFrame f = r.render(orion_pose(), 5, o);
  ASSERT_TRUE(f.truth.empty());
  // Central differences of the plane: its gradient's norm is 200 e- per image width; its value at the principal
  // point (the mean of the four pixels around 511.5, 511.5) is 300.
  const double gx = (f.signal.at(1000, 500) - f.signal.at(20, 500)) / 980.0;
  const double gy = (f.signal.at(500, 1000) - f.signal.at(500, 20)) / 980.0;
  EXPECT_NEAR(std::hypot(gx, gy) * 1024.0, 200.0, 1e-3);
  const double centre =
      0.25 * (f.signal.at(511, 511) + f.signal.at(512, 511) + f.signal.at(511, 512) + f.signal.at(512, 512));
  EXPECT_NEAR(centre, 300.0, 1e-3);
  // Another frame seed turns the gradient another way.
  const RenderedFrame g = r.render(orion_pose(), 6, o);
  EXPECT_GT(std::abs(g.signal.at(1000, 500) - f.signal.at(1000, 500)), 1.0);
}

TEST_F(FrameRendererTest, SmearSpreadsTheStarAlongItsTrack) {
  const SensorConfig sensor;
  FrameRenderer r(sensor, *index_, make_cpu_rasterizer(1024, 1024, sensor.optics.psf_sigma_px));
  RenderOptions o;
  o.noise = false;
  Pose p = orion_pose();
  p.w_is_s = Vec3(0.0, 0.01, 0.0);  // 0.01 rad/s about y: x moves by f * 0.01 * 0.1 s = 4.9 px
  const RenderedFrame still = r.render(orion_pose(), 1, o), moving = r.render(p, 1, o);
  const TruthStar& t = moving.truth.front();
  const int x = static_cast<int>(std::lround(t.x_px)), y = static_cast<int>(std::lround(t.y_px));
  // Peak drops by roughly the track length over the PSF width; the centroid stays at the mid-exposure position.
  EXPECT_LT(moving.signal.at(x, y), 0.5f * still.signal.at(x, y));
  double s = 0, sx = 0;
  for (int j = y - 10; j <= y + 10; ++j)
    for (int i = x - 15; i <= x + 15; ++i) {
      s += moving.signal.at(i, j);
      sx += i * static_cast<double>(moving.signal.at(i, j));
    }
  EXPECT_NEAR(sx / s, t.x_px, 0.02);
}

}  // namespace
}  // namespace starfix::render
