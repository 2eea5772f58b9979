"""WormGear.fmu through fmpy: validation, simulation, agreement with the native stepper,
FMU states, variable steps, physics through the interface, and bad calls."""

import ctypes
import math

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2LastSuccessfulTime, fmi2Terminated
from fmpy.validation import validate_fmu

# Defaults (docs/model.md section 5), written out here independently of the Rust code.
TG = 300.0
Z1, Z2, MODULE, D1 = 3, 37, 0.004, 0.044
R1, R2 = D1 / 2, MODULE * Z2 / 2
ALPHA = math.radians(20.0)
BETA = math.atan(Z1 * MODULE / D1)
A1, A3 = math.cos(ALPHA) * math.sin(BETA), math.cos(ALPHA) * math.cos(BETA)
M1, I1, I2, KM = 1.2, 2.9e-4, 0.016, 2e9
OMEGA_N = math.sqrt(KM / M1)


@pytest.fixture(scope="module")
def unzipped(fmu):
    return extract(fmu)


def slave(unzipped, model_description, name="wg", **kw):
    s = FMU2Slave(guid=model_description.guid, unzipDirectory=unzipped,
                  modelIdentifier=model_description.coSimulation.modelIdentifier, instanceName=name, **kw)
    s.instantiate()
    return s


def start(s, vr, reals=None, integers=None, tolerance=None, t0=0.0):
    s.setupExperiment(tolerance=tolerance, startTime=t0)
    if reals:
        s.setReal([vr(k) for k in reals], list(reals.values()))
    if integers:
        s.setInteger([vr(k) for k in integers], list(integers.values()))
    s.enterInitializationMode()
    s.exitInitializationMode()


def fmpy_grid(n, h, t0=0.0):
    """Step sizes exactly as fmpy's simulate_fmu computes them: next = t0 + (k+1) h."""
    t, steps = t0, []
    for k in range(n):
        nxt = t0 + (k + 1) * h
        steps.append((t, nxt - t))
        t = nxt
    return steps


def test_validate_fmu_finds_no_problems(fmu):
    assert validate_fmu(fmu) == []


def test_default_experiment_runs_as_co_simulation(fmu, model_description):
    assert model_description.coSimulation is not None
    exp = model_description.defaultExperiment
    r = simulate_fmu(fmu, fmi_type="CoSimulation", output=["mesh_force", "xn", "impact_count"])
    assert math.isclose(r["time"][-1], float(exp.stopTime))
    assert np.all(np.isfinite(r["mesh_force"]))
    assert r["impact_count"][-1] > 0, "the default operating point (omega = 1.2) impacts"


def test_results_match_the_native_stepper(fmu, native):
    h, n = 1e-5, 1000
    names = ["mesh_force", "xn", "xn_dot", "support_force_worm_x", "rotation_wheel", "contact_state"]
    r = simulate_fmu(fmu, stop_time=n * h, output_interval=h, output=names)
    p = native.params()
    opts = native.Options(1e-8, 1e-10, 0.0)
    model = ctypes.c_void_p()
    assert native.lib.wg_model_new(ctypes.byref(p), ctypes.byref(opts), ctypes.byref(model)) == 0, native.error()
    out = native.Outputs()
    rows = []
    try:
        for k, (t, step) in enumerate([(0.0, 0.0)] + fmpy_grid(n, h)):
            if k > 0:
                assert native.lib.wg_model_step(model, step) == 0, native.error()
            assert native.lib.wg_model_outputs(model, ctypes.byref(out)) == 0
            rows.append((out.mesh_force, out.xn, out.xn_dot, out.support_forces[0], out.rotations[1],
                         out.contact_state))
    finally:
        native.lib.wg_model_free(model)
    rows = np.array(rows)
    assert len(r) == len(rows)
    for j, name in enumerate(names):
        scale = max(np.max(np.abs(rows[:, j])), 1e-300)
        err = np.max(np.abs(r[name] - rows[:, j])) / scale
        assert err <= 1e-9, f"{name}: relative difference {err:.3e}"


def test_call_sequence_is_the_documented_one_and_all_ok(fmu):
    calls = []
    simulate_fmu(fmu, stop_time=1e-4, output_interval=1e-5, output=["mesh_force"], fmi_call_logger=calls.append)
    names = [c.split("(")[0] for c in calls]
    assert names[:4] == ["fmi2Instantiate", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
                         "fmi2ExitInitializationMode"], names[:6]
    assert names[-2:] == ["fmi2Terminate", "fmi2FreeInstance"]
    body = names[4:-2]
    assert body.count("fmi2DoStep") == 10
    assert set(body) <= {"fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2DoStep"}
    statuses = [c.rsplit("-> ", 1)[1] for c in calls if "-> " in c and not c.startswith("fmi2Instantiate")]
    assert statuses and set(statuses) == {"OK"}, [c for c in calls if "-> OK" not in c]


def run_slave(s, vr, n, h, names=("mesh_force",), t0=0.0):
    out = []
    for t, step in fmpy_grid(n, h, t0):
        s.doStep(t, step)
        out.append(s.getReal([vr(x) for x in names]))
    return np.array(out)


def test_two_instances_are_independent_and_individually_correct(unzipped, model_description, vr):
    def alone(damping):
        s = slave(unzipped, model_description, name=f"alone{damping}")
        start(s, vr, {"mesh_damping_ratio": damping})
        r = run_slave(s, vr, 300, 1e-5)
        s.terminate()
        s.freeInstance()
        return r

    a, b = slave(unzipped, model_description, "a"), slave(unzipped, model_description, "b")
    start(a, vr, {"mesh_damping_ratio": 0.08})
    start(b, vr, {"mesh_damping_ratio": 1.0})
    ra, rb = [], []
    for t, step in fmpy_grid(300, 1e-5):  # interleaved calls
        a.doStep(t, step)
        b.doStep(t, step)
        ra.append(a.getReal([vr("mesh_force")]))
        rb.append(b.getReal([vr("mesh_force")]))
    for s in (a, b):
        s.terminate()
        s.freeInstance()
    assert np.array_equal(np.array(ra), alone(0.08))
    assert np.array_equal(np.array(rb), alone(1.0))
    assert not np.allclose(ra, rb)


def test_fmu_state_restore_and_serialization(unzipped, model_description, vr):
    names = ("mesh_force", "xn", "displacement_wheel_z")
    s = slave(unzipped, model_description)
    start(s, vr)
    run_slave(s, vr, 200, 1e-5, names)
    t1 = 200 * 1e-5
    state = s.getFMUstate()
    blob = s.serializeFMUstate(state)
    first = run_slave(s, vr, 300, 1e-5, names, t0=t1)
    s.setFMUstate(state)
    again = run_slave(s, vr, 300, 1e-5, names, t0=t1)
    assert np.array_equal(first, again)
    s.freeFMUstate(state)
    # The serialized state moves to another instance.
    other = slave(unzipped, model_description, "other")
    restored = other.deSerializeFMUstate(blob)
    other.setFMUstate(restored)
    moved = run_slave(other, vr, 300, 1e-5, names, t0=t1)
    assert np.array_equal(first, moved)
    other.freeFMUstate(restored)
    # A truncated or corrupted blob is refused.
    for bad in (blob[: len(blob) // 2], blob[:-1], bytes([blob[0] ^ 1]) + blob[1:]):
        fresh = slave(unzipped, model_description, "fresh")
        with pytest.raises(FMICallException) as e:
            fresh.deSerializeFMUstate(bad)
        assert e.value.status == 3
        fresh.freeInstance()
    for x in (s, other):
        x.terminate()
        x.freeInstance()


def test_variable_communication_steps_give_the_fixed_grid_trajectory(unzipped, model_description, vr):
    tight = {"solver_relative_tolerance": 1e-11, "solver_absolute_tolerance": 1e-13}
    fixed = slave(unzipped, model_description, "fixed")
    start(fixed, vr, tight)
    ref = {}
    for t, step in fmpy_grid(400, 1e-5):
        fixed.doStep(t, step)
        ref[round((t + step) * 1e8)] = fixed.getReal([vr("mesh_force"), vr("xn")])
    var = slave(unzipped, model_description, "variable")
    start(var, vr, tight)
    t, k, compared = 0.0, 0, 0
    pattern = [1, 3, 2, 5, 1, 4]  # in units of 1e-5 s
    while k < 400:
        m = min(pattern[compared % len(pattern)], 400 - k)
        var.doStep(t, m * 1e-5)
        k += m
        t = k * 1e-5
        got = var.getReal([vr("mesh_force"), vr("xn")])
        want = ref[round(t * 1e8)]
        assert abs(got[0] - want[0]) <= 1e-6 * 2e5, (t, got, want)
        assert abs(got[1] - want[1]) <= 1e-6, (t, got, want)
        compared += 1
    assert compared > 100
    for x in (fixed, var):
        x.terminate()
        x.freeInstance()


def mean_mesh_force(s, vr, periods, samples, speed, t):
    """Mean of the mesh force over whole forcing periods: the trapezoid rule on a periodic,
    smooth signal converges spectrally."""
    period = 2 * math.pi / (Z1 * speed)
    h = period / samples
    acc = []
    for k in range(periods * samples):
        s.doStep(t, h)
        t += h
        acc.append(s.getReal([vr("mesh_force")])[0])
    return float(np.mean(acc)), t


def test_mean_mesh_force_follows_the_torque_balance(unzipped, model_description, vr):
    # A smooth operating point (no separation): low speed, mild excitation.
    omega = 0.3
    speed = omega * OMEGA_N / Z1
    te_balanced = TG * A3 * R2 / (A1 * R1)
    s = slave(unzipped, model_description)
    start(s, vr, {"worm_speed": speed, "transmission_error_amplitude": 5e-6, "mesh_stiffness_fluctuation": 0.1,
                  "load_torque": te_balanced, "solver_relative_tolerance": 1e-10,
                  "solver_absolute_tolerance": 1e-12})
    t = 0.0
    period = 2 * math.pi / (Z1 * speed)
    settle = 100
    for _ in range(settle):
        s.doStep(t, period)
        t += period
    mean, t = mean_mesh_force(s, vr, 10, 256, speed, t)
    assert s.getInteger([vr("impact_count")])[0] == 0, "the operating point must be smooth"
    static = TG / (A1 * R1)
    assert abs(mean / static - 1) < 1e-6, (mean, static)
    assert abs(mean / 55.14e3 - 1) < 5e-4, "the issue's 55.14 kN (from rounded a1)"
    # Step in load torque: 20 % above balance. The dampers share the imbalance:
    # Fm = (C1 a3 R2 Te + C2 a1 R1 Tg) / (C1 (a3 R2)^2 + C2 (a1 R1)^2), C_i = 2 xi_i I_i omega_n.
    te = 1.2 * te_balanced
    s.setReal([vr("load_torque")], [te])
    for _ in range(3 * settle):
        s.doStep(t, period)
        t += period
    mean, t = mean_mesh_force(s, vr, 10, 256, speed, t)
    c1, c2 = 2 * 0.05 * I1 * OMEGA_N, 2 * 0.05 * I2 * OMEGA_N
    expected = (c1 * A3 * R2 * te + c2 * A1 * R1 * TG) / (c1 * (A3 * R2) ** 2 + c2 * (A1 * R1) ** 2)
    assert abs(mean / expected - 1) < 1e-6, (mean, expected)
    assert abs(s.getReal([vr("static_mesh_force")])[0] / expected - 1) < 1e-12
    s.terminate()
    s.freeInstance()


def expect_error(call, *args):
    with pytest.raises(FMICallException) as e:
        call(*args)
    assert e.value.status == 3, e.value


def test_bad_calls_raise_and_the_instance_recovers_as_the_standard_says(unzipped, model_description, vr):
    messages = []

    def logger(component, instance, status, category, message):
        messages.append(message.decode())

    s = slave(unzipped, model_description, fmiCallLogger=None)
    # Wrong call order: doStep before initialization.
    expect_error(s.doStep, 0.0, 1e-5)
    assert s.getReal([vr("worm_mass")]) == [1.2], "getters work in the Error state; nothing changed"
    s.reset()  # the standard's way out of Error
    start(s, vr)
    s.doStep(0.0, 1e-5)
    saved = s.getFMUstate()
    # Unknown value reference.
    expect_error(s.getReal, [999999])
    s.setFMUstate(saved)  # the other way out of Error: a state saved before
    s.doStep(1e-5, 1e-5)
    saved2 = s.getFMUstate()
    # Setting a fixed parameter after initialization.
    expect_error(s.setReal, [vr("worm_mass")], [2.0])
    assert s.getReal([vr("worm_mass")]) == [1.2]
    s.setFMUstate(saved2)
    # A negative step.
    expect_error(s.doStep, 2e-5, -1e-5)
    s.setFMUstate(saved2)
    s.doStep(2e-5, 1e-5)
    assert s.getReal([vr("mesh_force")])[0] != 0.0
    s.freeFMUstate(saved)
    s.freeFMUstate(saved2)
    s.terminate()
    s.freeInstance()


def test_divergence_is_discard_with_last_successful_time(unzipped, model_description, vr):
    s = slave(unzipped, model_description)
    start(s, vr, integers={"formulation": 2})
    t = 0.0
    with pytest.raises(FMICallException) as e:
        for _ in range(1000):
            s.doStep(t, 1e-5)
            t += 1e-5
    assert e.value.status == 2
    last = s.getRealStatus(fmi2LastSuccessfulTime)
    assert t <= last < t + 1e-5
    assert s.getBooleanStatus(fmi2Terminated)
    assert all(math.isfinite(v) for v in s.getReal([vr("mesh_force"), vr("xn")]))
    s.terminate()
    s.freeInstance()


def test_native_api_reports_errors_with_messages(native):
    p = native.params(worm_mass=-1.0)
    model = ctypes.c_void_p()
    assert native.lib.wg_model_new(ctypes.byref(p), None, ctypes.byref(model)) == 2
    assert "worm_mass" in native.error()
    assert native.lib.wg_model_new(None, None, ctypes.byref(model)) == 1
    assert "null" in native.error()
    good = native.params()
    assert native.lib.wg_model_new(ctypes.byref(good), None, ctypes.byref(model)) == 0
    assert native.lib.wg_model_step(model, -1.0) == 1
    assert native.lib.wg_model_step(model, float("nan")) == 1
    native.lib.wg_model_free(model)


def test_native_bifurcation_point_low_speed_is_period_one_without_impacts(native):
    p = native.params()
    xs = (ctypes.c_double * 50)()
    vs = (ctypes.c_double * 50)()
    summary = native.Summary()
    assert native.lib.wg_bifurcation_point(ctypes.byref(p), 0.3, 200, 50, xs, vs, 50, ctypes.byref(summary)) == 0
    assert summary.status == 0, "settled"
    assert summary.period == 1 and summary.chaotic == 0
    # The adaptive record: the period confirmed over at least 8 periods, within the bounds.
    assert 8 <= summary.record_periods <= 50 and summary.transient_periods <= 200
    assert summary.points_written == summary.record_periods
    assert math.isnan(summary.lyapunov), "no twin on a settled periodic point"
    assert summary.impacts_drive_per_period == 0 and summary.impacts_back_per_period == 0
    assert summary.xn_min > 1.0, "full meshing: xn stays beyond the backlash"
    assert max(xs[:summary.points_written]) - min(xs[:summary.points_written]) < 1e-6


def test_model_description_declares_units_and_structure(model_description):
    units = {u.name for u in model_description.unitDefinitions}
    assert {"m", "N", "N.m", "N/m", "kg", "rad/s"} <= units
    variables = {v.name: v for v in model_description.modelVariables}
    assert variables["input_torque"].causality == "input" and variables["input_torque"].unit == "N.m"
    assert variables["mesh_force"].causality == "output" and variables["mesh_force"].unit == "N"
    assert variables["mesh_damping_ratio"].variability == "tunable"
    assert variables["worm_mass"].variability == "fixed"
    outputs = [v for v in model_description.modelVariables if v.causality == "output"]
    assert len(model_description.outputs) == len(outputs)
    # The initial unknowns: the outputs, and Model Exchange's state derivatives that are no
    # output (the accelerations), as FMI 2.0 §3.2.2 asks.
    accelerations = [v for v in model_description.modelVariables if v.causality == "local" and v.derivative]
    assert [u.variable for u in model_description.initialUnknowns] == [
        v for v in model_description.modelVariables if v in outputs or v in accelerations]
    assert len(accelerations) == 8 and len(model_description.derivatives) == 16
    # The event indicators are readable locals too (FMI 3.0 declares them in ModelStructure).
    indicators = [v for v in model_description.modelVariables if v.name.startswith("indicator_")]
    assert len(indicators) == model_description.numberOfEventIndicators == 14
    categories = {c if isinstance(c, str) else c.name for c in model_description.logCategories}
    assert categories == {"logEvents", "logSolver", "logStatusWarning", "logStatusDiscard", "logStatusError",
                          "logStatusFatal"}, categories


def test_a_tight_experiment_tolerance_selects_dop853_and_agrees(fmu):
    """fmi2SetupExperiment's tolerance sets rtol; below 3e-9 the FMU integrates with DOP853."""
    runs = {}
    for tol in (1e-8, 1e-11):
        msgs = []

        def logger(component, instance, status, category, message):
            msgs.append((category.decode(), message.decode()))

        r = simulate_fmu(fmu, stop_time=2e-3, output_interval=1e-5, relative_tolerance=tol, debug_logging=True,
                         logger=logger, output=["mesh_force", "xn"])
        solver = [m for c, m in msgs if c == "logSolver"]
        assert solver, msgs[:5]
        runs[tol] = (r, solver[-1])
    assert " dopri5 " in runs[1e-8][1], runs[1e-8][1]
    assert " dop853 " in runs[1e-11][1], runs[1e-11][1]
    coarse, fine = runs[1e-8][0], runs[1e-11][0]
    scale = np.abs(fine["mesh_force"]).max()
    assert np.abs(coarse["mesh_force"] - fine["mesh_force"]).max() < 1e-5 * scale


def test_messages_reach_the_importers_logger(fmu, unzipped, model_description, vr):
    msgs = []

    def logger(component, instance, status, category, message):
        msgs.append((status, category.decode(), message.decode()))

    simulate_fmu(fmu, stop_time=3e-3, output_interval=1e-5, debug_logging=True, logger=logger, output=["xn"])
    events = [m for m in msgs if m[1] == "logEvents"]
    assert any("impact" in m[2] and "mesh+b" in m[2] for m in events), msgs[:5]
    assert any(m[1] == "logSolver" for m in msgs)
    # Errors are passed on even with debug logging off.
    errors = []
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
        fmi2CallbackFreeMemoryTYPE
    from fmpy import calloc, free

    def err_logger(component, instance, status, category, message):
        errors.append((status, category.decode(), message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(err_logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    s = FMU2Slave(guid=model_description.guid, unzipDirectory=unzipped,
                  modelIdentifier=model_description.coSimulation.modelIdentifier, instanceName="quiet")
    s.instantiate(callbacks=callbacks, loggingOn=False)
    with pytest.raises(FMICallException):
        s.getReal([vr("mesh_force")])
    assert "illegal call sequence" in errors[-1][2], errors
    s.reset()
    start(s, vr)
    with pytest.raises(FMICallException):
        s.getReal([987654])
    assert errors and errors[-1][0] == 3 and errors[-1][1] == "logStatusError"
    assert "unknown Real value reference 987654" in errors[-1][2]
    s.freeInstance()
