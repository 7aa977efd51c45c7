"""Render at known poses, solve, and hold the solution to the truth within its own covariance."""
import threading

import numpy as np

import starfix
from conftest import EPOCH, error_arcsec, quat_mult

ARCSEC = np.radians(1.0 / 3600.0)


def chi2_quantile(p_z, k):
    """Wilson-Hilferty: the chi-square quantile of k degrees of freedom at the normal deviate p_z (good to 0.1 %
    for k >= 100)."""
    return k * (1.0 - 2.0 / (9.0 * k) + p_z * np.sqrt(2.0 / (9.0 * k))) ** 3


def test_fifty_seeds_are_solved_within_their_covariance(renderer, pipeline):
    n = 50
    poses = starfix.random_poses(n, 11, EPOCH)
    nees, outside = [], 0
    for k in range(n):
        q_true = poses["q_i_s"][k]
        solution = pipeline.process(renderer.render(q_true, None, None, EPOCH, seed=100 + k))
        assert solution.ok, f"frame {k}: {solution.status}"
        e = error_arcsec(solution.q_i_s, q_true)
        P = solution.covariance / ARCSEC**2
        nees.append(e @ np.linalg.solve(P, e))
        outside += int(np.sum(np.abs(e) > 3.0 * np.sqrt(np.diag(P))))
    # The mean NEES of 50 frames (3 dof each) inside its 95 % interval, and the 150 axis errors inside 3 sigma but
    # for at most 2 (0.4 expected; more than 2 has a probability of 0.8 %).
    lo, hi = chi2_quantile(-1.96, 3 * n) / n, chi2_quantile(1.96, 3 * n) / n
    assert lo < np.mean(nees) < hi, f"mean NEES {np.mean(nees):.2f} outside ({lo:.2f}, {hi:.2f})"
    assert outside <= 2, f"{outside} of {3 * n} axis errors beyond 3 sigma"


def test_attitude_error_matches_an_independent_quaternion_formula():
    rng = np.random.default_rng(5)
    for _ in range(20):
        q_true = rng.normal(size=4)
        q_true /= np.linalg.norm(q_true)
        theta = rng.normal(size=3) * 1e-4  # rad, sensor frame
        angle = np.linalg.norm(theta)
        dq = np.concatenate([[np.cos(angle / 2)], -np.sin(angle / 2) * theta / angle])  # exp(-theta / 2)
        q_est = quat_mult(q_true, dq)
        expected = np.degrees(theta) * 3600.0
        np.testing.assert_allclose(starfix.attitude_error_arcsec(q_est, q_true), expected, atol=1e-7)
        np.testing.assert_allclose(error_arcsec(q_est, q_true), expected, atol=1e-7)


def test_limb_frame_refraction_stars_agree_with_the_truth(sensor, catalog, pipeline):
    z = []
    for seed in (1, 4, 11):
        pose = starfix.limb_poses(1, seed, EPOCH, sensor, altitude_km=1000, limb_height_km=30)
        frame = starfix.render(sensor, catalog, pose["q_i_s"][0], pose["r_i"][0], pose["v_i"][0], EPOCH, seed=seed)
        solution = pipeline.process(frame)
        assert solution.ok
        truth = dict(zip(frame.truth["id"], frame.truth["refraction_arcsec"]))
        refraction = solution.refraction
        assert len(refraction["id"]) >= 3
        for star, R, sigma in zip(refraction["id"], refraction["refraction_arcsec"], refraction["sigma_arcsec"]):
            z.append((R - truth[star]) / sigma)
    z = np.array(z)
    # Normalised errors of the measured bending against the drawn one: no outlier, and of unit size on average.
    assert np.max(np.abs(z)) < 5.0, z
    assert 0.4 < np.sqrt(np.mean(z**2)) < 1.6, z


def test_threads_sharing_a_pipeline_get_the_sequential_solutions(renderer, pipeline):
    poses = starfix.random_poses(8, 21, EPOCH)
    frames = [renderer.render(q, None, None, EPOCH, seed=k) for k, q in enumerate(poses["q_i_s"])]
    sequential = [pipeline.process(f).q_i_s for f in frames]
    parallel = [None] * len(frames)

    def work(first):
        for k in range(first, len(frames), 2):
            parallel[k] = pipeline.process(frames[k]).q_i_s

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(sequential, parallel):
        np.testing.assert_array_equal(a, b)


def test_tracking_from_the_previous_solution(renderer, pipeline):
    q = starfix.random_poses(1, 31, EPOCH)["q_i_s"][0]
    step = np.radians(0.05) * np.array([0.6, -0.8, 0.0])  # a slew between frames, inside the 0.5 deg prior
    dq = np.concatenate([[np.cos(np.linalg.norm(step) / 2)], np.sin(np.linalg.norm(step) / 2) * step / np.linalg.norm(step)])
    previous = None
    for k in range(5):
        solution = pipeline.process(renderer.render(q, None, None, EPOCH, seed=200 + k), mode="track", prior=previous)
        assert solution.ok and solution.mode == ("lis" if k == 0 else "track"), (k, solution)
        e = error_arcsec(solution.q_i_s, q)
        sigma = np.degrees(np.sqrt(np.diag(solution.covariance))) * 3600
        assert np.all(np.abs(e) < 4 * sigma), (k, e, sigma)
        previous, q = solution, quat_mult(q, dq)
