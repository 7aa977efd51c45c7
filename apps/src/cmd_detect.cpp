#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/csv.hpp"
#include "starfix/pipeline/image_list.hpp"
#include "starfix/pipeline/sensor_options.hpp"
#include "starfix/starid/extract.hpp"
#include "starfix/starid/image_file.hpp"

namespace starfix::apps {

namespace {

struct DetectCliOptions {
  std::vector<std::string> inputs;
  std::string out, sensor, algorithm = "gauss";
  std::vector<std::string> sets;
  double threshold = 5.0;
};

int run_detect(const DetectCliOptions& o) {
  const SensorConfig sensor = load_command_sensor(o.sensor, o.sets);
  starid::ExtractOptions eo = pipeline::extract_options_for(sensor, o.algorithm);
  eo.detection.threshold_sigma = o.threshold;
  starid::StarExtractor extractor(eo);
  const std::vector<std::string> images = pipeline::expand_image_list(o.inputs);
  refuse_output_over_input("--out", o.out, images);
  std::ostringstream csv;
  // A row per star (status ok), and one per frame without any: no_stars, or error with the reason.
  csv << "frame,x,y,flux,sigma_x,sigma_y,snr,flags,status,message\n" << std::fixed;
  Progress progress("detect", images.size());
  std::size_t failed = 0, stars = 0;
  for (std::size_t k = 0; k < images.size(); ++k) {
    const std::string name = std::filesystem::path(images[k]).filename().string();
    try {
      const starid::LoadedImage img = starid::load_image(images[k]);
      const starid::ExtractResult r =
          extractor.extract(sensor.camera.bayer ? starid::luminance_from_bayer(img.dn) : img.dn);
      for (const auto& s : r.stars) {
        csv << name << "," << std::setprecision(4) << s.x << "," << s.y << "," << std::setprecision(1) << s.flux_dn
            << "," << std::setprecision(4) << std::sqrt(s.cov(0, 0)) << "," << std::sqrt(s.cov(1, 1)) << ","
            << std::setprecision(1) << s.snr << "," << s.flags << ",ok,\n";
      }
      if (r.stars.empty()) csv << name << ",,,,,,,,no_stars,\n";
      stars += r.stars.size();
    } catch (const std::exception& e) {
      std::cerr << "\ndetect: " << e.what() << " (skipped)\n";
      csv << name << ",,,,,,,,error," << csv_quoted(e.what()) << "\n";
      ++failed;
    }
    progress.step(k + 1);
  }
  write_text_atomic(o.out, csv.str());
  progress.finish(std::to_string(images.size() - failed) + " images, " + std::to_string(stars) + " stars, " +
                  std::to_string(failed) + " failed -> " + o.out);
  return failed ? 1 : 0;
}

}  // namespace

void add_detect_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand("detect", "Detect and centroid stars in images (FITS, PNG, TIFF)");
  auto o = std::make_shared<DetectCliOptions>();
  cmd->add_option("images", o->inputs, "Image files or folders")->required();
  cmd->add_option("--out", o->out, "Output CSV: frame,x,y,flux,sigma_x,sigma_y,snr,flags,status,message")->required();
  cmd->add_option("--sensor", o->sensor, "Sensor YAML (PSF width, gain, saturation)");
  cmd->add_option("--set", o->sets, "Override a sensor key");
  cmd->add_option("--algorithm", o->algorithm, "Centroider")
      ->check(CLI::IsMember(starid::centroider_names()))
      ->capture_default_str();
  cmd->add_option("--threshold", o->threshold, "Detection threshold, in units of the local noise")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  out.push_back({cmd, [o] { return run_detect(*o); }});
}

}  // namespace starfix::apps
