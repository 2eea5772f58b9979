"""Regime-map columns as Dask tasks. dask.distributed does the scheduling, the retries of
tasks lost with a worker, the dashboard and the worker management; this module only submits
one task per column and collects the results as they finish (no scheduler of our own).

A task receives the map's spec as its exact TOML text and returns the column as bytes
(every number by its bits), so a column computed on any worker is the column computed here.
"""

from __future__ import annotations

import hashlib
from typing import Callable, Dict, Iterable, Optional

from . import _native


def column_task(spec_toml: str, index: int) -> bytes:
    """The body of one Dask task: column `index` of the map on one core (a worker runs as
    many tasks at once as it has threads; the GIL is released, so they run in parallel)."""
    return _native.run_column(spec_toml, index, 1)


def _reason(error: BaseException) -> str:
    text = f"{type(error).__name__}: {error}".replace("\n", " ")
    return text[:300]


def run_columns(
    client, spec, on_column: Callable[[int, bytes], None], indices: Optional[Iterable[int]] = None
) -> Dict[int, bytes]:
    """Submits every column of `spec` (or those of `indices`) to `client` and returns
    {index: column bytes}.

    Tasks are keyed by the spec's digest and the column (the dashboard names them so). A task
    that raises is retried twice (Dask's `retries`); a task whose workers keep dying ends as Dask's KilledWorker after
    `distributed.scheduler.allowed-failures` attempts. Either way the column is kept, every
    cell `failed: <reason>`, so the map stays complete and says what happened. Ctrl-C
    cancels the outstanding tasks and re-raises."""
    from distributed import as_completed

    text = spec.to_toml()
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    # The spec goes to the workers once, not inside every task.
    shared = client.scatter(text, broadcast=True)
    futures = {}
    for j in range(spec.columns) if indices is None else indices:
        fut = client.submit(column_task, shared, j, key=f"wormgear-column-{digest}-{j}", retries=2)
        futures[fut.key] = (j, fut)
    found: Dict[int, bytes] = {}
    try:
        for fut in as_completed([f for _, f in futures.values()]):
            j = futures[fut.key][0]
            try:
                column = fut.result()
            except Exception as error:  # the task's own exception, or KilledWorker
                column = _native.failed_column(spec, j, _reason(error))
            found[j] = column
            on_column(j, column)
    except KeyboardInterrupt:
        client.cancel([f for _, f in futures.values()])
        raise
    finally:
        # Release the results on the cluster once they are here.
        for _, f in futures.values():
            f.release()
    return found
