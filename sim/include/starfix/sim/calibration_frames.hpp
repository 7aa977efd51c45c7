#pragma once
// The sensor's own calibration frames, simulated: darks with the shutter closed and flats under uniform light,
// through the same detector model and sensor seed as the sky frames (so the same fixed patterns).
#include <cstdint>

#include "starfix/core/sensor_config.hpp"
#include "starfix/starid/calibration.hpp"

namespace starfix::sim {

struct CalibrationPlan {
  int dark_frames = 256;
  int flat_frames = 64;
  double flat_level = 0.5;  // flat signal as a fraction of the full well
  std::uint64_t seed = 1;   // temporal noise of the calibration frames (the fixed patterns are the sensor's)
};

starid::DetectorCalibration take_calibration_frames(const SensorConfig& sensor, const CalibrationPlan& plan);

}  // namespace starfix::sim
