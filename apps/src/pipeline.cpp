#include "starfix/apps/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "starfix/apps/paths.hpp"
#include "starfix/apps/sensor_bridge.hpp"
#include "starfix/catalog/io.hpp"
#include "starfix/core/earth.hpp"

namespace starfix::apps {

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

AttitudePipeline::AttitudePipeline(const SensorConfig& sensor, const std::string& catalog_path,
                                   const std::string& pattern_db_path, bool verbose,
                                   std::optional<starid::IdentifyOptions> identify)
    : sensor_(sensor),
      camera_(sensor.camera),
      catalog_(catalog::read_catalog_fits(catalog_path.empty() ? default_catalog_path() : catalog_path)),
      extractor_(extract_options_for(sensor)) {
  index_ = std::make_unique<catalog::SkyIndex>(catalog_);
  const starid::PatternDbOptions po = pattern_db_options_for(sensor);
  std::string path = pattern_db_path;
  if (path.empty()) {
    std::ostringstream name;
    name << "patterns_edge" << po.max_edge_deg << "_v" << po.mag_max << "_n" << po.stars_per_circle << ".db";
    path = (std::filesystem::path(default_catalog_path()).parent_path() / name.str()).string();
  }
  bool loaded = false;
  if (std::filesystem::exists(path)) {
    try {
      db_ = starid::PatternDatabase::load(path);
      loaded = db_.built_from(catalog_, po);
    } catch (const std::exception& e) {
      if (verbose) std::cerr << "pattern database " << path << " unusable (" << e.what() << "): rebuilding\n";
    }
  }
  if (!loaded) {
    const auto t0 = std::chrono::steady_clock::now();
    db_ = starid::PatternDatabase::build(catalog_, po);
    db_.save(path);
    if (verbose) {
      std::cerr << "pattern database: " << db_.size() << " patterns of " << db_.pattern_star_count()
                << " stars built in " << std::lround(ms_since(t0)) << " ms -> " << path << "\n";
    }
  }
  identifier_ =
      std::make_unique<starid::StarIdentifier>(*index_, db_, camera_, identify.value_or(identify_options_for(sensor)));
}

void AttitudePipeline::set_calibration(starid::DetectorCalibration c) {
  starid::ExtractOptions o = extract_options_for(sensor_);
  if (!c.empty()) o.centroid.prnu = c.gain_error;
  extractor_ = starid::StarExtractor(o);
  calibration_ = std::move(c);
}

FrameResult AttitudePipeline::process(const cv::Mat& dn, const Epoch& t, const Vec3& v_i, const Vec3& r_i,
                                      SolveMode mode, const std::optional<Quat>& prior_q_i_s, double prior_sigma_rad) {
  FrameResult fr;
  auto t0 = std::chrono::steady_clock::now();
  if (!calibration_.empty()) {
    starid::apply_calibration(calibration_, dn, corrected_);
    last_ = extractor_.extract(corrected_);
  } else {
    last_ = extractor_.extract(dn);
  }
  fr.detect_ms = ms_since(t0);
  fr.n_detected = static_cast<int>(last_.stars.size());
  t0 = std::chrono::steady_clock::now();
  const catalog::ApparentPlace ap(t, v_i, r_i);
  // Away from the geocentre the Earth may be in view: grazing stars are kept out of the attitude.
  std::optional<starid::ObserverGeometry> geo;
  if (r_i.norm() > wgs84::kA) geo = starid::ObserverGeometry{r_i, C_e_i(t)};
  const starid::ObserverGeometry* g = geo ? &*geo : nullptr;
  const bool tracking = mode != SolveMode::kLostInSpace && prior_q_i_s.has_value();
  if (tracking) fr.solution = identifier_->track(last_.stars, ap, *prior_q_i_s, prior_sigma_rad, g);
  if (!tracking || (fr.solution.status != starid::SolveStatus::kOk && mode == SolveMode::kAuto)) {
    fr.solution = identifier_->lost_in_space(last_.stars, ap, g);
  }
  fr.solve_ms = ms_since(t0);
  if (geo && fr.solution.status == starid::SolveStatus::kOk) {
    starid::RefractionOptions ro;
    ro.mag_max = identifier_->options().verify_mag_max;
    fr.refraction = starid::measure_refraction(last_.stars, fr.solution, *index_, ap, *geo, camera_, ro);
  }
  return fr;
}

}  // namespace starfix::apps
