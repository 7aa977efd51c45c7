"""Bad input raises a Python exception that names it, never a crash."""
import numpy as np
import pytest

import starfix
from conftest import EPOCH

Q = [1.0, 0.0, 0.0, 0.0]


def test_non_unit_or_malformed_quaternions(sensor, catalog):
    with pytest.raises(ValueError, match="q_i_s: not a unit quaternion"):
        starfix.render(sensor, catalog, [1.0, 0.1, 0.0, 0.0], None, None, EPOCH)
    with pytest.raises(ValueError, match="q_i_s: expected 4 numbers"):
        starfix.render(sensor, catalog, [1.0, 0.0, 0.0], None, None, EPOCH)
    with pytest.raises(ValueError, match="q_i_s: not finite"):
        starfix.render(sensor, catalog, [np.nan, 0.0, 0.0, 0.0], None, None, EPOCH)
    with pytest.raises(ValueError, match="q_true"):
        starfix.attitude_error_arcsec(Q, [2.0, 0.0, 0.0, 0.0])


def test_bad_positions_times_and_counts(sensor, catalog):
    with pytest.raises(ValueError, match="r_i: .* inside the Earth"):
        starfix.render(sensor, catalog, Q, [7000.0, 0.0, 0.0], None, EPOCH)  # km given for m
    with pytest.raises(ValueError, match="v_i: expected 3 numbers"):
        starfix.render(sensor, catalog, Q, None, [1.0, 2.0], EPOCH)
    with pytest.raises(ValueError, match="time_utc: invalid ISO-8601"):
        starfix.render(sensor, catalog, Q, None, None, "2015-13-45 noon")
    with pytest.raises(ValueError, match="time_utc: expected ISO-8601"):
        starfix.render(sensor, catalog, Q, None, None, 2015)
    with pytest.raises(ValueError, match="false_stars"):
        starfix.render(sensor, catalog, Q, None, None, EPOCH, false_stars=-1)
    with pytest.raises(ValueError, match="rasterizer 'vulkan'"):
        starfix.render(sensor, catalog, Q, None, None, EPOCH, rasterizer="vulkan")


def test_wrong_image_shape_or_dtype(sensor, pipeline):
    good = np.zeros((sensor.height_px, sensor.width_px), np.uint16)
    with pytest.raises(ValueError, match=r"image: shape \(1024, 1000\); the sensor's is \(1024, 1024\)"):
        pipeline.process(good[:, :1000])
    with pytest.raises(ValueError, match="image: shape"):
        starfix.detect(good.T[None], sensor)
    for dtype in (np.int32, np.complex64, np.bool_):
        with pytest.raises(ValueError, match="image: dtype"):
            starfix.detect(good.astype(dtype), sensor)
    with pytest.raises(ValueError, match="image: expected a numpy array"):
        pipeline.process(good.tolist())
    with pytest.raises(ValueError, match="unknown centroid algorithm 'sextractor'"):
        starfix.detect(good, sensor, algorithm="sextractor")


def test_bad_process_options(pipeline, sensor):
    image = np.full((sensor.height_px, sensor.width_px), 100, np.uint16)
    with pytest.raises(ValueError, match="mode 'fast'"):
        pipeline.process(image, time_utc=EPOCH, mode="fast")
    with pytest.raises(ValueError, match="prior: expected the previous frame's Solution"):
        pipeline.process(image, time_utc=EPOCH, prior=Q)
    with pytest.raises(ValueError, match="track_sigma_deg"):
        pipeline.process(image, time_utc=EPOCH, track_sigma_deg=0.0)
    with pytest.warns(UserWarning, match="no time_utc"):
        solution = pipeline.process(image)
    assert solution.status == "too_few_stars" and solution.q_i_s is None and solution.fallback_epoch


def test_sensor_files_and_overrides(sensor, tmp_path):
    with pytest.raises(ValueError, match="detector.read_nois_e"):
        starfix.Sensor.from_yaml(sensor.path, overrides={"detector.read_nois_e": 3})
    with pytest.raises(ValueError, match="detector.read_noise_e"):
        starfix.Sensor.from_yaml(sensor.path, overrides={"detector.read_noise_e": "loud"})
    with pytest.raises(ValueError, match="overrides: expected a dict"):
        starfix.Sensor.from_yaml(sensor.path, overrides=["detector.read_noise_e=3"])
    with pytest.raises(FileNotFoundError) as missing:
        starfix.Sensor.from_yaml(str(tmp_path / "nope.yaml"))
    assert missing.value.filename == str(tmp_path / "nope.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("camera: {width_px: 1024\n")
    with pytest.raises(ValueError, match="broken.yaml"):
        starfix.Sensor.from_yaml(str(broken))
    geometry = tmp_path / "geometry.yaml"
    geometry.write_text("camera:\n  width_px: 640\n  height_px: 480\n  fov_x_deg: 10\n")
    with pytest.raises(ValueError, match="geometry only"):
        starfix.Renderer(starfix.Sensor.from_yaml(str(geometry)), starfix.Catalog())


def test_missing_and_unreadable_files(tmp_path, sensor):
    with pytest.raises(FileNotFoundError):
        starfix.Catalog(str(tmp_path / "none.fits"))
    with pytest.raises(FileNotFoundError):
        starfix.read_frame(str(tmp_path / "none.fits"))
    text = tmp_path / "text.fits"
    text.write_text("not a FITS file\n")
    with pytest.raises(OSError, match="text.fits"):
        starfix.read_frame(str(text))
    with pytest.raises(OSError, match="text.fits"):
        starfix.Catalog(str(text))
    with pytest.raises(FileNotFoundError):
        starfix.nav.Scenario.from_yaml(str(tmp_path / "none.yaml"))


def test_frames_without_what_writing_needs(tmp_path, renderer):
    path = str(tmp_path / "f.fits")
    renderer.render(Q, None, None, EPOCH).write_fits(path)
    with pytest.raises(ValueError, match="no camera"):
        starfix.read_frame(path).write_fits(str(tmp_path / "g.fits"))
    with pytest.raises(ValueError, match="image is 1024x1024, the sensor 640x480"):
        geometry = tmp_path / "geometry.yaml"
        geometry.write_text("camera:\n  width_px: 640\n  height_px: 480\n  fov_x_deg: 10\n")
        starfix.read_frame(path, starfix.Sensor.from_yaml(str(geometry)))


def test_bad_monte_carlo_arguments():
    with pytest.raises(ValueError, match="case 'ins'"):
        starfix.nav.monte_carlo(case="ins")
    with pytest.raises(ValueError, match="trials: 0"):
        starfix.nav.monte_carlo(trials=0)
    with pytest.raises(ValueError, match="filter.step_s"):
        starfix.nav.Scenario.from_yaml(starfix.nav.Scenario().path, overrides={"filter.step_s": -1})
