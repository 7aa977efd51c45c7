#pragma once
// Where the command finds its default files. Only the command knows: the libraries take every path as an argument.
// Each default is looked up relative to the executable, first as installed (<prefix>/bin/starfix finds
// <prefix>/share/starfix/...), then as in the build tree (build/bin/starfix finds build/share/starfix/..., which
// the build links to the source tree's assets/ and scripts/, and build/data). An environment variable overrides
// each. A missing file is an error that says where it looked and what sets it.
#include <string>

namespace starfix::apps {

// A file of the assets folder (default sensor, scenario, example poses); $STARFIX_ASSETS overrides the folder.
std::string asset_path(const std::string& relative);
std::string default_sensor_path();    // assets/sensors/default.yaml
std::string default_scenario_path();  // assets/scenarios/default.yaml
// $STARFIX_CATALOG, else the built catalogue data/catalog_v8.fits (written by `make catalog`). Not checked: the
// readers name the file when it is missing.
std::string default_catalog_path();
// The catalogue a command reads: its --catalog option when given, else the default, which must exist (the error
// says where it looked and what sets it).
std::string resolve_catalog(const std::string& option);
// $STARFIX_KSTARS_DAT, else <build>/third_party/kstars/stars.dat (extracted by scripts/fetch-catalog).
std::string default_kstars_dat_path();
// A script the command runs (plots); $STARFIX_SCRIPTS overrides the folder.
std::string script_path(const std::string& name);
// The folders searched, for `starfix info`.
std::string search_summary();

}  // namespace starfix::apps
