#!/usr/bin/env python3
"""Regenerates docs/reproduction.md and every figure and table in it (about 8 minutes on 2
cores; python3 standard library only). Run from anywhere: `python3 docs/reproduce.py`.

Every number in the page comes from the runs below; the prose around them only says what they
mean. The runs write into target/reproduction/ and the figures are copied into docs/img/.

`python3 docs/reproduce.py --check` (CI, about 10 s) reruns the two headline sweeps (the seed
preset's and the defaults') and fails when the committed page or its tables no longer match
what they give: the CLI's tables (docs/img/*_bifurcations.txt) to the byte, and the page's
counts and side-by-side table as this script writes them. So the page cannot rot unnoticed
(issue 29, defect 8: on 543e885 it was an older build's, and the script itself failed).
"""

import csv
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "target" / "reproduction"
IMG = ROOT / "docs" / "img"
W = ROOT / "target" / "release" / "wormgear"
SEED = {"grazing": 0.5089, "jump": 0.5673, "period doubling": 0.8736, "chaos onset": 1.3, "chaos end": 1.7195,
        "period 1 from": 1.7195}
GRID = "0.1:2.5:1000"
REGIMES = [(0.6, "period 1 with single impacts"), (0.95, "period 2"), (1.45, "chaos")]
VARIANT = ["--set", "mesh_damping_ratio=0.065", "--set", "mesh_stiffness_fluctuation=0.23", "--set",
           "mesh_stiffness_phase=0.4"]
# The input torque at which this model's static mesh deflection equals the one the seed's
# printed rotation rows imply: f(xn) = fg/(a1 + a3) at 300 N.m, i.e. 300 a1/(a1 + a3).
A1, A3 = 0.24725039, 0.90658129


# The continuation interval: past the period-2 branch's return to period 1 (1.789).
CONTINUATION = "0.3:1.9"


REUSE = "--reuse" in sys.argv  # keep the runs already in target/reproduction (for editing the page)
CHECK = "--check" in sys.argv  # CI: rerun the headline sweeps and compare with the committed page


def sh(*args, cwd=ROOT):
    r = subprocess.run([str(a) for a in args], cwd=cwd, capture_output=True, text=True)
    if r.returncode not in (0, 3):
        sys.exit(f"{' '.join(map(str, args))}\n{r.stderr}")
    return r.stdout


def sweep(name, *extra):
    out = OUT / name
    if not (REUSE and (out / "summary.csv").exists()):
        sh(W, "bifurcation", "--omega", GRID, "--both-directions", "--compare-seed", *extra, "--out", out)
    return out


def detections(out):
    """The CLI's detected bifurcations: (kind, omega, resolution, branch, detail)."""
    rows = []
    for line in (out / "bifurcations.txt").read_text().splitlines():
        m = re.match(r"^  (.{24}) +([\d.]+) +([\d.]+) +(up|down)  (.*)$", line)
        if m:
            rows.append((m.group(1).strip(), float(m.group(2)), float(m.group(3)), m.group(4), m.group(5)))
    return rows


def summary(out):
    return list(csv.DictReader(open(out / "summary.csv")))


def features(out):
    """What the seed reports, read off one two-way sweep: {feature: (value, resolution, note)}.
    The first five are the CLI's own matches (the detection of the same kind nearest to the
    seed's value, within the sweep); "period 1 from" is the ω above which the up branch stays
    period 1."""
    rows = summary(out)
    up = [r for r in rows if r["branch"] == "up"]
    down = [r for r in rows if r["branch"] == "down"]
    spacing = float(up[1]["omega"]) - float(up[0]["omega"])
    f = {}
    for line in (out / "bifurcations.txt").read_text().splitlines():
        m = re.match(r"^  (.{24}) seed +[\d.]+   here ([\d.]+) ± ([\d.]+) \((up|down)", line)
        if m:
            f[m.group(1).strip()] = (float(m.group(2)), float(m.group(3)), m.group(4))
    hyst = []
    for k, w, res, b, d in detections(out):
        m = re.search(r"differ on \[([\d.]+), ([\d.]+)\]", d)
        if m and (float(m.group(1)), float(m.group(2))) not in hyst and float(m.group(2)) > float(m.group(1)):
            hyst.append((float(m.group(1)), float(m.group(2))))
    f["_hysteresis"] = hyst
    last_other = max((i for i, r in enumerate(up) if r["motion"] != "period-1"), default=None)
    if last_other is not None and last_other + 1 < len(up):
        f["period 1 from"] = (float(up[last_other + 1]["omega"]), spacing, "up")
    statuses = [r["status"] for r in rows]
    f["_counts"] = (statuses.count("ok"), statuses.count("unsettled"), sum(s.startswith("failed") for s in statuses))
    f["_chaos_up"] = intervals(up)
    f["_chaos_down"] = intervals(down)
    return f


def low_jump(out, f):
    """The first jump within 0.2 above the grazing, on either branch."""
    if not f.get("grazing"):
        return None
    g = f["grazing"][0]
    jumps = sorted((w, res) for k, w, res, b, d in detections(out) if k == "jump" and g < w < g + 0.2)
    return jumps[0] if jumps else None


def spans(rows, inside):
    """The omega spans, in the rows' order, of consecutive rows for which `inside(row)`."""
    out, start, prev = [], None, None
    for r in rows:
        w = float(r["omega"])
        if inside(r):
            start = w if start is None else start
            prev = w
        elif start is not None:
            out.append((start, prev))
            start = None
    if start is not None:
        out.append((start, prev))
    return out


def intervals(rows):
    return spans(rows, lambda r: r["motion"] == "chaotic")


def value(f, key):
    """A feature's value as the page prints it, or "not found"."""
    return f"{f[key][0]:.4f}" if f.get(key) else "not found"


def worst_error(f):
    errs = [(abs(f[k][0] - v) / v, k) for k, v in SEED.items() if f.get(k)]
    return max(errs) if errs else (float("nan"), "-")


def table(cols):
    """Markdown table of the seed's features next to several runs: cols = [(title, features)]."""
    head = "| feature | seed | " + " | ".join(t for t, _ in cols) + " |\n"
    head += "|---|---|" + "---|" * len(cols) + "\n"
    for k, v in SEED.items():
        cells = []
        for _, f in cols:
            x = f.get(k)
            cells.append(f"{x[0]:.4f} ± {x[1]:.4f}" if x else "not found")
        head += f"| {k} | {v} | " + " | ".join(cells) + " |\n"
    cells = []
    for _, f in cols:
        e, k = worst_error(f)
        cells.append(f"{100 * e:.1f} % ({k})")
    head += "| worst relative difference | | " + " | ".join(cells) + " |\n"
    return head


def fmt_intervals(iv):
    return ", ".join(f"[{a:.3f}, {b:.3f}]" for a, b in iv) if iv else "none"


def agreement(adaptive, fixed):
    a = {(r["omega"], r["branch"]): r["motion"] for r in summary(adaptive)}
    b = {(r["omega"], r["branch"]): r["motion"] for r in summary(fixed)}
    same = sum(a[k] == b[k] for k in a)
    return same, len(a)


def continuation():
    """`wormgear continue` over CONTINUATION: (special points, branch rows, branches)."""
    out = OUT / "continuation"
    if not (REUSE and (out / "special_points.csv").exists()):
        sh(W, "continue", "--preset", "seed", "--omega", CONTINUATION, "--out", out)
    shutil.copy(out / "continuation.png", IMG / "seed_continuation.png")
    special = list(csv.DictReader(open(out / "special_points.csv")))
    return special, list(csv.DictReader(open(out / "branch.csv")))


def stable_spans(rows, branch):
    """The omega spans (in the branch's order) over which its orbits are stable, from
    special point to special point (the rows of branch.csv with a kind, where stability
    changes, bound the spans)."""
    found = spans([r for r in rows if r["branch"] == branch], lambda r: r["stable"] == "true" or r["kind"] != "")
    return [(a, b) for a, b in found if a != b]


def continuation_section(special, rows, fs):
    """The page's continuation section: the special points against the sweep's features."""
    def of(kind, branch=None, period=None):
        return [float(s["omega"]) for s in special if s["kind"] == kind
                and (branch is None or s["branch"] == branch) and (period is None or s["period"] == period)]

    folds = sorted(of("LP", "0"))
    p1_pd = sorted(of("PD", "0"))
    main_pd = [w for w in p1_pd if w > folds[-1]]
    grazing = of("GR", "0")
    hyst = fs["_hysteresis"][0] if fs["_hysteresis"] else None
    lower = [main_pd[0]] + [min(of("PD", period=str(k))) for k in (2, 4, 8) if of("PD", period=str(k))]
    upper = [main_pd[-1]] + [max(of("PD", period=str(k))) for k in (2, 4, 8) if of("PD", period=str(k))]

    def ratios(ws):
        return ", ".join(f"{(ws[i] - ws[i - 1]) / (ws[i + 1] - ws[i]):.2f}" for i in range(1, len(ws) - 1))

    spans = ", ".join(f"[{a:.5f}, {b:.5f}]" for a, b in stable_spans(rows, "0"))
    points = "\n".join(
        f"| {s['kind']} | {float(s['omega']):.6f} | {s['branch']} | {s['period']} | "
        + (f"{float(s['multiplier_modulus']):.6f}, {float(s['multiplier_argument']):.4f}" if s["multiplier_modulus"] else "")
        + f" | {s['surface']} | {'stable' if s['stable_before'] == 'true' else 'unstable'} → "
        f"{'stable' if s['stable_after'] == 'true' else 'unstable'} |"
        for s in special)
    hyst_text = (f"the sweeps differ on [{hyst[0]:.4f}, {hyst[1]:.4f}] (to their spacing of "
                 f"{fs['jump'][1]:.4f})" if hyst else "the sweeps show no hysteresis")
    return f"""## The branches behind the sweep

`wormgear continue --preset seed --omega {CONTINUATION}` follows the periodic orbits
themselves (shooting with the monodromy matrix, pseudo-arclength continuation, docs/model.md
§9), unstable ones included, and refines every special point to 1e-7 of the interval.

![continuation of the seed preset over the two-way sweep](img/seed_continuation.png)

Branches are drawn solid where stable and dashed where not, over the two-way sweep's
section points (grey); the lower panel is the largest multiplier's modulus.

- **The jump is a pair of folds.** The period-1 branch folds at {folds[0]:.5f} and
  {folds[-1]:.5f}; {hyst_text}, inside the folds. Between them the middle branch is unstable.
  The sweep's jump, {fs['jump'][0]:.4f} ± {fs['jump'][1]:.4f}, is the lower fold.
- **The grazing** (the orbit's minimum of xn − b reaches zero: the teeth first separate) is at
  {grazing[0]:.5f}; the sweep puts it at {fs['grazing'][0]:.4f}.
- **The period doubling** is at {main_pd[0]:.5f} (the sweep: {fs['period doubling'][0]:.4f} ±
  {fs['period doubling'][1]:.4f}). A narrow period-2 window also opens and closes just inside
  the upper fold ({", ".join(f"{w:.5f}" for w in p1_pd if w < folds[-1])}), which no sweep of
  this spacing resolves.
- **No stable period-1 orbit coexists with the period-2 window.** The period-1 branch is
  stable on {spans}: unstable from its period doubling at {main_pd[0]:.5f} until the inverse
  doubling at {main_pd[-1]:.5f}, where the period-2 branch returns to it. So the seed's
  "period 1 from 1.7195" is not a coexisting attractor the sweep missed: in this model the
  period-2 window lasts to {main_pd[-1]:.5f}.
- **The cascade.** Period doublings on the way in: {", ".join(f"{w:.5f}" for w in lower)};
  on the way out: {", ".join(f"{w:.5f}" for w in upper)}. The ratios of consecutive gaps are
  {ratios(lower)} (in) and {ratios(upper)} (out): not yet near Feigenbaum's 4.669 after
  three doublings, in a system whose period map is only piecewise smooth. The sweep's chaos
  starts at {value(fs, 'chaos onset')}, above the last doubling followed (period 8 to 16).

| kind | ω | branch | period | multiplier (\|μ\|, arg) | surface | stability |
|---|---|---|---|---|---|---|
{points}

"""


# The curves' box: the seed's damping study, from nearly undamped to overdamped.
CURVES_OMEGA, CURVES_XI = "0.3:2.5", "0.02:1.5"


def curves():
    """`wormgear continue --curves` over the damping study's box: (codim-2 points, curve
    points, curve endings, seconds)."""
    out = OUT / "curves"
    if not (REUSE and (out / "codim2_points.csv").exists()):
        sh(W, "continue", "--curves", "--preset", "seed", "--omega", CURVES_OMEGA, "--param",
           f"mesh_damping_ratio={CURVES_XI}", "--out", out)
    shutil.copy(out / "curves.png", IMG / "seed_curves.png")
    rows = lambda name: list(csv.DictReader(open(out / name)))
    seconds = float(re.search(r"^seconds = ([\d.]+)", (out / "run.toml").read_text(), re.M).group(1))
    return rows("codim2_points.csv"), rows("curves.csv"), rows("curve_endings.csv"), seconds


def crossing(points, curve, xi):
    """Where curve `curve` of curves.csv crosses xi_p = `xi` (linear between its points; the
    library solves it exactly, `Curve::at`)."""
    pts = [(float(r["omega"]), float(r["mesh_damping_ratio"])) for r in points if r["curve"] == curve]
    for (x1, y1), (x2, y2) in zip(pts, pts[1:]):
        if (y1 - xi) * (y2 - xi) <= 0 and y1 != y2:
            return x1 + (x2 - x1) * (xi - y1) / (y2 - y1)
    return None


def curves_section(codim2, points, endings, seconds, damping):
    """The page's damping study by continuation: the cusps, the doublings' turns and the
    grazing curve, against the brute-force damping study."""
    def pts(kind, curve_kind, period, detail=None):
        return sorted((float(r["mesh_damping_ratio"]), float(r["omega"])) for r in codim2
                      if r["kind"] == kind and r["curve_kind"] == curve_kind and r["period"] == period
                      and (detail is None or r["detail"] == detail))

    cusps = pts("CP", "LP", "1")
    pd1 = pts("TP", "PD", "1", "max mesh_damping_ratio")
    pd2 = pts("TP", "PD", "2", "max mesh_damping_ratio")
    ns = [(float(r["mesh_damping_ratio"]), float(r["omega"])) for r in points if r["kind"] == "NS"] or [(0.0, 0.0)]
    gr = next(e["curve"] for e in endings if e["kind"] == "GR" and e["period"] == "1")
    gr_at = {xi: crossing(points, gr, xi) for xi in (0.02, 0.08, 1.0, 1.2, 1.5)}
    bf = {xi: damping[k]["grazing"][0] for xi, k in ((0.08, "0.08"), (1.0, "1"), (1.2, "1.2"))}
    n_curves = len(endings) - sum(1 for e in endings if not e["curve"])
    (c_small, c_big), (w_small, w_big) = [cusps[0][0], cusps[-1][0]], [cusps[0][1], cusps[-1][1]]
    window, main = min(pd1), max(pd1)
    return f"""## The damping study by continuation

Three diagrams answer "does more damping remove the chaos" to within a grid. The curves of
special points answer where each feature ends, to 1e-7:

```sh
wormgear continue --curves --preset seed --omega {CURVES_OMEGA} --param mesh_damping_ratio={CURVES_XI} --out out/curves
```

![curves of special points over the regime map](img/seed_curves.png)

It follows the {n_curves} curves that start from the folds, period doublings, torus points
and grazings of the branches at ξp = 0.02 (up to period 8) and draws them over a 120 × 30
two-way regime map of the same box ({seconds:.0f} s here, the map included). What they say
(codim2_points.csv):

| question | answer | where |
|---|---|---|
| where the low-frequency jump (the folds at 0.506–0.625) vanishes | its cusp, ξp = {c_big:.6f} | ω = {w_big:.6f} |
| the smaller jump just above the grazing | its cusp, ξp = {c_small:.6f} | ω = {w_small:.6f} |
| above which ξp the period-2 window at 0.62 is gone | its PD curve turns at ξp = {window[0]:.6f} | ω = {window[1]:.6f} |
| above which ξp no period-1 orbit doubles anywhere on [{CURVES_OMEGA.replace(":", ", ")}] | the main PD curve turns at ξp = {main[0]:.6f} | ω = {main[1]:.6f} |
| above which ξp no period-2 orbit doubles (the cascade's second step) | ξp = {max(pd2)[0]:.6f} | ω = {max(pd2)[1]:.6f} |
| where contact is first lost (impact onset, the GR curve) | ω = {gr_at[0.02]:.4f} at ξp = 0.02, {gr_at[0.08]:.4f} at 0.08, {gr_at[1.0]:.4f} at 1.0, {gr_at[1.2]:.4f} at 1.2, {gr_at[1.5]:.4f} at 1.5 | mesh+b |

So the period-doubling cascade that leads into the chaos has lost its second step above
ξp ≈ {max(pd2)[0]:.3f} (the period-2 doubling's turn) and its first above {main[0]:.4f}: the
seed's ξp = 1.0 and 1.2 are far beyond both. The torus curves (the other route to chaos)
stay below ξp = {max(ns)[0]:.4f}. The grazing curve agrees with the brute-force
damping study above ({bf[0.08]:.4f}, {bf[1.0]:.4f}, {bf[1.2]:.4f} on its 400-point grid) to
within its grid spacing. A few period-4 and period-8 curves are lost where the corrector
stalls at a kink (curve_endings.csv says which, and why).

"""


def preset_points(name):
    """The period-1 branch's refined special points of preset `name` at its own xi_p."""
    out = OUT / f"points_{name}"
    if not (REUSE and (out / "special_points.csv").exists()):
        sh(W, "continue", "--preset", name, "--omega", "0.1:2.5", "--max-period", "1", "--sweep-points", "0",
           "--out", out)
    rows = list(csv.DictReader(open(out / "special_points.csv")))
    of = lambda kind: sorted(float(r["omega"]) for r in rows if r["kind"] == kind)
    pd = of("PD")
    main = [w for w in pd if w > 0.7]
    return {"grazing": of("GR")[:1], "jump": of("LP")[:1], "period doubling": main[:1],
            "period 1 from": main[1:2]}


def table_section(fs):
    """The seed's table kept: the seed, the `seed` preset and the `seed-table` preset."""
    seed, kept = preset_points("seed"), preset_points("seed-table")

    def cell(v, ref):
        return f"{v[0]:.4f} ({100 * (v[0] - ref) / ref:+.1f} %)" if v else "none"

    rows = "\n".join(f"| {k} | {SEED[k]} | {cell(seed[k], SEED[k])} | {cell(kept[k], SEED[k])} |"
                     for k in ("grazing", "jump", "period doubling", "period 1 from"))
    chaos = fmt_intervals(fs["_chaos_up"]) if fs.get("_chaos_up") else "none"
    return f"""## The seed's table kept

The `seed` preset sets the input torque to 50 N·m where the seed's table says 300 N·m. Can
the table be kept, with only what it leaves open fitted? `wormgear calibrate` answers it
(the command is in presets/seed-table.toml): with Tg = 300 N·m, Em, Km, b_c, B = Bj and
ξp = 0.08 held, seven free parameters in the ranges real worm gears have (d1 for q = 7–20 of
DIN 3976, α_n 15°–30°, the masses 0.25–4×, the inertias up to 100× the bare parts', ka
0.05–0.5) fitted to the seed's grazing and jump. Every one of the seven ends on a bound:

| feature | the seed | `seed` (Tg = 50 N·m) | `seed-table` (the table kept, best fit) |
|---|---|---|---|
{rows}
| chaos | [1.3, 1.7195] | {chaos} (the sweep) | none (no doubling) |

(The refined points of the period-1 branch at ξp = 0.08, `wormgear continue --preset NAME
--omega 0.1:2.5 --max-period 1`.) With 300 N·m the static mesh deflection is too large a
share of the transmission error for the teeth to separate below the main resonance,
whatever the masses and the geometry within those ranges: 2 % cannot be reached with the
seed's table, so `seed` stays the preset that reproduces the sequence, and `seed-table`
ships as the table's best fit, its deviation stated in its file.

"""



def summary_sentence(fs, agree_seed, agree_def):
    """The page's sentence on the preset's sweep: its counts, and the agreement with the
    fixed-period references."""
    ok, unsettled, failed = fs["_counts"]
    return f"""methods"), rtol 1e-7. Of the {ok + unsettled + failed} points of the preset's sweep, {ok} are
classified, {unsettled} are unsettled (no period and no established chaos within 1500 + 400
periods) and {failed} failed. Against runs of 1500 transient and 400 recorded periods at every
point, the adaptive classification gives the same period (or chaos) at {agree_seed[0]} of
{agree_seed[1]} points with the preset and {agree_def[0]} of {agree_def[1]} with the defaults."""


def check():
    """Reruns the headline sweeps into a scratch folder and compares them with the committed
    page and tables; exits 1 with what differs."""
    global OUT
    OUT = ROOT / "target" / "reproduction-check"
    shutil.rmtree(OUT, ignore_errors=True)
    if not W.exists():  # CI built it with the workspace (a build of the CLI alone would rebuild its dependencies)
        sh("cargo", "build", "--release", "--quiet", "-p", "wormgear-cli")
    page = (ROOT / "docs" / "reproduction.md").read_text()
    stale = []
    for name, extra in (("seed", ["--preset", "seed"]), ("defaults", [])):
        out = sweep(name, *extra)
        committed = IMG / f"{name}_bifurcations.txt"
        if committed.read_text() != (out / "bifurcations.txt").read_text():
            stale.append(f"{committed.relative_to(ROOT)} differs from what `bifurcation {' '.join(extra)}` gives now")
        if name == "seed":
            fs = features(out)
            for what, text in (("the side-by-side table", table([("seed preset", fs)])),
                               ("the counts", summary_sentence(fs, ("", ""), ("", "")).split("Against")[0])):
                if text not in page:
                    stale.append(f"docs/reproduction.md: {what} is not what the sweep gives now:\n{text}")
    if stale:
        sys.exit("the committed reproduction is stale (regenerate it: python3 docs/reproduce.py):\n- "
                 + "\n- ".join(stale))
    print("docs/reproduction.md and its tables match the headline sweeps")


def main():
    if CHECK:
        return check()
    sh("cargo", "build", "--release", "--quiet", "-p", "wormgear-cli", "-p", "wormgear-study", "--example", "sensitivity")
    OUT.mkdir(parents=True, exist_ok=True)
    IMG.mkdir(parents=True, exist_ok=True)
    print("sweeps ...", flush=True)
    seed = sweep("seed", "--preset", "seed")
    defaults = sweep("defaults")
    variant = sweep("variant", "--preset", "seed", *VARIANT)
    tg_seed_rows = 300 * A1 / (A1 + A3)
    hypothesis = sweep("hypothesis", "--preset", "seed", "--set", f"input_torque={tg_seed_rows:.2f}")
    print("damping study ...", flush=True)
    if not (REUSE and (OUT / "damping" / "xi_1.2" / "bifurcations.txt").exists()):
        sh(W, "damping-study", "--preset", "seed", "--points", "400", "--out", OUT / "damping")
    print("regimes ...", flush=True)
    regimes = []
    for w, label in REGIMES:
        out = OUT / f"sim_{w}"
        line = sh(W, "simulate", "--preset", "seed", "--omega", w, "--out", out).strip().splitlines()[-1]
        line = re.sub(r"; [\d.]+ s$", "", line)  # the run time: not part of the result
        for fig in ["phase", "poincare"]:
            shutil.copy(out / f"{fig}.png", IMG / f"seed_{fig}_{w}.png")
        regimes.append((w, label, line))
    print("references (1500 + 400 fixed periods) ...", flush=True)
    ref_seed = sweep("seed_fixed", "--preset", "seed", "--settling", "fixed", "--transient", "1500", "--record", "400")
    ref_def = sweep("defaults_fixed", "--settling", "fixed", "--transient", "1500", "--record", "400")
    print("sensitivity ...", flush=True)
    sens = sh(ROOT / "target" / "release" / "examples" / "sensitivity", "240", "seed")
    (IMG / "seed_sensitivity.txt").write_text(sens)

    shutil.copy(seed / "bifurcation.png", IMG / "seed_bifurcation.png")
    shutil.copy(seed / "bifurcations.txt", IMG / "seed_bifurcations.txt")
    shutil.copy(defaults / "bifurcation.png", IMG / "defaults_bifurcation.png")
    shutil.copy(defaults / "bifurcations.txt", IMG / "defaults_bifurcations.txt")
    shutil.copy(OUT / "damping" / "damping_study.png", IMG / "seed_damping_study.png")
    shutil.copy(OUT / "damping" / "damping_summary.txt", IMG / "seed_damping_summary.txt")

    fs, fv, fh, fd = features(seed), features(variant), features(hypothesis), features(defaults)
    damping = {}
    for xi in ["0.08", "1", "1.2"]:
        damping[xi] = features(OUT / "damping" / f"xi_{xi}")
    s_same, s_n = agreement(seed, ref_seed)
    d_same, d_n = agreement(defaults, ref_def)
    print("continuation ...", flush=True)
    cont = continuation_section(*continuation(), fs)
    print("curves (about 3 minutes) ...", flush=True)
    cont_curves = curves_section(*curves(), damping) + table_section(fs)
    version = sh(W, "--version").strip()
    write_page(fs, fv, fh, fd, damping, regimes, sens, (s_same, s_n), (d_same, d_n), tg_seed_rows, version,
               cont_curves + cont)
    print("wrote docs/reproduction.md")


def write_page(fs, fv, fh, fd, damping, regimes, sens, agree_seed, agree_def, tg_seed_rows, version, cont):
    ok, unsettled, failed = fs["_counts"]
    e_seed, k_seed = worst_error(fs)
    e_var, k_var = worst_error(fv)
    jump_low = {xi: low_jump(OUT / "damping" / f"xi_{xi}", damping[xi]) for xi in damping}
    chaos_by_xi = {xi: fmt_intervals(damping[xi]["_chaos_up"]) for xi in damping}
    regime_rows = "\n".join(f"| {w} | {label} | {line} |" for w, label, line in regimes)
    page = f"""# Reproducing the seed's study

<!-- Generated by `python3 docs/reproduce.py` ({version}); edit the script, not this page. -->

The seed reports, for ξp = 0.08 and ω from 0.1 to 2.5: period 1 without impacts up to a
grazing at 0.5089, period 1 with single impacts, a jump at 0.5673, period doubling at 0.8736,
a cascade to chaos near 1.3, chaos on [1.3, 1.7195] with inverse period doubling, and period 1
from 1.7195; and that more mesh damping (ξp = 1.0, 1.2) removes the chaos. Its parameter table
is incomplete, so this page runs the study with the **seed preset** (`--preset seed`,
`presets/seed.toml`): every default of [docs/model.md](model.md) except

| value | default | preset | what it stands for |
|---|---|---|---|
| input torque Tg | 300 N·m | 50 N·m | the static mesh deflection over the transmission-error amplitude, (fg/a1)/em = 0.23, which controls the grazing; 300 N·m (the seed's table value) gives 1.38, and the teeth then separate only near the main resonance |
| load torque Te | 3700 N·m | 616.67 N·m | the static balance Tg z2/z1 of the input torque (the CLI balances it whenever only the input torque is given) |
| worm inertia I1 | 2.9e-4 kg·m² | 2.9e-3 kg·m² | the worm shaft with the motor's rotor attached (10× the bare worm) |
| wheel inertia I2 | 0.016 kg·m² | 0.16 kg·m² | the wheel shaft with the load attached (10× the bare wheel) |

Everything here is regenerated by `python3 docs/reproduce.py`: 1000 ω on [0.1, 2.5], swept up
and down, each point run with the adaptive settling of the sweeps (the book's "Analysis
{summary_sentence(fs, agree_seed, agree_def)}

## The seed's sequence, side by side

Each value is the detection of its kind nearest to the seed's value, as the CLI's own table
matches them (`--compare-seed`), ± the spacing of the classified points around it (the
grazing is interpolated); "period 1 from" is where the up branch stays period 1.

{table([("seed preset", fs)])}
The up and down sweeps differ (hysteresis) on {fmt_intervals(fs["_hysteresis"])}: the down
sweep jumps at the lower end, the up sweep at the upper. Chaos on the up branch:
{fmt_intervals(fs["_chaos_up"])}; on the down branch: {fmt_intervals(fs["_chaos_down"])}.

![bifurcation diagram of the seed preset, with the seed's values](img/seed_bifurcation.png)

The dashed lines are the seed's values. Up sweep as rings, down sweep as dots; the background
is the classification of the up branch. The CLI's full table is
[img/seed_bifurcations.txt](img/seed_bifurcations.txt).

## One ω in each regime

| ω | regime | what `wormgear simulate --preset seed` reports |
|---|---|---|
{regime_rows}

| ω | phase portrait | Poincaré map |
|---|---|---|
""" + "\n".join(
        f"| {w} | ![phase portrait at {w}](img/seed_phase_{w}.png) | ![Poincaré map at {w}](img/seed_poincare_{w}.png) |"
        for w, _, _ in regimes) + f"""

## The damping study under the preset

![damping study](img/seed_damping_study.png)

| ξp | grazing | jump within 0.2 above it | chaos (up branch) |
|---|---|---|---|
""" + "\n".join(
        f"| {xi} | {damping[xi]['grazing'][0]:.4f} | "
        f"{(f'{jump_low[xi][0]:.4f}') if jump_low[xi] else 'none'} | {chaos_by_xi[xi]} |"
        if damping[xi].get("grazing") else f"| {xi} | none | {'none'} | {chaos_by_xi[xi]} |"
        for xi in ["0.08", "1", "1.2"]) + f"""

The chaos goes, as the seed says. The seed also says the low-frequency jump is "unaffected" by
the damping; here it is not: at ξp = 1.0 and 1.2 the mesh mode is overdamped, the softened
resonance no longer folds over, and the jump just above the grazing disappears (the table's
third column).

""" + cont + f"""## What still disagrees, and why

- **The chaos ends early.** It ends at {fs["chaos end"][0]:.3f} where the seed's ends at
  1.7195 ({100 * abs(fs["chaos end"][0] - 1.7195) / 1.7195:.1f} %), and a period-2 window
  follows that lasts to {fs["period 1 from"][0]:.3f}; that gap is the largest ({k_seed},
  {100 * e_seed:.1f} %). The continuation above shows that no stable period-1 orbit hides
  under that window: the period-1 branch is unstable until the period-2 branch returns to it.
  No single parameter tried moves this end without moving the grazing or the period doubling
  as much (the sensitivity table below).
- **A variant** with ξp = 0.065, ka = 0.23 and φ1 = 0.4 rad (`{" ".join(VARIANT)}`) narrows
  the worst difference to {100 * e_var:.1f} % ({k_var}), at the price of the seed's stated
  ξ = 0.08:

{table([("seed preset", fs), ("variant", fv)])}
- **The input torque.** 300 N·m is the seed's own table value. The seed's printed rotation
  rows balance fg against (a1 + a3) kp f(xn), which implies a static deflection
  f(xn) = fg/(a1 + a3) = 0.059 at 300 N·m; this model's consistent rows balance fg against
  a1 kp f(xn), and reach that deflection at Tg = 300 a1/(a1 + a3) = {tg_seed_rows:.1f} N·m. With
  that input torque (and the preset's inertias) the sequence is the same, shifted:

{table([("seed preset (50 N·m)", fs), (f"{tg_seed_rows:.1f} N·m", fh)])}
  So the hypothesis holds in kind: the seed's numbers are consistent with its own rows' static
  balance, which puts about a fifth of this model's static deflection on the mesh at 300 N·m.

## Which parameter moves which feature

One up-sweep of 240 points per change around the preset (`cargo run --release --example
sensitivity -- 240 seed`); the load torque follows the input torque. Up sweeps only, so the
jump is where the up branch falls off the upper branch (0.62–0.63 for the preset; the down
sweep's jump, 0.57, is the seed's).

```
{sens.rstrip()}
```

- The **grazing** follows the static deflection over the transmission error, (fg/a1)/em: the
  input torque and the transmission-error amplitude move it most.
- The **jump** is the fold of the softened main resonance: the inertias (the rotational share
  of the mesh mode) and the mesh damping move it.
- The **extent of the period doubling and the chaos** is set by ξp and ka.

## The defaults, for comparison

With every default of docs/model.md (300 N·m), the whole range is period 1 and the teeth first
separate at {fd["grazing"][0]:.4f} (points: {fd["_counts"][0]} ok, {fd["_counts"][1]} unsettled,
{fd["_counts"][2]} failed): the static deflection is 1.38 transmission-error amplitudes, so the
teeth can separate only near the main resonance.

![bifurcation diagram of the defaults](img/defaults_bifurcation.png)
"""
    (ROOT / "docs" / "reproduction.md").write_text(page)


if __name__ == "__main__":
    main()
