#pragma once
// The catalogue that `make catalog` built, loaded once per test executable, for tests that need real stars.
#include <filesystem>
#include <stdexcept>
#include <string>

#include "starfix/catalog/io.hpp"
#include "starfix/catalog/sky_index.hpp"

namespace starfix::test_support {

inline const catalog::Catalog& built_catalog() {
  static const catalog::Catalog c = [] {
    const std::string path = std::string(STARFIX_DATA_DIR) + "/catalog_v8.fits";
    if (!std::filesystem::exists(path)) throw std::runtime_error(path + " missing: run `make catalog` first");
    return catalog::read_catalog_fits(path);
  }();
  return c;
}

inline const catalog::SkyIndex& built_sky_index() {
  static const catalog::SkyIndex index(built_catalog());
  return index;
}

}  // namespace starfix::test_support
