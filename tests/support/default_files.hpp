#pragma once
// The default files the command would use, as the tests find them: in the source tree and the build's data folder.
#include <string>

namespace starfix::test {

inline std::string default_sensor_file() {
  return std::string(STARFIX_SOURCE_DIR) + "/assets/sensors/default.yaml";
}
inline std::string default_scenario_file() {
  return std::string(STARFIX_SOURCE_DIR) + "/assets/scenarios/default.yaml";
}
inline std::string built_catalog_file() {
  return std::string(STARFIX_DATA_DIR) + "/catalog_v8.fits";
}

}  // namespace starfix::test
