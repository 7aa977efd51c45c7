#include "starfix/pipeline/sequence.hpp"

#include <sstream>
#include <stdexcept>

namespace starfix::pipeline {

SequenceSolver::SequenceSolver(AttitudePipeline& pipeline, SolveMode mode, double track_sigma_rad,
                               std::optional<Epoch> epoch)
    : pipeline_(pipeline), mode_(mode), track_sigma_rad_(track_sigma_rad), epoch_(epoch) {}

SequenceFrame SequenceSolver::solve_file(const std::string& path) {
  SequenceFrame out;
  out.path = path;
  try {
    const starid::LoadedImage img = starid::load_image(path);
    const CameraModel& cam = pipeline_.camera();
    if (img.dn.cols != cam.width() || img.dn.rows != cam.height()) {
      std::ostringstream msg;
      msg << path << ": image is " << img.dn.cols << "x" << img.dn.rows << ", the sensor " << cam.width() << "x"
          << cam.height();
      throw std::runtime_error(msg.str());
    }
    out.note = img.note;
    if (img.epoch) {
      out.epoch = *img.epoch;
      out.epoch_source = img.epoch_source;
    } else if (epoch_) {
      out.epoch = *epoch_;
      out.epoch_source = "--epoch";
    } else {
      out.epoch = Epoch::parse_utc(kFallbackEpochUtc);
      out.epoch_source = "fallback";
      out.fallback_epoch = true;
    }
    const Vec3 v = img.header ? img.header->v_i : Vec3::Zero();
    out.r_i = img.header ? img.header->r_i : Vec3::Zero();
    out.result = pipeline_.process(img.dn, out.epoch, v, out.r_i, mode_, prior_, prior_sigma_rad_, prior_focal_px_);
  } catch (const std::exception& e) {
    out.error = e.what();
    return out;
  }
  if (out.result.solution.status == starid::SolveStatus::kOk) {
    prior_ = out.result.solution.q_i_s;
    prior_focal_px_ = out.result.solution.focal_px;
    prior_sigma_rad_ = track_sigma_rad_;
  } else if (mode_ == SolveMode::kAuto) {
    prior_.reset();
  }
  return out;
}

}  // namespace starfix::pipeline
