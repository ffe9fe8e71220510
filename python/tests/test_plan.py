"""plan and optimize equal the CLI: T_f and peaks exactly, every trajectory column to 1e-12;
errors (infeasible limits, bad settings) carry the CLI's message."""

import csv
import json

import numpy as np
import pytest

import flextraj
from conftest import SCENARIOS, cli_error


def cli_outputs(cli, tmp_path, *args):
    out = tmp_path / "out"
    cli(*args, "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "trajectory.csv", newline="") as f:
        header = next(csv.reader(f))
    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    return summary, dict(zip(header, data.T))


def same_trajectory(p, ref):
    cols = p.columns()
    assert list(cols) == list(ref), "the columns of trajectory.csv, in order"
    for k, v in ref.items():
        np.testing.assert_allclose(cols[k], v, rtol=0, atol=1e-12, err_msg=k)


@pytest.mark.parametrize(
    "name, extra",
    [(None, []), ("case3_controlled.toml", []), ("case1_free.toml", ["--eta", "0.1,0.06,0.03,5"])],
)
def test_plan_equals_the_cli(cli, tmp_path, name, extra):
    path = None if name is None else SCENARIOS / name
    sc = flextraj.Scenario.load(path)
    args = ["plan"] + ([] if path is None else [path]) + extra
    summary, ref = cli_outputs(cli, tmp_path, *args)
    eta = None if not extra else [float(x) for x in extra[1].split(",")]
    p = flextraj.plan(sc, eta=eta)
    assert p.duration == summary["T_f"]
    assert p.status == summary["status"]
    assert p.peaks == summary["peaks"]
    assert p.binding == summary["binding"]
    for k in ("eta", "samples", "discrete_motor_torque_peaks", "limits", "base_mode", "joints"):
        assert p.summary[k] == summary[k], k
    same_trajectory(p, ref)
    assert p.time_law == json.loads((tmp_path / "out" / "timelaw.json").read_text())
    assert p.q.shape == (summary["samples"], sc.dof)
    assert (p.f_b is not None) == (sc.base_mode == "controlled")
    # Arrays are views of the plan's own buffers, not copies.
    assert p.columns()["q_1"].base is not None


@pytest.mark.parametrize(
    "name", ["case1_free.toml", "case2_free_speed.toml", "case3_controlled.toml"]
)
def test_optimize_equals_the_cli(cli, tmp_path, name):
    summary, ref = cli_outputs(cli, tmp_path, "optimize", SCENARIOS / name)
    p = flextraj.optimize(flextraj.Scenario.load(SCENARIOS / name))
    s = p.summary
    for k in ("T_f", "eta", "shape", "gain_percent", "worst_ratio", "binding", "peaks",
              "status", "iterations", "initial", "reached", "limits"):
        assert s[k] == summary[k], k
    same_trajectory(p, ref)
    assert s["worst_ratio"] <= 1.0


def test_free_form_optimize_equals_the_cli(cli, tmp_path):
    """The free-form law of `optimize --time-law free`: T_f, peaks, binding and status of
    summary.json exactly, the law record of timelaw.json exactly, the trajectory to 1e-12."""
    path = SCENARIOS / "case1_free.toml"
    summary, ref = cli_outputs(cli, tmp_path, "optimize", path, "--time-law", "free",
                               "--intervals", "60")
    p = flextraj.optimize(flextraj.Scenario.load(path), time_law="free", intervals=60)
    s = p.summary
    assert p.duration == summary["T_f"]
    assert p.peaks == summary["peaks"] and p.binding == summary["binding"]
    assert p.status == summary["status"]
    for k in ("time_law", "profile_kind", "intervals", "interval_s", "warm_start",
              "gain_over_bounded_snap_percent", "worst_ratio", "sampled_motor_model",
              "iterations", "accepted_steps", "constraint_evaluations", "limits"):
        assert s[k] == summary[k], k
    bs = dict(s["bounded_snap"]), dict(summary["bounded_snap"])
    for d in bs:
        d.pop("wall_time_s")
    assert bs[0] == bs[1]
    law = json.loads((tmp_path / "out" / "timelaw.json").read_text())
    assert p.time_law == law
    assert len(law["pieces"]) == 60 and law["duration"] == p.duration
    same_trajectory(p, ref)
    # Shorter than the bounded-snap optimum it starts from, within the limits.
    assert p.duration < s["bounded_snap"]["T_f"] and s["worst_ratio"] <= 1.0


@pytest.mark.parametrize(
    "kwargs, args",
    [
        ({"intervals": 0}, ["--intervals", "0"]),
        ({"intervals": 100000}, ["--intervals", "100000"]),
    ],
)
def test_free_form_bad_intervals_have_the_cli_message(cli, tmp_path, kwargs, args):
    path = SCENARIOS / "case1_free.toml"
    with pytest.raises(flextraj.FlextrajError) as e:
        flextraj.optimize(flextraj.Scenario.load(path), time_law="free", **kwargs)
    cmd = ["optimize", path, "--time-law", "free", *args, "--out", tmp_path / "o"]
    assert str(e.value) == cli_error(cli(*cmd, check=False))


def test_unknown_time_law_is_an_error():
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    with pytest.raises(flextraj.FlextrajError) as e:
        flextraj.optimize(sc, time_law="bang-bang")
    assert str(e.value) == "time law 'bang-bang': expected bounded-snap or free"


def test_optimize_margin_and_kind(cli, tmp_path):
    summary, _ = cli_outputs(cli, tmp_path, "optimize", SCENARIOS / "case1_free.toml",
                             "--margin", "20", "--kind", "optimal")
    p = flextraj.optimize(flextraj.Scenario.load(SCENARIOS / "case1_free.toml"),
                          margin=20, kind="optimal")
    assert p.duration == summary["T_f"] and p.summary["eta"] == summary["eta"]


def gravity_scenario(tmp_path):
    """Case 1 on a fixed base under gravity with a 0.01 N·m limit on s1: infeasible."""
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    sc.set("base.mode", "fixed")
    sc.set("robot.gravity", [0.0, 0.0, -9.81])
    sc.set("limits.motor_torque[1]", 0.01)
    path = tmp_path / "gravity.toml"
    path.write_text(sc.to_toml())
    return flextraj.Scenario.load(path), path


def test_infeasible_limits_raise_with_the_cli_message(cli, tmp_path):
    sc, path = gravity_scenario(tmp_path)
    with pytest.raises(flextraj.InfeasibleError) as e:
        flextraj.optimize(sc)
    msg = cli_error(cli("optimize", path, "--out", tmp_path / "o", check=False))
    assert str(e.value) == msg
    assert "no time law can satisfy it" in msg
    # The plan at η0 exists and says the limits are exceeded.
    assert flextraj.plan(sc).status == "limits_exceeded"


@pytest.mark.parametrize(
    "call, args",
    [
        (lambda sc: flextraj.optimize(sc, margin=150), ["optimize", "--margin", "150"]),
        (lambda sc: flextraj.plan(sc, rate=-1.0), ["plan", "--rate=-1"]),
        (lambda sc: flextraj.plan(sc, eta=[0.1, 0.1, 0.1]), ["plan", "--eta", "0.1,0.1,0.1"]),
    ],
)
def test_bad_settings_have_the_cli_message(cli, tmp_path, call, args):
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    with pytest.raises(flextraj.FlextrajError) as e:
        call(sc)
    cmd = [args[0], SCENARIOS / "case1_free.toml", *args[1:], "--out", tmp_path / "o"]
    assert str(e.value) == cli_error(cli(*cmd, check=False))


def test_no_limit_is_an_error_with_the_cli_message(cli, tmp_path):
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    sc.set("limits", {"margin": 0.0})
    path = tmp_path / "nolimits.toml"
    path.write_text(sc.to_toml())
    with pytest.raises(flextraj.FlextrajError) as e:
        flextraj.optimize(sc)
    assert "no limit applies to a free base" in str(e.value)
    assert str(e.value) == cli_error(cli("optimize", path, "--out", tmp_path / "o", check=False))


def test_computation_releases_the_gil():
    """A Python thread keeps running while an optimisation computes."""
    import threading
    import time

    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    th = threading.Thread(target=count)
    th.start()
    time.sleep(0.02)
    start = time.perf_counter()
    flextraj.optimize(sc)
    end = time.perf_counter()
    stop.set()
    th.join()
    during = [t for t in ticks if start < t < end]
    # With the GIL held the thread could not tick at all during the call (≥ 0.1 s here).
    assert len(during) >= 10, (len(during), end - start)
