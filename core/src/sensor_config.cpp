#include "starfix/core/sensor_config.hpp"

#include <cmath>

namespace starfix {

double electrons_from_vmag(const SensorConfig& c, double vmag) {
  const double photons_s_cm2 = c.photometry.v0_photon_flux_s_cm2 * std::pow(10.0, -0.4 * vmag);
  return photons_s_cm2 * c.optics.aperture_cm2 * c.optics.transmission * c.detector.quantum_efficiency *
         c.detector.exposure_s;
}

std::string SensorConfig::validate() const {
  if (detector.hot_pixel_min_factor > detector.hot_pixel_max_factor) {
    return "detector.hot_pixel_min_factor must not exceed detector.hot_pixel_max_factor";
  }
  const double max_dn = std::ldexp(1.0, detector.adc_bits) - 1.0;
  if (detector.adc_offset_dn >= max_dn) return "detector.adc_offset_dn must be below the ADC range (2^adc_bits - 1)";
  if (camera.cx_px >= camera.width_px || camera.cy_px >= camera.height_px) {
    return "camera.cx_px/cy_px must lie inside the image";
  }
  return {};
}

}  // namespace starfix
