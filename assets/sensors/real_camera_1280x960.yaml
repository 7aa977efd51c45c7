# A "real camera" for the real-camera check (scripts/real-camera-check): 1280 x 960, 13.0 deg, a pincushion lens
# decentred, cos^6 vignetting, 0.1 % hot pixels. Units are in the key names (SI otherwise).
camera:
  width_px: 1280
  height_px: 960
  fov_x_deg: 13.0
  cx_px: 655.0
  cy_px: 470.0
  k1: 0.1
  k2: -0.02
  p1: 0.0
  p2: 0.0
optics:
  aperture_cm2: 2.88
  transmission: 0.7
  psf_sigma_px: 0.9
  vignetting_exponent: 6
photometry:
  v0_photon_flux_s_cm2: 2.9e6
detector:
  exposure_s: 0.1
  quantum_efficiency: 0.5
  full_well_e: 13500
  read_noise_e: 5
  dark_current_e_s: 125
  dsnu_e: 3
  prnu: 0.01
  hot_pixel_fraction: 1.0e-3
  hot_pixel_min_factor: 10
  hot_pixel_max_factor: 100
  adc_gain_dn_per_e: 0.30
  adc_offset_dn: 100
  adc_bits: 12
  cosmic_ray_rate_cm2_s: 0
  pixel_pitch_um: 5.5
sensor_seed: 7
