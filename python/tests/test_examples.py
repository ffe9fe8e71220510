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
    # The README: 11.327 s (59.4 %), 13.027 s (53.3 %), 14.943 s (46.4 %).
    for row, (tf, gain) in zip(rows, [("11.327", "59.4"), ("13.027", "53.3"), ("14.943", "46.4")]):
        assert f" | {tf} s | {gain} % | " in row, row
    assert fig.exists() or "no figure" in p.stdout
