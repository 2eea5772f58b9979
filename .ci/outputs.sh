#!/usr/bin/env bash
# Writes a fixed set of outputs into DIR, for comparing two builds byte for byte (`cmp -r`
# through `diff -r`): a refactoring must leave every one unchanged. Run it on each build and
# compare: `bash .ci/outputs.sh /tmp/a && (checkout other) bash .ci/outputs.sh /tmp/b &&
# diff -r /tmp/a /tmp/b`. It builds the CLI and the FMUs (fmu-pack --drivetrain) first, and
# needs .venv (fmpy) for the serialized FMU states. run.toml's lines that differ between any
# two runs (seconds taken, command line, commit, executor threads) are dropped.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(realpath -m "${1:?usage: .ci/outputs.sh DIR}")
rm -rf "$out" && mkdir -p "$out"
# (-p wormgear-cli since the workspace split; the root package's binary before it)
cargo build --release -q -p wormgear-cli 2>/dev/null || cargo build --release -q --bin wormgear
cargo run --release -q -p fmu-pack -- --drivetrain --run --results "$out/fmu" >/dev/null
rm -rf "$out/fmu/binary"   # the unpacked library itself differs with every code change
wg=target/release/wormgear
run() { "$wg" "$@" >/dev/null 2>&1 || [ $? -eq 3 ]; }
run simulate --omega 1.2 --transient 50 --periods 20 --out "$out/simulate"
run simulate --preset seed --omega 1.45 --transient 50 --periods 20 --section-only --out "$out/simulate-section"
run bifurcation --omega 0.1:2.5:60 --both-directions --out "$out/bifurcation"
run bifurcation --preset seed --omega 0.5:1.8:60 --both-directions --out "$out/bifurcation-seed"
run bifurcation --sweep backlash=5e-5:2e-4:12 --omega 1.2 --both-directions --out "$out/parameter-sweep"
run damping-study --points 30 --omega 0.5:1.5 --out "$out/damping"
run map --omega 0.8:1.6:12 --param mesh_damping_ratio=0.05:0.1:4 --out "$out/map"
"$wg" params --toml > "$out/params.toml"
for f in "$out"/*/run.toml "$out"/*/map.toml; do
    [ -f "$f" ] && sed -i -E '/^(seconds|command|commit|executor) = /d' "$f"
done
cp modelDescription.xml "$out/WormGear.modelDescription.xml"
for fmu in Motor Load; do unzip -p "examples/drivetrain/$fmu.fmu" modelDescription.xml > "$out/$fmu.modelDescription.xml"; done
# Serialized FMU states after 200 steps of each FMU's default set-up, through fmpy.
.venv/bin/python - "$out" <<'PY'
import sys, pathlib
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
out = pathlib.Path(sys.argv[1])
for fmu in ["WormGear.fmu", "examples/drivetrain/Motor.fmu", "examples/drivetrain/Load.fmu"]:
    md = read_model_description(fmu)
    d = extract(fmu)
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode(); s.exitInitializationMode()
    h = 1e-5 if "WormGear" in fmu else 1e-3
    for k in range(200):
        s.doStep(k * h, h)
    state = s.getFMUState()
    (out / (md.coSimulation.modelIdentifier + ".state")).write_bytes(bytes(s.serializeFMUState(state)))
    s.freeFMUState(state); s.terminate(); s.freeInstance()
PY
echo "outputs in $out"
