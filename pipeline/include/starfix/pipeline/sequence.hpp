#pragma once
// A sequence of image files solved in order, as `starfix process` runs it: each solved frame's attitude is the next
// frame's tracking prior (lost in space again after a failure in auto mode). Frames that cannot be read or do not
// fit the sensor come back as errors naming the file; the sequence goes on.
#include <optional>
#include <string>

#include "starfix/core/time.hpp"
#include "starfix/pipeline/attitude_pipeline.hpp"

namespace starfix::pipeline {

// The date apparent places use when an image has none and none was given (the default scenario's launch).
inline constexpr const char* kFallbackEpochUtc = "2015-01-01T00:00:00";

struct SequenceFrame {
  std::string path;
  Epoch epoch;                  // what the frame was processed for
  std::string epoch_source;     // the file's keyword or tag, "--epoch", or "fallback"
  bool fallback_epoch = false;  // no date anywhere: kFallbackEpochUtc (annual aberration may put the attitude
                                // off by up to 41")
  std::string note;             // what loading did to the data (colour reduced), empty when nothing
  std::string error;            // empty when the image was read and processed (the solution may still have failed)
  FrameResult result;           // when error is empty
  Vec3 r_i = Vec3::Zero();      // the observer the frame was processed for (from its header; zero without one)
};

class SequenceSolver {
 public:
  // The epoch of a frame: the file's own date (image_file.hpp), else `epoch` when given, else kFallbackEpochUtc.
  SequenceSolver(AttitudePipeline& pipeline, SolveMode mode, double track_sigma_rad,
                 std::optional<Epoch> epoch = std::nullopt);
  SequenceFrame solve_file(const std::string& path);

 private:
  AttitudePipeline& pipeline_;
  SolveMode mode_;
  double track_sigma_rad_;
  std::optional<Epoch> epoch_;
  std::optional<Quat> prior_;
  double prior_sigma_rad_ = 0.0;
  double prior_focal_px_ = 0.0;  // the last solution's (fitted) focal length
};

}  // namespace starfix::pipeline
