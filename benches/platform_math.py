#!/usr/bin/env python3
"""What the one pure-Rust math library costs (issue 18): every transcendental function of the
model and the solver goes through src/trig.rs (the `libm` crate, and the table-driven mesh
phase), so that every platform's binary computes the same bits. This runs the same fixed-work
sweep with this tree and with --baseline (default 65c8596, the commit before, on the
platform's C math library), in the same run:

    .venv/bin/python benches/platform_math.py [--baseline REV] [--repeats 5]

1. Instructions (callgrind, repeatable whatever else the machine does): a 20-point fixed
   sweep, 300 + 100 periods per point, one thread.
2. Time: a 100-point fixed sweep, the minimum of --repeats runs of each, alternating.
Prints both and their ratios.
"""

import argparse
import os
import re
import subprocess
import time
from pathlib import Path

from worktree import build_cli

ROOT = Path(__file__).resolve().parents[1]


def build(rev):
    return build_cli(rev, "bench-platform-math")


def sweep(points):
    return ["bifurcation", "--omega", f"0.1:2.5:{points}", "--settling", "fixed", "--transient", "300",
            "--record", "100", "--lyapunov", "never"]


def instructions(exe, out):
    out.mkdir(parents=True, exist_ok=True)
    log = out / "callgrind.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={log}", str(exe), *sweep(20),
                    "--out", str(out / "cg")], check=True, capture_output=True, env={**os.environ, "RAYON_NUM_THREADS": "1"})
    total = subprocess.run(["callgrind_annotate", str(log)], capture_output=True, text=True).stdout
    return int(re.search(r"([\d,]+) \(100\.0%\)\s+PROGRAM TOTALS", total).group(1).replace(",", ""))


def seconds(exe, out):
    t0 = time.perf_counter()
    subprocess.run([str(exe), *sweep(100), "--out", str(out / "t")], check=True, capture_output=True,
                   env={**os.environ, "RAYON_NUM_THREADS": "1"})
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--baseline", default="65c8596")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "wormgear-cli"], cwd=ROOT, check=True)
    here = ROOT / "target" / "release" / "wormgear"
    base = build(args.baseline)
    out = ROOT / "target" / "bench-platform-math" / "out"
    runs = {"platform libm (baseline)": base, "one pure-Rust libm (now)": here}
    ins = {name: instructions(exe, out / str(k)) for k, (name, exe) in enumerate(runs.items())}
    best = {name: float("inf") for name in runs}
    for _ in range(args.repeats):
        for k, (name, exe) in enumerate(runs.items()):
            best[name] = min(best[name], seconds(exe, out / str(k)))
    print(f"{'':28} {'instructions (20 points)':>26} {'seconds (100 points, min of ' + str(args.repeats) + ')':>32}")
    for name in runs:
        print(f"{name:28} {ins[name]:>26,} {best[name]:>32.3f}")
    (b, n) = list(runs)
    print(f"{'now / baseline':28} {ins[n] / ins[b]:>26.4f} {best[n] / best[b]:>32.3f}")


if __name__ == "__main__":
    main()
