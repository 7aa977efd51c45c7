#pragma once
// The star sensor's configuration: geometry, optics, photometry and detector noise (models.md section 6 design
// point as defaults). A plain struct: YAML loading lives in config/, the models that use it in core and render.
#include <cstdint>
#include <string>

namespace starfix {

struct CameraConfig {
  int width_px = 1024;
  int height_px = 1024;
  double fov_x_deg = 12.0;  // full field across the columns; focal length follows from it
  double cx_px = -1.0;      // principal point; < 0 means the image centre (width-1)/2
  double cy_px = -1.0;
  double k1 = 0.0, k2 = 0.0;  // radial distortion (normalised coordinates)
  double p1 = 0.0, p2 = 0.0;  // tangential distortion
  // The field of view known only within +- this fraction (0: known): identification then fits the focal length.
  double fov_tolerance = 0.0;
  // A raw colour sensor (Bayer mosaic): images are reduced to luminance (R + 2G + B) / 4 before detection.
  bool bayer = false;
};

struct OpticsConfig {
  double aperture_cm2 = 2.88;  // entrance pupil area (f = 26.8 mm, f/1.4)
  double transmission = 0.7;
  double psf_sigma_px = 0.8;  // Gaussian PSF (defocused)
  // Illumination falls as cos^n of the field angle: 4 is a thin lens's natural vignetting, more with a lens
  // barrel in the way; 0 is a flat field.
  double vignetting_exponent = 0.0;
};

struct PhotometryConfig {
  double v0_photon_flux_s_cm2 = 2.9e6;  // photons s^-1 cm^-2 from a V = 0 star, 400-700 nm
};

struct DetectorConfig {
  double exposure_s = 0.1;
  double quantum_efficiency = 0.5;
  double full_well_e = 13500.0;
  double read_noise_e = 5.0;  // models.md section 6 has 13; docs/refraction.md says why 5
  double dark_current_e_s = 125.0;
  double dsnu_e = 3.0;  // dark signal non-uniformity, rms e- per exposure
  double prnu = 0.01;   // photo-response non-uniformity, rms fraction
  double hot_pixel_fraction = 5e-4;
  double hot_pixel_min_factor = 10.0;  // hot pixels have 10-100x the dark current
  double hot_pixel_max_factor = 100.0;
  double adc_gain_dn_per_e = 0.30;
  double adc_offset_dn = 100.0;
  int adc_bits = 12;
  double cosmic_ray_rate_cm2_s = 0.0;  // hits per cm^2 of sensor per second (0: off)
  double pixel_pitch_um = 5.5;
};

struct SensorConfig {
  CameraConfig camera;
  OpticsConfig optics;
  PhotometryConfig photometry;
  DetectorConfig detector;
  std::uint64_t sensor_seed = 1;  // fixed patterns (DSNU, PRNU, hot pixels) come from this seed
  // Only the camera's geometry is known (a real camera with no photometric data sheet): the optics, photometry and
  // detector fields are placeholders, and the pipeline takes PSF width, saturation, the verification depth and the
  // centroid noise scale from the images instead (docs/pipeline.md).
  bool geometry_only = false;

  // Checks relations between fields that single-field ranges cannot (empty string when valid).
  std::string validate() const;
};

// Expected photo-electrons per exposure from a star of V magnitude (colour terms neglected: docs/render.md).
double electrons_from_vmag(const SensorConfig& c, double vmag);

}  // namespace starfix
