#!/usr/bin/env python3
"""Regime-map benchmark (issue #12): a 200 x 50 map (omega 1.0:1.8:200 x mesh damping ratio
0.04:0.12:50 on the seed preset, both branches: 20 000 point runs) on a Dask LocalCluster
of 1 and of 2 worker processes (one thread each), next to its peer, the local rayon run on
the same number of threads, in the same process.

    .venv/bin/python benches/regime_map.py [--omega-points 200] [--values 50] [--json FILE]

Prints points per second (a point is one omega on one branch of one column), the scaling
ratio 2 workers / 1 worker, and the Dask overhead (Dask / rayon at equal cores). Every run's
map.csv is checked to be the same bytes. docs/scaling.md quotes the numbers.
"""

import argparse
import json
import os
import platform
import sys
import time

import wormgear


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--omega-points", type=int, default=200)
    ap.add_argument("--values", type=int, default=50)
    ap.add_argument("--workers", default="1,2", help="worker counts, comma-separated")
    ap.add_argument("--json", help="also write the results here")
    args = ap.parse_args()
    from distributed import Client, LocalCluster

    p = wormgear.Params.preset("seed")
    values = wormgear.grid(0.04, 0.12, args.values)
    omega = wormgear.grid(1.0, 1.8, args.omega_points)
    points = 2 * len(values) * len(omega)
    print(f"map: seed preset, omega 1.0:1.8:{len(omega)} x mesh_damping_ratio 0.04:0.12:{len(values)}, "
          f"both branches = {points} points; {os.cpu_count()} cores, {platform.processor() or platform.machine()}")
    results = {"points": points, "wormgear": wormgear.__version__, "runs": []}
    reference = None
    for n in [int(w) for w in args.workers.split(",")]:
        t0 = time.perf_counter()
        local = wormgear.regime_map(p, "mesh_damping_ratio", values, omega, threads=n)
        t_local = time.perf_counter() - t0
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                          silence_logs=40) as cluster, Client(cluster) as client:
            client.wait_for_workers(n)
            t0 = time.perf_counter()
            on_dask = wormgear.regime_map(p, "mesh_damping_ratio", values, omega, client=client)
            t_dask = time.perf_counter() - t0
        csv = local.csv()
        assert on_dask.csv() == csv, "the Dask map differs from the local one"
        reference = reference or csv
        assert csv == reference, "the map depends on the thread count"
        run = {"workers": n, "rayon_s": t_local, "dask_s": t_dask,
               "rayon_points_per_s": points / t_local, "dask_points_per_s": points / t_dask}
        results["runs"].append(run)
        print(f"{n} worker(s): rayon {t_local:7.1f} s = {points / t_local:7.0f} points/s | "
              f"dask {t_dask:7.1f} s = {points / t_dask:7.0f} points/s | dask/rayon time {t_dask / t_local:.3f}")
    runs = results["runs"]
    if len(runs) >= 2:
        base = runs[0]
        for r in runs[1:]:
            ratio = r["dask_points_per_s"] / base["dask_points_per_s"]
            ideal = r["workers"] / base["workers"]
            r["dask_scaling"] = ratio
            print(f"scaling {base['workers']} -> {r['workers']} workers: x{ratio:.2f} on Dask "
                  f"(ideal x{ideal:.0f}), x{r['rayon_points_per_s'] / base['rayon_points_per_s']:.2f} on rayon")
    print(f"per worker core: {runs[0]['dask_points_per_s']:.0f} points/s on Dask "
          f"({1e3 / runs[0]['dask_points_per_s']:.1f} ms per point)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
