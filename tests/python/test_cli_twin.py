"""The same frame through the module and through `starfix render` / `starfix process`: the same file, pixels and
solution (the module is the command's engine, not a second implementation)."""
import csv
import filecmp

import numpy as np
import pytest

import starfix
from conftest import EPOCH, starfix_cli


@pytest.fixture(scope="module")
def twin(tmp_path_factory, sensor):
    """A limb pose rendered by the command (frame 0 of --seed 7) and by the module with frame 0's seed."""
    work = tmp_path_factory.mktemp("twin")
    pose = starfix.limb_poses(1, 4, EPOCH, sensor, altitude_km=1000, limb_height_km=30)
    q, r, v = pose["q_i_s"][0], pose["r_i"][0], pose["v_i"][0]
    poses_csv = work / "poses.csv"
    poses_csv.write_text("time_utc,qw,qx,qy,qz,rx_m,ry_m,rz_m,vx_mps,vy_mps,vz_mps\n" + EPOCH + ","
                         + ",".join(repr(float(x)) for x in (*q, *r, *v)) + "\n")
    starfix_cli("render", "--poses", poses_csv, "--seed", 7, "--out", work / "cli")
    return work, (q, r, v)


def test_render_writes_the_same_file_and_pixels(twin, sensor, catalog):
    work, (q, r, v) = twin
    frame = starfix.render(sensor, catalog, q, r, v, EPOCH, seed=starfix.batch_frame_seed(7, 0))
    from_cli = starfix.read_frame(str(work / "cli" / "frame_000000.fits"))
    np.testing.assert_array_equal(frame.image, from_cli.image)
    for key in frame.truth:
        np.testing.assert_array_equal(frame.truth[key], from_cli.truth[key], err_msg=key)
    assert frame.wcs_header.keys() == from_cli.wcs_header.keys()
    frame.write_fits(str(work / "module.fits"))
    assert filecmp.cmp(work / "module.fits", work / "cli" / "frame_000000.fits", shallow=False)


def test_process_gives_the_same_solution_and_refraction_stars(twin, sensor, catalog, pipeline):
    work, _ = twin
    fits = work / "cli" / "frame_000000.fits"
    starfix_cli("process", fits, "--mode", "lis", "--out", work / "process.csv", "--stars-out", work / "stars.csv",
                "--refraction-out", work / "refraction.csv")
    row = next(csv.DictReader(open(work / "process.csv")))
    solution = pipeline.process(starfix.read_frame(str(fits)))
    assert row["status"] == solution.status == "ok"
    assert int(row["n_matched"]) == solution.n_matched and int(row["n_detected"]) == solution.n_detected
    q_cli = np.array([float(row[k]) for k in ("qw", "qx", "qy", "qz")])
    np.testing.assert_allclose(solution.q_i_s, q_cli, rtol=0, atol=1e-11)  # the CSV's 12 digits
    arcsec2 = np.radians(1 / 3600) ** 2
    P = solution.covariance / arcsec2
    for name, (i, j) in {"xx": (0, 0), "xy": (0, 1), "xz": (0, 2), "yy": (1, 1), "yz": (1, 2), "zz": (2, 2)}.items():
        np.testing.assert_allclose(P[i, j], float(row[f"cov_{name}_arcsec2"]), rtol=1e-4, atol=1e-9, err_msg=name)

    stars = list(csv.DictReader(open(work / "stars.csv")))
    np.testing.assert_array_equal(solution.matches["id"], [int(s["id"]) for s in stars])
    np.testing.assert_allclose(solution.matches["residual_x_px"], [float(s["residual_x_px"]) for s in stars],
                               atol=1e-4)
    refraction = list(csv.DictReader(open(work / "refraction.csv")))
    assert len(refraction) == len(solution.refraction["id"]) >= 3
    np.testing.assert_array_equal(solution.refraction["id"], [int(s["id"]) for s in refraction])
    np.testing.assert_allclose(solution.refraction["refraction_arcsec"],
                               [float(s["refraction_arcsec"]) for s in refraction], rtol=1e-5)
    np.testing.assert_allclose(solution.refraction["h_g_km"], [float(s["h_g_km"]) for s in refraction], rtol=1e-5)


def test_an_array_and_its_frame_solve_alike(twin, pipeline):
    work, (q, r, v) = twin
    frame = starfix.read_frame(str(work / "cli" / "frame_000000.fits"))
    from_frame = pipeline.process(frame)
    from_array = pipeline.process(frame.image, time_utc=frame.time_utc, r_i=r, v_i=v)
    np.testing.assert_array_equal(from_frame.q_i_s, from_array.q_i_s)
    from_float = pipeline.process(frame.image.astype(np.float32), time_utc=frame.time_utc, r_i=r, v_i=v)
    np.testing.assert_array_equal(from_frame.q_i_s, from_float.q_i_s)
