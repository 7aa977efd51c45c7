#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/pipeline/calibration_file.hpp"
#include "starfix/sim/calibration_frames.hpp"

namespace starfix::apps {

namespace {

struct CalibrateCliOptions {
  std::string sensor, out;
  std::vector<std::string> sets;
  sim::CalibrationPlan plan;
};

int run_calibrate(const CalibrateCliOptions& o) {
  const SensorConfig sensor = load_command_sensor(o.sensor, o.sets);
  const auto t0 = std::chrono::steady_clock::now();
  const starid::DetectorCalibration c = sim::take_calibration_frames(sensor, o.plan);
  pipeline::write_calibration_fits(o.out, c, sensor.sensor_seed);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << std::fixed << std::setprecision(3) << "calibration of sensor seed " << sensor.sensor_seed << ": "
            << c.dark_frames << " darks, " << c.flat_frames << " flats at " << o.plan.flat_level
            << " of the full well (" << std::setprecision(1) << s << " s)\n"
            << std::setprecision(3) << "  dark mean " << c.dark_mean_dn << " DN, its error " << c.dark_error_dn
            << " DN rms; gain error " << 100.0 * c.gain_error << " % rms (PRNU " << 100.0 * sensor.detector.prnu
            << " %)\n  -> " << o.out << "\n";
  return 0;
}

}  // namespace

void add_calibrate_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand(
      "calibrate",
      "Take the sensor's dark and flat-field frames (simulated) and write the calibration FITS that "
      "process --calibration applies");
  auto o = std::make_shared<CalibrateCliOptions>();
  cmd->add_option("--out", o->out, "Calibration FITS to write")->required();
  cmd->add_option("--sensor", o->sensor, "Sensor YAML (default: assets/sensors/default.yaml)");
  cmd->add_option("--set", o->sets, "Override a sensor key, e.g. --set sensor_seed=2");
  cmd->add_option("--darks", o->plan.dark_frames, "Dark frames averaged")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--flats", o->plan.flat_frames, "Flat frames averaged")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--flat-level", o->plan.flat_level, "Flat signal as a fraction of the full well")
      ->check(CLI::Range(0.01, 0.95))
      ->capture_default_str();
  cmd->add_option("--seed", o->plan.seed, "Seed of the calibration frames' temporal noise")
      ->check(seed_check())
      ->capture_default_str();
  out.push_back({cmd, [o] { return run_calibrate(*o); }});
}

}  // namespace starfix::apps
