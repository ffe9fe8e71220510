#!/usr/bin/env bash
# Every test of flextraj: the Rust workspace (cargo test), then the Python package built in a
# fresh virtual environment and tested with pytest (python/ci.sh). Needs a Rust toolchain and
# Python 3 with venv and pip; the Python part installs its pinned test tools from PyPI.
#
# Long versions: FLEXTRAJ_STRESS_CASES=1000000 and FLEXTRAJ_FUZZ_CASES=3000 raise the seeded
# stress and fuzz counts (README).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release --workspace
bash python/ci.sh
