#pragma once
// How a sensor description becomes the image pipeline's options (the one place that maps SensorConfig onto
// starid's detection and centroiding parameters).
#include "starfix/core/sensor_config.hpp"
#include "starfix/starid/extract.hpp"

namespace starfix::apps {

starid::ExtractOptions extract_options_for(const SensorConfig& s, const std::string& algorithm = "gauss");

// The level at which a pixel counts as saturated: the ADC's top code or full well, whichever comes first.
double saturation_dn(const SensorConfig& s);

}  // namespace starfix::apps
