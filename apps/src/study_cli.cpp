#include "starfix/apps/study_cli.hpp"

#include <cstdlib>

#include "starfix/apps/paths.hpp"
#include "starfix/config/sensor_yaml.hpp"

namespace starfix::apps {

config::Scenario load_command_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  config::Scenario sc = config::load_scenario(path.empty() ? default_scenario_path() : path, overrides);
  if (sc.sensor_file.empty()) sc.sensor_file = default_sensor_path();
  return sc;
}

SensorConfig load_command_sensor(const std::string& path, const std::vector<std::string>& overrides) {
  return config::load_sensor_config(path.empty() ? default_sensor_path() : path, overrides);
}

std::string run_plot_script(const std::string& script, const std::string& dir, const std::string& made) {
  std::string path;
  try {
    path = script_path(script);
  } catch (const std::exception& e) {
    return std::string("no plots: ") + e.what();
  }
  const std::string cmd = "/usr/bin/python3 '" + path + "' '" + dir + "'";
  return std::system(cmd.c_str()) == 0 ? made : "plotting failed (needs /usr/bin/python3 with matplotlib)";
}

std::string plot_nav(const std::string& dir) {
  return run_plot_script("plot_nav.py", dir, "plots nav_*.png");
}

}  // namespace starfix::apps
