#pragma once
// How a sensor description becomes the image pipeline's options (the one place that maps SensorConfig onto
// starid's detection and centroiding parameters).
#include <vector>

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

// A geometry-only sensor's verification depth for one image: the magnitude down to which the catalogue, at the
// whole sky's mean density (sky_vmag_sorted: every catalogue magnitude, ascending), puts as many stars in a field of
// field_sr steradians as the image has detections (at least 8).
double verify_mag_for_detections(const std::vector<double>& sky_vmag_sorted, double field_sr, int detections);

// The level at which a pixel counts as saturated: the ADC's top code or full well, whichever comes first.
double saturation_dn(const SensorConfig& s);

}  // namespace starfix::pipeline
