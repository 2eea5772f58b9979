#!/usr/bin/env bash
# The drivetrain example in one command (README, "Using it in a drivetrain"): packs
# WormGear.fmu, Motor.fmu, Load.fmu and Drivetrain.ssp, then runs the SSP with fmpy's
# simulate_ssp and prints where its CSV and plot are.
set -euo pipefail
cd "$(dirname "$0")/../.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, numpy, matplotlib" 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt
fi
cargo run --release -q -p fmu-pack -- --drivetrain >/dev/null
.venv/bin/python examples/drivetrain/drivetrain.py "$@"
