"""Hostile input through the Python API: every bad value is a FlextrajError that names the
keyword or the scenario field, with a bounded message; never an OverflowError, a TypeError from
the bindings, a null reaching the scenario, or a crash.

The seeded fuzz test draws `FLEXTRAJ_FUZZ_CASES` cases (default 48):
`FLEXTRAJ_FUZZ_CASES=3000 python -m pytest python/tests/test_hostile.py`.
"""

import math
import os
import random

import pytest

import flextraj

# flextraj::limits::MAX_MESSAGE_CHARS, plus the "… (N more characters) …" joint.
MAX_MESSAGE = 2_100


def error_of(f, *args, **kwargs):
    with pytest.raises(flextraj.FlextrajError) as e:
        f(*args, **kwargs)
    message = str(e.value)
    assert len(message) <= MAX_MESSAGE, len(message)
    return message


def test_nan_and_infinity_are_named_not_null():
    s = flextraj.Scenario.builtin()
    m = error_of(s.set, "payload.body.cylinder.mass", float("nan"))
    assert "NaN is not a finite number" in m and "payload.body.cylinder.mass" in m, m
    assert "null" not in m, m
    m = error_of(s.set, "path.waypoints", [[0.0] * 7, [0.1] * 6 + [math.inf]])
    assert "path.waypoints[1][6]" in m and "inf is not a finite number" in m, m
    # the scenario is left unchanged
    assert s["payload.body.cylinder.mass"] == 2200.0


def test_huge_values_are_not_echoed():
    s = flextraj.Scenario.builtin()
    m = error_of(s.set, "path.waypoints", [[0.0] * 7] * 100_000)
    assert "path.waypoints" in m and "MAX_WAYPOINTS" in m, m
    m = error_of(s.set, "base.mode", "x" * 3_000_000)
    assert "base.mode" in m and "more characters" in m, m


@pytest.mark.parametrize("bad", [-1, 10**30, 2.5, "60", True])
def test_whole_number_keywords_are_named(bad):
    s = flextraj.Scenario.builtin()
    m = error_of(flextraj.optimize, s, time_law="free", intervals=bad)
    assert m.startswith("intervals = "), m
    m = error_of(flextraj.optimize, s, starts=bad)
    assert m.startswith("starts = "), m
    m = error_of(flextraj.multisine, periods=bad)
    assert m.startswith("periods = "), m


def test_a_setting_without_effect_is_an_error():
    s = flextraj.Scenario.builtin()
    m = error_of(flextraj.optimize, s, intervals=60)
    assert "intervals = 60" in m and "free" in m, m


HOSTILE = [
    float("nan"),
    float("inf"),
    -float("inf"),
    -1,
    0,
    1e308,
    -1e308,
    1e-300,
    10**40,
    -(10**40),
    "x",
    "",
    [],
    [1.0],
    [1.0] * 8,
    {"a": 1},
    None,
    True,
]

FIELDS = [
    "payload.body.cylinder.mass",
    "base.body.cylinder.radius",
    "base.initial_twist",
    "base.mount.xyz",
    "robot.gravity",
    "drives.stiffness",
    "drives.gear_ratio",
    "path.waypoints",
    "path.waypoints[-1][2]",
    "profile.eta",
    "control.rate",
    "limits.margin",
    "limits.motor_torque",
    "base.mode",
]


def cases():
    return int(os.environ.get("FLEXTRAJ_FUZZ_CASES", "48"))


def test_seeded_fuzz_of_scenario_fields():
    rng = random.Random(24)
    for _ in range(cases()):
        s = flextraj.Scenario.builtin()
        field = rng.choice(FIELDS)
        value = rng.choice(HOSTILE)
        try:
            s.set(field, value)
        except flextraj.FlextrajError as e:
            m = str(e)
            assert len(m) <= MAX_MESSAGE, (field, value, len(m))
            assert field.split("[")[0] in m or "scenario" in m, (field, value, m)
            # NaN never reaches the scenario as null (None may: it clears an optional field)
            assert value is None or "null" not in m, (field, value, m)
            continue
        # accepted: the scenario still plans or refuses with a named error
        try:
            flextraj.plan(s)
        except flextraj.FlextrajError as e:
            assert len(str(e)) <= MAX_MESSAGE


FLOATS = [float("nan"), float("inf"), -float("inf"), -1.0, 0.0, 1e-300, 1e308, -1e308, 1e-12, 3.0]
ETAS = [
    [0.04, 0.05, 0.02, 0.3],
    [float("nan"), 0.05, 0.02, 0.3],
    [0.04, 0.05, 0.02],
    [0.04, 0.05, 0.02, 0.3, 1.0],
    [0.0, 0.05, 0.02, 0.3],
    [-0.04, 0.05, 0.02, 0.3],
    [1e308, 1e308, 1e308, 1e308],
    [1e-300, 0.05, 0.02, 0.3],
    [],
]
NAMES = ["", "x", "free", "fixed", "controlled", "recursive", "optimal", "free-form", "\x00", "x" * 5000]


def keyword_cases(rng):
    """(function, args, kwargs) drawn from the calls that return in well under a second."""
    pick = rng.choice
    which = rng.randrange(4)
    if which == 0:
        return flextraj.profile, (pick(ETAS),), {"distance": pick(FLOATS), "kind": pick(NAMES)}
    if which == 1:
        kwargs = {}
        for key, values in [("eta", ETAS), ("base", NAMES), ("rate", FLOATS), ("kind", NAMES)]:
            if rng.random() < 0.5:
                kwargs[key] = pick(values)
        return flextraj.plan, (flextraj.Scenario.builtin(),), kwargs
    if which == 2:
        n = pick([0, 6, 7, 8])
        kwargs = {key: [pick(FLOATS) for _ in range(n)] for key in ["q", "qd", "tau"] if rng.random() < 0.5}
        return flextraj.inspect, (flextraj.Scenario.builtin(),), kwargs
    return flextraj.multisine, (), {"f0": pick(FLOATS), "band": (pick(FLOATS), pick(FLOATS)), "peak": pick(FLOATS)}


def test_seeded_fuzz_of_keyword_values():
    rng = random.Random(31)
    failures = 0
    for _ in range(cases()):
        f, args, kwargs = keyword_cases(rng)
        try:
            f(*args, **kwargs)
        except flextraj.FlextrajError as e:
            failures += 1
            m = str(e)
            assert m.strip() and len(m) <= MAX_MESSAGE, (f.__name__, kwargs, len(m))
            assert "null" not in m, (f.__name__, kwargs, m)
    assert failures > 0, "no hostile keyword was refused"


NEW_FIELDS = [
    ("geometry.clearance", FLOATS + ["x", [], None]),
    ("geometry.tolerance", FLOATS + ["x", [1.0], None]),
    ("geometry.check", [True, False, 1.0, "yes", None]),
    (
        "geometry.keep_out",
        [
            [{"name": "zone", "shape": {"sphere": {"radius": 0.3}}, "pose": {"xyz": [0.0, 3.5, 2.5]}}],
            [{"name": "zone", "shape": {"sphere": {"radius": float("nan")}}}],
            [{"name": "zone", "shape": {"sphere": {"radius": 50.0}}}],
            [{"name": "base", "shape": {"box": {"size": [1.0, 1.0, 1.0]}}}],
            [{"name": "zone", "shape": {"box": {"size": [1.0, -1.0]}}}],
            [{"name": "zone", "shape": {"mesh": {"file": "no-such-file.stl"}}}],
            [{"name": "zone"}],
            [1.0],
            "x",
        ],
    ),
    ("geometry.exclude", [[["base", "payload"]], [["base", "nobody"]], [["base"]], [[1.0, 2.0]], "x"]),
    (
        "geometry.pairs",
        [
            [{"bodies": ["payload", "base"], "clearance": 0.3}],
            [{"bodies": ["payload", "nobody"], "check": True}],
            [{"bodies": ["arm", "payload"], "clearance": float("inf")}],
            [{"bodies": ["arm"]}],
            [{"clearance": 0.1}],
        ],
    ),
    ("path.bspline", [{"degree": 5, "knots": [0.0, 1.0], "control_points": []}, {"degree": 10**6}, "x", 1.0]),
]


def test_seeded_fuzz_of_new_scenario_fields():
    rng = random.Random(37)
    for _ in range(cases()):
        s = flextraj.Scenario.builtin()
        field, values = rng.choice(NEW_FIELDS)
        value = rng.choice(values)
        try:
            s.set(field, value)
        except flextraj.FlextrajError as e:
            m = str(e)
            assert len(m) <= MAX_MESSAGE, (field, value, len(m))
            assert field.split(".")[0] in m or "scenario" in m, (field, value, m)
            continue
        try:
            flextraj.plan(s, rate=25.0)
        except flextraj.FlextrajError as e:
            assert str(e).strip() and len(str(e)) <= MAX_MESSAGE
