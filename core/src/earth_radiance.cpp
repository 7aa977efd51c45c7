#include "starfix/core/earth_radiance.hpp"

#include <cmath>

#include "starfix/core/units.hpp"

namespace starfix {

double electrons_per_pixel(const SensorConfig& sensor, double focal_px, double mag_arcsec2) {
  const double pixel_arcsec = 1.0 / (focal_px * kArcsec);
  return electrons_from_vmag(sensor, mag_arcsec2) * pixel_arcsec * pixel_arcsec;
}

double EarthSignal::at_height(double h_m) const {
  return h_m <= 0.0 ? disk_e : h_m < kLimbGlowTop_m ? glow_e * std::exp(-h_m / kLimbGlowScaleHeight_m) : 0.0;
}

EarthSignal earth_signal(const SensorConfig& sensor, double focal_px, const EarthRadiance& radiance) {
  return {electrons_per_pixel(sensor, focal_px, radiance.disk_mag_arcsec2),
          electrons_per_pixel(sensor, focal_px, radiance.glow_mag_arcsec2)};
}

}  // namespace starfix
