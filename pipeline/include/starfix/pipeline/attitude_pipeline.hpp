#pragma once
// One image in, an attitude and the refraction stars out: detector calibration, extraction (detection and
// centroiding), identification (tracking from a prior or lost-in-space), attitude with covariance, and the
// refraction angles of grazing stars. What never changes during a run (catalogue, sky index, pattern database,
// detector calibration) is built once as PipelineResources and shared read-only by every worker's pipeline;
// each AttitudePipeline keeps only its own scratch images, so one per thread.
#include <iosfwd>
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
#include "starfix/starid/image_file.hpp"
#include "starfix/starid/pattern_db.hpp"
#include "starfix/starid/refraction.hpp"

namespace starfix::pipeline {

enum class SolveMode { kLostInSpace, kTrack, kAuto };
// "lis", "track" or "auto"; throws std::invalid_argument naming the text otherwise.
SolveMode parse_solve_mode(const std::string& s);

struct FrameResult {
  starid::Solution solution;
  std::vector<starid::RefractionMeasurement> refraction;  // limb frames only
  int n_detected = 0;
  double detect_ms = 0.0;
  double solve_ms = 0.0;
};

// The read-only data of a run. The sky index and the pattern database refer to the catalogue they hold.
struct PipelineResources {
  std::shared_ptr<const catalog::Catalog> catalog;
  std::shared_ptr<const catalog::SkyIndex> index;
  std::shared_ptr<const starid::PatternDatabase> patterns;
};

// The pattern database file used when none is named: beside the catalogue, named by its build options.
std::string default_pattern_db_path(const std::string& catalog_path, const starid::PatternDbOptions& o);

// Reads the catalogue, builds its sky index, and loads the pattern database for this sensor from pattern_db_path
// (empty: default_pattern_db_path), building it (and saving it there when possible) when missing or stale. Notes
// on what was built go to `log` when given. Throws std::runtime_error naming the file at fault.
PipelineResources load_pipeline_resources(const SensorConfig& sensor, const std::string& catalog_path,
                                          const std::string& pattern_db_path, std::ostream* log = nullptr);
// The same for a catalogue already read and indexed; catalog_path (where it was read from) names the default
// pattern database.
PipelineResources load_pipeline_resources(const SensorConfig& sensor, std::shared_ptr<const catalog::Catalog> catalog,
                                          std::shared_ptr<const catalog::SkyIndex> index,
                                          const std::string& catalog_path, const std::string& pattern_db_path,
                                          std::ostream* log = nullptr);

class AttitudePipeline {
 public:
  // identify: the identification options (default: identify_options_for(sensor)).
  AttitudePipeline(const SensorConfig& sensor, PipelineResources resources,
                   std::optional<starid::IdentifyOptions> identify = std::nullopt);

  // Dark and flat-field correction of every frame before extraction (the centroider's PRNU term becomes what the
  // calibration leaves, its gain error). An empty calibration switches it off. Shared: calibrations are large.
  void set_calibration(std::shared_ptr<const starid::DetectorCalibration> c);
  // The centroider (starid::make_centroider's names; "gauss" unless set). Throws std::invalid_argument for an
  // unknown name.
  void set_centroid(const std::string& algorithm);
  const starid::DetectorCalibration* calibration() const { return calibration_.get(); }

  // One frame: extraction, then identification (track from the prior when given and asked for, lost-in-space
  // otherwise or as the fallback in auto mode). prior_focal_px: the focal length the prior fitted (fov tolerance).
  // dn: one channel, CV_32F or any depth cv::Mat::convertTo reads (the raw 16-bit frame).
  FrameResult process(const cv::Mat& dn, const Epoch& t, const Vec3& v_i, const Vec3& r_i, SolveMode mode,
                      const std::optional<Quat>& prior_q_i_s, double prior_sigma_rad, double prior_focal_px = 0.0);

  // Adds floor_px^2 to every detection's covariance before identification (0: off). Camera calibration uses it: a
  // camera model still off by a few tenths of a pixel must not prune the bright stars that show it.
  void set_identification_floor_px(double floor_px) { floor_px_ = floor_px; }

  const CameraModel& camera() const { return camera_; }
  const catalog::Catalog& catalog() const { return *resources_.catalog; }
  const PipelineResources& resources() const { return resources_; }
  starid::StarExtractor& extractor() { return extractor_; }
  const starid::StarIdentifier& identifier() const { return *identifier_; }
  const starid::ExtractResult& last_extraction() const { return last_; }

 private:
  SensorConfig sensor_;
  CameraModel camera_;
  PipelineResources resources_;
  starid::StarExtractor extractor_;
  std::unique_ptr<starid::StarIdentifier> identifier_;
  starid::ExtractResult last_;
  std::shared_ptr<const starid::DetectorCalibration> calibration_;
  cv::Mat corrected_, luminance_;
  double floor_px_ = 0.0;
  std::string centroid_ = "gauss";
  starid::ExtractOptions extract_options() const;
  std::vector<double> sky_vmag_sorted_;  // geometry-only sensors: for the verification depth of each image
};

}  // namespace starfix::pipeline
