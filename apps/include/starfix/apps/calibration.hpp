#pragma once
// The sensor's own calibration frames, simulated (darks with the shutter closed, flats under uniform light, through
// the same detector model and sensor seed as the sky frames, so the same fixed patterns), and the calibration file
// (FITS: the dark frame as the primary image, the gain in the GAIN extension, the counts and errors as keys).
#include <cstdint>
#include <string>

#include "starfix/core/sensor_config.hpp"
#include "starfix/starid/calibration.hpp"

namespace starfix::apps {

struct CalibrationPlan {
  int dark_frames = 256;
  int flat_frames = 64;
  double flat_level = 0.5;  // flat signal as a fraction of the full well
  std::uint64_t seed = 1;   // temporal noise of the calibration frames (the fixed patterns are the sensor's)
};

starid::DetectorCalibration take_calibration_frames(const SensorConfig& sensor, const CalibrationPlan& plan);

// Written to a temporary file, then renamed. Read errors name the file and what is missing.
void write_calibration_fits(const std::string& path, const starid::DetectorCalibration& c, std::uint64_t sensor_seed);
starid::DetectorCalibration read_calibration_fits(const std::string& path);

}  // namespace starfix::apps
