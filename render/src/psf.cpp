#include "starfix/render/psf.hpp"

#include <cmath>
#include <numbers>

namespace starfix::render {

int stamp_radius_px(double sigma_px) {
  return static_cast<int>(std::ceil(7.0 * sigma_px)) + 1;
}

std::vector<StarSpot> expand_smear(const std::vector<StarSpot>& spots, double sigma_px) {
  std::vector<StarSpot> out;
  out.reserve(spots.size());
  for (const StarSpot& s : spots) {
    const double length = std::hypot(s.dx_px, s.dy_px);
    const int n = std::max(1, static_cast<int>(std::ceil(length / (0.25 * sigma_px))));
    if (n == 1) {
      out.push_back({s.x_px, s.y_px, s.flux_e, 0.0, 0.0});
      continue;
    }
    for (int k = 0; k < n; ++k) {
      const double f = (k + 0.5) / n - 0.5;  // midpoints of n equal time slices
      out.push_back({s.x_px + f * s.dx_px, s.y_px + f * s.dy_px, s.flux_e / n, 0.0, 0.0});
    }
  }
  return out;
}

}  // namespace starfix::render
