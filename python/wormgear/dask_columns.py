"""`python -m wormgear.dask_columns --scheduler ADDRESS --spec FILE`: the Dask driver of
`wormgear map --scheduler`. It runs the map in FILE (a MapSpec's TOML) on the cluster and
prints one line per finished column, `WGCOL INDEX HEX-BYTES`, on stdout as it arrives
(other output is passed over); progress and errors go to stderr. The CLI assembles and writes the map, as it does for a local run.
"""

from __future__ import annotations

import argparse
import os
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m wormgear.dask_columns", description=__doc__)
    ap.add_argument("--scheduler", required=True, help="the Dask scheduler, e.g. tcp://host:8786")
    ap.add_argument("--spec", required=True, help="the map's spec (TOML, as MapSpec.to_toml writes it)")
    ap.add_argument(
        "--columns", help="only these columns, comma-separated, or - to read the list from stdin (a resumed map)"
    )
    ap.add_argument(
        "--timeout",
        default=os.environ.get("WORMGEAR_DASK_TIMEOUT", "30s"),
        help="how long to wait for the scheduler (default $WORMGEAR_DASK_TIMEOUT, else 30s)",
    )
    args = ap.parse_args(argv)
    try:
        from distributed import Client
    except ImportError:
        print("error: --scheduler needs dask.distributed: pip install 'dask[distributed]'", file=sys.stderr)
        return 2
    from . import MapSpec
    from ._dask import run_columns

    with open(args.spec, encoding="utf-8") as f:
        spec = MapSpec.from_toml(f.read())
    try:
        client = Client(args.scheduler, timeout=args.timeout)
    except (OSError, TimeoutError) as error:
        print(f"error: cannot reach the Dask scheduler {args.scheduler}: {error}", file=sys.stderr)
        return 2
    with client:
        workers = client.scheduler_info().get("workers", {})
        threads = sum(w.get("nthreads", 0) for w in workers.values())
        print(
            f"dask: {args.scheduler}, {len(workers)} workers ({threads} threads), dashboard {client.dashboard_link}",
            file=sys.stderr,
        )

        def emit(index: int, column: bytes) -> None:
            sys.stdout.write(f"WGCOL {index} {column.hex()}\n")
            sys.stdout.flush()

        try:
            indices = None
            if args.columns is not None:
                text = sys.stdin.read() if args.columns == "-" else args.columns
                indices = [int(j) for j in text.split(",") if j.strip()]
            run_columns(client, spec, emit, indices)
        except KeyboardInterrupt:
            return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
