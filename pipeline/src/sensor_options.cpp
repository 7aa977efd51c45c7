#include "starfix/pipeline/sensor_options.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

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
  o.scale_tolerance = s.camera.fov_tolerance;
  if (s.geometry_only) {
    // No photometry to predict the depth from: the pipeline sets it per image (verify_mag_for_detections), and
    // the centroid noise scale comes from the fit.
    o.scale_covariance_by_fit = true;
  }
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
  if (s.camera.bayer) {
    // The luminance filter widens the PSF (variance + 0.5 px^2) and correlates the noise.
    o.detection.binomial_prefiltered = true;
    o.background.noise_scale = starid::binomial_noise_scale();
    o.detection.psf_sigma_px = o.centroid.psf_sigma_px = std::sqrt(s.optics.psf_sigma_px * s.optics.psf_sigma_px + 0.5);
  }
  if (s.geometry_only) {
    // The PSF width is fitted per star, the gain measured from the stars' pixel residuals, saturation read from
    // each image; the PRNU is taken as none (a flat field, if the user has one, removes most of it anyway).
    if (algorithm == "gauss") o.algorithm = "gauss_free";
    o.centroid.prnu = 0.0;
    o.centroid.gain_dn_per_e = 0.0;  // unknown until measured (the fallback centroider weighs by the background alone)
    o.gain_from_stars = o.algorithm == "gauss" || o.algorithm == "gauss_free";
    o.saturation_from_image = true;
  }
  return o;
}

double verify_mag_for_detections(const std::vector<double>& sky_vmag_sorted, double field_sr, int detections) {
  if (sky_vmag_sorted.empty()) return 0.0;
  // Count matching: as many catalogue stars, on the sky's average density, as the image has detections.
  const double n = 2.0 * std::max(detections, 8) * 4.0 * std::numbers::pi / field_sr;
  const auto count = static_cast<std::size_t>(std::max(1.0, std::round(n)));  // the count-th brightest star
  return sky_vmag_sorted[std::min(count, sky_vmag_sorted.size()) - 1];
}

}  // namespace starfix::pipeline
