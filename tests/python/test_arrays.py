"""Dtypes, shapes and memory of what the module hands out, checked against closed forms and known stars."""
import gc

import numpy as np
import pytest

import starfix
from conftest import EPOCH

ORION = np.array([0.9063, 0.0, 0.4226, 0.0]) / np.linalg.norm([0.9063, 0.0, 0.4226, 0.0])


@pytest.fixture(scope="module")
def frame(renderer):
    poses = starfix.random_poses(1, 3, EPOCH)
    return renderer.render(poses["q_i_s"][0], None, None, EPOCH, seed=4, false_stars=3)


def test_image_is_the_frames_own_uint16_buffer(frame, sensor):
    a, b = frame.image, frame.image
    assert a.dtype == np.uint16 and a.shape == (sensor.height_px, sensor.width_px)
    assert a.flags.c_contiguous and not a.flags.owndata
    assert np.shares_memory(a, b)  # a view of the frame's pixels, never a copy
    old = int(a[10, 20])
    a[10, 20] = 4095
    assert frame.image[10, 20] == 4095
    a[10, 20] = old


def test_an_image_outlives_its_frame(renderer):
    image = renderer.render(ORION, None, None, EPOCH, seed=1).image
    gc.collect()
    expected = renderer.render(ORION, None, None, EPOCH, seed=1).image
    np.testing.assert_array_equal(image, expected)


def test_truth_columns_and_the_wcs_put_each_star_on_its_pixel(frame, sensor):
    t = frame.truth
    # The FITS table's column types: ID 1K, X 1D, VMAG 1E, FLAGS 1J.
    assert t["id"].dtype == np.int64 and t["x"].dtype == np.float64 and t["flags"].dtype == np.int32
    assert t["vmag"].dtype == np.float32
    assert len({len(v) for v in t.values()}) == 1 and len(t["id"]) > 50
    assert np.sum(t["flags"] & 1) == 3  # the false stars
    h = frame.wcs_header
    assert h["NTRUTH"] == len(t["id"]) and h["CRPIX1"] == pytest.approx(sensor.cx_px + 1)
    np.testing.assert_allclose([h["QW"], h["QX"], h["QY"], h["QZ"]], frame.q_i_s, atol=1e-15)
    # The TAN projection (FITS WCS paper II) of each drawn direction through CRVAL and CD, in numpy: the truth pixel.
    ra, dec = np.radians(t["ra"]), np.radians(t["dec"])
    ra0, dec0 = np.radians(h["CRVAL1"]), np.radians(h["CRVAL2"])
    cos_c = np.sin(dec0) * np.sin(dec) + np.cos(dec0) * np.cos(dec) * np.cos(ra - ra0)
    xi = np.cos(dec) * np.sin(ra - ra0) / cos_c
    eta = (np.cos(dec0) * np.sin(dec) - np.sin(dec0) * np.cos(dec) * np.cos(ra - ra0)) / cos_c
    cd = np.array([[h["CD1_1"], h["CD1_2"]], [h["CD2_1"], h["CD2_2"]]])
    p = np.linalg.solve(cd, np.degrees(np.vstack([xi, eta])))
    np.testing.assert_allclose(p[0] + h["CRPIX1"] - 1, t["x"], atol=1e-6)
    np.testing.assert_allclose(p[1] + h["CRPIX2"] - 1, t["y"], atol=1e-6)


def test_write_and_read_back(frame, sensor, tmp_path):
    path = str(tmp_path / "f.fits")
    frame.write_fits(path)
    back = starfix.read_frame(path, sensor)
    np.testing.assert_array_equal(back.image, frame.image)
    for key in frame.truth:
        np.testing.assert_array_equal(back.truth[key], frame.truth[key], err_msg=key)
    assert back.wcs_header.keys() == frame.wcs_header.keys()
    for key, value in frame.wcs_header.items():
        assert back.wcs_header[key] == pytest.approx(value, rel=1e-14, abs=1e-300), key
    assert back.time_utc == frame.time_utc and back.path == path
    back.write_fits(str(tmp_path / "again.fits"))  # a frame read with its sensor can be written again


def test_solution_arrays(frame, pipeline):
    s = pipeline.process(frame)
    assert s.ok and s.q_i_s.shape == (4,) and s.q_i_s.dtype == np.float64
    assert s.covariance.shape == (3, 3)
    np.testing.assert_allclose(s.covariance, s.covariance.T)
    assert np.all(np.linalg.eigvalsh(s.covariance) > 0)
    assert s.sigma_cross_arcsec == pytest.approx(np.degrees(np.sqrt(np.trace(s.covariance[:2, :2]) / 2)) * 3600)
    assert all(len(v) == s.n_matched for v in s.matches.values())
    assert s.refraction["u_obs_i"].shape == (0, 3)  # a geocentric frame has no refraction stars
    assert s.fov_x_deg == pytest.approx(12.0, abs=1e-9) and s.fov_x_sigma_deg == 0.0


def test_detect_columns_and_input_types(frame, sensor):
    d = starfix.detect(frame.image, sensor)
    assert list(d) == ["x", "y", "flux", "sigma_x", "sigma_y", "snr", "flags"]
    assert d["x"].dtype == np.float64 and d["flags"].dtype == np.uint32 and len(d["x"]) > 50
    assert np.all(np.diff(d["flux"]) <= 0)  # brightest first
    for other in (frame.image.astype(np.float32), frame.image.astype(np.float64), frame, frame.image[:, ::-1][:, ::-1]):
        np.testing.assert_array_equal(starfix.detect(other, sensor)["x"], d["x"])
    # The bright truth stars with no other source within 6 px are found where they were drawn: to 0.03 px in the
    # median, all but a tenth within 0.1 px (an uncalibrated frame has hot pixels, some beside a star).
    t = frame.truth
    near = np.hypot(t["x"][:, None] - t["x"][None, :], t["y"][:, None] - t["y"][None, :])
    isolated = np.sum(near < 6.0, axis=1) == 1
    bright = (t["vmag"] < 6.0) & (t["flags"] == 0) & isolated
    assert np.sum(bright) >= 10
    miss = np.array([np.min(np.hypot(d["x"] - x, d["y"] - y)) for x, y in zip(t["x"][bright], t["y"][bright])])
    assert np.median(miss) < 0.03 and np.mean(miss > 0.1) <= 0.1, miss


def test_cone_finds_known_stars_at_their_places(catalog):
    # Alnilam (epsilon Ori): ICRS 05h36m12.81s -01d12m06.9s, V 1.69 (Hipparcos, J2000 places at epoch 2000).
    c = catalog.cone(84.0534, -1.2019, 0.5, mag_max=3.0)
    assert len(c["id"]) == 1 and c["vmag"][0] == pytest.approx(1.69, abs=0.05)
    assert np.hypot((c["ra_deg"][0] - 84.05339) * np.cos(np.radians(1.2019)), c["dec_deg"][0] + 1.20192) < 2 / 3600
    wide = catalog.cone(84.0, -1.0, 5.0, mag_max=4.0)
    assert np.all(np.diff(wide["vmag"]) >= 0)  # brightest first
    # Apparent places at an epoch: annual aberration moves every star by at most 20.5" (plus its proper motion).
    apparent = catalog.cone(84.0, -1.0, 5.0, mag_max=4.0, epoch=EPOCH)
    assert set(apparent["id"]) == set(wide["id"])
    order = np.argsort(apparent["id"]), np.argsort(wide["id"])
    shift = np.hypot((apparent["ra_deg"][order[0]] - wide["ra_deg"][order[1]]) * np.cos(np.radians(wide["dec_deg"][order[1]])),
                     apparent["dec_deg"][order[0]] - wide["dec_deg"][order[1]]) * 3600
    assert np.all((shift > 5) & (shift < 21.5)), shift


def test_sensor_attributes_and_overrides(sensor):
    assert (sensor.width_px, sensor.height_px, sensor.fov_x_deg) == (1024, 1024, 12.0)
    assert sensor.focal_px == pytest.approx(511.5 / np.tan(np.radians(6.0)), rel=1e-3)
    other = starfix.Sensor.from_yaml(sensor.path, overrides={"detector.read_noise_e": 3, "camera.bayer": True})
    assert other.read_noise_e == 3.0 and other.bayer and sensor.read_noise_e == 5.0
    assert "read_noise_e: 3" in other.to_yaml()


def test_every_gl_backend_draws_the_same_frame(sensor, catalog):
    # EGL (surfaceless here) and OSMesa both run llvmpipe: the same pixels and truth; the backend says what it is.
    frames = {}
    for name in ("egl", "osmesa"):
        r = starfix.Renderer(sensor, catalog, rasterizer=name)
        assert r.rasterizer.startswith(name + " (") and "OpenGL" in r.rasterizer
        frames[name] = r.render(ORION, None, None, EPOCH, seed=7, false_stars=2)
    np.testing.assert_array_equal(frames["egl"].image, frames["osmesa"].image)
    np.testing.assert_array_equal(frames["egl"].truth["x"], frames["osmesa"].truth["x"])
    assert starfix.Renderer(sensor, catalog).rasterizer.split(" ")[0] in ("egl", "osmesa")  # auto: a GL backend
