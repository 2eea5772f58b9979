#!/usr/bin/env bash
# The README's test command: sets up what the tests need, then runs every check.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh

echo "== format and lints"
cargo fmt --all --check
cargo clippy --workspace --all-targets -- -D warnings

echo "== Rust tests"
cargo test --release --workspace

echo "== fmu-pack (WormGear.fmu, and the drivetrain's Motor.fmu, Load.fmu, Drivetrain.ssp)"
cargo run --release -p fmu-pack -- --drivetrain

echo "== fault-injection build (a panic forced inside each boundary, for tests/python/test_state_table.py)"
bash .ci/fault-build.sh

echo "== Python tests: fmpy, C and C++ (the function x state table, the ports, the drivetrain SSP),"
echo "   the wormgear package (against the CLI, bit for bit) and regime maps on a 2-process Dask cluster"
.venv/bin/python -m pytest -q tests/python

echo "== the drivetrain example's documented run"
.venv/bin/python examples/drivetrain/drivetrain.py --out out/drivetrain

echo "== the Python example's documented run (pip install ./python was done by .ci/setup.sh)"
.venv/bin/python examples/python/regime_map.py --out out/python-map

echo "== fuzz: random FMI call sequences, fixed seed (fuzz/)"
cargo run --release -q -p wormgear-fuzz -- --seed 1 --sequences 3000

echo "== valgrind memcheck: C/C++ examples, bad calls, a fuzz seed"
bash tests/valgrind.sh
