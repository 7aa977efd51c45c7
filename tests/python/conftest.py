"""Shared fixtures of the Python module's tests: the default sensor, catalogue and pipeline, read once per file."""
import os
import subprocess

import numpy as np
import pytest

import starfix

EPOCH = "2015-01-01T00:10:00"


@pytest.fixture(scope="module")
def sensor():
    return starfix.Sensor()


@pytest.fixture(scope="module")
def catalog():
    return starfix.Catalog()


@pytest.fixture(scope="module")
def pipeline(sensor, catalog):
    return starfix.Pipeline(sensor, catalog)


@pytest.fixture(scope="module")
def renderer(sensor, catalog):
    return starfix.Renderer(sensor, catalog)


def starfix_cli(*args):
    """Runs build/bin/starfix (STARFIX_BIN) and returns its stdout; fails the test with its output otherwise."""
    run = subprocess.run([os.environ["STARFIX_BIN"], *map(str, args)], capture_output=True, text=True)
    assert run.returncode == 0, f"starfix {' '.join(map(str, args))} failed:\n{run.stdout}\n{run.stderr}"
    return run.stdout


def quat_mult(a, b):
    """Hamilton product of scalar-first quaternions."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


def error_arcsec(q_est, q_true):
    """Attitude error as a rotation vector in the sensor frame, from the quaternions alone (an independent reference
    for the module's attitude_error_arcsec). The project's convention, C_s_i,est = exp([theta x]) C_s_i,true
    (docs/conventions.md), is q_est = q_true (x) exp(-theta / 2) for quaternions q_i_s."""
    d = quat_mult(np.array([q_true[0], -q_true[1], -q_true[2], -q_true[3]]), np.asarray(q_est))
    d = d if d[0] >= 0 else -d
    half = np.arctan2(np.linalg.norm(d[1:]), d[0])
    axis = d[1:] / max(np.linalg.norm(d[1:]), 1e-300)
    return -np.degrees(2.0 * half * axis) * 3600.0
