#!/usr/bin/env bash
# Times flextraj's rigid-body algorithms against Pinocchio's C++ on the case-study arm, side by
# side in one run: CRBA (fixed base), the floating-base mass matrix, RNEA and ABA.
#
#   bash scripts/compare-pinocchio.sh
#
# Pinocchio is found through PINOCCHIO_PREFIX (a prefix holding include/pinocchio and lib/), or
# PINOCCHIO_VENV (a Python virtual environment with the PyPI wheels `pin` and `cmeel-eigen`:
#   python3 -m venv /some/venv && /some/venv/bin/pip install pin cmeel-eigen),
# or a system install under /usr or /opt/openrobots. Without it the script says so and exits
# with status 3; nothing else in the project needs Pinocchio.
set -euo pipefail
cd "$(dirname "$0")/.."

find_prefix() {
    if [[ -n "${PINOCCHIO_PREFIX:-}" ]]; then
        echo "$PINOCCHIO_PREFIX"
        return
    fi
    if [[ -n "${PINOCCHIO_VENV:-}" ]]; then
        for p in "$PINOCCHIO_VENV"/lib/python3*/site-packages/cmeel.prefix; do
            [[ -d "$p/include/pinocchio" ]] && { echo "$p"; return; }
        done
    fi
    for p in /opt/openrobots /usr/local /usr; do
        [[ -d "$p/include/pinocchio" ]] && { echo "$p"; return; }
    done
}

prefix="$(find_prefix || true)"
if [[ -z "$prefix" || ! -d "$prefix/include/pinocchio" ]]; then
    echo "Pinocchio not found: set PINOCCHIO_PREFIX, or PINOCCHIO_VENV to a virtual environment"
    echo "with 'pip install pin cmeel-eigen' (see the top of this script). No comparison run."
    exit 3
fi
eigen=""
for p in "$prefix/include/eigen3" /usr/include/eigen3 /usr/local/include/eigen3; do
    [[ -d "$p/Eigen" ]] && { eigen="$p"; break; }
done
if [[ -z "$eigen" ]]; then
    echo "Eigen headers not found next to Pinocchio ($prefix) or in /usr/include/eigen3:"
    echo "pip install cmeel-eigen into the same environment. No comparison run."
    exit 3
fi

out=target/pinocchio-compare
mkdir -p "$out"
src=benches/pinocchio/compare.cpp
if [[ ! -x "$out/compare" || "$src" -nt "$out/compare" ]]; then
    echo "building $src against $prefix (a few minutes) ..." >&2
    # The Boost limits Pinocchio's joint variant needs (its CMake config sets the same).
    g++ -O3 -DNDEBUG -std=c++17 \
        -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
        -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
        -I"$prefix/include" -I"$eigen" "$src" -o "$out/compare" \
        -L"$prefix/lib" -lpinocchio_default -Wl,-rpath,"$prefix/lib"
fi

model="$out/model.txt"
rust="$(cargo run --release -q -p flextraj-dynamics --example pinocchio_compare -- "$model")"
pin="$("$out/compare" "$model")"

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)," \
    "load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "thread CPU time per call, least of 15 rounds of 20,000 calls (Pinocchio: the faster of"
echo "its LOCAL and WORLD conventions for CRBA and ABA)"
printf '%-16s %14s %14s %10s\n' algorithm "flextraj (ns)" "Pinocchio (ns)" "speed-up"
while read -r name ns; do
    p="$(awk -v n="$name" '$1 == n { print $2 }' <<<"$pin")"
    printf '%-16s %14.1f %14.1f %9.2fx\n' "$name" "$ns" "$p" "$(awk -v a="$p" -v b="$ns" 'BEGIN { print a / b }')"
done <<<"$rust"
