"""The Python package `wormgear` (python/, PyO3): parameters, simulate, bifurcation and
regime maps, checked against the CLI to the bit, against hand-made expectations, and for
the GIL being released."""

import csv
import os
import math
import pickle
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

import wormgear

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "target" / "release" / "wormgear"


def cli(*args, check=True):
    if not CLI.is_file():
        raise FileNotFoundError(f"{CLI} is missing: run `cargo build --release -p wormgear-cli` first")
    r = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"wormgear {' '.join(map(str, args))}: rc {r.returncode}\n{r.stderr}")
    return r


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    """A CSV field as the CLI wrote it: Rust's shortest round-trip form, empty for none."""
    return math.nan if text == "" else float(text)


def same_bits(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


# --- Params ---------------------------------------------------------------------------------


def test_every_si_parameter_is_there_by_name_with_its_cli_default():
    table = {row["name"]: row for row in wormgear.Params.describe()}
    cli_toml = cli("params", "--toml").stdout
    cli_values = wormgear.Params.from_toml(cli_toml)
    p = wormgear.Params()
    assert set(wormgear.Params.names()) == set(table) | {"formulation"}
    for name, row in table.items():
        assert getattr(p, name) == row["default"] == getattr(cli_values, name), name
        assert row["unit"] and row["description"]


def test_bad_values_raise_value_errors_that_name_the_field():
    with pytest.raises(ValueError) as e:
        wormgear.Params(mesh_damping_ratio=-0.5)
    assert isinstance(e.value, wormgear.InvalidParameterError)
    assert e.value.field == "mesh_damping_ratio" and "mesh_damping_ratio" in str(e.value)
    p = wormgear.Params()
    with pytest.raises(wormgear.InvalidParameterError) as e:
        p.backlash = float("nan")
    assert e.value.field == "backlash"
    assert p.backlash == wormgear.Params().backlash, "a refused value changes nothing"
    with pytest.raises(ValueError) as e:
        wormgear.Params(mesh_dampin_ratio=0.1)
    assert e.value.field == "mesh_dampin_ratio"
    with pytest.raises(wormgear.InvalidParameterError, match="must be a number") as e:
        wormgear.Params(load_torque="heavy")
    assert e.value.field == "load_torque"
    with pytest.raises(AttributeError, match="no parameter `nonsense`"):
        _ = p.nonsense
    with pytest.raises(ValueError, match="formulation"):
        p.formulation = "newtonian"
    # Each value is fine alone; the model as a whole is checked too.
    q = wormgear.Params(natural_frequency=1e-300)
    with pytest.raises(wormgear.InvalidParameterError):
        q.validate()


def test_dict_toml_and_pickle_round_trips_are_exact_and_agree_with_the_cli(tmp_path):
    p = wormgear.Params.preset("seed")
    p.load_torque = 0.1 + 0.2  # not a short decimal
    p.mesh_stiffness_phase = 1.0 / 3.0
    p.formulation = "seed-literal"
    d = p.to_dict()
    assert d["formulation"] == "seed-literal" and d["load_torque"] == 0.1 + 0.2
    for back in (
        wormgear.Params.from_dict(d),
        wormgear.Params(**d),
        wormgear.Params.from_toml(p.to_toml()),
        pickle.loads(pickle.dumps(p)),
    ):
        assert back == p
        for name in wormgear.Params.names():
            a, b = getattr(back, name), getattr(p, name)
            assert a == b and (not isinstance(a, float) or math.copysign(1, a) == math.copysign(1, b)), name
    # The CLI reads the Python TOML and writes it back unchanged.
    f = tmp_path / "p.toml"
    f.write_text(p.to_toml())
    assert cli("params", "--params", f, "--toml").stdout == p.to_toml()
    assert wormgear.Params.preset("seed") == wormgear.Params.from_toml(cli("params", "--preset", "seed", "--toml").stdout)
    with pytest.raises(wormgear.InvalidOptionError, match="unknown preset"):
        wormgear.Params.preset("nope")


def test_an_input_torque_alone_gets_the_static_balance_as_in_the_cli():
    with pytest.warns(UserWarning, match="static balance"):
        p = wormgear.Params(input_torque=20)
    cli_p = wormgear.Params.from_toml(cli("params", "--set", "input_torque=20", "--toml").stdout)
    assert p == cli_p and p.load_torque == 20 * p.wheel_teeth / p.worm_threads
    # Both given: as given.
    q = wormgear.Params(input_torque=20, load_torque=100)
    assert q.load_torque == 100


def test_engineering_units_by_hand():
    p = wormgear.Params()
    omega_n = p.omega_n
    w = 1.3
    rpm, hz = p.engineering_units(w)
    assert hz == pytest.approx(w * omega_n / (2 * math.pi), rel=1e-15)
    assert rpm == pytest.approx(hz / p.worm_threads * 60, rel=1e-15)
    assert p.with_omega(w).omega == pytest.approx(w, rel=1e-14)


# --- simulate -------------------------------------------------------------------------------


def test_simulate_gives_the_cli_numbers_bit_for_bit(tmp_path):
    out = tmp_path / "sim"
    cli("simulate", "--preset", "seed", "--omega", 1.45, "--periods", 20, "--transient", 40, "--samples", 16, "--out", out)
    rows = read_csv(out / "timeseries.csv")
    r = wormgear.simulate(wormgear.Params.preset("seed"), omega=1.45, periods=20, transient=40, samples=16, as_frame=False)
    assert len(rows) == len(r.tau) == 20 * 16 + 1
    col = lambda name: [number(row[name]) for row in rows]
    assert same_bits(r.tau, col("tau"))
    assert same_bits(r.t, col("t_s"))
    for k, name in enumerate(r.state_names):
        assert same_bits(r.states[:, k], col(name)), name
    for name in ("xn", "xn_dot", "P", "mesh_force_N", "dynamic_factor"):
        assert same_bits(getattr(r, name), col(name)), name
    assert np.array_equal(r.contact, [int(row["contact"]) for row in rows])
    for k, name in enumerate(r.support_force_names):
        assert same_bits(r.support_forces_N[:, k], col(name)), name
    events = read_csv(out / "events.csv")
    assert same_bits(r.events["tau"], [float(e["tau"]) for e in events])
    assert list(r.events["kind"]) == [e["kind"] for e in events]
    assert list(r.events["surface"]) == [e["surface"] for e in events]
    # The events run from the start; the record's impacts are its drive- and back-side
    # entries, and the transient's are counted apart.
    kinds = list(r.events["kind"])
    record = [k for k, tau in zip(kinds, r.events["tau"]) if tau > r.tau[0]]
    assert r.impacts_drive == record.count("impact-drive") and r.impacts_back == record.count("impact-back")
    assert r.impacts_drive > 0
    assert kinds.count("impact-drive") + kinds.count("impact-back") == r.impacts_drive + r.impacts_back + r.transient_impacts


def test_simulate_samples_where_it_says_and_in_si():
    p = wormgear.Params()
    r = wormgear.simulate(p, omega=0.9, periods=5, transient=3, samples=10)
    period = 2 * math.pi / 0.9
    assert r.tau[0] == pytest.approx(3 * period, rel=1e-14)
    assert np.allclose(np.diff(r.tau), period / 10, rtol=1e-12)
    assert np.allclose(r.t, r.tau / p.omega_n, rtol=1e-15)
    assert r.states.shape == (51, 16) and r.support_forces_N.shape == (51, 6)
    assert r.state("x1") is not None and np.array_equal(r.state("x1"), r.states[:, 0])
    assert r.method == "dopri5"  # auto at rtol 1e-8
    # The default parameters: permanent drive-side contact; once settled, the mesh force
    # averages the static one over whole periods (the mean balances the load torque).
    settled = wormgear.simulate(p, omega=0.9, periods=20, transient=300, samples=32)
    assert np.all(settled.contact == 1)
    assert abs(settled.dynamic_factor[:-1].mean() - 1) < 0.01, settled.dynamic_factor[:-1].mean()


def test_bad_options_and_divergence_raise_typed_errors():
    p = wormgear.Params()
    for kwargs, field in [
        (dict(rtol=2.0), "rtol"),
        (dict(method="rk4"), "method"),
        (dict(periods=0), "periods"),
        (dict(omega=-1.0), "omega"),
        (dict(periods=10_000_000, samples=64), "samples"),
        (dict(periods=-5), "periods"),
        (dict(transient=2**33), "transient"),
        (dict(samples=10.0), "samples"),
        (dict(periods=True), "periods"),
    ]:
        with pytest.raises(wormgear.InvalidOptionError) as e:
            wormgear.simulate(p, **kwargs)
        assert e.value.field == field and isinstance(e.value, ValueError)
    with pytest.raises(wormgear.InvalidOptionError) as e:
        wormgear.bifurcation(p, [0.8, 0.9], settling="sometimes")
    assert e.value.field == "settling"
    with pytest.raises(wormgear.InvalidOptionError) as e:
        wormgear.bifurcation(p, [0.8, 0.9], record=-1)
    assert e.value.field == "record" and not isinstance(e.value, ArithmeticError)
    with pytest.raises(wormgear.InvalidOptionError) as e:
        wormgear.grid(0.5, 1.0, 10**12)
    assert e.value.field == "points"
    with pytest.raises(wormgear.InvalidOptionError):
        wormgear.bifurcation(p, [0.9, 0.8])
    # The seed's printed equations diverge (docs/model.md): a typed error, not a crash.
    literal = wormgear.Params(formulation="seed-literal")
    with pytest.raises(wormgear.DivergenceError) as e:
        wormgear.simulate(literal, omega=1.0, periods=50)
    message = str(e.value)
    assert isinstance(e.value, ArithmeticError)
    assert "diverged" in message or "underflow" in message, message


# --- bifurcation ----------------------------------------------------------------------------


def test_bifurcation_gives_the_cli_numbers_bit_for_bit(tmp_path):
    out = tmp_path / "sweep"
    cli("bifurcation", "--preset", "seed", "--omega", "1.2:1.7:14", "--both-directions", "--out", out)
    p = wormgear.Params.preset("seed")
    seen = []
    summary, points = wormgear.bifurcation(
        p, wormgear.grid(1.2, 1.7, 14), both_directions=True, as_frame=False, progress=lambda d, t: seen.append((d, t))
    )
    assert seen[-1] == (28, 28)
    rows = read_csv(out / "summary.csv")
    assert len(rows) == len(summary["omega"]) == 28
    for name in rows[0]:
        got = summary[name]
        want = [row[name] for row in rows]
        if got.dtype == object:
            assert list(got) == want, name
        else:
            assert same_bits(got, [number(w) for w in want]), name
    prow = read_csv(out / "points.csv")
    for name in prow[0]:
        got, want = points[name], [row[name] for row in prow]
        if got.dtype == object:
            assert list(got) == want, name
        else:
            assert same_bits(got, [number(w) for w in want]), name
    # The seed preset is not all period-1 over this range.
    assert len(set(summary["motion"])) > 1


def test_bifurcation_returns_dataframes_with_pandas_and_keeps_failed_points():
    pd = pytest.importorskip("pandas")
    literal = wormgear.Params(formulation="seed-literal")
    summary, points = wormgear.bifurcation(literal, [1.0, 1.2], both_directions=True)
    assert isinstance(summary, pd.DataFrame) and isinstance(points, pd.DataFrame)
    # What produced it travels with it.
    assert summary.attrs["wormgear"] == wormgear.__version__
    assert summary.attrs["params"]["formulation"] == "seed-literal"
    assert len(summary) == 4
    assert all(s.startswith("failed") for s in summary["status"]), list(summary["status"])
    assert all(d for d in summary["detail"])
    assert len(points) == 0


# --- threads --------------------------------------------------------------------------------


def test_the_gil_is_released_so_threads_run_in_parallel():
    """While one thread is inside a simulation, another runs Python code: a fixed amount of
    it, small next to the simulation on any machine (both are CPU work of the same machine),
    finishes while the simulation is still running. With the GIL held for the call, the
    Python work could only start after the call returned."""
    p = wormgear.Params.preset("seed")
    args = dict(omega=1.45, periods=40_000, transient=10, samples=1, events=False)
    reference = wormgear.simulate(p, **args).xn
    results, entered, done = {}, [threading.Event(), threading.Event()], [threading.Event(), threading.Event()]

    def work(k):
        entered[k].set()
        results[k] = wormgear.simulate(p, **args).xn
        done[k].set()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for e in entered:
        e.wait()
    # Some 1e5 bytecodes (milliseconds) against some 40 000 forcing periods (a second here).
    total = 0
    for i in range(100_000):
        total += i & 7
    still_running = not any(d.is_set() for d in done)
    for t in threads:
        t.join()
    assert still_running, "the Python work did not run while the simulations ran: the GIL is held"
    assert same_bits(results[0], reference) and same_bits(results[1], reference)


# --- regime maps ----------------------------------------------------------------------------

MAP = dict(param="mesh_damping_ratio", values=(0.04, 0.12, 4), omega=(1.0, 1.8, 24))


def _map_args():
    return (
        wormgear.Params.preset("seed"),
        MAP["param"],
        wormgear.grid(*MAP["values"]),
        wormgear.grid(*MAP["omega"]),
    )


def test_a_regime_map_is_the_cli_map_bit_for_bit_on_any_thread_count(tmp_path):
    one = wormgear.regime_map(*_map_args(), threads=1, out=tmp_path / "py1")
    two = wormgear.regime_map(*_map_args(), threads=2, out=tmp_path / "py2")
    assert one.csv() == two.csv()
    assert one.complete and one.cells_ok + one.cells_unsettled + one.cells_failed == 4 * 24 * 2
    out = tmp_path / "cli"
    cli("map", "--preset", "seed", "--omega", "1.0:1.8:24", "--param", "mesh_damping_ratio=0.04:0.12:4", "--threads", 1, "--out", out)
    for name in ("map.csv", "map.png", "map.svg"):
        assert (tmp_path / "py1" / name).read_bytes() == (out / name).read_bytes(), name
        assert (tmp_path / "py2" / name).read_bytes() == (out / name).read_bytes(), name
    rows = read_csv(out / "map.csv")
    assert list(rows[0])[:8] == ["omega", "mesh_damping_ratio", "branch", "start", "status", "motion", "period", "impacts_per_period"]
    assert "lyapunov" in rows[0]
    # The seed preset's phenomena show: period doubling and chaos.
    motions = {r["motion"] for r in rows}
    assert "period-2" in motions and "chaotic" in motions
    # map.toml reads back as the same spec and loads as parameters.
    spec = wormgear.MapSpec.from_toml((out / "map.toml").read_text())
    assert spec.values == wormgear.grid(*MAP["values"]) and spec.omega == wormgear.grid(*MAP["omega"])
    assert wormgear.Params.from_toml((out / "map.toml").read_text()) == wormgear.Params.preset("seed")


def test_the_table_matches_map_csv_and_every_cell_is_there():
    m = wormgear.regime_map(*_map_args(), as_frame=False)
    rows = list(csv.DictReader(m.csv().splitlines()))
    t = m.table
    assert set(rows[0]) <= set(t), set(rows[0]) - set(t)
    assert len(rows) == len(t["omega"]) == 4 * 24 * 2
    assert same_bits(t["worm_rpm"], [number(r["worm_rpm"]) for r in rows])
    assert list(t["record_periods"]) == [int(r["record_periods"]) for r in rows]
    assert same_bits(t["omega"], [float(r["omega"]) for r in rows])
    assert same_bits(t["mesh_damping_ratio"], [float(r["mesh_damping_ratio"]) for r in rows])
    assert list(t["status"]) == [r["status"] for r in rows]
    assert same_bits(t["lyapunov"], [number(r["lyapunov"]) for r in rows])
    # Each (value, branch) has the whole omega grid, up then down.
    for v in wormgear.grid(*MAP["values"]):
        for b in ("up", "down"):
            w = [r["omega"] for r in rows if float(r["mesh_damping_ratio"]) == v and r["branch"] == b]
            assert [float(x) for x in w] == wormgear.grid(*MAP["omega"])


def test_a_map_with_diverging_points_reports_them_in_the_status_column(tmp_path):
    p = wormgear.Params(mesh_damping_ratio=0.01)
    m = wormgear.regime_map(
        p, "mesh_stiffness_fluctuation", [0.1, 0.95], wormgear.grid(0.5, 2.5, 6), as_frame=False, out=tmp_path
    )
    status = list(m.table["status"])
    assert m.complete and len(status) == 2 * 6 * 2
    failed = [s for s, ka in zip(status, m.table["mesh_stiffness_fluctuation"]) if s.startswith("failed")]
    assert failed and all(s == "failed: diverged" for s in failed)
    assert all(s == "ok" for s, ka in zip(status, m.table["mesh_stiffness_fluctuation"]) if ka == 0.1)
    assert m.cells_failed == len(failed)
    assert (tmp_path / "map.png").stat().st_size > 10_000


def test_bad_map_specs_are_refused_before_any_work():
    p = wormgear.Params()
    with pytest.raises(wormgear.InvalidParameterError) as e:
        wormgear.regime_map(p, "mesh_damping_ratio", [-1.0, 0.1], [0.8, 0.9])
    assert e.value.field == "mesh_damping_ratio"
    with pytest.raises(wormgear.InvalidParameterError):
        wormgear.regime_map(p, "no_such", [1.0], [0.8, 0.9])
    with pytest.raises(wormgear.InvalidOptionError):
        wormgear.regime_map(p, "worm_speed", [1.0, 2.0], [0.8, 0.9])
    with pytest.raises(wormgear.InvalidOptionError):
        wormgear.regime_map(p, "mesh_damping_ratio", [0.1, 0.2], [0.9, 0.8])
    with pytest.raises(wormgear.InvalidOptionError):
        wormgear.regime_map(p, "mesh_damping_ratio", [0.1, 0.2], [0.8, 0.9], threads=0)


def test_the_example_runs_and_writes_the_map_and_its_png(tmp_path):
    import sys

    r = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / "regime_map.py"), "--out", str(tmp_path), "--quick"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "map.png").stat().st_size > 10_000
    rows = read_csv(tmp_path / "map.csv")
    assert rows and {"omega", "branch", "status", "period", "lyapunov"} <= set(rows[0])


def settings_stub_block(table):
    """The stubs' block of the sweep settings, generated from the one table."""
    lines = [
        "class SweepSettings(TypedDict, total=False):",
        '    """The sweep settings, by the names of the CLI\'s flags (None or absent: the default)."""',
        "",
    ]
    for s in table:
        if s["choices"]:
            kind = "Literal[" + ", ".join(f'"{c}"' for c in s["choices"]) + "]"
        elif s["name"] in ("rtol", "atol"):
            kind = "float"
        else:
            kind = "int"
        lines += [f"    {s['name']}: Optional[{kind}]", f'    """{s["help"]} (default {s["default"]})."""']
    return "\n".join(lines) + "\n"


STUB_BEGIN = "# BEGIN sweep settings (generated from SWEEP_SETTINGS by tests/python/test_package.py)\n"
STUB_END = "# END sweep settings\n"


def test_the_type_stubs_declare_every_parameter_and_native_function():
    """The stubs declare what the module has; their block of sweep settings is the table's
    (WORMGEAR_WRITE_STUBS=1 rewrites it in python/wormgear/_native.pyi)."""
    from pathlib import Path as P

    from wormgear import _native

    installed = P(wormgear.__file__).parent
    assert (installed / "py.typed").is_file(), "the package is not marked typed"
    stub = (installed / "_native.pyi").read_text()
    for name in wormgear.Params.names():
        assert f"    {name}: " in stub, f"Params.{name} is not in the stub"
    for name in dir(_native):
        if name.startswith("_") or name == "WORMGEAR_VERSION":
            continue
        assert f"def {name}(" in stub or f"class {name}" in stub or f"\n{name}: " in stub, f"_native.{name} is not in the stub"
    for fn in (wormgear.simulate, wormgear.bifurcation, wormgear.regime_map):
        assert fn.__doc__ and len(fn.__doc__) > 200
    block = settings_stub_block(_native.SWEEP_SETTINGS)
    source = P(__file__).resolve().parents[2] / "python" / "wormgear" / "_native.pyi"
    text = source.read_text()
    head, rest = text.split(STUB_BEGIN)
    _, tail = rest.split(STUB_END)
    if os.environ.get("WORMGEAR_WRITE_STUBS"):
        source.write_text(head + STUB_BEGIN + block + STUB_END + tail)
    assert STUB_BEGIN + block + STUB_END in stub, "the stubs' sweep settings are stale: WORMGEAR_WRITE_STUBS=1 pytest -k stubs"


def test_the_sweep_settings_are_one_table_for_the_functions_and_their_errors():
    from wormgear import _native

    names = [s["name"] for s in _native.SWEEP_SETTINGS]
    assert names == ["rtol", "atol", "method", "settling", "transient", "transient_converging", "record", "lyapunov"]
    import inspect

    for fn in (wormgear.bifurcation, wormgear.regime_map):
        sig = inspect.signature(fn)
        assert all(sig.parameters[n].kind is inspect.Parameter.KEYWORD_ONLY for n in names), fn
        assert all(n in fn.__doc__ for n in names)
    with pytest.raises(wormgear.InvalidOptionError, match="tolerance") as e:
        wormgear.bifurcation(wormgear.Params(), [0.8, 0.9], tolerance=1e-8)
    assert "rtol" in str(e.value)
    # The classes are bound to the kinds by type: each derives from the built-in it refines.
    assert issubclass(wormgear.InvalidParameterError, ValueError)
    assert issubclass(wormgear.DivergenceError, ArithmeticError)
    assert issubclass(wormgear.StepBudgetError, RuntimeError)
    assert all(issubclass(c, wormgear.WormgearError) for c in (
        wormgear.InvalidParameterError, wormgear.InvalidOptionError, wormgear.DivergenceError, wormgear.StepBudgetError))


@pytest.fixture()
def sigint_raises():
    """Python's own SIGINT handler (KeyboardInterrupt), whatever this process inherited: a
    background job of a non-interactive shell starts with SIGINT ignored, and then
    `_thread.interrupt_main` does nothing."""
    import signal

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_stops_a_call_between_points_and_a_map_keeps_its_finished_columns(tmp_path, sigint_raises):
    """Ctrl-C (interrupt_main: the SIGINT handler's flag) arrives once a call is inside the
    native code, observed, not guessed: from a progress callback after the k-th point or
    column, or, for a call without callbacks, from a thread that can only run once the
    call has released the GIL (the switch interval is made too long for anything else)."""
    import _thread
    import sys

    p = wormgear.Params.preset("seed")
    grid = wormgear.grid(0.5, 2.5, 400)

    def interrupted(call):
        try:
            call()
        except KeyboardInterrupt as e:
            return e
        raise AssertionError("the call was not interrupted")

    # A sweep stops between points: interrupted at its 5th point, it does not run the
    # other 795 (the native code checks for Ctrl-C at least every 100 ms; these points
    # take far longer than that together on any machine).
    calls = []

    def progress(done, total):
        calls.append(done)
        if done == 5:
            _thread.interrupt_main()

    e = interrupted(lambda: wormgear.bifurcation(p, grid, progress=progress, settling="fixed", transient=300, record=100))
    assert type(e) is KeyboardInterrupt
    assert 5 <= len(calls) < 2 * len(grid), len(calls)

    def from_inside(call):
        """Runs `call` with a thread that interrupts it once it has released the GIL. The
        thread is started first and waits on an event: Thread.start itself waits for the
        thread (releasing the GIL), and an interrupt could land in that wait. Once the event
        is set the thread needs the GIL, which the main thread keeps (the switch interval is
        too long for anything else) until the call releases it."""
        ready = threading.Event()
        helper = threading.Thread(target=lambda: (ready.wait(), _thread.interrupt_main()))
        helper.start()
        previous = sys.getswitchinterval()
        sys.setswitchinterval(1000.0)
        try:
            ready.set()
            e = interrupted(call)
            helper.join()
            return e
        finally:
            sys.setswitchinterval(previous)

    # Calls without callbacks see it too: a sweep, and a simulation between blocks.
    assert type(from_inside(lambda: wormgear.bifurcation(p, grid))) is KeyboardInterrupt
    e = from_inside(lambda: wormgear.simulate(p, omega=1.45, periods=200_000, samples=1, events=False))
    assert type(e) is KeyboardInterrupt
    # A map keeps what finished, and writes it: interrupted once its first column is done.
    n = 24
    args = (p, "mesh_damping_ratio", wormgear.grid(0.03, 0.12, n), wormgear.grid(1.0, 1.8, 10))

    def first_column(index, column):
        _thread.interrupt_main()

    e = interrupted(
        lambda: wormgear.regime_map(
            *args, threads=1, out=tmp_path, on_column=first_column, settling="fixed", transient=150, record=50
        )
    )
    assert isinstance(e, wormgear.MapInterrupted)
    partial = e.partial
    assert not partial.complete and 0 < len(partial.columns) < n
    assert len(partial.table) == len(partial.columns) * 2 * 10
    assert (tmp_path / "map.csv").read_text() == partial.csv()


# --- continuation ---------------------------------------------------------------------------


def test_continuation_is_the_cli_continuation_bit_for_bit(tmp_path):
    """`wormgear.continuation` runs the CLI's `continue`: the same files to the byte, and
    tables that hold the files' numbers to the bit."""
    cli_out, py_out = tmp_path / "cli", tmp_path / "py"
    cli("continue", "--preset", "seed", "--omega", "0.45:0.7", "--sweep-points", "0", "--out", cli_out)
    seen = []
    c = wormgear.continuation(
        wormgear.Params.preset("seed"),
        (0.45, 0.7),
        out=py_out,
        as_frame=False,
        progress=lambda b, k, w: seen.append((b, k, w)),
    )
    for name in ("branch.csv", "special_points.csv"):
        assert (py_out / name).read_bytes() == (cli_out / name).read_bytes(), name
    assert {Path(f).name for f in c.files} == {
        "branch.csv", "special_points.csv", "continuation.png", "continuation.svg", "run.toml"
    }
    assert "run_command = \"continue\"" in (py_out / "run.toml").read_text()
    # One progress call per orbit continued: not for a branch's first orbits (a doubled
    # branch's birth and first step) nor for the point where it ends; each an orbit of the
    # table.
    # The table holds the orbits and, in their places, the refined special points.
    assert len(c.branch["omega"]) == c.orbits + len(c.special_points["kind"])
    rows = set(zip(c.branch["branch"].astype(int), c.branch["period"].astype(int), c.branch["omega"]))
    assert len(set(seen)) == len(seen) and set(seen) <= rows
    assert c.orbits - 3 * len(c.branches) <= len(seen) < c.orbits
    assert {(b["id"], b["period"]) for b in c.branches} == {(b, k) for b, k, _ in seen}
    for table, name in ((c.branch, "branch.csv"), (c.special_points, "special_points.csv")):
        rows = read_csv(cli_out / name)
        for col in rows[0]:
            got, want = table[col], [row[col] for row in rows]
            if got.dtype == object:
                assert list(got) == want, col
            elif got.dtype == bool:
                assert list(got) == [w == "true" for w in want], col
            else:
                assert same_bits(got, [number(w) for w in want]), col
    # The jump's two folds, the narrow period-2 window's doublings and the grazing where
    # the back flank first loses contact; a doubling's multiplier crossed at -1, a fold's at +1.
    kinds = sorted(c.special_points["kind"])
    assert kinds == ["GR", "LP", "LP", "PD", "PD"], kinds
    for kind, mod, arg in zip(
        c.special_points["kind"], c.special_points["multiplier_modulus"], c.special_points["multiplier_argument"]
    ):
        if kind == "PD":
            assert abs(mod - 1) < 1e-6 and abs(abs(arg) - math.pi) < 1e-9
        if kind == "LP":
            assert abs(mod - 1) < 1e-5 and arg == 0
    assert c.table.splitlines()[0].split()[:2] == ["kind", "omega"]


def test_continuation_refuses_bad_input_before_any_work():
    p = wormgear.Params.preset("seed")
    bad = [
        dict(range=(0.7, 0.45)),
        dict(range=(0.0, 0.5)),
        dict(range=(0.45, 0.7), start=0.9),
        dict(range=(0.45, 0.7), max_period=0),
        dict(range=(0.45, 0.7), orbit_rtol=-1e-9),
        dict(range=(0.45, 0.7), no_such_setting=1),
        dict(range=(0.45, 0.7), omega=0.5),
        dict(range=(0.05, 0.1), parameter="mesh_damping_ratio"),
        dict(range=(0.05, 0.1), parameter="no_such_parameter", omega=0.5),
        dict(range=(0.45, 0.7), sweep_points=-1),
    ]
    for kwargs in bad:
        with pytest.raises(ValueError) as e:
            wormgear.continuation(p, **kwargs)
        assert isinstance(e.value, wormgear.WormgearError), kwargs
    with pytest.raises(wormgear.InvalidOptionError, match="continuation settings are max_period"):
        wormgear.continuation(p, (0.45, 0.7), no_such_setting=1)
    names = [s["name"] for s in wormgear._native.CONTINUATION_SETTINGS]
    assert "max_period" in names and all(f"    {n}, default" in wormgear.continuation.__doc__ for n in names)


def test_curves_are_the_cli_curves_bit_for_bit(tmp_path):
    """`wormgear.curves` runs the CLI's `continue --curves`: the same files to the byte, and
    tables that hold the files' numbers to the bit."""
    cli_out, py_out = tmp_path / "cli", tmp_path / "py"
    cli("continue", "--curves", "--preset", "seed", "--omega", "0.75:1.9", "--param",
        "mesh_damping_ratio=0.02:0.3", "--max-period", "1", "--map", "6x3", "--out", cli_out)
    seen = []
    c = wormgear.curves(
        wormgear.Params.preset("seed"), (0.75, 1.9), "mesh_damping_ratio", (0.02, 0.3),
        map=(6, 3), max_period=1, out=py_out, as_frame=False,
        progress=lambda *a: seen.append(a),
    )
    for name in ("curves.csv", "codim2_points.csv", "curve_endings.csv", "map.csv"):
        assert (py_out / name).read_bytes() == (cli_out / name).read_bytes(), name
    assert {Path(f).name for f in c.files} == {
        "curves.csv", "codim2_points.csv", "curve_endings.csv", "map.csv", "curves.png", "curves.svg", "run.toml"
    }
    assert 'run_command = "curves"' in (py_out / "run.toml").read_text()
    for table, name in ((c.curves, "curves.csv"), (c.codim2_points, "codim2_points.csv")):
        rows = read_csv(cli_out / name)
        for col in rows[0]:
            got, want = table[col], [row[col] for row in rows]
            if got.dtype == object:
                assert list(got) == want, col
            else:
                assert same_bits(got, [number(w) for w in want]), col
    # Progress: the seed branch's orbits, then the points of the curves from its two
    # doublings, followed side by side; the second is the first's other end, dropped. Every
    # point of the one kept is reported but its first (and each is a row of curves.csv).
    seed = [a for a in seen if a[0] == "seed"]
    points = [a for a in seen if a[0] == "PD"]
    assert seed and len(seed) + len(points) == len(seen)
    assert {a[1] for a in points} == {0, 1} and {a[2] for a in points} == {1}
    kept = {(a[3], a[4]) for a in points if a[1] == 0}
    rows = set(zip(c.curves["omega"], c.curves["mesh_damping_ratio"]))
    assert kept <= rows and len(kept) == len(rows) - 1
    assert set(c.codim2_points["kind"]) == {"TP", "EP"}


def test_curves_refuse_bad_input_before_any_work():
    p = wormgear.Params.preset("seed")
    xi = "mesh_damping_ratio"
    bad = [
        dict(omega=(0.7, 0.45), parameter=xi, range=(0.02, 0.3)),
        dict(omega=(0.45, 0.7), parameter=xi, range=(0.3, 0.02)),
        dict(omega=(0.45, 0.7), parameter=xi, range=(-0.1, 0.3)),
        dict(omega=(0.45, 0.7), parameter="no_such_parameter", range=(0.02, 0.3)),
        dict(omega=0.5, parameter=xi, range=(0.02, 0.3)),
        dict(omega=(0.45, 0.7), parameter=xi, range=(0.02, 0.3), along=("backlash", (1e-4, 2e-4))),
        dict(omega=(0.45, 0.7), parameter=xi, range=(0.02, 0.3), map=(1, 4)),
        dict(omega=(0.45, 0.7), parameter=xi, range=(0.02, 0.3), curve_points=1),
        dict(omega=(0.45, 0.7), parameter=xi, range=(0.02, 0.3), max_period=0),
        dict(omega=(0.45, 0.7), parameter=xi, range=(0.02, 0.3), no_such_setting=1),
    ]
    for kwargs in bad:
        with pytest.raises(ValueError) as e:
            wormgear.curves(p, progress=lambda *a: pytest.fail(f"work before the checks: {kwargs}"), **kwargs)
        assert isinstance(e.value, wormgear.WormgearError), kwargs


def test_ctrl_c_stops_the_curves_between_points_and_keeps_the_curves_so_far(tmp_path, sigint_raises):
    """Interrupted from its progress callback at a curve's 10th point (observed, not
    guessed), a run of curves raises ContinuationInterrupted whose `partial` holds the
    curves so far, written to `out` with run.toml marked interrupted."""
    import _thread

    points = []

    def progress(kind, curve, period, x, y):
        if kind != "seed":
            points.append((x, y))
            if len(points) == 10:
                _thread.interrupt_main()

    with pytest.raises(wormgear.ContinuationInterrupted) as e:
        wormgear.curves(wormgear.Params.preset("seed"), (0.45, 0.75), "mesh_damping_ratio", (0.02, 0.5),
                        max_period=1, out=tmp_path, progress=progress, as_frame=False)
    partial = e.value.partial
    assert not partial.complete and partial.map is None
    n = len(partial.curves["curve"])
    # Stopped within the 100 ms the native code waits between its checks: the first curves'
    # points so far, not the whole box's (about 250).
    assert 10 <= n < 150, n
    assert 'status = "interrupted"' in (tmp_path / "run.toml").read_text()
    assert len(read_csv(tmp_path / "curves.csv")) == n


def test_margins_are_the_cli_margins_bit_for_bit(tmp_path):
    """`wormgear.margins` runs the CLI's `margins`: the same margins.csv and curves' files,
    and a table holding the file's numbers."""
    cli_out, py_out = tmp_path / "cli", tmp_path / "py"
    cli("margins", "--preset", "seed", "--param", "mesh_damping_ratio=0.02:0.3", "--omega", "0.45:1.9",
        "--max-period", "1", "--out", cli_out)
    m = wormgear.margins(wormgear.Params.preset("seed"), "mesh_damping_ratio", (0.02, 0.3), omega=(0.45, 1.9),
                         max_period=1, out=py_out, as_frame=False)
    for name in ("margins.csv", "curves.csv", "codim2_points.csv", "curve_endings.csv"):
        assert (py_out / name).read_bytes() == (cli_out / name).read_bytes(), name
    assert 'run_command = "margins"' in (py_out / "run.toml").read_text()
    assert m.at[1] == 0.08 and abs(m.at[0] - 1.2) < 1e-12
    rows = read_csv(cli_out / "margins.csv")
    assert list(m.margins["kind"]) == [r["kind"] for r in rows]
    assert same_bits(m.margins["value"], [number(r["value"]) for r in rows])
    assert "free of period doubling: mesh_damping_ratio > " in m.table
    with pytest.raises(wormgear.InvalidOptionError, match="outside the box"):
        wormgear.margins(wormgear.Params.preset("seed"), "mesh_damping_ratio", (0.1, 0.5))


def test_ctrl_c_stops_a_continuation_between_orbits_and_keeps_the_branches_so_far(tmp_path, sigint_raises):
    """Interrupted from its progress callback after the 30th orbit (observed, not guessed),
    a continuation raises ContinuationInterrupted, a KeyboardInterrupt whose `partial` holds
    the orbits so far, and writes them with run.toml marked interrupted."""
    import _thread

    seen = []

    def progress(branch, period, value):
        seen.append(value)
        if len(seen) == 30:
            _thread.interrupt_main()

    with pytest.raises(wormgear.ContinuationInterrupted) as e:
        wormgear.continuation(wormgear.Params.preset("seed"), (0.3, 1.9), out=tmp_path, progress=progress,
                              as_frame=False)
    assert isinstance(e.value, KeyboardInterrupt)
    partial = e.value.partial
    # Stopped within the 100 ms the native code waits between its checks: far fewer orbits
    # than the whole continuation's (several hundred).
    assert not partial.complete and 30 <= len(seen) <= partial.orbits < 200, (len(seen), partial.orbits)
    assert len(partial.branch["omega"]) == partial.orbits + len(partial.special_points["kind"])
    assert 'status = "interrupted"' in (tmp_path / "run.toml").read_text()
    rows = read_csv(tmp_path / "branch.csv")
    assert len(rows) == len(partial.branch["omega"])
    assert max(float(r["omega"]) for r in rows) < 1.9
