#include "starfix/catalog/catalog.hpp"

#include <algorithm>

namespace starfix::catalog {

Catalog filter_by_magnitude(const Catalog& in, double mag_max) {
  Catalog out = in;
  out.stars.clear();
  for (const auto& s : in.stars)
    if (s.vmag <= mag_max) out.stars.push_back(s);
  out.mag_limit = std::min(in.mag_limit, mag_max);
  return out;
}

}  // namespace starfix::catalog
