# A real camera known by its geometry alone (no photometry): the field of view told 7 % wide.
camera:
  width_px: 1024
  height_px: 1024
  fov_x_deg: 12.84
  fov_tolerance: 0.1
