#include "starfix/apps/paths.hpp"

#include <cstdlib>

#ifndef STARFIX_ASSETS_DIR
#error "STARFIX_ASSETS_DIR must be defined by the build"
#endif

namespace starfix::apps {

namespace {
std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return (v && *v) ? std::string(v) : fallback;
}
}  // namespace

std::string asset_path(const std::string& relative) {
  return std::string(STARFIX_ASSETS_DIR) + "/" + relative;
}

std::string default_catalog_path() {
  return env_or("STARFIX_CATALOG", std::string(STARFIX_DATA_DIR) + "/catalog_v8.fits");
}
std::string default_kstars_dat_path() {
  return env_or("STARFIX_KSTARS_DAT", STARFIX_KSTARS_DAT);
}

}  // namespace starfix::apps
