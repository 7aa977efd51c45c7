#pragma once
// How a sensor description becomes the image pipeline's options (the one place that maps SensorConfig onto
// starid's detection and centroiding parameters).
#include "starfix/core/sensor_config.hpp"
#include "starfix/starid/extract.hpp"
#include "starfix/starid/identify.hpp"
#include "starfix/starid/pattern_db.hpp"

namespace starfix::pipeline {

starid::ExtractOptions extract_options_for(const SensorConfig& s, const std::string& algorithm = "gauss");

// Pattern database for this camera: patterns as wide as the field.
starid::PatternDbOptions pattern_db_options_for(const SensorConfig& s);
// Identification: catalogue stars predicted down to the magnitude this sensor detects at SNR 8.
starid::IdentifyOptions identify_options_for(const SensorConfig& s);

// The level at which a pixel counts as saturated: the ADC's top code or full well, whichever comes first.
double saturation_dn(const SensorConfig& s);

}  // namespace starfix::pipeline
