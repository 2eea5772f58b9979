#!/usr/bin/env python3
"""Continuation benchmark (issue #19): the seed preset's period-1 branch and the first
period-2 branch continued over omega in [0.1, 2.5], every special point refined, against the
brute-force 1000-point two-way sweep over the same interval, in the same run.

    .venv/bin/python benches/continuation.py [--repeats 3]

Rows (each the minimum of --repeats runs of the release CLI, target/release/wormgear):
1. `continue --preset seed --omega 0.1:2.5 --max-period 2 --sweep-points 0`: one thread
   (the continuation is sequential along a branch);
2. the same with `--max-period 8`: the cascade to period 8 as well;
3. `bifurcation --preset seed --omega 0.1:2.5:1000 --both-directions`: on every core, and
   with RAYON_NUM_THREADS=1 for the cost per core.

For each: seconds, orbits (or points), and what it locates: the continuation every special
point to 1e-7 of the interval (its `refined_to`, printed as the worst), the sweep every
feature to its grid's spacing (0.0024). The ratios are sweep time over continuation time.
"""

import argparse
import csv
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLI = ROOT / "target" / "release" / "wormgear"


def timed(args, env=None, repeats=3):
    """The minimum wall time of `repeats` runs, and the last run's stdout and output dir."""
    best, out, stdout = float("inf"), None, ""
    for _ in range(repeats):
        out = Path(tempfile.mkdtemp(prefix="wg-bench-"))
        t = time.perf_counter()
        r = subprocess.run([str(CLI), *args, "--out", str(out)], capture_output=True, text=True,
                           env={**os.environ, **(env or {})})
        dt = time.perf_counter() - t
        if r.returncode != 0:
            sys.exit(f"wormgear {' '.join(args)}: rc {r.returncode}\n{r.stderr}")
        best, stdout = min(best, dt), r.stdout
    return best, stdout, out


def continuation_row(max_period, repeats):
    args = ["continue", "--preset", "seed", "--omega", "0.1:2.5", "--max-period", str(max_period),
            "--sweep-points", "0"]
    seconds, stdout, out = timed(args, repeats=repeats)
    m = re.search(r"(\d+) orbits on (\d+) branches, (\d+) special points", stdout)
    if not m:
        sys.exit(f"unexpected output of wormgear continue:\n{stdout}")
    special = list(csv.DictReader(open(out / "special_points.csv")))
    worst = max(float(s["refined_to"]) for s in special) if special else float("nan")
    kinds = {}
    for s in special:
        kinds[s["kind"]] = kinds.get(s["kind"], 0) + 1
    return dict(seconds=seconds, orbits=int(m.group(1)), branches=int(m.group(2)), special=int(m.group(3)),
                worst=worst, kinds=kinds)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "wormgear-cli"], cwd=ROOT, check=True)
    version = subprocess.run([str(CLI), "--version"], capture_output=True, text=True).stdout.strip()
    print(f"{version}; {platform.processor() or platform.machine()}, {os.cpu_count()} cores, {date.today()}")
    print(f"minimum of {a.repeats} runs each\n")
    c2 = continuation_row(2, a.repeats)
    c8 = continuation_row(8, a.repeats)
    sweep_args = ["bifurcation", "--preset", "seed", "--omega", "0.1:2.5:1000", "--both-directions"]
    s_all, _, _ = timed(sweep_args, repeats=a.repeats)
    s_one, _, _ = timed(sweep_args, env={"RAYON_NUM_THREADS": "1"}, repeats=a.repeats)
    spacing = 2.4 / 999

    def kinds(c):
        return " ".join(f"{k}×{n}" for k, n in sorted(c["kinds"].items()))

    print("| job | threads | seconds | orbits or points | located | sweep (all cores) / this |")
    print("|---|---|---|---|---|---|")
    for name, c in (("continuation, period 1 and 2", c2), ("continuation, cascade to period 8", c8)):
        print(f"| {name} | 1 | {c['seconds']:.2f} | {c['orbits']} orbits on {c['branches']} branches | "
              f"{kinds(c)}, each to {c['worst']:.0e} | {s_all / c['seconds']:.2f}× |")
    print(f"| two-way sweep, 1000 points | {os.cpu_count()} | {s_all:.2f} | 2000 points | "
          f"to ±{spacing:.4f} | 1.00× |")
    print(f"| two-way sweep, 1000 points | 1 | {s_one:.2f} | 2000 points | to ±{spacing:.4f} | "
          f"{s_all / s_one:.2f}× |")
    print(f"\nper core: the sweep on one thread takes {s_one / c2['seconds']:.2f}× the period-1-and-2 "
          f"continuation and {s_one / c8['seconds']:.2f}× the cascade")


if __name__ == "__main__":
    main()
