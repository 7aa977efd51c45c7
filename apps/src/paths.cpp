#include "starfix/apps/paths.hpp"

#include <cstdlib>

namespace starfix::apps {

namespace {
std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return (v && *v) ? std::string(v) : fallback;
}
}  // namespace

std::string default_catalog_path() {
  return env_or("STARFIX_CATALOG", std::string(STARFIX_DATA_DIR) + "/catalog_v8.fits");
}
std::string default_kstars_dat_path() {
  return env_or("STARFIX_KSTARS_DAT", STARFIX_KSTARS_DAT);
}

}  // namespace starfix::apps
