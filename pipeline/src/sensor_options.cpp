#include "starfix/pipeline/sensor_options.hpp"

#include <algorithm>
#include <cmath>

#include "starfix/core/sensor_config.hpp"
#include "starfix/starid/crlb.hpp"

namespace starfix::pipeline {

double saturation_dn(const SensorConfig& s) {
  const double adc_top = std::ldexp(1.0, s.detector.adc_bits) - 1.0;
  const double full_well = s.detector.adc_gain_dn_per_e * s.detector.full_well_e + s.detector.adc_offset_dn;
  // A little below the limit: the read noise spreads a saturated pixel's code by a few DN.
  return std::min(adc_top, full_well) - 3.0 * s.detector.adc_gain_dn_per_e * s.detector.read_noise_e;
}

starid::PatternDbOptions pattern_db_options_for(const SensorConfig& s) {
  starid::PatternDbOptions o;
  o.max_edge_deg = std::min(s.camera.fov_x_deg, s.camera.fov_x_deg * s.camera.height_px / s.camera.width_px);
  return o;
}

starid::IdentifyOptions identify_options_for(const SensorConfig& s) {
  starid::IdentifyOptions o;
  starid::CrlbInput in;
  in.psf_sigma_px = s.optics.psf_sigma_px;
  in.background_e = s.detector.dark_current_e_s * s.detector.exposure_s;
  in.read_noise_e = s.detector.read_noise_e;
  const double flux = starid::flux_for_snr(8.0, in);
  o.verify_mag_max = -2.5 * std::log10(flux / electrons_from_vmag(s, 0.0));
  return o;
}

starid::ExtractOptions extract_options_for(const SensorConfig& s, const std::string& algorithm) {
  starid::ExtractOptions o;
  o.algorithm = algorithm;
  o.detection.psf_sigma_px = s.optics.psf_sigma_px;
  o.detection.saturation_dn = saturation_dn(s);
  o.centroid.psf_sigma_px = s.optics.psf_sigma_px;
  o.centroid.gain_dn_per_e = s.detector.adc_gain_dn_per_e;
  o.centroid.prnu = s.detector.prnu;
  o.centroid.saturation_dn = o.detection.saturation_dn;
  return o;
}

}  // namespace starfix::pipeline
