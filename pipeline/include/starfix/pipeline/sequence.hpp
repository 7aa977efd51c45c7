#pragma once
// A sequence of image files solved in order, as `starfix process` runs it: each solved frame's attitude is the next
// frame's tracking prior (lost in space again after a failure in auto mode). Frames that cannot be read or do not
// fit the sensor come back as errors naming the file; the sequence goes on.
#include <optional>
#include <string>

#include "starfix/core/time.hpp"
#include "starfix/pipeline/attitude_pipeline.hpp"

namespace starfix::pipeline {

struct SequenceFrame {
  std::string path;
  std::string error;        // empty when the image was read and processed (the solution may still have failed)
  FrameResult result;       // when error is empty
  Vec3 r_i = Vec3::Zero();  // the observer the frame was processed for (from its header; zero without one)
};

class SequenceSolver {
 public:
  // default_epoch: for images without a starfix header (PNG, TIFF, foreign FITS).
  SequenceSolver(AttitudePipeline& pipeline, SolveMode mode, double track_sigma_rad, const Epoch& default_epoch);
  SequenceFrame solve_file(const std::string& path);

 private:
  AttitudePipeline& pipeline_;
  SolveMode mode_;
  double track_sigma_rad_;
  Epoch default_epoch_;
  std::optional<Quat> prior_;
  double prior_sigma_rad_ = 0.0;
};

}  // namespace starfix::pipeline
