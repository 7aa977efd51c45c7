#include "starfix/config/scenario.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "starfix/core/time.hpp"
#include "starfix/core/units.hpp"
#include "yaml_section.hpp"

namespace starfix::config {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// starid::centroider_names(): config does not link starid (tests/config checks that every one loads).
const std::vector<std::string> kCentroiders{"cog",   "cog3",        "cog5",        "cog7",       "tcog",      "iwc",
                                            "gauss", "gauss_level", "gauss_plane", "gauss_glow", "gauss_free"};
}  // namespace

double frames_per_window(const nav::ObservationWindow& w, double star_rate_hz) {
  return std::floor((w.end_s - w.start_s) * star_rate_hz + 1e-9) + 1.0;
}

Scenario load_scenario(const std::string& path_in, const std::vector<std::string>& overrides) {
  Scenario sc;
  if (path_in.empty()) throw ConfigError("no scenario file given");
  sc.path = path_in;
  const YAML::Node root = load_yaml_with_overrides(sc.path, overrides);
  ConfigSection top(root, std::make_shared<const std::string>(sc.path), "", /*required=*/true);

  auto& t = sc.trajectory;
  ConfigSection tr = top.section("trajectory");
  tr.read("launch_utc", t.launch_utc);
  try {
    (void)Epoch::parse_utc(t.launch_utc);  // checked here, where the file and key are known
  } catch (const std::invalid_argument& e) {
    throw ConfigError(tr.where("launch_utc") + ": " + e.what());
  }
  tr.read("latitude_deg", t.lat_deg, -90.0, 90.0);
  tr.read("longitude_deg", t.lon_deg, -360.0, 360.0);
  tr.read("launch_azimuth_deg", t.launch_azimuth_deg, -360.0, 360.0);
  tr.read("vertical_rise_s", t.vertical_rise_s, 0.0, 1000.0);
  tr.read("burnout_s", t.burnout_s, 1.0, 10000.0);
  tr.read("end_s", t.end_s, 1.0, 1e5);
  tr.read("mass_ratio", t.mass_ratio, 1.01, 100.0);
  tr.read("ballistic_coeff_kg_m2", t.ballistic_coeff_kg_m2, 1.0, 1e6);
  tr.read("target_range_km", t.target_range_km, 1.0, 20000.0);
  tr.read("target_end_altitude_km", t.target_end_altitude_km, 0.0, 5000.0);
  tr.read("imu_rate_hz", t.rate_hz, 10.0, 2000.0);
  tr.read("max_slew_s", t.max_slew_s, 1.0, 1e4);
  std::vector<double> mount;
  tr.read("mounting_euler321_deg", mount, 3);
  t.mounting_b_s = {mount[0] * kDeg, mount[1] * kDeg, mount[2] * kDeg};
  tr.finish();
  t.windows.clear();
  for (ConfigSection& w : top.sections("windows")) {
    nav::ObservationWindow win;
    w.read("start_s", win.start_s, 0.0, kInf);
    w.read("end_s", win.end_s, 0.0, kInf);
    w.read("azimuth_deg", win.azimuth_deg, -360.0, 360.0);
    w.read("tangent_height_km", win.tangent_height_km, 0.0, 200.0);
    w.read("limb_offset_px", win.limb_offset_px, -2000.0, 2000.0);
    w.read("azimuth_search_deg", win.azimuth_search_deg, 0.0, 180.0);
    w.finish();
    t.windows.push_back(win);
  }
  // Without a window the star sensor never sees a star: every star-aided case would quietly be SINS alone.
  if (t.windows.empty())
    throw ConfigError(top.where("windows") + ": no observation window: the star sensor would never observe");

  ConfigSection imu = top.section("imu");
  auto& m = sc.nav.imu;
  imu.read("gyro_bias_deg_h", m.gyro_bias_deg_h, 0.0, 100.0);
  imu.read("accel_bias_ug", m.accel_bias_ug, 0.0, 1e5);
  imu.read("arw_deg_rt_h", m.arw_deg_rt_h, 0.0, 10.0);
  imu.read("vrw_ug_rt_hz", m.vrw_ug_rt_hz, 0.0, 1e5);
  imu.read("gyro_scale_ppm", m.gyro_scale_ppm, 0.0, 1e5);
  imu.read("accel_scale_ppm", m.accel_scale_ppm, 0.0, 1e5);
  imu.finish();

  ConfigSection ie = top.section("initial_errors");
  ie.read("position_m", sc.nav.initial.position_m, 1e-3, 1e6);
  ie.read("velocity_mps", sc.nav.initial.velocity_mps, 1e-6, 1e3);
  ie.read("attitude_arcsec", sc.nav.initial.attitude_arcsec, 1e-3, 1e5);
  ie.finish();

  ConfigSection f = top.section("filter");
  auto& fc = sc.nav.filter;
  f.read("step_s", fc.step_s, 1e-3, 10.0);
  f.read("constraint_interval_s", fc.constraint_interval_s, 1e-3, 100.0);
  f.read("constraint_extra_sigma_ug", fc.constraint_extra_sigma_ug, 0.0, 1e4);
  f.read("gate_probability", fc.gate_probability, 0.0, 1.0 - 1e-12);
  f.read("refraction_min_km", fc.refraction_min_km, 0.0, 100.0);
  f.read("refraction_max_km", fc.refraction_max_km, 0.0, 100.0);
  f.read("refraction_model_sigma_m", fc.refraction_model_sigma_m, 0.0, 1e5);
  f.read("output_interval_s", fc.output_interval_s, 1e-3, 1000.0);
  std::string model = "fit";
  f.read("refraction_model", model, {"fit", "raytraced"});
  fc.raytraced_refraction_model = model == "raytraced";
  f.read("refraction_bias_state", fc.refraction_bias_state);
  f.read("refraction_bias_sigma_m", fc.refraction_bias_sigma_m, 1e-3, 1e5);
  f.finish();

  ConfigSection s = top.section("star_sensor");
  s.read("sensor_file", sc.sensor_file);
  s.read("rate_hz", sc.nav.star_rate_hz, 0.01, 100.0);
  s.read("mag_limit", sc.star_mag_limit, -2.0, 12.0);
  ConfigSection img = s.section("images");
  img.read("correlated_cross_arcsec", sc.correlated_cross_arcsec, 0.0, 3600.0);
  img.read("correlated_roll_arcsec", sc.correlated_roll_arcsec, 0.0, 3600.0);
  img.read("correlated_refraction_fraction", sc.correlated_refraction_fraction, 0.0, 1.0);
  img.read("calibration_darks", sc.calibration_darks, 0, 100000);
  img.read("calibration_flats", sc.calibration_flats, 0, 100000);
  if ((sc.calibration_darks == 0) != (sc.calibration_flats == 0) || sc.calibration_darks == 1 ||
      sc.calibration_flats == 1)
    throw ConfigError(img.where("calibration_flats") +
                      ": with calibration_darks, both 0 (no calibration) or both at least 2");
  img.set_required(false);  // newer than the scenario files users have: absent, auto
  img.read("calibration_seed", sc.calibration_seed);
  img.read("calibration_per_trial", sc.calibration_per_trial);
  img.read("noise_seed", sc.noise_seed);
  img.read("rasterizer", sc.rasterizer, {"auto", "egl", "osmesa", "cpu"});
  img.read("centroid", sc.centroid, kCentroiders);
  img.read("replay_simulated", sc.replay_simulated, {"none", "refraction", "attitude"});
  img.read("replay_without_scene", sc.replay_without_scene);
  img.finish();
  ConfigSection sim = s.section("simulated");
  sim.read("fov_deg", sc.simulated.fov_deg, 0.1, 90.0);
  sim.read("sigma_cross_arcsec", sc.simulated.sigma_cross_arcsec, 1e-4, 3600.0);
  sim.read("sigma_roll_arcsec", sc.simulated.sigma_roll_arcsec, 1e-4, 3600.0);
  std::string noise = "crlb";
  sim.read("refraction_noise", noise, {"crlb", "constant"});
  sc.refraction_noise_crlb = noise == "crlb";
  sim.read("refraction_sigma_arcsec", sc.simulated.refraction_sigma_arcsec, 1e-4, 3600.0);
  sim.read("min_tangent_km", sc.simulated.min_tangent_km, 0.0, 100.0);
  sim.read("max_tangent_km", sc.simulated.max_tangent_km, 0.0, 100.0);
  sim.finish();
  s.finish();
  top.finish();
  if (fc.refraction_min_km >= fc.refraction_max_km)
    throw ConfigError(f.where("refraction_max_km") + ": must exceed filter.refraction_min_km");
  return sc;
}

}  // namespace starfix::config
