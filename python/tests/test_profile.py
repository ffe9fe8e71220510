"""The time law: T_f, phases and samples equal the CLI's; λ's derivatives are consistent."""

import numpy as np
import pytest

import flextraj

ETA0 = [0.04, 0.05, 0.02, 0.3]


@pytest.mark.parametrize("kind, distance", [("recursive", 1.0), ("optimal", 0.1)])
def test_equals_the_cli(cli, cli_json, tmp_path, kind, distance):
    p = flextraj.profile(ETA0, distance, kind)
    d = ["--distance", str(distance)]
    out = cli_json("profile", "--eta", "0.04,0.05,0.02,0.3", "--kind", kind, *d, "--json")
    assert p.duration == out["T_f"]
    assert p.summary() == out
    assert p.phases.shape == (len(out["phases"]), 3)
    assert p.phases[:, 1].tolist() == [ph["duration"] for ph in out["phases"]]
    csv = tmp_path / "p.csv"
    cli("profile", "--eta", "0.04,0.05,0.02,0.3", "--kind", kind, *d, "--rate", "50", "--out", csv)
    ref = np.loadtxt(csv, delimiter=",", skiprows=1)
    s = p.sample(50.0)
    assert s.shape == ref.shape
    np.testing.assert_allclose(s, ref, rtol=0, atol=1e-12)


def test_case_study_duration_and_shape():
    p = flextraj.profile(ETA0)
    assert abs(p.duration - 27.895879356523) < 1e-9  # README: T_f(η0) = 27.895879356523 s
    assert p.kind == "recursive" and p.eta == tuple(ETA0)
    t = np.linspace(0.0, p.duration, 2001)
    x = p.eval(t)
    assert x.shape == (2001, 5)
    assert x[0, 0] == 0.0 and abs(x[-1, 0] - 1.0) < 1e-12
    # Within the limits, and rest to rest.
    for k, lim in enumerate(ETA0):
        assert np.max(np.abs(x[:, k + 1])) <= lim * (1 + 1e-12)
    assert np.allclose(x[[0, -1], 1:4], 0.0, atol=1e-12)
    # Each derivative is the time derivative of the one before (central differences).
    h = 1e-5
    tm = np.linspace(0.5, p.duration - 0.5, 97)
    fd = (p.eval(tm + h) - p.eval(tm - h)) / (2 * h)
    np.testing.assert_allclose(fd[:, :3], p.eval(tm)[:, 1:4], atol=1e-7)
    # A scalar time gives one row.
    assert p.eval(1.0).shape == (1, 5)


def test_errors():
    with pytest.raises(flextraj.FlextrajError, match="2 value"):
        flextraj.profile([0.1, 0.2])
    with pytest.raises(flextraj.FlextrajError, match="kind 'fast'"):
        flextraj.profile(ETA0, kind="fast")
    with pytest.raises(flextraj.FlextrajError) as e:
        flextraj.profile([0.04, -0.05, 0.02, 0.3])
    assert "-0.05" in str(e.value)
    with pytest.raises(flextraj.FlextrajError, match="rate"):
        flextraj.profile(ETA0).sample(0.0)
    # The minimum-time profile does not exist where v would act: the CLI's message.
    with pytest.raises(flextraj.FlextrajError, match="no finite structure"):
        flextraj.profile(ETA0, 1.0, "optimal")


def test_eta_count_error_is_the_cli_message(cli):
    from conftest import cli_error

    with pytest.raises(flextraj.FlextrajError) as e:
        flextraj.profile([0.1, 0.2, 0.3])
    msg = cli_error(cli("profile", "--eta", "0.1,0.2,0.3", check=False))
    assert str(e.value) == msg
    assert "eta (3 values given): expected 4 values V,A,J,S" in msg
