// The calibration file: what is written is read back exactly, and a file that is not one is named in the error.
#include "starfix/sim/calibration_frames.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "starfix/config/sensor_yaml.hpp"
#include "starfix/pipeline/calibration_file.hpp"
#include "support/default_files.hpp"

namespace starfix::sim {
namespace {

TEST(CalibrationFile, RoundTripIsExact) {
  SensorConfig s = config::load_sensor_config(test::default_sensor_file());
  s.camera.width_px = 96;
  s.camera.height_px = 64;
  CalibrationPlan plan;
  plan.dark_frames = 4;
  plan.flat_frames = 3;
  const starid::DetectorCalibration c = take_calibration_frames(s, plan);
  const std::string path = (std::filesystem::temp_directory_path() / "starfix_calibration_test.fits").string();
  pipeline::write_calibration_fits(path, c, s.sensor_seed);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const starid::DetectorCalibration r = pipeline::read_calibration_fits(path);
  ASSERT_EQ(r.dark_dn.size(), cv::Size(96, 64));
  EXPECT_EQ(cv::norm(r.dark_dn, c.dark_dn, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(r.gain, c.gain, cv::NORM_INF), 0.0);
  // (header keys are written with 15 significant digits)
  EXPECT_NEAR(r.dark_mean_dn, c.dark_mean_dn, 1e-12 * c.dark_mean_dn);
  EXPECT_NEAR(r.gain_error, c.gain_error, 1e-12 * c.gain_error);
  EXPECT_NEAR(r.dark_error_dn, c.dark_error_dn, 1e-12 * c.dark_error_dn);
  EXPECT_EQ(r.dark_frames, 4);
  EXPECT_EQ(r.flat_frames, 3);
  // The frames carry the sensor's patterns: the gain spreads by its PRNU (1 %), well above 3 flats' noise.
  cv::Scalar mean, sd;
  cv::meanStdDev(c.gain, mean, sd);
  EXPECT_NEAR(mean[0], 1.0, 1e-6);
  EXPECT_GT(sd[0], 0.8 * s.detector.prnu);
  std::filesystem::remove(path);
}

TEST(CalibrationFile, ErrorsNameTheFile) {
  const std::string path = (std::filesystem::temp_directory_path() / "starfix_not_a_calibration.fits").string();
  std::ofstream(path) << "not FITS";
  try {
    pipeline::read_calibration_fits(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  EXPECT_THROW(pipeline::read_calibration_fits("/nonexistent/calibration.fits"), std::runtime_error);
}

}  // namespace
}  // namespace starfix::sim
