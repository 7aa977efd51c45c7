// The Earth's surface brightness in a sensor's electrons: against the photometry written out by hand, and the
// glow's profile with height.
#include "starfix/core/earth_radiance.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "starfix/core/camera.hpp"

namespace starfix {
namespace {

TEST(EarthRadiance, ASurfaceGivesItsBrightnessTimesThePixelsSolidAngle) {
  const SensorConfig s;  // 2.9e6 photons/s/cm^2 at V 0, 2.88 cm^2, 0.7, QE 0.5, 0.1 s; 12 deg over 1024 px
  const double f_px = 512.0 / std::tan(6.0 * std::acos(-1.0) / 180.0);
  ASSERT_NEAR(CameraModel(s.camera).focal_px(), f_px, 1e-9);
  const double pixel_arcsec = 180.0 * 3600.0 / std::acos(-1.0) / f_px;  // 42.34"
  const double v0_e = 2.9e6 * 2.88 * 0.7 * 0.5 * 0.1;                   // 292,320 e- from a V = 0 star
  for (double mu : {15.6, 16.35, 21.0}) {
    const double by_hand = v0_e * std::pow(10.0, -0.4 * mu) * pixel_arcsec * pixel_arcsec;
    EXPECT_NEAR(electrons_per_pixel(s, f_px, mu), by_hand, 1e-12 * by_hand) << mu;
  }
  // The defaults with the default sensor: the renderer's former 300 and 150 e-, within their rounding to 0.05 mag.
  const EarthSignal e = earth_signal(s, f_px, EarthRadiance{});
  EXPECT_NEAR(e.disk_e, 301.6, 0.05);
  EXPECT_NEAR(e.glow_e, 151.2, 0.05);
  // Another sensor: twice the aperture, half the exposure, and a focal length twice as long (a quarter of the
  // solid angle): a quarter of the electrons.
  SensorConfig t = s;
  t.optics.aperture_cm2 *= 2.0;
  t.detector.exposure_s *= 0.5;
  EXPECT_NEAR(electrons_per_pixel(t, 2.0 * f_px, 15.6), 0.25 * e.disk_e, 1e-12 * e.disk_e);
}

TEST(EarthRadiance, TheGlowFallsByItsScaleHeightToItsTop) {
  const EarthSignal e{300.0, 150.0};
  EXPECT_EQ(e.at_height(0.0), 300.0);  // the ray meets the disk
  EXPECT_EQ(e.at_height(-5e3), 300.0);
  EXPECT_NEAR(e.at_height(1e-3), 150.0, 1e-4);
  EXPECT_NEAR(e.at_height(8e3), 150.0 / std::exp(1.0), 1e-12);
  EXPECT_NEAR(e.at_height(40e3), 150.0 * std::exp(-5.0), 1e-12);
  EXPECT_EQ(e.at_height(150e3 + 1.0), 0.0);
}

}  // namespace
}  // namespace starfix
