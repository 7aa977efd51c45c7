#pragma once
// The command's side of the studies: its default files filled in, and the plots it runs afterwards.
#include <string>
#include <vector>

#include "starfix/config/scenario.hpp"
#include "starfix/core/sensor_config.hpp"

namespace starfix::apps {

// The scenario file (default: assets/scenarios/default.yaml) with its sensor file filled in when it names none.
config::Scenario load_command_scenario(const std::string& path, const std::vector<std::string>& overrides);
// The sensor file (default: assets/sensors/default.yaml) with --set overrides.
SensorConfig load_command_sensor(const std::string& path, const std::vector<std::string>& overrides = {});
// Runs a plotting script of the scripts folder on `dir` with Debian's /usr/bin/python3 (its matplotlib; another
// python3 may come first on PATH); returns a note for the terminal.
std::string run_plot_script(const std::string& script, const std::string& dir, const std::string& made);
std::string plot_nav(const std::string& dir);

}  // namespace starfix::apps
