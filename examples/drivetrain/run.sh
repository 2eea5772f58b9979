#!/usr/bin/env bash
# The drivetrain example in one command (docs/drivetrain.md): packs
# WormGear.fmu, Motor.fmu, Load.fmu and Drivetrain.ssp, runs the SSP with fmpy's simulate_ssp
# (Co-Simulation), then the three FMUs in Model Exchange as one system with fmpy's CVode
# (drivetrain_me.py), and prints where each CSV and plot are. Arguments go to both scripts
# (--out DIR, --stop T).
set -euo pipefail
cd "$(dirname "$0")/../.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, numpy, matplotlib" 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt
fi
cargo run --release -q -p fmu-pack -- --drivetrain >/dev/null
.venv/bin/python examples/drivetrain/drivetrain.py "$@"
.venv/bin/python examples/drivetrain/drivetrain_me.py "$@"
