#!/usr/bin/env python3
"""Per-period cost against a compiled peer (issue #21): the same equations (the
Newton-consistent form of docs/model.md, benches/gear_model.py) as a numba `cfunc`,
integrated by numbalsoda's DOP853, which steps through the kinks under its own error
control (no event location).

    python3 benches/peer.py [--rtols 1e-7,1e-8,1e-9,1e-10] [--repeats 2] [--points 200]
                            [--method auto|dopri5|dop853]

(--method is our pair, as `wormgear --method`: auto picks by rtol; the references at rtol
1e-13 are always auto, that is DOP853.)

It sets up what it needs itself: target/peer-venv with numpy, numba and numbalsoda
(which builds its DOP853 and LSODA from Fortran and C++: gfortran and cmake come from apt
when missing), then reruns itself there. Not part of .ci/run's pass/fail.

1. The fixed-work sweep, the same for both: --points omega on [0.1, 2.5], up only, each
   point from the previous one's end state (the first from the static equilibrium with the
   transient doubled, as the sweep does), 300 transient + 100 recorded periods, one thread;
   on our side `RAYON_NUM_THREADS=1 wormgear bifurcation --omega 0.1:2.5:N --settling fixed
   --transient 300 --record 100 --lyapunov never --rtol R`.
2. A single trajectory: 2000 periods from the static equilibrium at omega = 1.2 (`wormgear
   simulate --transient 0 --periods 2000 --section-only`), rtol 1e-6 ... 1e-11.

Errors: the section points' xn (every recorded period), as the largest difference over the
xn range, against each code's own rtol-1e-13 run and against the other's. Both high-accuracy
runs are checked to agree first. The ratio "at equal error" is the peer's time interpolated
(log-log, along its own tolerances) at our error, over our time.
"""

import argparse
import csv
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VENV = ROOT / "target" / "peer-venv"
CLI = ROOT / "target" / "release" / "wormgear"
# Our pair (`--method`), for the timed runs; the references are always auto.
METHOD = ["--method", "auto"]
REFERENCE_RTOL = 1e-13
# The peer's tighter runs, for its error curve: without event location its error falls
# slowly with the tolerance, and our errors are matched along this curve.
PEER_CURVE = [1e-11, 1e-12]


def ensure_venv():
    """Reruns this script in target/peer-venv, creating it first if needed."""
    python = VENV / "bin" / "python"
    if Path(sys.prefix).resolve() == VENV.resolve():
        return
    if not python.exists() or subprocess.run([python, "-c", "import numba, numbalsoda"]).returncode != 0:
        missing = [tool for tool in ("gfortran", "cmake") if shutil.which(tool) is None]
        if missing:
            print(f"installing {' '.join(missing)} (apt)", flush=True)
            sudo = [] if os.geteuid() == 0 else ["sudo"]
            subprocess.run([*sudo, "apt-get", "install", "-y", "-q", *missing], check=True)
        subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
        print("installing numpy, numba, numbalsoda into target/peer-venv", flush=True)
        subprocess.run([python, "-m", "pip", "install", "-q", "numpy", "numba", "numbalsoda"], check=True)
    os.execv(python, [str(python), *sys.argv])


def peer(G):
    """The numba right-hand side (data = [omega]) and the numbalsoda DOP853 integrator."""
    import numpy as np
    from numba import cfunc
    from numbalsoda import dop853, lsoda_sig

    g, mu, k, xi, q = G["g"], G["mu"], G["k"], G["xi"], G["q"]
    km, ka, xip, em, b, bj = G["km"], G["ka"], G["xip"], G["em"], G["b"], G["bj"]

    @cfunc(lsoda_sig)
    def rhs(t, y, dy, data):
        omega = data[0]
        ph = omega * t
        c, s = math.cos(ph), math.sin(ph)
        xn = -em * c
        xnd = em * omega * s
        for i in range(8):
            xn += g[i] * y[i]
            xnd += g[i] * y[8 + i]
        f = xn - b if xn > b else (xn + b if xn < -b else 0.0)
        p = km * (1.0 + ka * c) * f + 2.0 * xip * xnd
        for i in range(8):
            v = y[8 + i]
            dy[i] = v
            a = -2.0 * xi[i] * v + mu[i] * (q[i] - g[i] * p)
            if i < 6:
                x = y[i]
                a -= k[i] * (x - bj if x > bj else (x + bj if x < -bj else 0.0))
            dy[8 + i] = a
        return

    def integrate(y0, omega, times, rtol):
        usol, ok = dop853(rhs.address, np.asarray(y0, dtype=np.float64), np.asarray(times, dtype=np.float64),
                          data=np.array([omega]), rtol=rtol, atol=rtol / 100, mxstep=10**9)
        if not ok:
            raise RuntimeError(f"numbalsoda dop853 failed at omega = {omega}, rtol = {rtol}")
        return usol

    return integrate


def xn_of(G, y):
    """xn at a section (the phase is a whole number of periods: cos = 1)."""
    return y[:, :8] @ G["g"] - G["em"]


def peer_sweep(G, integrate, omegas, rtol, transient=300, record=100):
    """The fixed-work sweep: each point's recorded sections' xn, and the seconds."""
    import numpy as np

    from gear_model import equilibrium

    y = equilibrium(G)
    out = []
    t0 = time.perf_counter()
    for i, w in enumerate(omegas):
        T = 2 * math.pi / w
        tr = 2 * transient if i == 0 else transient
        times = np.concatenate([[0.0], T * np.arange(tr + 1, tr + record + 1)])
        usol = integrate(y, w, times, rtol)
        out.append(xn_of(G, usol[1:]))
        y = usol[-1]
    return time.perf_counter() - t0, out


def our_sweep(points, rtol, tmp):
    """Our side of the sweep: the seconds, and each point's sections' xn from points.csv."""
    out = Path(tmp) / f"ours-{rtol:g}"
    args = [str(CLI), "bifurcation", "--omega", f"0.1:2.5:{points}", "--settling", "fixed", "--transient", "300",
            "--record", "100", "--lyapunov", "never", "--rtol", repr(rtol), "--out", str(out)]
    if rtol != REFERENCE_RTOL:
        args += METHOD
    t0 = time.perf_counter()
    r = subprocess.run(args, capture_output=True, text=True, env={**os.environ, "RAYON_NUM_THREADS": "1"})
    seconds = time.perf_counter() - t0
    if r.returncode not in (0, 3):
        sys.exit(f"wormgear bifurcation: rc {r.returncode}\n{r.stderr}")
    by_omega = {}
    for row in csv.DictReader(open(out / "points.csv")):
        by_omega.setdefault(row["omega"], []).append(float(row["xn"]))
    return seconds, [by_omega[w] for w in sorted(by_omega, key=float)]


def our_single(omega, periods, rtol, tmp):
    """One trajectory from the static equilibrium: the seconds and xn at every period."""
    out = Path(tmp) / f"single-{rtol:g}"
    args = [str(CLI), "simulate", "--omega", repr(omega), "--transient", "0", "--periods", str(periods),
            "--section-only", "--rtol", repr(rtol), "--out", str(out)]
    if rtol != REFERENCE_RTOL:
        args += METHOD
    t0 = time.perf_counter()
    r = subprocess.run(args, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"wormgear simulate: rc {r.returncode}\n{r.stderr}")
    return seconds, [[float(row["xn"]) for row in csv.DictReader(open(out / "section.csv"))]]


def peer_single(G, integrate, omega, periods, rtol):
    import numpy as np

    from gear_model import equilibrium

    T = 2 * math.pi / omega
    t0 = time.perf_counter()
    usol = integrate(equilibrium(G), omega, T * np.arange(periods + 1), rtol)
    return time.perf_counter() - t0, [xn_of(G, usol)]


def table(title, runs, extra, ours_ref, peer_ref, periods):
    """The rows of one comparison: runs = [(rtol, ours (s, xn), peer (s, xn))]; `extra` are
    more of the peer's runs [(rtol, (s, xn))], at tighter tolerances, for its error curve."""
    print(f"   the two rtol-{REFERENCE_RTOL:g} runs differ by {error(ours_ref, peer_ref):.1e} of the xn range "
          "(they should agree to about 1e-9)")
    peer_runs = [(r, p) for r, _, p in runs] + extra
    curve = [(error(xp, peer_ref), tp) for _, (tp, xp) in peer_runs]
    print("   the peer's error curve (rtol: seconds, error against its own reference): "
          + ", ".join(f"{r:g}: {tp:.3f} s, {error(xp, peer_ref):.1e}" for r, (tp, xp) in peer_runs))
    print(f"\n{title}\n")
    print("| rtol | wormgear s | µs/period | error (own ref) | (peer's ref) | peer s | µs/period | "
          "error (own ref) | (our ref) | peer faster by (same rtol) | we are faster by (equal error) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r, (t, xs), (tp, xp) in runs:
        e = error(xs, ours_ref)
        equal = at_equal_error(curve, e)
        ratio = f"{equal / t:.2f}×" if math.isfinite(equal) else "the peer does not reach it"
        print(f"| {r:g} | {t:.3f} | {1e6 * t / periods:.1f} | {e:.1e} | {error(xs, peer_ref):.1e} | {tp:.3f} | "
              f"{1e6 * tp / periods:.1f} | {error(xp, peer_ref):.1e} | {error(xp, ours_ref):.1e} | "
              f"{t / tp:.2f}× | {ratio} |")


def best(runs):
    """The fastest of repeated (seconds, result) runs, with the first's result."""
    return min(r[0] for r in runs), runs[0][1]


def error(a, b):
    """The largest section difference over the xn range of b."""
    import numpy as np

    x, y = np.concatenate(a), np.concatenate(b)
    if x.shape != y.shape:
        return float("nan")
    return float(np.max(np.abs(x - y)) / (np.max(y) - np.min(y)))


def at_equal_error(curve, err):
    """The time on the (error, seconds) curve at `err`, interpolated in log-log."""
    pts = sorted((e, s) for e, s in curve if e > 0 and math.isfinite(e))
    if not pts:
        return float("nan")
    if err <= pts[0][0]:
        return float("nan")  # below the peer's best accuracy: no time to compare with
    for (e0, s0), (e1, s1) in zip(pts, pts[1:]):
        if e0 <= err <= e1:
            f = (math.log(err) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(s0) + f * (math.log(s1) - math.log(s0)))
    return pts[-1][1]  # beyond its loosest run: its loosest time (the peer is not slower)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rtols", default="1e-7,1e-8,1e-9,1e-10")
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--method", choices=["auto", "dopri5", "dop853"], default="auto")
    a = ap.parse_args()
    METHOD[1] = a.method
    ensure_venv()
    sys.path.insert(0, str(ROOT / "benches"))
    import numpy as np

    from gear_model import groups

    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "wormgear-cli"], cwd=ROOT, check=True)
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    version = subprocess.run([str(CLI), "--version"], capture_output=True, text=True).stdout.strip()
    print(f"{version}; {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; {date.today()}; "
          f"our method: {a.method}")
    G = groups({})
    integrate = peer(G)
    integrate(np.zeros(16), 1.0, [0.0, 1.0], 1e-6)  # compile the cfunc before timing
    omegas = [0.1 + 2.4 * i / (a.points - 1) for i in range(a.points)]
    rtols = [float(r) for r in a.rtols.split(",")]
    periods = a.points * 400 + 300
    with tempfile.TemporaryDirectory() as tmp:
        print(f"\n1. Fixed-work sweep: {a.points} omega on [0.1, 2.5], up, 300 + 100 periods, one thread "
              f"({periods} periods); minimum of {a.repeats} runs")
        _, ours_ref = our_sweep(a.points, REFERENCE_RTOL, tmp)
        _, peer_ref = peer_sweep(G, integrate, omegas, REFERENCE_RTOL)
        runs = [(r, best([our_sweep(a.points, r, tmp) for _ in range(a.repeats)]),
                 best([peer_sweep(G, integrate, omegas, r) for _ in range(a.repeats)])) for r in rtols]
        extra = [(r, best([peer_sweep(G, integrate, omegas, r) for _ in range(a.repeats)]))
                 for r in PEER_CURVE if r < min(rtols)]
        table("The sweep:", runs, extra, ours_ref, peer_ref, periods)

        single = 2000
        print(f"\n2. One trajectory: {single} periods from the static equilibrium at omega = 1.2; minimum of "
              f"{a.repeats} runs")
        _, ours_ref = our_single(1.2, single, REFERENCE_RTOL, tmp)
        _, peer_ref = peer_single(G, integrate, 1.2, single, REFERENCE_RTOL)
        runs = [(r, best([our_single(1.2, single, r, tmp) for _ in range(a.repeats)]),
                 best([peer_single(G, integrate, 1.2, single, r) for _ in range(a.repeats)]))
                for r in [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11]]
        extra = [(r, best([peer_single(G, integrate, 1.2, single, r) for _ in range(a.repeats)]))
                 for r in PEER_CURVE if r < 1e-11]
        table("The trajectory (our seconds include starting the process and writing section.csv):", runs,
              extra, ours_ref, peer_ref, single)


if __name__ == "__main__":
    main()
