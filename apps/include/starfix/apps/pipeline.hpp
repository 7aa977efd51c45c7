#pragma once
// The image-to-attitude pipeline as the apps run it: catalogue, sky index, pattern database (built or loaded),
// extraction and identification with the sensor's options, and one call per frame.
#include <memory>
#include <optional>
#include <string>

#include "starfix/catalog/catalog.hpp"
#include "starfix/catalog/sky_index.hpp"
#include "starfix/core/camera.hpp"
#include "starfix/core/sensor_config.hpp"
#include "starfix/starid/calibration.hpp"
#include "starfix/starid/extract.hpp"
#include "starfix/starid/identify.hpp"
#include "starfix/starid/pattern_db.hpp"
#include "starfix/starid/refraction.hpp"

namespace starfix::apps {

enum class SolveMode { kLostInSpace, kTrack, kAuto };
SolveMode parse_solve_mode(const std::string& s);

struct FrameResult {
  starid::Solution solution;
  std::vector<starid::RefractionMeasurement> refraction;  // limb frames only
  int n_detected = 0;
  double detect_ms = 0.0;
  double solve_ms = 0.0;
};

class AttitudePipeline {
 public:
  // pattern_db_path empty: the default file in the build's data folder (built when missing or stale).
  AttitudePipeline(const SensorConfig& sensor, const std::string& catalog_path, const std::string& pattern_db_path,
                   bool verbose = true, std::optional<starid::IdentifyOptions> identify = std::nullopt);

  // Dark and flat-field correction of every frame before extraction (the centroider's PRNU term becomes what the
  // calibration leaves, its gain error). An empty calibration switches it off.
  void set_calibration(starid::DetectorCalibration c);
  const starid::DetectorCalibration& calibration() const { return calibration_; }

  // One frame: extraction, then identification (track from the prior when given and asked for, lost-in-space
  // otherwise or as the fallback in auto mode).
  FrameResult process(const cv::Mat& dn, const Epoch& t, const Vec3& v_i, const Vec3& r_i, SolveMode mode,
                      const std::optional<Quat>& prior_q_i_s, double prior_sigma_rad);

  const CameraModel& camera() const { return camera_; }
  const catalog::Catalog& catalog() const { return catalog_; }
  starid::StarExtractor& extractor() { return extractor_; }
  const starid::StarIdentifier& identifier() const { return *identifier_; }
  const starid::ExtractResult& last_extraction() const { return last_; }

 private:
  SensorConfig sensor_;
  CameraModel camera_;
  catalog::Catalog catalog_;
  std::unique_ptr<catalog::SkyIndex> index_;
  starid::PatternDatabase db_;
  starid::StarExtractor extractor_;
  std::unique_ptr<starid::StarIdentifier> identifier_;
  starid::ExtractResult last_;
  starid::DetectorCalibration calibration_;
  cv::Mat corrected_;
};

}  // namespace starfix::apps
