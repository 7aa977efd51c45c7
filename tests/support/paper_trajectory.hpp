#pragma once
// The paper's truth trajectory with the default windows, generated once per test executable (~1 s).
#include "starfix/core/camera.hpp"
#include "starfix/nav/trajectory.hpp"

namespace starfix::test_support {

inline const nav::Trajectory& paper_trajectory() {
  static const nav::Trajectory tr = nav::generate_trajectory(nav::TrajectorySpec::paper(), CameraModel(CameraConfig{}));
  return tr;
}

}  // namespace starfix::test_support
