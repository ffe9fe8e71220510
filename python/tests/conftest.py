"""Shared fixtures: the repository's scenarios and the `flextraj` command line to compare with.

The CLI is found at $FLEXTRAJ_CLI, else at target/release/flextraj of the repository. Tests that
compare with it are skipped when it is missing, unless FLEXTRAJ_REQUIRE_CLI=1 (as python/ci.sh
sets), where a missing CLI fails them.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


def _cli_path():
    env = os.environ.get("FLEXTRAJ_CLI")
    if env:
        return Path(env)
    return ROOT / "target" / "release" / "flextraj"


@pytest.fixture(scope="session")
def cli():
    """Runs the flextraj CLI: cli(*args) -> CompletedProcess (text, not checked)."""
    path = _cli_path()
    if not path.exists():
        if os.environ.get("FLEXTRAJ_REQUIRE_CLI") == "1":
            pytest.fail(f"flextraj CLI not found at {path} (build it: cargo build --release)")
        pytest.skip(f"flextraj CLI not found at {path}")

    def run(*args, check=True):
        p = subprocess.run(
            [str(path), *map(str, args)], capture_output=True, text=True, cwd=ROOT
        )
        if check and p.returncode != 0:
            raise AssertionError(f"flextraj {' '.join(map(str, args))} failed:\n{p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    def run(*args):
        return json.loads(cli(*args).stdout)

    return run


def cli_error(completed):
    """The message of a failed CLI run (its 'error: ' line)."""
    assert completed.returncode == 1, completed
    lines = [l for l in completed.stderr.splitlines() if l.startswith("error: ")]
    assert lines, completed.stderr
    return lines[-1][len("error: "):]
