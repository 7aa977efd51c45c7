#pragma once
// Default locations of generated data (in the build tree; overridable by environment variables).
#include <string>

namespace starfix::apps {

// A file of the source tree's assets/ folder (default configurations and scenarios).
std::string asset_path(const std::string& relative);
// $STARFIX_CATALOG, else <build>/data/catalog_v8.fits (written by `make catalog`).
std::string default_catalog_path();
// $STARFIX_KSTARS_DAT, else <build>/third_party/kstars/stars.dat (extracted by scripts/fetch-catalog).
std::string default_kstars_dat_path();

}  // namespace starfix::apps
