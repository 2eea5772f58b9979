#!/usr/bin/env python3
"""Curves benchmark (issue #30): the seed preset's curves of special points in (omega, xi_p)
over omega 0.3-2.5 x xi_p 0.02-1.5, every codimension-two point refined, against the
200 x 50 brute-force regime map of the same box, in the same run.

    .venv/bin/python benches/curves.py [--repeats 1] [--max-period 2]

Rows (each the minimum of --repeats runs of the release CLI, target/release/wormgear, on
every core):
1. `continue --curves --preset seed --omega 0.3:2.5 --param mesh_damping_ratio=0.02:1.5
   --max-period P --map none`: the curves alone;
2. `map --preset seed --omega 0.3:2.5:200 --param mesh_damping_ratio=0.02:1.5:50`: the map.

For each: seconds, and how exactly it locates the boundaries: the curves every
codimension-two point to its `refined_to` (the worst printed) and every curve point to the
corrector's tolerance; the map each boundary to ± one cell (0.011 in omega, 0.030 in
xi_p). The ratio is the map's time over the curves'.
"""

import argparse
import csv
import os
import platform
import subprocess
import sys
from datetime import date
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from continuation import CLI, ROOT, timed  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--max-period", type=int, default=2)
    a = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "wormgear-cli"], cwd=ROOT, check=True)
    version = subprocess.run([str(CLI), "--version"], capture_output=True, text=True).stdout.strip()
    print(f"{version}; {platform.processor() or platform.machine()}, {os.cpu_count()} cores, {date.today()}")
    print(f"minimum of {a.repeats} runs each\n")
    box = ["--preset", "seed", "--omega", "0.3:2.5", "--param", "mesh_damping_ratio=0.02:1.5"]
    c_s, _, out = timed(["continue", "--curves", *box, "--max-period", str(a.max_period), "--map", "none"],
                        repeats=a.repeats)
    points = list(csv.DictReader(open(out / "curves.csv")))
    codim2 = [r for r in csv.DictReader(open(out / "codim2_points.csv")) if r["kind"] != "EP"]
    worst = max((float(r["refined_to"]) for r in codim2), default=float("nan"))
    curves = len({r["curve"] for r in points})
    m_s, _, _ = timed(["map", "--preset", "seed", "--omega", "0.3:2.5:200", "--param",
                       "mesh_damping_ratio=0.02:1.5:50"], repeats=a.repeats)
    print("| job | seconds | what it finds | located to | map / this |")
    print("|---|---|---|---|---|")
    print(f"| curves, periods up to {a.max_period} | {c_s:.1f} | {curves} curves, {len(points)} points, "
          f"{len(codim2)} codim-2 points | {worst:.0e} of the box | {m_s / c_s:.2f}× |")
    print(f"| regime map 200 × 50, two-way | {m_s:.1f} | 20000 cells | ± 0.011 in omega, ± 0.030 in xi_p | 1.00× |")


if __name__ == "__main__":
    main()
