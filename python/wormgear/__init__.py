"""wormgear: the nonlinear dynamics of a worm-gear pair, from Python.

An 8-DOF bending-torsional-axial model with backlash, support clearances and time-varying
mesh stiffness, integrated in Rust (Dormand-Prince 5(4) with event location at every kink).
The numbers are those of the `wormgear` CLI, bit for bit.

    >>> import wormgear
    >>> p = wormgear.Params.preset("seed")
    >>> run = wormgear.simulate(p, omega=1.45, periods=50)
    >>> run.xn.shape
    (3201,)
    >>> summary, points = wormgear.bifurcation(p, omega=wormgear.grid(1.2, 1.7, 60))
    >>> m = wormgear.regime_map(p, "mesh_damping_ratio", wormgear.grid(0.04, 0.12, 5),
    ...                         wormgear.grid(1.0, 1.8, 40), out="map")
    >>> c = wormgear.continuation(p, (0.3, 1.2))
    >>> c.special_points[["kind", "omega", "branch"]]

Every long call releases the GIL, so Python threads run in parallel, and stops at Ctrl-C
between points. `regime_map(..., client=dask.distributed.Client(...))` runs the map's
columns as Dask tasks (docs/scaling.md).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _native
from ._errors import (
    ContinuationInterrupted,
    DivergenceError,
    MapInterrupted,
    InvalidOptionError,
    InvalidParameterError,
    StepBudgetError,
    WormgearError,
)
from ._native import MapSpec, Params, grid

__version__: str = _native.__version__

ParamsLike = Union[Params, Mapping[str, Any]]

__all__ = [
    "Params",
    "MapSpec",
    "simulate",
    "bifurcation",
    "regime_map",
    "continuation",
    "curves",
    "margins",
    "grid",
    "SimulationResult",
    "Bifurcation",
    "RegimeMap",
    "Continuation",
    "Curves",
    "Margins",
    "WormgearError",
    "InvalidParameterError",
    "InvalidOptionError",
    "DivergenceError",
    "StepBudgetError",
    "MapInterrupted",
    "ContinuationInterrupted",
    "__version__",
]


def _pandas(as_frame: Optional[bool]):
    """pandas, when it is installed and `as_frame` is not False (True insists on it)."""
    if as_frame is False:
        return None
    try:
        import pandas as pd
    except ImportError:
        if as_frame:
            raise
        return None
    return pd


def _stamped(frame, provenance: Optional[dict]):
    """`frame` carrying what produced it in `.attrs`: the wormgear version and `provenance`."""
    if provenance:
        frame.attrs.update({"wormgear": __version__, **provenance})
    return frame


def _frame(columns: dict, as_frame: Optional[bool], provenance: Optional[dict] = None):
    """A pandas DataFrame when pandas is installed (or `as_frame` is True), else the dict of
    numpy arrays itself (strings as object arrays). A DataFrame carries what produced it in
    `.attrs` (the wormgear version, the parameters and the options)."""
    pd = _pandas(as_frame)
    if pd is not None:
        return _stamped(pd.DataFrame(columns), provenance)
    return {k: (v if isinstance(v, np.ndarray) else np.asarray(v, dtype=object)) for k, v in columns.items()}


@dataclass
class SimulationResult:
    """One simulated operating point: the record after the transient.

    Times: `tau` (dimensionless, tau = omega_n t) and `t` [s]. `states` has one row per
    sample and the columns `state_names` (the 8 coordinates in units of b_c, then their
    tau-derivatives). SI outputs: `mesh_force_N`, `dynamic_factor` (mesh force over the
    static one), `support_forces_N` (columns `support_force_names`). `xn`, `xn_dot`: the
    relative mesh displacement and velocity (units of b_c); `contact`: 0 separated, 1 drive
    side, -1 back side. `events`: every located contact event from the start, the transient's
    too (tau, surface, direction, kind), a DataFrame with pandas; `impacts_drive` and
    `impacts_back` count the record's, `transient_impacts` the transient's."""

    omega: float
    worm_rpm: float
    mesh_hz: float
    tau: np.ndarray
    t: np.ndarray
    states: np.ndarray
    state_names: list
    xn: np.ndarray
    xn_dot: np.ndarray
    P: np.ndarray
    contact: np.ndarray
    mesh_force_N: np.ndarray
    dynamic_factor: np.ndarray
    support_forces_N: np.ndarray
    support_force_names: list
    events: Any
    events_dropped: int
    impacts_drive: int
    impacts_back: int
    transient_impacts: int
    periods: int
    transient: int
    samples: int
    rtol: float
    atol: float
    method: str
    params: Params = field(repr=False)

    @property
    def impacts_per_period(self) -> float:
        """Entries into flank contact (both sides) per forcing period of the record."""
        return (self.impacts_drive + self.impacts_back) / max(self.periods, 1)

    def state(self, name: str) -> np.ndarray:
        """One column of `states` by name ("x1", "theta2_dot", ...)."""
        return self.states[:, self.state_names.index(name)]


def simulate(
    params: ParamsLike,
    omega: Optional[float] = None,
    periods: int = 100,
    transient: int = 300,
    samples: int = 64,
    *,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    method: str = "auto",
    events: bool = True,
    as_frame: Optional[bool] = None,
) -> SimulationResult:
    """Simulates one operating point as `wormgear simulate` does, to the same bits.

    omega: the dimensionless mesh frequency (None: the parameters' worm_speed).
    periods: forcing periods recorded after `transient` discarded ones, `samples` per period
    (the record has periods * samples + 1 samples, the section every `samples`-th).
    rtol/atol: tolerances (defaults 1e-8 and rtol/100); method: "auto", "dopri5", "dop853".

    Raises InvalidParameterError / InvalidOptionError (ValueError) for bad input and
    DivergenceError or StepBudgetError if the integration fails."""
    p = params if isinstance(params, Params) else Params.from_dict(dict(params))
    d = _native.simulate(
        p, omega, periods, transient, samples, rtol=rtol, atol=atol, method=method, events=events
    )
    d["events"] = _frame(d["events"], as_frame, {"params": p.to_dict(), "omega": d["omega"]})
    return SimulationResult(params=p, **d)


class Bifurcation(NamedTuple):
    """A sweep's results: `summary` has one row per (omega, branch), the columns of the CLI's
    summary.csv (plus `detail`, a failure's whole message); `points` one row per section
    point (omega, branch, xn, xn_dot, worm_rpm, mesh_hz). Each is a pandas DataFrame when
    pandas is installed, else a dict of numpy arrays."""

    summary: Any
    points: Any


def _with_settings(*sections):
    """A decorator giving `fn`, which takes settings as `**settings`, the settings of each
    (title, table) section as keyword-only parameters of its signature and a section of its
    docstring, from the one table the CLI's flags and the files use too."""
    import inspect

    def decorate(fn):
        sig = inspect.signature(fn)
        params = [p for p in sig.parameters.values() if p.kind is not inspect.Parameter.VAR_KEYWORD]
        doc = fn.__doc__ or ""
        for title, table in sections:
            lines = []
            for s in table:
                params.append(inspect.Parameter(s["name"], inspect.Parameter.KEYWORD_ONLY, default=None))
                choices = f" ({', '.join(repr(c) for c in s['choices'])})" if s.get("choices") else ""
                lines.append(f"    {s['name']}{choices}, default {s['default']}: {s['help']}.")
            doc += f"\n\n    {title} (None or absent: the default):\n" + "\n".join(lines)
        fn.__signature__ = sig.replace(parameters=params)
        fn.__doc__ = doc
        return fn

    return decorate


# The sweep settings (`_native.SWEEP_SETTINGS`) as keywords.
_with_sweep_settings = _with_settings(("Sweep settings", _native.SWEEP_SETTINGS))


@_with_sweep_settings
def bifurcation(
    params: ParamsLike,
    omega: Sequence[float],
    both_directions: bool = True,
    *,
    progress: Optional[Callable[[int, int], None]] = None,
    as_frame: Optional[bool] = None,
    **settings: Any,
) -> Bifurcation:
    """A bifurcation sweep over the ascending `omega` grid as `wormgear bifurcation` runs it
    (each branch one seamless continuation, so the result is the same on any machine).

    both_directions: sweep down as well as up (jumps and hysteresis show).
    progress(done, total) is called after every point. A point whose integration fails is
    kept with status "failed: ..." and its branch continues from the static equilibrium;
    only bad input raises."""
    p = params if isinstance(params, Params) else Params.from_dict(dict(params))
    summary, points = _native.bifurcation(
        p, [float(w) for w in omega], both_directions, progress=progress, **settings
    )
    provenance = {"params": p.to_dict(), "options": dict(both_directions=both_directions, **settings)}
    return Bifurcation(_frame(summary, as_frame, provenance), _frame(points, as_frame, provenance))


@dataclass
class RegimeMap:
    """A regime map: `table` has one row per (value, branch, omega) with the columns of
    map.csv (and `regime`, the chart's class); a DataFrame with pandas. `complete` is False
    for the partial map of an interrupted run (`MapInterrupted.partial`); `files` lists what
    `out=` wrote (map.csv, map.toml, map.png, map.svg)."""

    spec: MapSpec
    columns: list
    table: Any
    complete: bool
    executor: str
    files: list
    cells_ok: int
    cells_unsettled: int
    cells_failed: int
    hysteresis_cells: int

    def csv(self) -> str:
        """map.csv's text (the CLI's `wormgear map` writes the same bytes)."""
        return _native.map_csv(self.spec, self.columns)

    def write(self, out: str) -> list:
        """Writes map.csv, map.toml, map.png and map.svg into the directory `out`."""
        self.files = _native.write_map(self.spec, self.columns, str(out), self.executor)
        return self.files


def _progress_printer(total: int) -> Callable[[int], None]:
    """A column count on stderr: rewritten in place on a terminal, else a line per tenth."""
    done = [0]
    started = time.perf_counter()
    tty = sys.stderr.isatty()

    def tick(_index: int) -> None:
        done[0] += 1
        k = done[0]
        text = f"wormgear map: {k}/{total} columns, {time.perf_counter() - started:.0f} s"
        if tty:
            print("\r" + text, end="\n" if k == total else "", file=sys.stderr, flush=True)
        elif k == total or k * 10 // total != (k - 1) * 10 // total:
            print(text, file=sys.stderr, flush=True)

    return tick


@_with_sweep_settings
def regime_map(
    params: ParamsLike,
    param: str,
    values: Sequence[float],
    omega: Sequence[float],
    *,
    client: Any = None,
    threads: Optional[int] = None,
    out: Optional[str] = None,
    progress: bool = False,
    on_column: Optional[Callable[[int, bytes], None]] = None,
    as_frame: Optional[bool] = None,
    **settings: Any,
) -> RegimeMap:
    """A regime map of omega against the parameter `param` (an SI name), the twin of
    `wormgear map --omega ... --param NAME=...`: one column per value of `values`
    (ascending), each a two-way continuation along the ascending `omega` grid.

    Without `client` the columns run here on rayon (`threads`, default one per core); with
    `client` (a dask.distributed.Client) each column is one Dask task, and results stream
    back as they finish (`on_column(index, column_bytes)`, `progress` prints a count). The
    map is the same bytes either way, and on any number of threads or workers. A task lost
    with its worker is rerun by Dask; one that cannot run at all, or a point that diverges,
    is reported in the status column ("failed: ..."), never lost.

    out: a directory to write map.csv, map.toml, map.png and map.svg into."""
    p = params if isinstance(params, Params) else Params.from_dict(dict(params))
    spec = MapSpec(p, param, [float(v) for v in values], [float(w) for w in omega], **settings)
    tick = _progress_printer(spec.columns) if progress else None
    finished: dict = {}

    def seen(index: int, column: bytes) -> None:
        finished[index] = column
        if tick:
            tick(index)
        if on_column:
            on_column(index, column)

    if client is None:
        executor = f"local, {threads} threads" if threads else "local, one thread per core"
    else:
        executor = f"dask {getattr(client.scheduler, 'address', client)}"
    try:
        if client is None:
            _native.run_map(spec, threads, seen)
        else:
            from ._dask import run_columns

            run_columns(client, spec, seen)
    except KeyboardInterrupt:
        partial = _assemble(spec, finished, executor, as_frame)
        if out is not None:
            partial.write(out)
        raise MapInterrupted(partial) from None
    result = _assemble(spec, finished, executor, as_frame)
    if out is not None:
        result.write(out)
    return result


def _assemble(spec: MapSpec, finished: dict, executor: str, as_frame: Optional[bool]) -> RegimeMap:
    columns = [finished[j] for j in sorted(finished)]
    ok, unsettled, failed, hysteresis = _native.map_tally(spec, columns)
    return RegimeMap(
        spec=spec,
        columns=columns,
        table=_frame(_native.map_table(spec, columns), as_frame, {"spec": spec.to_toml(), "executor": executor}),
        complete=len(columns) == spec.columns,
        executor=executor,
        files=[],
        cells_ok=ok,
        cells_unsettled=unsettled,
        cells_failed=failed,
        hysteresis_cells=hysteresis,
    )


def _csv_frame(text: Optional[str], as_frame: Optional[bool], provenance: dict):
    """A CSV table of the native code as a DataFrame (pandas reads it), or a dict of numpy
    arrays: numbers as floats (an empty field is NaN), `true`/`false` as bools, else
    strings."""
    if text is None:
        return None
    import io

    pd = _pandas(as_frame)
    if pd is not None:
        return _stamped(pd.read_csv(io.StringIO(text), keep_default_na=False, na_values=[""]), provenance)
    import csv

    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    columns = {}
    for j, name in enumerate(header):
        cells = [r[j] for r in body]
        if cells and all(c in ("true", "false") for c in cells):
            columns[name] = np.array([c == "true" for c in cells])
            continue
        try:
            columns[name] = np.array([float(c) if c else np.nan for c in cells])
        except ValueError:
            columns[name] = np.asarray(cells, dtype=object)
    return columns


@dataclass
class Continuation:
    """Periodic orbits continued over an interval (`wormgear continue`'s results).

    `branch`: one row per orbit of every branch (branch.csv's columns: the parameter, branch
    id, period k, the point's kind, stability and unstable multipliers, xn at the section
    and its extremes, the section state, the multipliers by modulus and argument, the
    Liouville check, Newton's residual); `special_points`: one row per fold (LP), period
    doubling (PD), Neimark-Sacker point (NS) or grazing (GR), refined on the branch;
    `sweep_summary` and `sweep_points`: the two-way brute-force sweep over the interval (None
    without `sweep_points`). DataFrames with pandas, else dicts of numpy arrays.
    `branches`: one dict per branch (id, period, parent, orbits, first, last, ending);
    `table`: the special points as the CLI prints them; `notes`: what could not be done;
    `files`: what `out=` wrote; `complete`: False for the branches so far of an interrupted
    call (`ContinuationInterrupted.partial`)."""

    branch: Any
    special_points: Any
    sweep_summary: Any
    sweep_points: Any
    branches: list
    table: str
    notes: list
    orbits: int
    files: list
    complete: bool = True


@_with_settings(
    ("Continuation settings", _native.CONTINUATION_SETTINGS),
    ("Sweep settings, for the starting simulation and the sweep", _native.SWEEP_SETTINGS),
)
def continuation(
    params: ParamsLike,
    range: Sequence[float],
    parameter: str = "omega",
    *,
    omega: Optional[float] = None,
    start: Optional[float] = None,
    sweep_points: int = 0,
    out: Optional[str] = None,
    progress: Optional[Callable[[int, int, float], None]] = None,
    as_frame: Optional[bool] = None,
    **settings: Any,
) -> Continuation:
    """Periodic orbits followed over `range` = (min, max) by shooting and pseudo-arclength
    continuation, the twin of `wormgear continue` (the same numbers and files, bit for bit).

    parameter: "omega" (the dimensionless mesh frequency), or an SI parameter's name
    continued at the fixed `omega`. The first branch starts from a settled simulation at
    `start` (default: the interval's start); period doublings are followed onto the branch
    of twice the period up to `max_period`. sweep_points: a two-way brute-force sweep over
    the interval with this many points each way, drawn under the branches (0: none).
    out: a directory for branch.csv, special_points.csv, the sweep's files, continuation.png
    and .svg, and run.toml. progress(branch, period, value) is called after every orbit.

    Ctrl-C stops the work between orbits and raises ContinuationInterrupted (a
    KeyboardInterrupt) whose `partial` holds the orbits so far, also written to `out`."""
    p = params if isinstance(params, Params) else Params.from_dict(dict(params))
    lo, hi = (float(v) for v in range)
    d = _native.continuation(
        p, (lo, hi), parameter, omega, start, sweep_points, None if out is None else str(out),
        progress=progress, **settings
    )
    provenance = {
        "params": p.to_dict(),
        "options": dict(range=(lo, hi), parameter=parameter, omega=omega, start=start, sweep_points=sweep_points, **settings),
    }
    result = Continuation(
        branch=_csv_frame(d["branch"], as_frame, provenance),
        special_points=_csv_frame(d["special_points"], as_frame, provenance),
        sweep_summary=_csv_frame(d["sweep_summary"], as_frame, provenance),
        sweep_points=_csv_frame(d["sweep_points"], as_frame, provenance),
        branches=d["branches"],
        table=d["table"],
        notes=d["notes"],
        orbits=d["orbits"],
        files=d["files"],
        complete=not d["interrupted"],
    )
    if d["interrupted"]:
        raise ContinuationInterrupted(result) from None
    return result


@dataclass
class Curves:
    """Curves of special points in a plane (`wormgear continue --curves`'s results).

    `curves`: one row per point of every curve (curves.csv: kind LP/PD/GR, curve, period, the
    two axes by name, worm_rpm, mesh_hz, a grazing's surface, the test function's residual,
    the orbit's residual, the unstable multipliers besides the critical one, Newton's
    iterations); `codim2_points`: one row per codimension-two point (CP cusp, TP turning
    point, LPPD fold-flip, PDNS, LPGR/PDGR/GRGR meeting a grazing, EP leaving the box);
    `curve_endings`: each curve's ends and why, then the notes; `map`: the regime map drawn
    under the curves (map.csv's columns; None without one). DataFrames with pandas, else
    dicts of numpy arrays. `notes`: what started no curve; `files`: what `out=` wrote;
    `complete`: False for the curves so far of an interrupted call
    (`ContinuationInterrupted.partial`)."""

    curves: Any
    codim2_points: Any
    curve_endings: Any
    map: Any
    notes: list
    files: list
    complete: bool = True


@_with_settings(
    ("Continuation settings (the seed branches' and the curves' corrector)", _native.CONTINUATION_SETTINGS),
    ("Sweep settings, for the starting simulation and the regime map", _native.SWEEP_SETTINGS),
)
def curves(
    params: ParamsLike,
    omega: Union[float, Sequence[float]],
    parameter: str,
    range: Sequence[float],
    *,
    along: Optional[tuple] = None,
    map: Optional[Sequence[int]] = (120, 30),
    curve_points: int = 2000,
    out: Optional[str] = None,
    progress: Optional[Callable[[str, Optional[int], int, float, Optional[float]], None]] = None,
    as_frame: Optional[bool] = None,
    **settings: Any,
) -> Curves:
    """The curves of the folds (LP), period doublings (PD) and grazings (GR) found along the
    plane's first axis at the low end of `range`, followed in the plane with their
    codimension-two points: the twin of `wormgear continue --curves` (the same numbers and
    files, bit for bit).

    The plane is (omega, `parameter`) over `omega` = (min, max) by `range` = (min, max); or,
    with `along` = (name, (min, max)), (that SI parameter, `parameter`) at the fixed `omega`.
    map: the (omega points, parameter values) of the brute-force regime map drawn under the
    curves (None: none; only in an (omega, parameter) plane). out: a directory for
    curves.csv, codim2_points.csv, curve_endings.csv, map.csv, curves.png and .svg, and
    run.toml. progress("seed", branch, period, x, None) is called after every orbit of the
    seed branches, progress(kind, curve, period, x, y) after every point of a curve.

    Ctrl-C stops the work between points and raises ContinuationInterrupted (a
    KeyboardInterrupt) whose `partial` holds the curves so far, also written to `out`."""
    p = params if isinstance(params, Params) else Params.from_dict(dict(params))
    lo, hi = (float(v) for v in range)
    w = float(omega) if isinstance(omega, (int, float)) else tuple(float(v) for v in omega)
    ax = None if along is None else (str(along[0]), tuple(float(v) for v in along[1]))
    m = None if map is None else tuple(int(v) for v in map)
    d = _native.curves(
        p, w, parameter, (lo, hi), ax, m, curve_points, None if out is None else str(out),
        progress=progress, **settings
    )
    provenance = {
        "params": p.to_dict(),
        "options": dict(omega=w, parameter=parameter, range=(lo, hi), along=ax, map=m, curve_points=curve_points, **settings),
    }
    result = Curves(
        curves=_csv_frame(d["curves"], as_frame, provenance),
        codim2_points=_csv_frame(d["codim2_points"], as_frame, provenance),
        curve_endings=_csv_frame(d["curve_endings"], as_frame, provenance),
        map=_csv_frame(d["map"], as_frame, provenance),
        notes=d["notes"],
        files=d["files"],
        complete=not d["interrupted"],
    )
    if d["interrupted"]:
        raise ContinuationInterrupted(result) from None
    return result


@dataclass
class Margins:
    """Design margins of an operating point (`wormgear margins`'s results).

    `margins`: one row per answer (margins.csv: kind impact onset / jump / period doubling /
    torus; along omega, the parameter, or `range`; side below / above / free above; value,
    distance and unit; worm_rpm and distance_rpm along omega; the branch's period; a
    grazing's surface; the answer in words). `table`: as the CLI prints it. `at`: (omega,
    the parameter's value). `curves`, `codim2_points`, `curve_endings`: the curves of the
    box the range answers come from. DataFrames with pandas, else dicts of numpy arrays.
    `files`: what `out=` wrote; `complete`: False for what an interrupted call had done
    (`ContinuationInterrupted.partial`)."""

    margins: Any
    table: str
    at: tuple
    curves: Any
    codim2_points: Any
    curve_endings: Any
    files: list
    complete: bool = True


@_with_settings(
    ("Continuation settings (max_period defaults to 2 here)", _native.CONTINUATION_SETTINGS),
    ("Sweep settings, for the starting simulations", _native.SWEEP_SETTINGS),
)
def margins(
    params: ParamsLike,
    parameter: str,
    range: Optional[Sequence[float]] = None,
    *,
    omega: Sequence[float] = (0.1, 2.5),
    curve_points: int = 2000,
    out: Optional[str] = None,
    progress: Optional[Callable[[str, Optional[int], int, float, Optional[float]], None]] = None,
    as_frame: Optional[bool] = None,
    **settings: Any,
) -> Margins:
    """The design margins of the operating point of `params` (its worm_speed, and the value
    of `parameter`): the twin of `wormgear margins` (the same files, bit for bit).

    For each kind of boundary (impact onset, jump, period doubling, torus): the nearest one
    below and above the operating point along omega (at the parameter's value) and along
    the parameter (at the operating omega), from the continuations through the operating
    point; and the parameter value above which the speed range `omega` = (min, max) is free
    of it, from the curves of the box `omega` x `range` (default: a quarter to four times
    the value). progress is called as by `curves`. Ctrl-C raises ContinuationInterrupted."""
    p = params if isinstance(params, Params) else Params.from_dict(dict(params))
    r = None if range is None else tuple(float(v) for v in range)
    w = tuple(float(v) for v in omega)
    d = _native.margins(p, parameter, r, w, curve_points, None if out is None else str(out),
                        progress=progress, **settings)
    provenance = {
        "params": p.to_dict(),
        "options": dict(parameter=parameter, range=r, omega=w, curve_points=curve_points, **settings),
    }
    result = Margins(
        margins=_csv_frame(d["margins"], as_frame, provenance),
        table=d["table"],
        at=tuple(d["at"]),
        curves=_csv_frame(d["curves"], as_frame, provenance),
        codim2_points=_csv_frame(d["codim2_points"], as_frame, provenance),
        curve_endings=_csv_frame(d["curve_endings"], as_frame, provenance),
        files=d["files"],
        complete=not d["interrupted"],
    )
    if d["interrupted"]:
        raise ContinuationInterrupted(result) from None
    return result
