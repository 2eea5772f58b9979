#!/usr/bin/env bash
# Regenerates the figures and tables of docs/reproduction.md (about 2 minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin wormgear --example sensitivity
W=target/release/wormgear
OUT=target/reproduction
for xi in 0.08 1.0 1.2 0.04; do
    "$W" bifurcation --omega 0.1:2.5:1000 --xi-p "$xi" --both-directions --out "$OUT/xi_$xi" > "$OUT.xi_$xi.log"
    cp "$OUT/xi_$xi/bifurcation.png" "docs/img/bifurcation_xi_$xi.png"
    cp "$OUT/xi_$xi/bifurcations.txt" "docs/img/bifurcations_xi_$xi.txt"
done
"$W" damping-study --points 400 --out "$OUT/damping" > "$OUT.damping.log"
cp "$OUT/damping/damping_study.png" docs/img/damping_study.png
cp "$OUT/damping/damping_summary.txt" docs/img/damping_summary.txt
target/release/examples/sensitivity 240 > docs/img/sensitivity.txt
"$W" simulate --omega 1.2 --out "$OUT/sim" > /dev/null
cp "$OUT/sim/poincare.png" docs/img/poincare_1.2.png
cp "$OUT/sim/time.png" docs/img/time_1.2.png
