"""simulate equals `flextraj simulate`: the metrics exactly, every column of simulation.csv to
1e-12, from a Plan object or a plan folder; the feedforward tracks, the naive command does not."""

import csv
import json

import numpy as np
import pytest

import flextraj
from conftest import SCENARIOS, cli_error


def cli_sim(cli, tmp_path, scenario, plan_dir, *args):
    out = tmp_path / "sim"
    cli("simulate", scenario, "--plan", plan_dir, *args, "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "simulation.csv", newline="") as f:
        header = next(csv.reader(f))
    data = np.loadtxt(out / "simulation.csv", delimiter=",", skiprows=1)
    return summary, dict(zip(header, data.T))


@pytest.mark.parametrize(
    "name, command", [("case1_free.toml", "feedforward"), ("case3_controlled.toml", "naive")]
)
def test_equals_the_cli(cli, tmp_path, name, command):
    path = SCENARIOS / name
    plan_dir = tmp_path / "plan"
    cli("plan", path, "--eta", "0.2,0.2,0.2,2", "--out", plan_dir)
    summary, ref = cli_sim(cli, tmp_path, path, plan_dir, "--settle", "1", "--command", command)
    sc = flextraj.Scenario.load(path)
    for plan in (plan_dir, flextraj.plan(sc, eta=[0.2, 0.2, 0.2, 2.0])):
        s = flextraj.simulate(sc, plan, settle=1.0, command=command)
        assert s.metrics == summary["metrics"]
        for k in ("settings", "status", "health", "plan_base_mode"):
            assert s.summary[k] == summary[k], k
        cols = s.columns()
        assert list(cols) == list(ref)
        for k, v in ref.items():
            np.testing.assert_allclose(cols[k], v, rtol=0, atol=1e-12, err_msg=k)


def test_feedforward_tracks_and_naive_does_not():
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    plan = flextraj.plan(sc, eta=[0.2, 0.2, 0.2, 2.0])
    ff = flextraj.simulate(sc, plan, settle=1.0).metrics["overall"]
    naive = flextraj.simulate(sc, plan, settle=1.0, command="naive").metrics["overall"]
    assert ff["max_motion"] < 1e-6 < naive["max_motion"]


def test_integrator_choice_equals_the_cli(cli, tmp_path):
    path = SCENARIOS / "case1_free.toml"
    plan_dir = tmp_path / "plan"
    cli("plan", path, "--eta", "0.2,0.2,0.2,2", "--out", plan_dir)
    summary, _ = cli_sim(cli, tmp_path, path, plan_dir, "--settle", "1", "--integrator", "rk4")
    sc = flextraj.Scenario.load(path)
    rk4 = flextraj.simulate(sc, plan_dir, settle=1.0, integrator="rk4")
    assert rk4.metrics == summary["metrics"]
    assert rk4.summary["settings"] == summary["settings"]
    assert rk4.summary["settings"]["sixth_order"] is False
    rk6 = flextraj.simulate(sc, plan_dir, settle=1.0)
    assert rk6.summary["settings"]["sixth_order"] is True
    assert abs(rk6.metrics["overall"]["max_motion"] - rk4.metrics["overall"]["max_motion"]) < 1e-8
    with pytest.raises(flextraj.FlextrajError, match="integrator 'rk5': expected rk6, rk4 or modal"):
        flextraj.simulate(sc, plan_dir, integrator="rk5")


def test_errors_have_the_cli_message(cli, tmp_path):
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    plan_dir = tmp_path / "plan"
    cli("plan", SCENARIOS / "case1_free.toml", "--out", plan_dir)
    with pytest.raises(flextraj.FlextrajError) as e:
        flextraj.simulate(sc, plan_dir, command="naive", drive="torque")
    msg = cli_error(cli("simulate", SCENARIOS / "case1_free.toml", "--plan", plan_dir,
                        "--command", "naive", "--drive", "torque", "--out", tmp_path / "s",
                        check=False))
    assert str(e.value) == msg
    with pytest.raises(flextraj.FlextrajError) as e:
        flextraj.simulate(sc, tmp_path / "missing")
    msg = cli_error(cli("simulate", SCENARIOS / "case1_free.toml", "--plan", tmp_path / "missing",
                        "--out", tmp_path / "s", check=False))
    assert str(e.value) == msg
