"""compare equals `flextraj compare`: the four rows of section 6.1, and their ordering."""

import json

import pytest

import flextraj
from conftest import SCENARIOS


def test_equals_the_cli(cli, tmp_path):
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    sc.set("profile.eta", [0.17, 0.04, 0.03, 290.0])  # near case 1's optimum: 11.5 s
    path = tmp_path / "fast.toml"
    path.write_text(sc.to_toml())
    cli("compare", path, "--settle", "1", "--out", tmp_path / "cmp")
    ref = json.loads((tmp_path / "cmp" / "compare.json").read_text())
    got = flextraj.compare(flextraj.Scenario.load(path), settle=1.0)
    assert {k: got[k] for k in ("scenario", "eta", "rate")} == {k: ref[k] for k in ("scenario", "eta", "rate")}
    # compare.json's numbers went through summary.json and serde_json's float parser, which
    # may round the last bit differently: equal to 1e-14 (the CLI prints 3 digits).
    assert len(got["rows"]) == len(ref["rows"]) == 4
    for g, r in zip(got["rows"], ref["rows"]):
        assert set(g) == set(r)
        for k, v in r.items():
            assert g[k] == (pytest.approx(v, rel=1e-14) if isinstance(v, float) else v), k
    rows = {r["folder"]: r for r in got["rows"]}
    # The paper's pattern: the feedforward that knows the base tracks (to the 400 Hz hold of a
    # law with sub-millisecond snap phases), the others do not, by four orders of magnitude.
    assert rows["fixed-feedforward"]["max_error_during"] < 1e-4 < 1e-2 < rows["fixed-naive"]["max_error_during"]
    assert rows["free-feedforward"]["max_error_during"] < 1e-4 < 1e-2 < rows["free-fixed-base"]["max_error_during"]
    assert all(r["status"] == "completed" for r in got["rows"])
