"""starfix.nav.monte_carlo against `starfix nav`: the same row, digit for digit, for the same seed."""
import csv

import numpy as np
import pytest

import starfix
from conftest import starfix_cli

TRIALS, SEED = 2, 3  # constrained SINS/RCNS


@pytest.fixture(scope="module")
def cli_row(tmp_path_factory):
    out = tmp_path_factory.mktemp("nav")
    printed = starfix_cli("nav", "--case", "rcns", "--constraint", "on", "--trials", TRIALS, "--seed", SEED,
                          "--no-plots", "--out", out)
    # The plots are not what is compared; skipped, the command says so and writes none.
    assert "plots skipped (--no-plots)" in printed
    assert not list(out.glob("*.png"))
    summary = next(csv.DictReader(open(out / "summary.csv")))
    series = list(csv.DictReader(open(out / "timeseries_rcns_on.csv")))
    final = list(csv.DictReader(open(out / "final_rcns_on.csv")))
    return summary, series, final


@pytest.fixture(scope="module")
def result():
    return starfix.nav.monte_carlo(case="rcns", constraint=True, trials=TRIALS, seed=SEED, threads=2)


def test_summary_row_is_the_commands(cli_row, result):
    summary, _, _ = cli_row
    assert list(result.summary) == list(summary)
    for key, text in summary.items():
        value = result.summary[key]
        if key == "seconds":
            continue
        if isinstance(value, str):
            assert value == text, key
        elif isinstance(value, int):
            assert value == int(text), key
        else:
            assert f"{value:.6g}" == f"{float(text):.6g}", key  # the CSV's six significant digits
    assert result.summary["case"] == "rcns" and result.summary["trials"] == TRIALS


def test_series_and_final_states_are_the_commands(cli_row, result):
    _, series, final = cli_row
    assert list(result.series) == list(series[0])
    for key, values in result.series.items():
        assert values.dtype == np.float64 and len(values) == len(series)
        np.testing.assert_allclose(values, [float(r[key]) for r in series], rtol=1e-6, err_msg=key)
    assert list(result.final) == list(final[0]) and len(final) == TRIALS
    for key, values in result.final.items():
        np.testing.assert_allclose(values, [float(r[key]) for r in final], rtol=1e-6, err_msg=key)
    np.testing.assert_allclose(result.nees, result.final["nees_final"])
    # The error's components per inertial axis make up its norms.
    for axes, norm in ((("drx_m", "dry_m", "drz_m"), "pos_err_m"), (("dvx_mps", "dvy_mps", "dvz_mps"), "vel_err_mps")):
        components = np.array([result.final[k] for k in axes])
        np.testing.assert_allclose(np.linalg.norm(components, axis=0), result.final[norm], rtol=1e-5, err_msg=norm)
    assert sum(result.consistency.values()) >= 0 and list(result.consistency)[:3] == ["drx", "dry", "drz"]


def test_threads_do_not_change_the_numbers(result):
    one = starfix.nav.monte_carlo(case="rcns", constraint=True, trials=TRIALS, seed=SEED, threads=1)
    for key in result.summary:
        if key != "seconds":
            assert one.summary[key] == result.summary[key] or (np.isnan(one.summary[key]) and np.isnan(result.summary[key])), key


def test_scenario_with_overrides():
    default = starfix.nav.Scenario()
    assert default.end_s == 2700.0 and default.sensor_file.endswith("default.yaml")
    faster = starfix.nav.Scenario.from_yaml(default.path, overrides={"filter.step_s": 0.05})
    assert faster.step_s == 0.05 and default.step_s == 0.1
