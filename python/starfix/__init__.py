"""starfix: star-sensor images rendered, solved and navigated, from numpy.

    import starfix
    sensor, catalog = starfix.Sensor(), starfix.Catalog()
    frame = starfix.render(sensor, catalog, q_i_s, r_i, v_i, "2015-01-01T00:10:00")
    solution = starfix.Pipeline(sensor, catalog).process(frame)

Conventions (docs/conventions.md): quaternions q_i_s scalar first (w, x, y, z), rotating sensor-frame vectors
into the inertial (J2000/GCRS) frame; positions in m and velocities in m/s, geocentric inertial; pixels 0-based
with row 0 at the top; times ISO-8601 UTC text or datetime. Heavy calls release the GIL.
"""
from . import nav
from ._starfix import (
    Catalog,
    Frame,
    Pipeline,
    Renderer,
    Sensor,
    Solution,
    attitude_error_arcsec,
    batch_frame_seed,
    detect,
    get_threads,
    limb_poses,
    random_poses,
    read_frame,
    render,
    set_threads,
)

__all__ = [
    "Catalog",
    "Frame",
    "Pipeline",
    "Renderer",
    "Sensor",
    "Solution",
    "attitude_error_arcsec",
    "batch_frame_seed",
    "detect",
    "get_threads",
    "limb_poses",
    "nav",
    "random_poses",
    "read_frame",
    "render",
    "set_threads",
]
