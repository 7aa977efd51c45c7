#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/sim/centroid_tune.hpp"
#include "starfix/starid/centroid.hpp"

namespace starfix::apps {

namespace {

struct TuneCliOptions {
  std::vector<std::string> sweeps, sets;
  std::string algorithms = "cog5,iwc,gauss", out, sensor, rasterizer = "auto";
  int stars = 2000;
  std::uint64_t seed = 1;
  bool fixed_patterns = false, no_plots = false;
};

int run_tune(const TuneCliOptions& o) {
  sim::TuneSettings st;
  st.sensor = load_command_sensor(o.sensor, o.sets);
  st.stars = o.stars;
  st.seed = o.seed;
  st.fixed_patterns = o.fixed_patterns;
  st.rasterizer = choose_rasterizer(o.rasterizer, st.sensor, std::cerr);
  st.algorithms.clear();
  std::stringstream ss(o.algorithms);
  for (std::string a; std::getline(ss, a, ',');) {
    starid::make_centroider(a, starid::CentroidOptions{});  // validates the name
    st.algorithms.push_back(a);
  }
  std::vector<sim::Sweep> sweeps;
  for (const auto& s : o.sweeps) sweeps.push_back(sim::parse_sweep(s));
  if (sweeps.empty()) sweeps = {sim::parse_sweep("snr=10,20,50,100,200")};
  const std::vector<sim::TunePoint> points = sim::sweep_points(sweeps);

  std::ostringstream tune, scurve;
  tune << "algorithm,psf_sigma_px,snr,flux_e,background_e,read_noise_e,window_px,threshold_sigma,n_stars,failures,"
          "gradient_e_px,rms_error_px,crlb_px,ratio,bias_px,bias_y_px,plane_fraction,saturated_fraction,glow_scale_px,"
          "phase_bias_y_px\n";
  scurve << "algorithm,psf_sigma_px,snr,phase_px,bias_px,n\n";
  Progress progress("centroid-tune", points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (const sim::TuneRow& r : sim::run_tune_point(st, points[k], k)) {
      tune << r.algorithm << "," << std::setprecision(6) << r.psf_sigma_px << "," << r.snr << "," << r.flux_e << ","
           << r.background_e << "," << r.read_noise_e << "," << r.window_px << "," << r.threshold_sigma << ","
           << r.n_stars << "," << r.failures << "," << r.gradient_e_px << "," << r.rms_error_px << "," << r.crlb_px
           << "," << r.ratio << "," << r.bias_px << "," << r.bias_y_px << "," << r.plane_fraction << ","
           << r.saturated_fraction << "," << r.glow_scale_px << "," << r.phase_bias_y_px << "\n";
      const int bins = static_cast<int>(r.scurve_n.size());
      for (int b = 0; b < bins; ++b) {
        scurve << r.algorithm << "," << r.psf_sigma_px << "," << r.snr << "," << (b + 0.5) / bins - 0.5 << ","
               << r.scurve_bias_px[static_cast<std::size_t>(b)] << "," << r.scurve_n[static_cast<std::size_t>(b)]
               << "\n";
      }
    }
    progress.step(k + 1);
  }
  namespace fs = std::filesystem;
  fs::create_directories(o.out);
  write_text_atomic((fs::path(o.out) / "tune.csv").string(), tune.str());
  write_text_atomic((fs::path(o.out) / "scurve.csv").string(), scurve.str());
  std::string plots = "plots skipped";
  if (!o.no_plots) {
    const bool gradient_swept = std::any_of(
        sweeps.begin(), sweeps.end(), [](const sim::Sweep& s) { return s.name == "gradient" && s.values.size() > 1; });
    plots = run_plot_script("plot_tune.py", o.out,
                            std::string("plots tune.png, scurve.png") + (gradient_swept ? ", gradient.png" : ""));
  }
  progress.finish(std::to_string(points.size()) + " points x " + std::to_string(st.algorithms.size()) +
                  " algorithms -> " + o.out + "/tune.csv, scurve.csv; " + plots);
  return 0;
}

}  // namespace

void add_tune_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand(
      "centroid-tune", "Measure centroiders against truth and the Cramer-Rao bound over parameter sweeps");
  auto o = std::make_shared<TuneCliOptions>();
  cmd->add_option("--sweep", o->sweeps,
                  "name=a:b:step or name=v1,v2 with name in psf_sigma, snr, mag, background, read_noise, window, "
                  "threshold, gradient (the background's slope along y, e-/px per px), glow_scale (px: the background "
                  "falls along y as exp(-y / glow_scale), as the limb glow; repeatable; default snr=10,20,50,100,200)");
  cmd->add_option("--algorithms", o->algorithms, "Comma-separated centroiders")->capture_default_str();
  cmd->add_option("--stars", o->stars, "Stars per sweep point")->check(CLI::Range(10, 10000000))->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed")->check(seed_check())->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--sensor", o->sensor, "Sensor YAML");
  cmd->add_option("--set", o->sets, "Override a sensor key");
  cmd->add_flag("--fixed-patterns", o->fixed_patterns, "Keep PRNU, DSNU and hot pixels (default: calibrated sensor)");
  add_rasterizer_option(*cmd, o->rasterizer);
  cmd->add_flag("--no-plots", o->no_plots, "Write the CSV files only");
  out.push_back({cmd, [o] { return run_tune(*o); }});
}

}  // namespace starfix::apps
