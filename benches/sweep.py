#!/usr/bin/env python3
"""Sweep benchmark (issue #7): the headline job against the code before the adaptive settling,
the classification against long fixed runs, and the work-precision of one trajectory.

    .venv/bin/python benches/sweep.py [--baseline REV] [--repeats 3] [--no-reference]

1. Headline job: `wormgear bifurcation --omega 0.1:2.5:1000 --both-directions`, on the
   defaults and on the seed preset, timed as a whole (minimum of --repeats runs) by this tree
   and by --baseline (default 6c41b3f, main before issue #7: 300 + 100 fixed periods per
   point, one chunk per thread), built from git in target/bench-baseline.
2. Reference (skip with --no-reference): the same grid with --settling fixed --transient 1500
   --record 400 (about 80 s per parameter set); the share of points where the adaptive run
   gives the same period (or chaos).
3. Work-precision, one trajectory of 20 forcing periods from the static equilibrium, for
   rtol 1e-7 ... 1e-10 (atol = rtol/100): error against a reference at rtol 1e-13 and the cost
   per period, for Dormand-Prince 5(4) and DOP853 here (`cargo bench --bench work_precision`),
   for the baseline (its `simulate`, timed over 10 000 periods), and for scipy's RK45 on the same
   right-hand side written in numpy from docs/model.md (no event location: it does less work).
"""

import argparse
import json
import math
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from gear_model import equilibrium, groups, rhs
from worktree import build_cli

ROOT = Path(__file__).resolve().parents[1]
BASELINE_REV = "6c41b3f"
SEED = {"input_torque": 50.0, "load_torque": 50.0 * 37 / 3, "worm_inertia": 2.9e-3, "wheel_inertia": 0.16}


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode not in (0, 3):
        sys.exit(f"{' '.join(map(str, cmd))}\n{r.stderr}")
    return r


def build_baseline(rev):
    return build_cli(rev, "bench-baseline")


def sweep_seconds(exe, args, out):
    t0 = time.perf_counter()
    r = run([str(exe), "bifurcation", "--omega", "0.1:2.5:1000", "--both-directions", *args, "--out", str(out)])
    wall = time.perf_counter() - t0
    return wall, r.stdout


def summary(path):
    import csv
    rows = list(csv.DictReader(open(path)))
    return {(r["omega"], r["branch"]): r for r in rows}


def classification(row):
    """The period or regime of a summary row, in either format (before and after issue #7)."""
    if "motion" in row:
        return row["motion"]
    n = int(row["period"])
    if n > 0:
        return f"period-{n}"
    lam = float(row["lyapunov"]) if row["lyapunov"] else 0.0
    return "chaotic" if lam > 0.01 else "quasi-periodic"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", default=BASELINE_REV)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-reference", action="store_true")
    ap.add_argument("--only", choices=["headline", "work-precision", "instructions"],
                    help="run one part only")
    args = ap.parse_args()
    part = lambda name: args.only in (None, name)

    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"machine: {os.cpu_count()} cores ({cpu}), {platform.system()} {platform.release()}; {date.today()}")
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "wormgear-cli"], cwd=ROOT, check=True)
    exe = ROOT / "target" / "release" / "wormgear"
    base = build_baseline(args.baseline)
    out = ROOT / "target" / "bench-sweep"
    seed_file = Path(tempfile.mkdtemp()) / "seed.toml"
    seed_file.write_text("".join(f"{k} = {v!r}\n" for k, v in SEED.items()))

    if part("headline"):
        headline(args, exe, base, out, seed_file)
    if part("work-precision"):
        work_precision(base, out, seed_file)
    if part("instructions"):
        instructions(base, exe, seed_file)


def headline(args, exe, base, out, seed_file):
    print("\n1. Headline job: 1000 omega on [0.1, 2.5], both directions (minimum of "
          f"{args.repeats} runs; baseline {args.baseline}: 300 + 100 fixed periods per point)")
    print(f"{'parameters':>12} {'baseline s':>11} {'this tree s':>12} {'speed-up':>9} {'target <= 3.5 s':>16}")
    cases = [("defaults", [], []), ("seed preset", ["--params", str(seed_file)], ["--preset", "seed"])]
    for name, base_args, new_args in cases:
        tb = min(sweep_seconds(base, base_args, out / "base")[0] for _ in range(args.repeats))
        tn = min(sweep_seconds(exe, new_args, out / "new")[0] for _ in range(args.repeats))
        print(f"{name:>12} {tb:11.2f} {tn:12.2f} {tb / tn:8.1f}x {'met' if tn <= 3.5 else 'NOT met':>16}")
        s = summary(out / "new" / "summary.csv")
        periods = [int(r["transient_periods"]) + int(r["record_periods"]) for r in s.values()]
        statuses = [r["status"] for r in s.values()]
        print(f"{'':>12} periods per point: mean {np.mean(periods):.1f}, max {max(periods)}; "
              f"{statuses.count('ok')} ok, {statuses.count('unsettled')} unsettled, "
              f"{sum(x.startswith('failed') for x in statuses)} failed")
        if not args.no_reference:
            sweep_seconds(exe, [*new_args, "--settling", "fixed", "--transient", "1500", "--record", "400"],
                          out / "reference")
            ref = summary(out / "reference" / "summary.csv")
            agree = sum(classification(s[k]) == classification(ref[k]) for k in s)
            print(f"{'':>12} against 1500 + 400 fixed periods: the period agrees at {agree}/{len(s)} points "
                  f"({100 * agree / len(s):.1f} %, target >= 98 %)")



def work_precision(base, out, seed_file):
    print("\n2. Work-precision: 20 periods from the static equilibrium; error = max |y - y_ref| / max |y_ref|")
    r = run(["cargo", "bench", "--quiet", "--bench", "work_precision", "--", "--json"], cwd=ROOT)
    rows = [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]
    refs = {x["problem"]: x for x in rows if "reference" in x}
    ours = [x for x in rows if "method" in x]
    print(f"{'problem':>9} {'rtol':>7} {'method':>18} {'us/period':>10} {'evals/period':>13} {'error':>9} "
          f"{'vs baseline':>12}")
    for problem, ref in refs.items():
        over = SEED if problem == "seed" else {}
        G = groups(over)
        omega, periods = ref["omega"], ref["periods"]
        y_ref = np.array(ref["reference"])
        scale = np.abs(y_ref).max()
        period = 2 * math.pi / omega
        for rtol in [1e-7, 1e-8, 1e-9, 1e-10]:
            # The baseline: its simulate over 10 000 periods for the time, 20 for the error.
            bargs = ["--params", str(seed_file)] if over else []
            rl = run([str(base), "simulate", "--omega", str(omega), "--transient", "10000", "--periods", "1",
                      "--samples", "1", "--rtol", str(rtol), "--atol", str(rtol / 100), *bargs, "--out",
                      str(out / "wp")])
            secs = float(re.search(r"([\d.]+) s$", rl.stdout.strip().splitlines()[-1]).group(1))
            base_us = secs / 10001 * 1e6
            run([str(base), "simulate", "--omega", str(omega), "--transient", "0", "--periods", str(int(periods)),
                 "--samples", "1", "--rtol", str(rtol), "--atol", str(rtol / 100), *bargs, "--out", str(out / "wp")])
            last = open(out / "wp" / "timeseries.csv").read().strip().splitlines()[-1].split(",")
            base_err = np.abs(np.array([float(v) for v in last[1:17]]) - y_ref).max() / scale
            print(f"{problem:>9} {rtol:7.0e} {'baseline (dopri5)':>18} {base_us:10.1f} {'':>13} {base_err:9.1e}")
            for x in ours:
                if x["problem"] == problem and x["rtol"] == rtol:
                    print(f"{'':>9} {'':>7} {x['method']:>18} {x['us_per_period']:10.1f} "
                          f"{x['evals_per_period']:13.0f} {x['error']:9.1e} {base_us / x['us_per_period']:11.2f}x")
            t0 = time.perf_counter()
            sol = solve_ivp(rhs(G, omega), (0.0, periods * period), equilibrium(G), method="RK45", rtol=rtol,
                            atol=rtol / 100)
            sp = (time.perf_counter() - t0) / periods * 1e6
            err = np.abs(sol.y[:, -1] - y_ref).max() / scale
            print(f"{'':>9} {'':>7} {'scipy RK45':>18} {sp:10.1f} {sol.nfev / periods:13.0f} {err:9.1e} "
                  f"{base_us / sp:11.2f}x")


def instructions(base, exe, seed_file):
    """Instructions per forcing period (callgrind counts instructions, not seconds: the same for
    the same binary and inputs whatever else the machine does): 1000 periods of `simulate`
    minus a run of none, so that start-up and plotting cancel."""
    print("\n3. Instructions per forcing period (valgrind --tool=callgrind), the baseline against the "
          "automatic choice")
    print(f"{'problem':>9} {'rtol':>7} {'baseline':>12} {'this tree':>12} {'method':>8} {'ratio':>7}")

    def count(exe_, args, transient):
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={d}/cg", exe_, "simulate",
                                *args, *transient, "--periods", "2", "--samples", "1", "--out", f"{d}/o"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit(r.stderr[-2000:])
        return int(re.search(r"Collected : (\d+)", r.stderr).group(1))

    # The automatic choice's switch, as this tree's CLI states it (`--method`'s help).
    help_text = subprocess.run([str(exe), "simulate", "--help"], capture_output=True, text=True).stdout
    switch = float(re.search(r"DOP853 below rtol ([0-9.e+-]+)", help_text).group(1))
    for problem, omega, over in [("defaults", 1.2, []), ("seed", 0.95, ["--params", str(seed_file)])]:
        for rtol in [1e-9, 1e-10]:
            tol = ["--omega", str(omega), "--rtol", str(rtol), "--atol", str(rtol / 100), *over]
            per = {}
            for name, exe_ in [("baseline", base), ("tree", exe)]:
                long = count(str(exe_), tol, ["--transient", "1000"])
                short = count(str(exe_), tol, ["--transient", "0"])
                per[name] = (long - short) / 1000
            method = "dop853" if rtol < switch else "dopri5"
            print(f"{problem:>9} {rtol:7.0e} {per['baseline']:12.0f} {per['tree']:12.0f} {method:>8} "
                  f"{per['baseline'] / per['tree']:6.2f}x")


if __name__ == "__main__":
    main()
