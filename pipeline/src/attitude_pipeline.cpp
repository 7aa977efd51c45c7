#include "starfix/pipeline/attitude_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "starfix/catalog/io.hpp"
#include "starfix/core/earth.hpp"
#include "starfix/core/file_kind.hpp"
#include "starfix/pipeline/sensor_options.hpp"

namespace starfix::pipeline {

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

SolveMode parse_solve_mode(const std::string& s) {
  if (s == "lis") return SolveMode::kLostInSpace;
  if (s == "track") return SolveMode::kTrack;
  if (s == "auto") return SolveMode::kAuto;
  throw std::invalid_argument("mode '" + s + "': expected lis, track or auto");
}

std::string default_pattern_db_path(const std::string& catalog_path, const starid::PatternDbOptions& po) {
  std::ostringstream name;
  name << "patterns_edge" << po.max_edge_deg << "_v" << po.mag_max << "_n" << po.stars_per_circle << ".db";
  return (std::filesystem::path(catalog_path).parent_path() / name.str()).string();
}

PipelineResources load_pipeline_resources(const SensorConfig& sensor, const std::string& catalog_path,
                                          const std::string& pattern_db_path, std::ostream* log) {
  if (catalog_path.empty()) throw std::invalid_argument("no catalogue file given");
  auto catalog = std::make_shared<const catalog::Catalog>(catalog::read_catalog_fits(catalog_path));
  auto index = std::make_shared<const catalog::SkyIndex>(*catalog);
  return load_pipeline_resources(sensor, std::move(catalog), std::move(index), catalog_path, pattern_db_path, log);
}

PipelineResources load_pipeline_resources(const SensorConfig& sensor, std::shared_ptr<const catalog::Catalog> catalog,
                                          std::shared_ptr<const catalog::SkyIndex> index,
                                          const std::string& catalog_path, const std::string& pattern_db_path,
                                          std::ostream* log) {
  if (!catalog || !index) throw std::invalid_argument("load_pipeline_resources: no catalogue given");
  PipelineResources r;
  r.catalog = catalog;
  r.index = std::move(index);
  const starid::PatternDbOptions po = pattern_db_options_for(sensor);
  const std::string path = pattern_db_path.empty() ? default_pattern_db_path(catalog_path, po) : pattern_db_path;
  if (std::filesystem::exists(path)) {
    // Only a database of starfix's own (stale or another format version) is rebuilt over; anything else at that
    // path is the user's file, named back to them rather than replaced by ~80 MB of patterns.
    std::error_code ec;
    if (std::filesystem::file_size(path, ec) > 0 && !starid::PatternDatabase::is_own_file(path)) {
      throw std::runtime_error(path + ": is " + file_kind(path) +
                               ", not a starfix pattern database: not overwritten (give another pattern database "
                               "path, or remove the file)");
    }
    try {
      auto db = std::make_shared<starid::PatternDatabase>(starid::PatternDatabase::load(path));
      if (db->built_from(*catalog, po)) r.patterns = std::move(db);
    } catch (const std::exception& e) {
      if (log) *log << "pattern database " << path << " unusable (" << e.what() << "): rebuilding\n";
    }
  }
  if (!r.patterns) {
    const auto t0 = std::chrono::steady_clock::now();
    auto db = std::make_shared<starid::PatternDatabase>(starid::PatternDatabase::build(*catalog, po));
    try {
      db->save(path);
      if (log)
        *log << "pattern database: " << db->size() << " patterns of " << db->pattern_star_count() << " stars built in "
             << std::lround(ms_since(t0)) << " ms -> " << path << "\n";
    } catch (const std::exception& e) {
      // A read-only catalogue folder (an installed prefix) costs a rebuild per run, not the run.
      if (log) *log << "pattern database built in memory; not saved (" << e.what() << ")\n";
    }
    r.patterns = std::move(db);
  }
  return r;
}

AttitudePipeline::AttitudePipeline(const SensorConfig& sensor, PipelineResources resources,
                                   std::optional<starid::IdentifyOptions> identify)
    : sensor_(sensor),
      camera_(sensor.camera),
      resources_(std::move(resources)),
      extractor_(extract_options_for(sensor)) {
  if (!resources_.catalog || !resources_.index || !resources_.patterns)
    throw std::invalid_argument("AttitudePipeline: catalogue, sky index and pattern database are all needed");
  identifier_ = std::make_unique<starid::StarIdentifier>(*resources_.index, *resources_.patterns, camera_,
                                                         identify.value_or(identify_options_for(sensor)));
  if (sensor_.geometry_only) {
    for (const auto& star : resources_.catalog->stars) sky_vmag_sorted_.push_back(star.vmag);
    std::sort(sky_vmag_sorted_.begin(), sky_vmag_sorted_.end());
  }
}

starid::ExtractOptions AttitudePipeline::extract_options() const {
  starid::ExtractOptions o = extract_options_for(sensor_, centroid_);
  if (calibration_) o.centroid.prnu = calibration_->gain_error;  // what the flat field leaves of the PRNU
  return o;
}

void AttitudePipeline::set_calibration(std::shared_ptr<const starid::DetectorCalibration> c) {
  calibration_ = c && !c->empty() ? std::move(c) : nullptr;
  extractor_ = starid::StarExtractor(extract_options());
}

void AttitudePipeline::set_centroid(const std::string& algorithm) {
  centroid_ = algorithm;
  extractor_ = starid::StarExtractor(extract_options());  // make_centroider refuses an unknown name
}

FrameResult AttitudePipeline::process(const cv::Mat& dn, const Epoch& t, const Vec3& v_i, const Vec3& r_i,
                                      SolveMode mode, const std::optional<Quat>& prior_q_i_s, double prior_sigma_rad,
                                      double prior_focal_px) {
  FrameResult fr;
  auto t0 = std::chrono::steady_clock::now();
  // Dark and flat apply to the raw pixels; a colour mosaic becomes luminance after them.
  const cv::Mat* img = &dn;
  if (calibration_) {
    // A 16-bit frame is read as it is: the calibration's one pass is its conversion too.
    starid::apply_calibration(*calibration_, dn, corrected_);
    img = &corrected_;
  } else if (dn.depth() != CV_32F) {
    dn.convertTo(corrected_, CV_32F);
    img = &corrected_;
  }
  if (sensor_.camera.bayer) {
    luminance_ = starid::luminance_from_bayer(*img);
    img = &luminance_;
  }
  last_ = extractor_.extract(*img);
  fr.detect_ms = ms_since(t0);
  if (floor_px_ > 0.0)
    for (auto& star : last_.stars) star.cov += Eigen::Matrix2d::Identity() * (floor_px_ * floor_px_);
  fr.n_detected = static_cast<int>(last_.stars.size());
  if (sensor_.geometry_only) {
    identifier_->set_verify_mag_max(
        verify_mag_for_detections(sky_vmag_sorted_, camera_.fov_x_rad() * camera_.fov_y_rad(), fr.n_detected));
  }
  t0 = std::chrono::steady_clock::now();
  const catalog::ApparentPlace ap(t, v_i, r_i);
  // Away from the geocentre the Earth may be in view: grazing stars are kept out of the attitude.
  std::optional<starid::ObserverGeometry> geo;
  if (r_i.norm() > wgs84::kA) geo = starid::ObserverGeometry{r_i, C_e_i(t)};
  const starid::ObserverGeometry* g = geo ? &*geo : nullptr;
  const bool tracking = mode != SolveMode::kLostInSpace && prior_q_i_s.has_value();
  if (tracking) fr.solution = identifier_->track(last_.stars, ap, *prior_q_i_s, prior_sigma_rad, g, prior_focal_px);
  if (!tracking || (fr.solution.status != starid::SolveStatus::kOk && mode == SolveMode::kAuto)) {
    fr.solution = identifier_->lost_in_space(last_.stars, ap, g);
  }
  fr.solve_ms = ms_since(t0);
  if (geo && fr.solution.status == starid::SolveStatus::kOk) {
    starid::RefractionOptions ro;
    ro.mag_max = identifier_->options().verify_mag_max;
    fr.refraction = starid::measure_refraction(last_.stars, fr.solution, *resources_.index, ap, *geo, camera_, ro);
  }
  return fr;
}

}  // namespace starfix::pipeline
