// The default scenario file describes the paper's scenario (the same as nav::TrajectorySpec::paper() and the
// defaults the navigator's tests use), and overrides reach the structs.
#include "starfix/config/scenario.hpp"

#include <gtest/gtest.h>

#include "starfix/config/error.hpp"
#include "starfix/starid/centroid.hpp"
#include "support/default_files.hpp"

namespace starfix::config {
namespace {

TEST(Scenario, DefaultFileIsThePapersScenario) {
  const Scenario sc = config::load_scenario(test::default_scenario_file());
  const nav::TrajectorySpec paper = nav::TrajectorySpec::paper();
  EXPECT_EQ(sc.trajectory.launch_utc, "2015-01-01T00:00:00");
  EXPECT_DOUBLE_EQ(sc.trajectory.lat_deg, 40.0);
  EXPECT_DOUBLE_EQ(sc.trajectory.lon_deg, 116.0);
  EXPECT_DOUBLE_EQ(sc.trajectory.burnout_s, 180.0);
  EXPECT_DOUBLE_EQ(sc.trajectory.end_s, 2700.0);
  ASSERT_EQ(sc.trajectory.windows.size(), paper.windows.size());
  for (std::size_t i = 0; i < paper.windows.size(); ++i) {
    const auto &a = sc.trajectory.windows[i], &b = paper.windows[i];
    EXPECT_DOUBLE_EQ(a.start_s, b.start_s);
    EXPECT_DOUBLE_EQ(a.end_s, b.end_s);
    EXPECT_DOUBLE_EQ(a.azimuth_deg, b.azimuth_deg);
    EXPECT_DOUBLE_EQ(a.azimuth_search_deg, b.azimuth_search_deg);
    EXPECT_DOUBLE_EQ(a.tangent_height_km, b.tangent_height_km);
    EXPECT_DOUBLE_EQ(a.limb_offset_px, b.limb_offset_px);
  }
  EXPECT_DOUBLE_EQ(sc.nav.imu.gyro_bias_deg_h, 0.01);
  EXPECT_DOUBLE_EQ(sc.nav.imu.accel_bias_ug, 50.0);
  const nav::SimulatedSensorConfig sim;
  EXPECT_DOUBLE_EQ(sc.simulated.sigma_cross_arcsec, sim.sigma_cross_arcsec);
  EXPECT_DOUBLE_EQ(sc.simulated.sigma_roll_arcsec, sim.sigma_roll_arcsec);
}

TEST(Scenario, OverridesAndErrors) {
  const Scenario sc =
      config::load_scenario(test::default_scenario_file(), {"filter.step_s=0.05", "star_sensor.rate_hz=4"});
  EXPECT_DOUBLE_EQ(sc.nav.filter.step_s, 0.05);
  EXPECT_DOUBLE_EQ(sc.nav.star_rate_hz, 4.0);
  try {
    config::load_scenario(test::default_scenario_file(), {"filter.refraction_min_km=50"});
    FAIL() << "an empty refraction band was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("filter.refraction_max_km"), std::string::npos) << e.what();
  }
  EXPECT_THROW(config::load_scenario(test::default_scenario_file(), {"windows=3"}), ConfigError);
  try {
    config::load_scenario(test::default_scenario_file(), {"star_sensor.images.calibration_darks=0"});
    FAIL() << "flats without darks were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration_flats"), std::string::npos) << e.what();
  }
  const Scenario uncalibrated =
      config::load_scenario(test::default_scenario_file(),
                            {"star_sensor.images.calibration_darks=0", "star_sensor.images.calibration_flats=0"});
  EXPECT_EQ(uncalibrated.calibration_darks, 0);
  EXPECT_EQ(config::load_scenario(test::default_scenario_file()).calibration_seed, 1u);
  EXPECT_EQ(
      config::load_scenario(test::default_scenario_file(), {"star_sensor.images.calibration_seed=7"}).calibration_seed,
      7u);
  EXPECT_THROW(config::load_scenario(test::default_scenario_file(), {"star_sensor.images.calibration_seed=-1"}),
               ConfigError);
  EXPECT_EQ(config::load_scenario(test::default_scenario_file()).noise_seed, 0u);
  EXPECT_EQ(config::load_scenario(test::default_scenario_file(), {"star_sensor.images.noise_seed=3"}).noise_seed, 3u);
  EXPECT_FALSE(config::load_scenario(test::default_scenario_file()).calibration_per_trial);
  EXPECT_TRUE(config::load_scenario(test::default_scenario_file(), {"star_sensor.images.calibration_per_trial=true"})
                  .calibration_per_trial);
  EXPECT_THROW(
      config::load_scenario(test::default_scenario_file(), {"star_sensor.images.calibration_per_trial=sometimes"}),
      ConfigError);
}

TEST(Scenario, CentroidIsAnyOfStaridsCentroiders) {
  EXPECT_EQ(config::load_scenario(test::default_scenario_file()).centroid, "gauss");
  for (const std::string& name : starid::centroider_names())
    EXPECT_EQ(config::load_scenario(test::default_scenario_file(), {"star_sensor.images.centroid=" + name}).centroid,
              name);
  try {
    config::load_scenario(test::default_scenario_file(), {"star_sensor.images.centroid=gaus"});
    FAIL() << "an unknown centroider was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("star_sensor.images.centroid"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace starfix::config
