"""inspect: the rigid-body dynamics equal the CLI's output."""

import numpy as np
import pytest

import flextraj
from conftest import SCENARIOS, cli_error

Q = [0.1, -0.5, 0.2, 1.1, -0.3, 0.7, 0.4]
QD = [0.01, -0.02, 0.03, 0.0, 0.05, -0.01, 0.02]


def test_equals_the_cli(cli_json):
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    py = flextraj.inspect(sc, q=Q, qd=QD, qdd=np.array(QD) * 2, tau=[1.0] * 7,
                          base_twist=[0, 0, 0.001, 0, 0, 0])
    ref = cli_json(
        "inspect", SCENARIOS / "case1_free.toml",
        "--q=" + ",".join(map(str, Q)), "--qd=" + ",".join(map(str, QD)),
        "--qdd=" + ",".join(str(2 * v) for v in QD), "--tau=" + ",".join(["1.0"] * 7),
        "--base-twist=0,0,0.001,0,0,0",
    )
    assert set(py) == set(ref)
    for k, v in ref.items():
        if k not in ("scenario", "joints", "warnings"):
            np.testing.assert_array_equal(py[k], np.asarray(v, dtype=float), err_msg=k)
        else:
            assert py[k] == v
    m = py["mass_matrix"]
    assert m.shape == (7, 7)
    np.testing.assert_allclose(m, m.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(m) > 0)


@pytest.mark.parametrize(
    "kwargs, args, message",
    [
        ({"q": [0.0, 1.0]}, ["--q=0,1"], "q: 2 values given, expected 7"),
        ({"base_twist": [0.0] * 3}, ["--base-twist=0,0,0"], "base_twist: 3 values given, expected 6"),
        ({"tau": [0, 0, 0, float("nan"), 0, 0, 0]}, ["--tau=0,0,0,NaN,0,0,0"],
         "tau: entry 3 is NaN, expected a finite number"),
    ],
)
def test_bad_inputs_have_the_library_message(cli, kwargs, args, message):
    """The checks of inputs are the library's (flextraj::inspect::input), for both faces."""
    sc = flextraj.Scenario.builtin()
    with pytest.raises(flextraj.FlextrajError) as e:
        flextraj.inspect(sc, **kwargs)
    assert str(e.value) == message
    assert cli_error(cli("inspect", *args, check=False)) == message
