"""Type stubs of the extension module `wormgear._native` (python/src/lib.rs). Use the
package's functions (`wormgear.simulate`, `bifurcation`, `regime_map`); these are what they
call."""

from typing import Any, Callable, Literal, Mapping, Optional, Sequence, TypedDict, Union

from typing_extensions import Unpack

import numpy as np

__version__: str
WORMGEAR_VERSION: str
SWEEP_SETTINGS: list[dict[str, Any]]
"""The sweep settings: one dict per setting (name, default, help, choices), the table the
CLI's flags, run.toml and map.toml use too."""

CONTINUATION_SETTINGS: list[dict[str, Any]]
"""The continuation settings: one dict per setting (name, default, help), the names of the
CLI's `continue` flags (with `_` for `-`) and of run.toml's keys."""

# BEGIN sweep settings (generated from SWEEP_SETTINGS by tests/python/test_package.py)
class SweepSettings(TypedDict, total=False):
    """The sweep settings, by the names of the CLI's flags (None or absent: the default)."""

    rtol: Optional[float]
    """Relative tolerance of the solver (default 1e-7)."""
    atol: Optional[float]
    """Absolute tolerance of the solver (units of b_c) (default rtol / 100)."""
    method: Optional[Literal["auto", "dopri5", "dop853"]]
    """The Runge-Kutta pair: auto (DOP853 below rtol 3e-9, where it is cheaper; else Dormand-Prince 5(4)), dopri5 or dop853 (default auto)."""
    settling: Optional[Literal["adaptive", "fixed"]]
    """adaptive (each point runs until its answer is known) or fixed (exactly --transient then --record periods) (default adaptive)."""
    transient: Optional[int]
    """Most forcing periods of transient per point (adaptive: it ends when the Poincare section has settled, or here unless it is visibly converging; a transient far from any recurrence is recorded after a third of this; fixed: exactly this many). Doubled for a start from equilibrium (default 300)."""
    transient_converging: Optional[int]
    """Most forcing periods of transient for a point whose section is visibly converging (a slow spiral towards an orbit near a bifurcation); adaptive settling only (default 1500)."""
    record: Optional[int]
    """Most forcing periods recorded per point (adaptive: until the period is confirmed or chaos is established; fixed: exactly this many) (default 400)."""
    lyapunov: Optional[Literal["auto", "always", "never"]]
    """When the Lyapunov twin runs: auto (only where no period settled, where it decides chaos), always, or never (default auto)."""
# END sweep settings

class WormgearError(Exception):
    """Base class of every wormgear error; `field` names the parameter or option at fault."""

    field: Optional[str]

class InvalidParameterError(WormgearError, ValueError): ...
class InvalidOptionError(WormgearError, ValueError): ...
class DivergenceError(WormgearError, ArithmeticError): ...
class StepBudgetError(WormgearError, RuntimeError): ...

class Params:
    """The model's SI parameters by name; every value checked when set (a ValueError,
    `InvalidParameterError`, naming the field). Round-trips exactly through `to_dict` /
    `from_dict`, `to_toml` / `from_toml` and pickle."""

    def __init__(self, **values: Union[float, str]) -> None: ...
    @staticmethod
    def names() -> list[str]:
        """Every name Params takes: the SI parameters, then `formulation`."""
    @staticmethod
    def describe() -> list[dict[str, Any]]:
        """One dict per parameter: name, symbol, unit, default, description."""
    @staticmethod
    def preset(name: str) -> Params:
        """A shipped parameter set ("seed")."""
    @staticmethod
    def from_dict(values: Mapping[str, Union[float, str]]) -> Params: ...
    @staticmethod
    def from_toml(text: str) -> Params:
        """The defaults with the `name = value` pairs of `text` (run.toml and map.toml load)."""
    def to_dict(self) -> dict[str, Union[float, str]]: ...
    def to_toml(self) -> str: ...
    def validate(self) -> None:
        """Checks the whole model (InvalidParameterError if it cannot be integrated)."""
    def copy(self) -> Params: ...
    @property
    def omega(self) -> float:
        """The dimensionless mesh frequency of worm_speed."""
    @property
    def omega_n(self) -> float:
        """The reference frequency omega_n [rad/s]."""
    def engineering_units(self, omega: float) -> tuple[float, float]:
        """(worm speed [rpm], mesh frequency [Hz]) of a dimensionless omega."""
    def with_omega(self, omega: float) -> Params:
        """A copy whose worm_speed gives `omega`."""
    def __getattr__(self, name: str) -> Any: ...
    def __setattr__(self, name: str, value: Union[float, str]) -> None: ...

    # The SI parameters (Params.describe() has units and descriptions).
    characteristic_length: float
    backlash: float
    support_clearance: float
    input_torque: float
    load_torque: float
    load_torque_fluctuation: float
    transmission_error_amplitude: float
    transmission_error_phase: float
    mesh_stiffness: float
    mesh_stiffness_fluctuation: float
    mesh_stiffness_phase: float
    mesh_damping_ratio: float
    normal_module: float
    worm_threads: float
    wheel_teeth: float
    worm_pitch_diameter: float
    normal_pressure_angle: float
    worm_mass: float
    worm_inertia: float
    wheel_mass: float
    wheel_inertia: float
    worm_support_stiffness_x: float
    worm_support_stiffness_y: float
    worm_support_stiffness_z: float
    wheel_support_stiffness_x: float
    wheel_support_stiffness_y: float
    wheel_support_stiffness_z: float
    support_damping_ratio: float
    worm_torsional_damping_ratio: float
    wheel_torsional_damping_ratio: float
    natural_frequency: float
    worm_speed: float
    initial_worm_speed: float
    formulation: str

ParamsLike = Union[Params, Mapping[str, Union[float, str]]]

class MapSpec:
    """What a regime map sweeps, checked in full when made; pickles by its exact TOML."""

    def __init__(
        self,
        params: ParamsLike,
        parameter: str,
        values: Sequence[float],
        omega: Sequence[float],
        **settings: Unpack[SweepSettings],
    ) -> None: ...
    @staticmethod
    def from_toml(text: str) -> MapSpec: ...
    def to_toml(self) -> str: ...
    @property
    def parameter(self) -> str: ...
    @property
    def values(self) -> list[float]: ...
    @property
    def omega(self) -> list[float]: ...
    @property
    def params(self) -> Params: ...
    @property
    def columns(self) -> int: ...
    @property
    def points(self) -> int: ...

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
) -> dict[str, Any]: ...
def bifurcation(
    params: ParamsLike,
    omega: Sequence[float],
    both_directions: bool = True,
    *,
    progress: Optional[Callable[[int, int], object]] = None,
    **settings: Unpack[SweepSettings],
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]: ...
def continuation(
    params: ParamsLike,
    range: tuple[float, float],
    parameter: str = "omega",
    omega: Optional[float] = None,
    start: Optional[float] = None,
    sweep_points: Optional[int] = None,
    out: Optional[str] = None,
    *,
    progress: Optional[Callable[[int, int, float], object]] = None,
    **settings: Any,
) -> dict[str, Any]:
    """Periodic orbits continued in `parameter` over `range` (`wormgear continue`): the
    texts of branch.csv and special_points.csv (`branch`, `special_points`), the sweep's
    (`sweep_summary`, `sweep_points`, None without one), `branches`, `table`, `notes`,
    `orbits` and `files` (what `out` got). `settings`: the continuation settings
    (CONTINUATION_SETTINGS) and the sweep settings (SWEEP_SETTINGS)."""
def curves(
    params: ParamsLike,
    omega: Union[float, tuple[float, float]],
    parameter: str,
    range: tuple[float, float],
    along: Optional[tuple[str, tuple[float, float]]] = None,
    map: Optional[tuple[int, int]] = None,
    curve_points: Optional[int] = None,
    out: Optional[str] = None,
    *,
    progress: Optional[Callable[..., object]] = None,
    **settings: Any,
) -> dict[str, Any]:
    """Curves of special points in a plane (`wormgear continue --curves`): the texts of
    curves.csv, codim2_points.csv, curve_endings.csv and map.csv (`curves`,
    `codim2_points`, `curve_endings`, `map`: None without one), `notes`, `files` (what
    `out` got) and `interrupted`."""
def margins(
    params: ParamsLike,
    parameter: str,
    range: Optional[tuple[float, float]] = None,
    omega: tuple[float, float] = (0.1, 2.5),
    curve_points: Optional[int] = None,
    out: Optional[str] = None,
    *,
    progress: Optional[Callable[..., object]] = None,
    **settings: Any,
) -> dict[str, Any]:
    """Design margins of the operating point (`wormgear margins`): margins.csv's text
    (`margins`), the printed `table`, the curves' tables, `at`, `files`, `interrupted`."""
def grid(min: float, max: float, points: int) -> list[float]:
    """`points` values from min to max inclusive, as the CLI computes MIN:MAX:POINTS."""
def run_column(spec_toml: str, index: int, threads: int = 1) -> bytes:
    """Column `index` of the map whose spec is `spec_toml` (a Dask task's body), on
    `threads` cores (1: a Dask task is one thread's work)."""
def failed_column(spec: MapSpec, index: int, reason: str) -> bytes: ...
def run_map(
    spec: MapSpec, threads: Optional[int] = None, on_column: Optional[Callable[[int, bytes], object]] = None
) -> list[bytes]: ...
def map_csv(spec: MapSpec, columns: Sequence[bytes]) -> str: ...
def map_table(spec: MapSpec, columns: Sequence[bytes]) -> dict[str, np.ndarray]: ...
def map_tally(spec: MapSpec, columns: Sequence[bytes]) -> tuple[int, int, int, int]: ...
def write_map(spec: MapSpec, columns: Sequence[bytes], out: str, executor: str) -> list[str]: ...
