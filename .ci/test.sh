#!/usr/bin/env bash
# The README's test command: sets up what the tests need, then runs every check. Each stage
# prints its name and how long it took. Everything is built once, by one `cargo build
# --workspace --all-targets` (one feature resolution for every crate, so that `cargo test`
# and the tools after it rebuild nothing); the tools then run from target/release.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}/release"
began=$SECONDS
stage_start=$SECONDS
stage() {
    local now=$SECONDS
    [ -n "${stage_name:-}" ] && echo "   ($((now - stage_start)) s)"
    stage_name="$1"
    stage_start=$now
    echo "== $1"
}

stage "setup: the venv with fmpy, the toolchains, the Python package's wheel"
bash .ci/setup.sh

stage "format, lints and the API documentation (warning-free)"
cargo fmt --all --check
cargo clippy --workspace --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet
python3 .ci/imports.py >/dev/null
.venv/bin/mkdocs build --strict --quiet

stage "build: every crate, test and tool of the workspace"
cargo build --release --workspace --all-targets

stage "Rust tests (the header is generated and checked fresh by tests/header.rs)"
cargo test --release --workspace

stage "platforms: WormGear.fmu, Motor.fmu and Load.fmu for linux64 (glibc 2.17, cargo zigbuild) and win64 (rustc-web, mingw-w64), and Drivetrain.ssp"
PATH="$PWD/.venv/bin:$PATH" "$target/fmu-pack" --all-platforms --drivetrain

stage "fault-injection build (a panic forced inside each boundary, for tests/python/test_state_table.py)"
bash .ci/fault-build.sh

stage "Python tests: fmpy, C and C++ (the state table, the ports, the drivetrain SSP), every platform's binary (win64 under Wine), the wormgear package's wheel (against the CLI, bit for bit) and regime maps on a 2-process Dask cluster"
.venv/bin/python -m pytest -q tests/python

stage "the drivetrain example's documented runs (the SSP in Co-Simulation, the three FMUs in Model Exchange)"
.venv/bin/python examples/drivetrain/drivetrain.py --out out/drivetrain
.venv/bin/python examples/drivetrain/drivetrain_me.py --out out/drivetrain

stage "the Python example's documented run (the wheel was installed by .ci/setup.sh)"
.venv/bin/python examples/python/regime_map.py --out out/python-map

stage "the committed reproduction matches its script (docs/reproduce.py --check: the headline sweeps)"
python3 docs/reproduce.py --check

stage "fuzz: random FMI call sequences, fixed seed (fuzz/)"
"$target/fmi-fuzz" --seed 1 --sequences 3000
"$target/fmi-fuzz" --interface me --seed 1 --sequences 3000
"$target/fmi-fuzz" --api 3 --seed 1 --sequences 3000
"$target/fmi-fuzz" --api 3 --interface me --seed 1 --sequences 3000

stage "valgrind memcheck: C/C++ examples, bad calls, a fuzz seed"
bash tests/valgrind.sh

stage "done"
echo "all checks passed in $((SECONDS - began)) s"
