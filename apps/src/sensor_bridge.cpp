#include "starfix/apps/sensor_bridge.hpp"

#include <algorithm>
#include <cmath>

namespace starfix::apps {

double saturation_dn(const SensorConfig& s) {
  const double adc_top = std::ldexp(1.0, s.detector.adc_bits) - 1.0;
  const double full_well = s.detector.adc_gain_dn_per_e * s.detector.full_well_e + s.detector.adc_offset_dn;
  // A little below the limit: the read noise spreads a saturated pixel's code by a few DN.
  return std::min(adc_top, full_well) - 3.0 * s.detector.adc_gain_dn_per_e * s.detector.read_noise_e;
}

starid::ExtractOptions extract_options_for(const SensorConfig& s, const std::string& algorithm) {
  starid::ExtractOptions o;
  o.algorithm = algorithm;
  o.detection.psf_sigma_px = s.optics.psf_sigma_px;
  o.detection.saturation_dn = saturation_dn(s);
  o.centroid.psf_sigma_px = s.optics.psf_sigma_px;
  o.centroid.gain_dn_per_e = s.detector.adc_gain_dn_per_e;
  return o;
}

}  // namespace starfix::apps
