"""Scenarios: loading, reading and changing fields, and errors with the CLI's messages."""

import copy
import pickle

import pytest

import flextraj
from conftest import SCENARIOS, cli_error


def test_builtin_and_file():
    b = flextraj.Scenario.builtin()
    assert b.name == "baxter-satellite"
    assert b.origin is None
    assert b.dof == 7 and len(b.joint_names) == 7
    assert b.base_mode == "free"
    assert b.eta == (0.04, 0.05, 0.02, 0.3)
    assert b.rate == 400.0
    c = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    assert c.name == "case1-free"
    assert c.limits["motor_torque"] == [75.0] * 4 + [50.0] * 3
    assert c["payload.body.cylinder.mass"] == 2200.0
    assert c["path.waypoints[-1][6]"] == 2.59
    assert c["drives"]["gear_ratio"] == [20.0] * 4 + [18.0] * 3


def test_set_in_place_and_copy():
    c = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    d = c.with_field("payload.body.cylinder.mass", 1500)
    assert d["payload.body.cylinder.mass"] == 1500.0
    assert c["payload.body.cylinder.mass"] == 2200.0, "with_field leaves the original"
    c.set("base.mode", "controlled")
    assert c.base_mode == "controlled"
    c["limits.margin"] = 20.0
    assert c.limits["motor_torque"][0] == pytest.approx(60.0, rel=1e-15)
    c.set("drives.stiffness", 500.0)
    assert c["drives.stiffness"] == 500.0
    # The TOML of an edited scenario loads back to the same scenario.
    e = flextraj.Scenario.from_toml(c.to_toml())
    assert e.to_dict() == c.to_dict()


def test_pickle_and_copy_round_trip():
    c = flextraj.Scenario.load(SCENARIOS / "case2_free_speed.toml").with_field(
        "base.mount.xyz[0]", 0.5
    )
    for d in (pickle.loads(pickle.dumps(c)), copy.deepcopy(c)):
        assert d.to_dict() == c.to_dict()
        assert d.origin == c.origin


@pytest.mark.parametrize(
    "path, value, expected",
    [
        ("payload.body.cylinder.mas", 1.0, "scenario field 'payload.body.cylinder.mas': 'payload.body.cylinder' has no 'mas' (it has: mass, radius, length)"),
        ("path.waypoints[7]", 1.0, "index 7 out of range: 'path.waypoints' has 2 entries"),
        ("drives.motor_inertia[2]", 1.0, "single number for every joint"),
        ("base.mode", "floating", "base.mode"),
    ],
)
def test_bad_field(path, value, expected):
    c = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    before = c.to_dict()
    with pytest.raises(flextraj.FlextrajError, match=None) as e:
        c.set(path, value)
    assert expected in str(e.value)
    assert c.to_dict() == before, "a failed set leaves the scenario unchanged"


@pytest.mark.parametrize(
    "path, value",
    [
        ("drives.stiffness[2]", -843.0),
        ("limits.margin", 120.0),
        ("drives.gear_ratio", [20.0, 20.0]),
        ("limits.motor_torque[4]", 0.0),
    ],
)
def test_bad_value_has_the_cli_message(cli, tmp_path, path, value):
    c = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    with pytest.raises(flextraj.FlextrajError) as e:
        c.set(path, value)
    # The same edit, written as a file: the CLI and Scenario.load say the same.
    bad_file = tmp_path / "bad.toml"
    bad_file.write_text(_edit_toml(c, path, value))
    cli_msg = cli_error(cli("plan", bad_file, "--out", tmp_path / "out", check=False))
    assert str(e.value) == cli_msg
    with pytest.raises(flextraj.FlextrajError) as e2:
        flextraj.Scenario.load(bad_file)
    assert str(e2.value) == cli_msg


def _edit_toml(scenario, path, value):
    """TOML text of `scenario` with `path` set to `value` without any check (through dicts)."""
    import json
    import re

    d = scenario.to_dict()
    keys = re.findall(r"[A-Za-z_0-9]+|\[-?\d+\]", path)
    at = d
    for k in keys[:-1]:
        at = at[int(k[1:-1])] if k.startswith("[") else at[k]
    last = keys[-1]
    if last.startswith("["):
        at[int(last[1:-1])] = value
    else:
        at[last] = value
    return _to_toml(d)


def _to_toml(d, prefix=""):
    """A small TOML writer for scenario dicts (tables of scalars, lists and inline tables)."""
    import json

    def val(v):
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {val(x)}" for k, x in v.items()) + " }"
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        return repr(float(v)) if isinstance(v, float) else str(v)

    top = [f"{k} = {val(v)}" for k, v in d.items() if not isinstance(v, dict) and v is not None]
    out = "\n".join(top) + "\n"
    for k, v in d.items():
        if isinstance(v, dict):
            out += f"\n[{k}]\n"
            out += "\n".join(f"{kk} = {val(vv)}" for kk, vv in v.items() if vv is not None) + "\n"
    return out
