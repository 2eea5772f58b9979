"""One regression test per defect of issue #8 (found by fuzzing the FMU), through the raw FMI
functions of the packed binary."""

import ctypes
import math
import resource

import pytest

from fmi_raw import (DISCARD, DO_STEP_STATUS, ERROR, LAST_SUCCESSFUL_TIME, OK, PENDING_STATUS, TERMINATED, WARNING,
                     D, I, P)


@pytest.fixture
def running(binary):
    i = binary.instance()
    i.initialize()
    assert i.DoStep(0.0, 1e-5, 1) == OK
    yield i
    i.free()


GETTERS = {"GetStatus": I, "GetRealStatus": D, "GetIntegerStatus": I, "GetBooleanStatus": I,
           "GetStringStatus": ctypes.c_char_p}
KINDS = [DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED]
PROVIDED = {("GetStatus", DO_STEP_STATUS), ("GetRealStatus", LAST_SUCCESSFUL_TIME), ("GetBooleanStatus", TERMINATED)}


def test_1_a_status_a_getter_cannot_provide_is_discard_and_leaves_the_instance_healthy(running):
    t = 1e-5
    for getter, ctype in GETTERS.items():
        for kind in KINDS:
            out = ctype()
            status = getattr(running, getter)(kind, ctypes.byref(out))
            assert status == (OK if (getter, kind) in PROVIDED else DISCARD), (getter, kind)
            # The instance is unchanged: the next step runs.
            assert running.DoStep(t, 1e-5, 1) == OK, (getter, kind, running.messages[-1:])
            t += 1e-5
    # An unknown kind is a bad argument.
    assert running.GetStatus(7, ctypes.byref(I())) == ERROR


@pytest.mark.parametrize("name,value", [
    ("characteristic_length", 1e308), ("input_torque", 1e308), ("load_torque", 1e308),
    ("mesh_damping_ratio", 1e308), ("support_damping_ratio", 1e308), ("wheel_mass", 4.9e-324),
    ("worm_speed", 1e15), ("wheel_inertia", 1e-12),
    # Found by the fuzzer (seed 20261214): the output power overflowed after the divergence.
    ("load_torque_fluctuation", 1e308),
])
def test_2_3_values_that_break_the_model_are_refused_where_they_are_set(binary, name, value):
    """Each value is valid alone; the model they make is not (non-finite groups, NaN outputs,
    absurd stiffness or mesh frequency). They are refused at fmi2SetReal, with a reason,
    and nothing changes."""
    i = binary.instance()
    before = i.serialized()
    assert i.set_real(name, value) == ERROR
    assert any(w in i.messages[-1][2] for w in ("finite", "stiff", "mesh frequency", "clearances", "range", "mass ratio")), \
        i.messages[-1]
    assert i.Reset() == OK
    assert i.payload(i.serialized()) == i.payload(before)
    # The defaults still run, and every output is finite.
    i.initialize()
    for k in range(10):
        assert i.DoStep(k * 1e-5, 1e-5, 1) == OK
    outputs = [v for v in i.b.vr if v in ("mesh_force", "xn", "dynamic_factor", "static_mesh_force")]
    for v in outputs:
        status, x = i.get_real(v)
        assert status == OK and math.isfinite(x), (v, x)
    i.free()


def test_3_an_absurd_step_is_refused_at_once_and_a_long_one_is_legal(running):
    assert running.DoStep(1e-5, 1e300, 1) == ERROR
    assert "precision" in running.messages[-1][2]
    assert running.Reset() == OK
    running.initialize()
    # 1 s is 4e4 forcing periods: more steps than the old fixed budget spread over one call
    # would need at higher speeds; the budget is per forcing period now, so it just runs.
    assert running.DoStep(0.0, 1.0, 1) == OK, running.messages[-1:]


def test_4_debug_logging_names_the_categories_that_log(binary):
    i = binary.instance(logging_on=True)
    cats = (ctypes.c_char_p * 1)(b"logEvents")
    assert i.SetDebugLogging(1, 1, cats) == OK
    i.initialize()
    for k in range(200):
        assert i.DoStep(k * 1e-5, 1e-5, 1) == OK
    logged = {m[1] for m in i.messages}
    assert "logEvents" in logged and "logSolver" not in logged, logged
    i.free()


def test_5_a_refused_call_changes_nothing(running):
    s0 = running.save()
    before = running.serialized()
    # A value that would break the model is refused at fmi2SetReal, before any step.
    assert running.set_real("mesh_damping_ratio", 1e308) == ERROR
    assert running.payload(running.serialized()) == running.payload(before)
    # Back out of the Error state with the saved state; a refused step (a wrong
    # communication point) leaves the model where it was too.
    assert running.SetFMUstate(s0) == OK
    assert running.DoStep(0.5, 1e-5, 1) == ERROR
    assert running.payload(running.serialized()) == running.payload(before)
    running.FreeFMUstate(ctypes.byref(s0))


def test_6_the_event_log_is_drained_every_step_and_states_stay_small(binary):
    """Memory stays flat: the log is bounded per step and drained whether the step succeeds
    or is discarded, and saved states do not carry it."""
    i = binary.instance(logging_on=True)
    i.initialize()
    assert i.set_real("worm_speed", 20400.0) == OK  # omega = 1.5: an impact every period
    size = len(i.serialized())
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert i.DoStep(0.0, 1.0, 1) == OK
    events = [m for m in i.messages if m[1] == "logEvents"]
    assert len(events) == 10_001 and "more crossings in this step are not listed" in events[-1][2], \
        (len(events), events[-1])
    i.messages.clear()
    states = [i.save() for _ in range(50)]
    assert len(i.serialized()) == size
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0) / 1024
    assert grown_mb < 50, f"{grown_mb:.0f} MB"
    for s in states:
        assert i.FreeFMUstate(ctypes.byref(s)) == OK
    i.free()


def test_a_state_of_another_instance_is_refused_with_the_reason(binary):
    """Found in review: the registry recorded a state's instance and did not check it, so b
    could set, serialize or free a's state (an alias across threads)."""
    a, b = binary.instance(), binary.instance(logging_on=True)
    a.initialize()
    b.initialize()
    s = a.save()
    for name, args in (("SetFMUstate", (s,)), ("FreeFMUstate", (ctypes.byref(s),)),
                       ("SerializedFMUstateSize", (s, ctypes.byref(ctypes.c_size_t())))):
        assert getattr(b, name)(*args) == ERROR, name
        assert "FMUstate is an FMU state of another instance" in b.messages[-1][2], b.messages[-1]
    assert a.SetFMUstate(s) == OK
    assert a.FreeFMUstate(ctypes.byref(s)) == OK
    a.free()
    b.free()


def test_9_a_state_from_another_parameterization_warns_and_restores_its_parameters(binary):
    a, b = binary.instance(logging_on=True), binary.instance(logging_on=True)
    assert a.set_real("mesh_stiffness", 3e9) == OK
    a.initialize()
    raw = a.serialized()
    b.initialize()
    s = P()
    assert b.DeSerializeFMUstate(raw, len(raw), ctypes.byref(s)) == OK
    assert b.SetFMUstate(s) == WARNING
    assert "mesh_stiffness: 2000000000 -> 3000000000" in b.messages[-1][2], b.messages[-1]
    assert b.get_real("mesh_stiffness") == (OK, 3e9)
    b.FreeFMUstate(ctypes.byref(s))
    a.free()
    b.free()


def test_10_huge_array_lengths_are_refused_before_they_are_read(binary):
    n = 1 << 40
    i = binary.instance()
    one = (I * 1)()
    # Illegal here: refused by the state check before the arrays are looked at.
    assert i.GetBoolean(i.vrs(0), n, one) == ERROR
    assert i.Reset() == OK
    i.initialize()
    # Legal: the first value reference is checked and refused, the rest is never read.
    assert i.GetBoolean(i.vrs(999999), n, one) == ERROR
    assert i.Reset() == OK
    assert i.SetBoolean(i.vrs(999999), n, one) == ERROR
    assert i.Reset() == OK
    cats = (ctypes.c_char_p * 1)(b"logNothing")
    assert i.SetDebugLogging(1, n, cats) == ERROR
    i.free()


def test_11_small_ones(binary):
    i = binary.instance()
    # A tolerance below what any step can meet.
    assert i.SetupExperiment(1, 4.9e-324, 0.0, 0, 0.0) == ERROR
    assert i.Reset() == OK
    # A communication point 9e-7 s off, with a 1 s step.
    i.initialize()
    assert i.DoStep(9e-7, 1.0, 1) == ERROR
    assert i.Reset() == OK
    # A step below the resolution of the time.
    i.initialize(start=1e17)
    assert i.DoStep(1e17, 1e-5, 1) == ERROR and "resolution" in i.messages[-1][2]
    assert i.Reset() == OK
    # Outputs are readable in the Error state reached from Instantiated.
    assert i.DoStep(0.0, 1e-5, 1) == ERROR
    status, f = i.get_real("mesh_force")
    assert status == OK and f > 0, (status, f, i.messages[-1:])
    i.free()


def test_11_native_api_refuses_bad_solver_options(native):
    p = native.params()
    model = ctypes.c_void_p()
    for bad in (-1.0, float("nan"), float("inf")):
        opts = native.Options(relative_tolerance=1e-8, absolute_tolerance=1e-10, max_step=bad)
        assert native.lib.wg_model_new(ctypes.byref(p), ctypes.byref(opts), ctypes.byref(model)) == 1
        assert "max_step" in native.error()
    opts = native.Options(relative_tolerance=1e-8, absolute_tolerance=1e-10, max_step=0.0)
    assert native.lib.wg_model_new(ctypes.byref(p), ctypes.byref(opts), ctypes.byref(model)) == 0
    native.lib.wg_model_free(model)


def test_a_crashing_importer_environment_is_not_needed_for_errors(binary):
    """No logger at all: errors still return fmi2Error and nothing crashes."""
    from fmi_raw import Callbacks

    cb = Callbacks()
    c = binary.lib.fmi2Instantiate(b"x", 1, binary.guid, b"", ctypes.byref(cb), 0, 0)
    assert c
    assert binary.lib.fmi2DoStep(c, 0.0, 1e-5, 1) == ERROR
    binary.lib.fmi2FreeInstance(c)
    assert binary.lib.fmi2DoStep(c, 0.0, 1e-5, 1) == ERROR, "a freed component is refused"

