"""The testbed: identification recovers the plant that made the record; the inverse-model
command makes the plant follow the reference, the naive one does not."""

import json

import numpy as np
import pytest

import flextraj
from conftest import SCENARIOS


def test_identify_recovers_the_plant():
    rate = 20.0
    u = flextraj.multisine(f0=0.01, band=(0.01, 0.4), peak=0.3, periods=4, rate=rate)
    assert u.shape == (4 * int(rate / 0.01),)
    w, z = 2.1, 0.07
    t, q_m, q = flextraj.measure(u, rate=rate, noise=0.0, omega_n=w, zeta=z)
    np.testing.assert_array_equal(q_m, u)
    fit = flextraj.identify(t, q_m, q)
    assert fit["model"]["natural_frequency_rad_s"] == pytest.approx(w, rel=1e-6)
    assert fit["model"]["damping_ratio"] == pytest.approx(z, rel=1e-5)
    assert fit["normalised_residual"] < 1e-6


def test_identify_matches_the_cli(cli, cli_json, tmp_path):
    cmd = tmp_path / "u.csv"
    rec = tmp_path / "rec.csv"
    cli("multisine", "--out", cmd, "--measured", rec, "--noise", "0.001", "--seed", "3")
    data = np.genfromtxt(rec, delimiter=",", names=True)
    py = flextraj.identify(data["t"], data["q_m"], data["q"])
    ref = cli_json("identify", rec, "--json")
    assert py == ref
    # And the virtual measurement is the CLI's.
    t, q_m, q = flextraj.measure(flextraj.multisine(), noise=0.001, seed=3)
    np.testing.assert_allclose(q, data["q"], rtol=0, atol=1e-12)


def test_inverse_command_tracks_and_naive_does_not():
    """The inverse-model command makes the plant follow q_d up to the hold's O(h²) error,
    which falls four-fold per doubling of the rate; the naive command's error does not fall."""
    errors, naive = [], []
    for rate in (40.0, 80.0, 160.0):
        t, q_d, u_inv = flextraj.invert(duration=10.0, distance=1.0, rate=rate, settle=20.0)
        _, _, u_naive = flextraj.invert(10.0, 1.0, rate=rate, settle=20.0, naive=True)
        assert t.shape == q_d.shape == u_inv.shape == u_naive.shape
        assert t[1] == 1.0 / rate and q_d[0] == 0.0 and abs(q_d[-1] - 1.0) < 1e-12
        _, _, q_inv = flextraj.measure(u_inv, rate=rate)
        _, _, q_naive = flextraj.measure(u_naive, rate=rate)
        errors.append(np.max(np.abs(q_inv[: len(q_d)] - q_d)))
        naive.append(np.max(np.abs(q_naive[: len(q_d)] - q_d)))
    assert errors[0] / errors[1] > 3.5 and errors[1] / errors[2] > 3.5, errors
    assert errors[2] < 1e-3, errors
    assert min(naive) > 0.2, naive


def test_errors():
    with pytest.raises(flextraj.FlextrajError, match="hold 'end'"):
        flextraj.invert(10.0, 1.0, hold="end")
    with pytest.raises(flextraj.FlextrajError, match="duration"):
        flextraj.invert(-1.0, 1.0)


def test_testbed_writes_the_cli_folder(cli, tmp_path):
    scenario = SCENARIOS / "testbed_misidentified.toml"
    args = dict(mismatch_grid=True, omega_factors=[0.55, 1.0], zeta_factors=[0.5])
    py = flextraj.testbed(scenario, out=tmp_path / "py", **args)
    cli(
        "testbed", scenario, "--mismatch-grid", "--omega-factors", "0.55,1",
        "--zeta-factors", "0.5", "--out", tmp_path / "cli",
    )
    names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "py").iterdir())
    assert "mismatch_grid.csv" in names and "table3.csv" in names
    for name in names:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    # The report is the summary.json record, with the grid beside it.
    grid = py.pop("mismatch_grid")
    assert py == json.loads((tmp_path / "py" / "summary.json").read_text())
    assert [(p["natural_frequency_factor"], p["duration"]) for p in grid] == [
        (0.55, 10.0), (0.55, 20.0), (1.0, 10.0), (1.0, 20.0)
    ]
    at_scenario = [p for p in grid if p["natural_frequency_factor"] == 0.55]
    for p, case in zip(at_scenario, [c for c in py["cases"] if c["command"] == "inverted"]):
        assert p["inverted_rmse"] == case["mean_rmse"]


def test_testbed_errors():
    with pytest.raises(flextraj.FlextrajError, match="mismatch_grid=True"):
        flextraj.testbed(omega_factors=[1.0])
    with pytest.raises(flextraj.FlextrajError, match="natural-frequency factor"):
        flextraj.testbed(mismatch_grid=True, omega_factors=[-1.0])
