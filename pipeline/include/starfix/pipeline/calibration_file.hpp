#pragma once
// The detector calibration file (FITS: the dark frame as the primary image, the gain in the GAIN extension, the
// counts and errors as keys), written by `starfix calibrate` and read by `process --calibration`.
#include <cstdint>
#include <string>

#include "starfix/starid/calibration.hpp"

namespace starfix::pipeline {

// Written to a temporary file, then renamed. Read errors name the file and what is missing.
void write_calibration_fits(const std::string& path, const starid::DetectorCalibration& c, std::uint64_t sensor_seed);
starid::DetectorCalibration read_calibration_fits(const std::string& path);

}  // namespace starfix::pipeline
