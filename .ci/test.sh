#!/usr/bin/env bash
# The README's test command: sets up what the tests need, then runs every check. Each stage
# prints its name and how long it took; the architecture chapter of the book (docs/) lists
# the last fresh-clone run's.
#
# The machine has two cores, and much of the suite is single-threaded (a test waiting on a
# subprocess, valgrind, the fuzzer), so independent work runs side by side:
#  - apt and pip at once (both wait on the network: .ci/setup.sh);
#  - while the lints, the Rust tests and the fault-injection build run, the platforms'
#    builds and packing (fmu-pack --all-platforms --drivetrain) and the Python wheel run in
#    the background (their own target directories);
#  - pytest in two processes (pytest-xdist); the examples, the reproduction check and the
#    fuzzer two at a time; valgrind's runs two at a time (tests/valgrind.sh).
# Everything of the host is built once, by one `cargo build --workspace --all-targets` (one
# feature resolution for every crate, so that `cargo test` and the tools after it rebuild
# nothing); clippy and the documentation then check in the release profile, so that the
# dependencies they need are checked once for both. The tools run from target/release.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}/release"
logs="${CARGO_TARGET_DIR:-target}/ci"
mkdir -p "$logs"
began=$SECONDS
stage_start=$SECONDS
stage() {
    local now=$SECONDS
    [ -n "${stage_name:-}" ] && echo "   ($((now - stage_start)) s)"
    stage_name="$1"
    stage_start=$now
    echo "== $1"
}

# Runs the commands given as strings, at most two at a time; fails when any fails, after
# printing its output (each job's output goes to its log, printed when it ends).
pool() {
    local running=0 k=0 status=0
    local names=()
    for cmd in "$@"; do
        if [ "$running" -ge 2 ]; then
            wait -n || status=1
            running=$((running - 1))
        fi
        k=$((k + 1))
        (
            t0=$SECONDS
            if bash -c "$cmd" >"$logs/pool.$k.log" 2>&1; then
                echo "   [$((SECONDS - t0)) s] $cmd"
                tail -n 3 "$logs/pool.$k.log" | sed 's/^/     /'
            else
                echo "   FAILED after $((SECONDS - t0)) s: $cmd"
                cat "$logs/pool.$k.log"
                exit 1
            fi
        ) &
        running=$((running + 1))
    done
    while [ "$running" -gt 0 ]; do
        wait -n || status=1
        running=$((running - 1))
    done
    return "$status"
}

stage "setup: the venv with fmpy and the toolchains (apt and pip side by side)"
bash .ci/setup.sh

stage "build: every crate, test and tool of the workspace (the Python package is the wheel's)"
cargo build --release --workspace --exclude wormgear-python --all-targets

stage "in the background: the platforms (fmu-pack --all-platforms --drivetrain: linux64 on glibc 2.17, win64) and the Python wheel"
(
    t0=$SECONDS
    PATH="$PWD/.venv/bin:$PATH" "$target/fmu-pack" --all-platforms --drivetrain
    echo "platforms: $((SECONDS - t0)) s"
    t1=$SECONDS
    bash .ci/wheel.sh
    echo "wheel: $((SECONDS - t1)) s"
) >"$logs/background.log" 2>&1 &
background=$!

stage "format, lints, the API documentation (warning-free), the import graph and the book"
cargo fmt --all --check
cargo clippy --release --workspace --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --release --workspace --no-deps --quiet
python3 .ci/imports.py >/dev/null
.venv/bin/mkdocs build --strict --quiet

stage "Rust tests (the C header is generated and checked fresh by capi/tests/header.rs)"
cargo test --release --workspace --exclude wormgear-python

stage "fault-injection build (a panic forced inside each boundary, for tests/python/test_state_table.py)"
bash .ci/fault-build.sh

stage "waiting for the background: the platforms' FMUs and the wheel"
if ! wait "$background"; then
    cat "$logs/background.log"
    echo "the platforms' build or the wheel failed" >&2
    exit 1
fi
grep -E "^(platforms|wheel): " "$logs/background.log" | sed 's/^/   /'

stage "Python tests, two processes: fmpy, C and C++ (the state tables, the ports, the exports, the drivetrain SSP), every platform's binary (win64 under Wine), the wheel (against the CLI, bit for bit) and regime maps on a 2-process Dask cluster"
.venv/bin/python -m pytest -q -n 2 tests/python

stage "the examples' documented runs, the reproduction check and the fuzzer (random FMI call sequences, fixed seed), two at a time"
pool \
    "\"$target/fmi-fuzz\" --seed 1 --sequences 3000" \
    ".venv/bin/python examples/drivetrain/drivetrain.py --out out/drivetrain && .venv/bin/python examples/drivetrain/drivetrain_me.py --out out/drivetrain" \
    ".venv/bin/python examples/python/regime_map.py --out out/python-map" \
    "\"$target/fmi-fuzz\" --interface me --seed 1 --sequences 3000" \
    "\"$target/fmi-fuzz\" --api 3 --seed 1 --sequences 3000" \
    "\"$target/fmi-fuzz\" --api 3 --interface me --seed 1 --sequences 3000" \
    "python3 docs/reproduce.py --check"

stage "valgrind memcheck: C/C++ examples, bad calls, a fuzz seed of each API (two at a time)"
bash tests/valgrind.sh

stage "done"
echo "all checks passed in $((SECONDS - began)) s"
