#include "starfix/render/psf.hpp"

#include <cmath>
#include <numbers>

namespace starfix::render {

double electrons_from_vmag(const SensorConfig& c, double vmag) {
  const double photons_s_cm2 = c.photometry.v0_photon_flux_s_cm2 * std::pow(10.0, -0.4 * vmag);
  return photons_s_cm2 * c.optics.aperture_cm2 * c.optics.transmission * c.detector.quantum_efficiency *
         c.detector.exposure_s;
}

double pixel_fraction(double d_px, double sigma_px) {
  const double k = 1.0 / (std::numbers::sqrt2 * sigma_px);
  const double a = (d_px - 0.5) * k;
  const double b = (d_px + 0.5) * k;
  if (a >= 0.0) return 0.5 * (std::erfc(a) - std::erfc(b));
  if (b <= 0.0) return 0.5 * (std::erfc(-b) - std::erfc(-a));
  return 1.0 - 0.5 * (std::erfc(-a) + std::erfc(b));
}

int stamp_radius_px(double sigma_px) { return static_cast<int>(std::ceil(7.0 * sigma_px)) + 1; }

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
