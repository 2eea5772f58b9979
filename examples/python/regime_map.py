"""A regime map of the worm-gear pair, notebook style (each `# %%` is a cell in Jupyter or
VS Code; `python examples/python/regime_map.py` runs them all).

The seed's calibrated parameters, swept over the mesh frequency omega and the mesh damping
ratio: where the pair runs period-1 in contact, where the flanks separate and impact, where
period doubling leads to chaos, and where the up and down sweeps disagree (hysteresis).
Writes map.csv, map.toml, map.png and map.svg into --out (default: out/python-map).
"""

# %% Setup
import argparse
import time

import wormgear

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--out", default="out/python-map", help="output directory")
ap.add_argument("--quick", action="store_true", help="a coarse map (seconds), for a smoke test")
ap.add_argument("--scheduler", help="run on this Dask scheduler (tcp://host:8786) instead of locally")
args, _ = ap.parse_known_args()

# %% Parameters: the seed's set, everything else SI by name
p = wormgear.Params.preset("seed")
print(p)
print(f"omega_n = {p.omega_n:.1f} rad/s; omega = 1.45 is {p.engineering_units(1.45)[0]:.0f} worm rpm")

# %% One operating point first: a chaotic response with impacts
run = wormgear.simulate(p, omega=1.45, periods=200)
print(f"omega = {run.omega}: {run.impacts_per_period:.2f} impacts per period, "
      f"dynamic factor up to {run.dynamic_factor.max():.2f}")

# %% The map: omega x mesh damping ratio, each column a two-way continuation along omega
omega = wormgear.grid(1.0, 1.8, 20 if args.quick else 120)
damping = wormgear.grid(0.04, 0.12, 3 if args.quick else 17)
client = None
if args.scheduler:
    from distributed import Client

    client = Client(args.scheduler)
    print("Dask dashboard:", client.dashboard_link)
started = time.perf_counter()
m = wormgear.regime_map(p, "mesh_damping_ratio", damping, omega, client=client, out=args.out, progress=True)
seconds = time.perf_counter() - started
print(f"{m.spec.points * 2} points in {seconds:.1f} s on {m.executor}: {m.cells_ok} ok, "
      f"{m.cells_unsettled} unsettled, {m.cells_failed} failed, {m.hysteresis_cells} cells of hysteresis")

# %% The table (a pandas DataFrame when pandas is installed)
table = m.table
try:
    print(table.groupby(["branch", "motion"]).size().unstack(fill_value=0))
except AttributeError:  # a dict of numpy arrays without pandas
    from collections import Counter

    for (branch, motion), n in sorted(Counter(zip(table["branch"], table["motion"])).items()):
        print(f"{branch:5} {motion:15} {n}")

# %% The files
for f in m.files:
    print("wrote", f)
