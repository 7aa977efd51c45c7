# A low-noise star sensor: with it constrained SINS/RCNS reaches the paper's 58.98 m and 0.05 m/s with simulated
# measurements (55.0 m, scripts/sensor-sweep); with images 63.5 m / 0.032 m/s, the filter consistent (docs/e2e.md:
# a refraction error all trials of the one trajectory share). The default sensor but for three keys: a scientific-CMOS read noise of 1 e- (default 5),
# the dark current of a cooled detector, 1 e-/s (default 125), and f/1.0 optics at the same 26.8 mm focal length:
# twice the collecting area (default f/1.4).
# Units are in the key names (SI otherwise). Unknown keys are errors.
camera:
  width_px: 1024
  height_px: 1024
  fov_x_deg: 12.0          # focal length = (width/2) / tan(fov/2) = 4871.6 px
  cx_px: -1                # principal point; -1 = image centre (511.5)
  cy_px: -1
  k1: 0.0                  # radial-tangential distortion, off
  k2: 0.0
  p1: 0.0
  p2: 0.0
optics:
  aperture_cm2: 5.76       # f = 26.8 mm at f/1.0 (2.71 cm diameter)
  transmission: 0.7
  psf_sigma_px: 0.8        # defocused Gaussian
photometry:
  v0_photon_flux_s_cm2: 2.9e6   # V = 0, 400-700 nm
detector:
  exposure_s: 0.1
  quantum_efficiency: 0.5
  full_well_e: 13500
  read_noise_e: 1            # scientific CMOS
  dark_current_e_s: 1       # cooled
  dsnu_e: 3
  prnu: 0.01
  hot_pixel_fraction: 5.0e-4
  hot_pixel_min_factor: 10
  hot_pixel_max_factor: 100
  adc_gain_dn_per_e: 0.30
  adc_offset_dn: 100
  adc_bits: 12
  cosmic_ray_rate_cm2_s: 0     # off by default; e.g. 5 in low Earth orbit
  pixel_pitch_um: 5.5
sensor_seed: 1
