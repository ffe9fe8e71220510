#!/usr/bin/env bash
# Builds the flextraj Python package in a fresh virtual environment and runs its tests.
#
# Needs: a Rust toolchain (cargo) and Python >= 3.9 with venv and pip (python3, or $PYTHON).
# Run from anywhere:  bash python/ci.sh
# Exits non-zero if the build fails or any test fails, and also if pytest collects no test.
#
# The venv is made under $FLEXTRAJ_VENV (default: target/python-ci-venv of the repository) and
# removed first, so every run starts clean. The Rust build shares the repository's target/
# folder with `cargo build --release`, so compiled dependencies are reused.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
python="${PYTHON:-python3}"
venv="${FLEXTRAJ_VENV:-$root/target/python-ci-venv}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"

# Pinned test tool chain (PyPI).
pins=(
  "maturin==1.16.0"
  "numpy==2.4.6"
  "pytest==9.2.0"
  "dask==2026.11.0"
  "distributed==2026.11.0"
  "mcap==1.6.0"
  "mcap-ros2-support==0.6.0"
)

started=$(date +%s)
echo "python/ci.sh: $("$python" --version 2>&1), $(cargo --version)"

# The CLI the tests compare with.
(cd "$root" && cargo build --release --locked --bin flextraj)
export FLEXTRAJ_CLI="$CARGO_TARGET_DIR/release/flextraj"
export FLEXTRAJ_REQUIRE_CLI=1

rm -rf "$venv"
"$python" -m venv "$venv"
# shellcheck disable=SC1091
source "$venv/bin/activate"
python -m pip install --quiet --disable-pip-version-check "${pins[@]}"

# Build the wheel with cargo through maturin, then install it as a user would.
rm -rf "$CARGO_TARGET_DIR/python-wheels"
(cd "$here" && maturin build --release --locked --out "$CARGO_TARGET_DIR/python-wheels")
python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps \
  "$CARGO_TARGET_DIR"/python-wheels/flextraj-*.whl

# Run the tests from a folder without the sources, so the installed package is the one tested.
cd "$here/tests"
set +e
python -m pytest -q -p no:cacheprovider .
status=$?
set -e
if [ "$status" -eq 5 ]; then
  echo "python/ci.sh: pytest collected no test" >&2
  status=1
fi
echo "python/ci.sh: pytest exit $status, $(( $(date +%s) - started )) s"
exit "$status"
