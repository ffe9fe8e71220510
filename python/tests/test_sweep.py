"""Sweeps from Python: the same table as `flextraj sweep`, point by point or all at once,
resumable, picklable; bad sweeps are errors."""

import csv
import pickle

import numpy as np
import pytest

import flextraj
from conftest import SCENARIOS

SPEC = {
    "run": "optimize",
    "field": [{"path": "payload.body.cylinder.mass", "from": 500.0, "to": 4000.0, "steps": 4}],
}


def sweep():
    return flextraj.Sweep(flextraj.Scenario.load(SCENARIOS / "case1_free.toml"), SPEC)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def same_rows(table, csv_rows):
    """A table (dict of columns) equals CSV rows in every column but the wall time."""
    assert len(table["point"]) == len(csv_rows)
    for i, r in enumerate(csv_rows):
        for k, v in r.items():
            if k == "wall_time_s":
                continue
            got = table[k][i]
            if k in ("status", "binding", "reason"):
                assert got == v, (k, i)
            elif v == "":
                assert np.isnan(got), (k, i)
            else:
                assert got == float(v), (k, i, got, v)


def test_equals_the_cli_table(cli, tmp_path):
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        f'scenario = "{SCENARIOS / "case1_free.toml"}"\nrun = "optimize"\n'
        '[[field]]\npath = "payload.body.cylinder.mass"\nfrom = 500.0\nto = 4000.0\nsteps = 4\n'
    )
    cli("sweep", spec, "--out", tmp_path / "out")
    ref = read_csv(tmp_path / "out" / "sweep.csv")
    s = flextraj.Sweep.load(spec)
    assert s.fields == ["payload.body.cylinder.mass"]
    assert s.points[:, 0].tolist() == [float(r["payload.body.cylinder.mass"]) for r in ref]
    assert s.points[0, 0] == 500.0 and s.points[-1, 0] == 4000.0
    t = s.run(threads=2)
    same_rows(t, ref)
    assert list(t) == s.header
    assert set(t["status"]) == {"converged"}
    # T_f grows with the payload.
    assert np.all(np.diff(t["T_f"]) > 0)


def test_points_one_by_one_equal_the_pool():
    s = sweep()
    t = s.run()
    rows = s.run_points([3, 1]) + s.run_points([0, 2])
    u = flextraj.table(rows, s.header)
    for k in s.header:
        if k != "wall_time_s":
            np.testing.assert_array_equal(u[k], t[k], err_msg=k)


def test_resume_and_pickle(tmp_path):
    s = pickle.loads(pickle.dumps(sweep()))
    f = tmp_path / "t.csv"
    part = s.run(f, limit=2)
    assert len(part["point"]) == 2
    full = s.run(f)
    assert full["point"].tolist() == [0, 1, 2, 3]
    straight = sweep().run()
    for k in s.header:
        if k != "wall_time_s":
            np.testing.assert_array_equal(full[k], straight[k], err_msg=k)


def test_infeasible_and_invalid_points_are_rows():
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    sc.set("base.mode", "fixed")
    sc.set("robot.gravity", [0.0, 0.0, -9.81])
    sc.set("payload.body.cylinder.mass", 1.0)
    s = flextraj.Sweep(sc, {"field": [{"path": "limits.motor_torque[1]", "values": [0.01, -1.0]}]})
    t = s.run()
    assert t["status"].tolist() == ["infeasible", "invalid"]
    assert "no time law can satisfy it" in t["reason"][0]
    assert "limits.motor_torque[1]" in t["reason"][1]
    assert np.isnan(t["T_f"]).all()


def test_bad_sweeps():
    sc = flextraj.Scenario.builtin()
    with pytest.raises(flextraj.FlextrajError, match="has no 'mas'"):
        flextraj.Sweep(sc, {"field": [{"path": "payload.body.cylinder.mas", "values": [1.0]}]})
    with pytest.raises(flextraj.FlextrajError, match="steps"):
        flextraj.Sweep(sc, {"field": [{"path": "control.rate", "from": 100.0, "to": 400.0}]})
    with pytest.raises(flextraj.FlextrajError, match="sweep spec is not valid"):
        flextraj.Sweep(sc, {"fields": []})
    with pytest.raises(flextraj.FlextrajError, match="cannot read sweep file"):
        flextraj.Sweep.load("no/such/sweep.toml")


def test_free_form_sweep_equals_the_cli_and_optimize(cli, tmp_path):
    """A sweep of free-form laws: the CLI's table, and each row the free-form optimum of its
    point's scenario (T_f and the bounded-snap warm start's T_f)."""
    spec = tmp_path / "free.toml"
    spec.write_text(
        f'scenario = "{SCENARIOS / "case1_free.toml"}"\n'
        '[[field]]\npath = "payload.body.cylinder.mass"\nvalues = [800.0, 3000.0]\n'
        '[optimize]\ntime_law = "free"\nintervals = 60\n'
    )
    cli("sweep", spec, "--out", tmp_path / "out")
    ref = read_csv(tmp_path / "out" / "sweep.csv")
    s = flextraj.Sweep.load(spec)
    assert "T_f_bounded_snap" in s.header and s.spec()["optimize"]["time_law"] == "free"
    t = s.run(threads=2)
    same_rows(t, ref)
    for i in range(len(s)):
        p = flextraj.optimize(s.scenario_of(i), time_law="free", intervals=60)
        assert t["T_f"][i] == p.duration
        assert t["T_f_bounded_snap"][i] == p.summary["bounded_snap"]["T_f"]
        assert t["T_f"][i] < t["T_f_bounded_snap"][i]
    # The same sweep from a dict, and a bad time law named.
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    d = {"field": [{"path": "payload.body.cylinder.mass", "values": [800.0]}],
         "optimize": {"time_law": "free", "intervals": 60}}
    assert flextraj.Sweep(sc, d).run_points([0])[0]["T_f"] == t["T_f"][0]
    d["optimize"]["time_law"] = "bang-bang"
    with pytest.raises(flextraj.FlextrajError) as e:
        flextraj.Sweep(sc, d)
    assert "bang-bang" in str(e.value) and "bounded-snap" in str(e.value)
