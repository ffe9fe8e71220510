"""The example scripts run and reproduce the README's optimised-cases table (T_f, gain)."""

import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_optimised_cases_reproduces_the_readme_table(tmp_path):
    fig = tmp_path / "case1.png"
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / "optimised_cases.py"), str(fig)],
        capture_output=True, text=True, check=True,
    )
    rows = [l for l in p.stdout.splitlines() if l.startswith("| 1:") or l.startswith("| 2:") or l.startswith("| 3:")]
    assert len(rows) == 3, p.stdout
    # The README's table of the optimised cases: the same T_f and gain, row by row.
    readme = (EXAMPLES.parents[1] / "README.md").read_text(encoding="utf-8")
    table = [l for l in readme.splitlines() if l.startswith("| 1: free base, τ_m ≤")]
    assert len(table) == 1, "the README's optimised-cases table"
    start = readme.splitlines().index(table[0])
    expected = [l.split(" | ")[1:3] for l in readme.splitlines()[start:start + 3]]
    assert len(expected) == 3 and all(len(e) == 2 for e in expected), expected
    for row, (tf, gain) in zip(rows, expected):
        assert f" | {tf} | {gain} | " in row, (row, tf, gain)
    assert fig.exists() or "no figure" in p.stdout
