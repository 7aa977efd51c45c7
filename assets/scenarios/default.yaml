# The paper's scenario (models.md section 9): a ballistic flight launched 2015-01-01 00:00:00 UTC from 40 N 116 E,
# engine off at 180 s, free flight to 2700 s, and six 10 s star-observation windows. Every key must be given.
trajectory:
  launch_utc: "2015-01-01T00:00:00"
  latitude_deg: 40.0
  longitude_deg: 116.0
  launch_azimuth_deg: 60.0
  vertical_rise_s: 10.0
  burnout_s: 180.0
  end_s: 2700.0
  mass_ratio: 4.0                # lift-off / burnout mass
  ballistic_coeff_kg_m2: 3000.0  # drag below 100 km
  # A minimum-energy 10,000 km shot lasts ~2100 s: 2700 s needs a lofted one. The generator solves the thrust level
  # and the burnout pitch for this range and a re-entry (100 km) at end_s.
  target_range_km: 10000.0
  target_end_altitude_km: 100.0
  imu_rate_hz: 200.0
  max_slew_s: 60.0
  mounting_euler321_deg: [0.0, 0.0, 0.0]  # C_b_s: roll, pitch, yaw
# Star-gazing windows: the sensor looks at the limb, to the side of the ground track (azimuth from the heading,
# searched +- azimuth_search_deg for the view with the most V <= mag_limit stars grazing 25-45 km, as a mission
# planner would), with the given tangent height limb_offset_px rows below the image centre: ~85 % of each frame
# is sky for the attitude, and the refraction stars sit in a band across its lower part.
windows:
  - {start_s: 400.0, end_s: 410.0, azimuth_deg: 90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}
  - {start_s: 1000.0, end_s: 1010.0, azimuth_deg: -90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}
  - {start_s: 1550.0, end_s: 1560.0, azimuth_deg: 90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}
  - {start_s: 2100.0, end_s: 2110.0, azimuth_deg: -90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}
  - {start_s: 2550.0, end_s: 2560.0, azimuth_deg: 90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}
  - {start_s: 2650.0, end_s: 2660.0, azimuth_deg: -90.0, azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}
imu:
  gyro_bias_deg_h: 0.01   # random constant, 1 sigma per axis (paper)
  accel_bias_ug: 50.0     # random constant, 1 sigma per axis (paper)
  arw_deg_rt_h: 0.001
  vrw_ug_rt_hz: 5.0
  gyro_scale_ppm: 0.0
  accel_scale_ppm: 0.0
# Calibrated so that stand-alone SINS, without and with the constraint, reproduces the paper's first two rows
# (`starfix nav --calibrate`, docs/nav.md). The velocity error is not fitted: it excites the same mode as the
# position error, and the vehicle starts at rest on the pad.
initial_errors:
  position_m: 53.7
  velocity_mps: 0.02
  attitude_arcsec: 18.7
filter:
  step_s: 0.1
  constraint_interval_s: 1.0
  constraint_extra_sigma_ug: 0.0
  gate_probability: 0.9999
  refraction_min_km: 25.0   # where the fit is within ~150 m of the ray-traced truth (docs/nav.md)
  refraction_max_km: 45.0
  # the fit's height-dependent error left after the common bias: the RMS about its mean over 25-45 km of the fit's
  # h_g error at the ray-traced R (docs/refraction.md: -160, -80, -30, 0, -220 m at 25, 30, 35, 40, 45 km) is 84 m
  refraction_model_sigma_m: 80.0
  refraction_model: fit   # fit (the paper's, default) or raytraced (a diagnostic without model error)
  # The fit's apparent heights are biased against the ray-traced US76 truth (docs/nav.md): one extra state
  # estimates that common bias (false: the paper's 15 states).
  refraction_bias_state: true
  refraction_bias_sigma_m: 60.0    # ~1 % in density
  output_interval_s: 1.0
star_sensor:
  sensor_file: ""     # empty: assets/sensors/default.yaml
  # frames per second in the windows: 0.1 s exposures back to back (global shutter, integrating while the last frame
  # is read out); 101 frames per window. 5 Hz gives 104 m instead of 88 m for constrained SINS/RCNS (docs/e2e.md).
  rate_hz: 10.0
  mag_limit: 7.0     # as the image pipeline's refraction search (starid verify_mag_max)
  images:
    # dark and flat frames averaged into the detector calibration before the flight (0: frames uncalibrated)
    calibration_darks: 256
    calibration_flats: 64
    # the seed of their temporal noise: one calibration serves every trial of a run (docs/e2e.md)
    calibration_seed: 1
    # true: each trial takes its own darks and flats (their residual drawn per trial, as the simulator's errors)
    calibration_per_trial: false
    # another draw of every frame's noise for the same trials (0: the trial seed's own; docs/e2e.md)
    noise_seed: 0
    # how the stars are drawn: auto (a GPU through EGL, else OSMesa, else EGL on the CPU, else the CPU reference),
    # egl, osmesa or cpu (docs/render.md)
    rasterizer: auto
    # the image pipeline's centroider: gauss (a Gaussian fit on a background level, or on a plane and its
    # curvature where the background slopes: the limb glow under refraction stars; docs/starid.md), gauss_level,
    # gauss_plane, gauss_glow, iwc, ...
    centroid: gauss
    # a diagnostic of the replay (docs/e2e.md): refraction or attitude replays the images with the simulator's
    # errors in place of theirs on that measurement (the same stars, sigmas and covariances); none (the images')
    replay_simulated: none
    # a diagnostic of the replay: each refraction star's error less the mean over the run's trials of that star at
    # that epoch, its scene part (docs/e2e.md)
    replay_without_scene: false
    # attitude error common to a window's frames (docs/e2e.md), added N times to each frame's covariance
    correlated_cross_arcsec: 0.02
    correlated_roll_arcsec: 0.3
    # each refraction star's centroid error common to its frames in a window, in its sigmas (docs/e2e.md: 0.038
    # measured on 857 star-windows since the centroid fits a background plane under the limb glow; 0.152 before),
    # weighed by the filter by the frames of the star it fuses; the simulated sensor (refraction_noise: crlb) draws
    # it too
    correlated_refraction_fraction: 0.04
  simulated:          # the measurement model without images (from limb frames of the default sensor)
    fov_deg: 12.0
    sigma_cross_arcsec: 0.23
    sigma_roll_arcsec: 2.8
    # crlb: each refraction star's centroid sigma from the sensor's photometry and the Cramer-Rao bound of its
    # dimmed image (what the image pipeline achieves, docs/e2e.md); constant: refraction_sigma_arcsec for every
    # star (the paper's setting, sigma_R ~ 0.45")
    refraction_noise: crlb
    refraction_sigma_arcsec: 0.6
    min_tangent_km: 20.0
    max_tangent_km: 50.0
