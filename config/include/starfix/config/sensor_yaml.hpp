#pragma once
// Loading of each module's configuration struct from YAML (the only place that knows the YAML layout).
#include <string>
#include <vector>

#include "starfix/core/sensor_config.hpp"

namespace starfix::config {

// Reads a sensor YAML file with "--set key=value" overrides. Every key must be
// present. Throws ConfigError naming the file, line and key for a missing key, a wrong type, an out-of-range
// value, an unknown key or a missing file.
SensorConfig load_sensor_config(const std::string& path, const std::vector<std::string>& overrides = {});

// The configuration as YAML text (echo of what was loaded, and the documentation of every key).
std::string to_yaml(const SensorConfig& c);

}  // namespace starfix::config
