#!/usr/bin/env python3
"""Sweep benchmark (issue #3): one bifurcation sweep with the defaults, 1000 omega points over
[0.1, 2.5], 300 transient + 100 recorded periods, both directions, timed as a whole; and in
the same run a peer on a sample of those omega: scipy solve_ivp (RK45, the same rtol/atol) on
the same right-hand side written in numpy from MODEL.md section 3.

    .venv/bin/python benches/sweep.py [--points 1000] [--peer-periods 20]

Per sampled omega both sides run on one core: wormgear runs that omega alone (two points
omega and omega + 1e-6, one branch, one chunk, RAYON_NUM_THREADS=1, including the Lyapunov
twin and dense sampling that the sweep does), scipy integrates the same 400 periods without
events (it does less work). scipy is timed over --peer-periods periods and scaled to 400 (its
cost per period is steady). Each per-omega figure is the minimum of --repeats runs on both
sides (these machines are shared; the minimum is the least disturbed run). The sweep's
average cost per point is reported too.
"""

import argparse
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
RTOL, ATOL = 1e-7, 1e-9  # the sweep's defaults


def groups():
    """Dimensionless groups of the defaults (MODEL.md sections 3 and 4), computed here."""
    m1, m2, i1, i2, km, ksup = 1.2, 5.9, 2.9e-4, 0.016, 2e9, 1e8
    bc, tg, te, em = 1e-4, 300.0, 3700.0, 2e-5
    z1, z2, mod, d1 = 3, 37, 0.004, 0.044
    r1, r2 = d1 / 2, mod * z2 / 2
    beta, alpha = math.atan(z1 * mod / d1), math.radians(20)
    a1, a2, a3 = math.cos(alpha) * math.sin(beta), math.sin(alpha), math.cos(alpha) * math.cos(beta)
    wn = math.sqrt(km / m1)
    mass = np.array([m1, m1, m1, m2, m2, m2, i1 / r1**2, i2 / r2**2])
    k = ksup / (mass[:6] * wn**2)
    xi = np.concatenate([0.05 * np.sqrt(ksup / mass[:6]) / wn, [0.05, 0.05]])
    return dict(
        g=np.array([a1, a2, -a3, -a1, -a2, a3, a1, a3]), mu=m1 / mass, k=k, xi=xi, km=km / (m1 * wn**2),
        ka=0.2, xip=0.08, em=em / bc, b=1.0, bj=1.0,
        q=np.array([0, 0, 0, 0, 0, 0, tg / (m1 * r1 * bc * wn**2), te / (m1 * r2 * bc * wn**2)]),
    )


G = groups()


def dead_zone(x, b):
    return np.where(x > b, x - b, np.where(x < -b, x + b, 0.0))


def rhs(omega):
    g, mu, k, xi, q = G["g"], G["mu"], G["k"], G["xi"], G["q"]

    def f(t, y):
        pos, vel = y[:8], y[8:]
        ph = omega * t
        xn = g @ pos - G["em"] * math.cos(ph)
        xnd = g @ vel + G["em"] * omega * math.sin(ph)
        p = G["km"] * (1 + G["ka"] * math.cos(ph)) * (xn - G["b"] if xn > G["b"] else (xn + G["b"] if xn < -G["b"] else 0.0))
        p += 2 * G["xip"] * xnd
        acc = -2 * xi * vel + mu * (q - g * p)
        acc[:6] -= k * dead_zone(pos[:6], G["bj"])
        return np.concatenate([vel, acc])

    return f


def equilibrium():
    g, mu, k = G["g"], G["mu"], G["k"]
    p = G["q"][6] / g[6]
    y = np.zeros(16)
    f = -mu[:6] * g[:6] * p / k
    y[:6] = np.where(f > 0, f + G["bj"], np.where(f < 0, f - G["bj"], 0.0))
    target = G["b"] + p / G["km"]
    y[7] = (target - (g[:7] @ y[:7] - G["em"])) / g[7]
    return y


def scipy_seconds_per_period(omega, periods):
    period = 2 * math.pi / omega
    t_eval = period * np.arange(1, periods + 1)
    start = time.perf_counter()
    sol = solve_ivp(rhs(omega), (0.0, periods * period), equilibrium(), method="RK45", rtol=RTOL, atol=ATOL,
                    t_eval=t_eval)
    elapsed = time.perf_counter() - start
    assert sol.success, sol.message
    return elapsed / periods, sol.nfev / periods


def wormgear_seconds_per_point(exe, omega, out):
    """One core, one branch: the cost of a sweep point at this omega (mean of two points)."""
    cmd = [str(exe), "bifurcation", "--omega", f"{omega}:{omega + 1e-6}:2", "--transient", "300", "--record", "100",
           "--chunks", "1", "--rtol", str(RTOL), "--atol", str(ATOL), "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "RAYON_NUM_THREADS": "1"})
    if r.returncode != 0:
        sys.exit(r.stderr)
    m = re.search(r"(\d+) omega points in ([\d.]+) s", r.stdout)
    return float(m.group(2)) / int(m.group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=int, default=1000)
    ap.add_argument("--peer-periods", type=int, default=20)
    ap.add_argument("--sample", type=float, nargs="*", default=[0.3, 1.2, 2.0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()

    subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "wormgear"], cwd=ROOT, check=True)
    exe = ROOT / "target" / "release" / "wormgear"
    out = ROOT / "target" / "bench-sweep"
    cmd = [str(exe), "bifurcation", "--omega", f"0.1:2.5:{args.points}", "--transient", "300", "--record", "100",
           "--both-directions", "--rtol", str(RTOL), "--atol", str(ATOL), "--out", str(out)]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    sweep_wall = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(r.stderr)
    m = re.search(r"(\d+) omega points in ([\d.]+) s", r.stdout)
    points, sweep_inner = int(m.group(1)), float(m.group(2))
    threads = int(os.environ.get("RAYON_NUM_THREADS", os.cpu_count()))
    wall_per_point = sweep_wall / points
    cpu_per_point = wall_per_point * threads
    periods_per_point = 400

    print(f"wormgear sweep: {points} omega points (1000 x 2 directions at the defaults), 300 + 100 periods each,")
    print(f"  rtol {RTOL}, atol {ATOL}, {threads} threads: {sweep_wall:.2f} s wall ({sweep_inner:.2f} s inside the sweep)")
    print(f"  target: under 30 s -> {'met' if sweep_wall < 30 else 'NOT met'}")
    print(f"  per omega point: {wall_per_point * 1e3:.2f} ms wall, {cpu_per_point * 1e3:.2f} ms CPU")
    print()
    print(f"peer: scipy solve_ivp RK45, rtol {RTOL}, atol {ATOL}, numpy RHS, {args.peer_periods} periods per omega,")
    print(f"  minimum of {args.repeats} runs on both sides,")
    print(f"  scaled to {periods_per_point} periods per point")
    print(f"{'omega':>7} {'scipy s/point':>14} {'rhs/period':>11} {'wormgear ms/point':>18} {'ratio':>8}")
    ratios = []
    for omega in args.sample:
        runs = [scipy_seconds_per_period(omega, args.peer_periods) for _ in range(args.repeats)]
        spp, nfev = min(r[0] for r in runs), runs[0][1]
        per_point = spp * periods_per_point
        ours = min(wormgear_seconds_per_point(exe, omega, out / "single") for _ in range(args.repeats))
        ratios.append(per_point / ours)
        print(f"{omega:7.2f} {per_point:14.2f} {nfev:11.0f} {ours * 1e3:18.2f} {ratios[-1]:8.0f}")
    worst = min(ratios)
    print()
    print(f"smallest ratio per omega point (one core each): {worst:.0f} (target >= 100 -> {'met' if worst >= 100 else 'NOT met'})")
    print(f"sweep average: {cpu_per_point * 1e3:.2f} ms CPU per point over the whole omega range")


if __name__ == "__main__":
    main()
