"""Every function of FMI 2.0 Co-Simulation in every state this FMU can reach, against the
standard's table.

The expectations are one table, tests/data/fmi2_cs_state_table.toml, written from the standard
(FMI 2.0.4 sections 4.2.4 and 2.1.3, cited there with what this FMU adds where the standard
leaves a choice). The fuzzer (fuzz/) checks its random calls against the same table.
StepInProgress and StepCanceled are unreachable here (fmi2DoStep never returns fmi2Pending), so
their columns are not tested.
"""

import ctypes
import os
from pathlib import Path

import pytest

import state_tables
from state_tables import ok, returns

from fmi_raw import (DISCARD, DO_STEP_STATUS, ERROR, FATAL, LAST_SUCCESSFUL_TIME, OK, PENDING_STATUS, TERMINATED, D,
                     I, P, SZ)

ALL = {"Instantiated", "InitializationMode", "StepComplete", "StepFailed", "Terminated", "Error", "Fatal"}


TABLE = state_tables.load("fmi2_cs_state_table.toml", saved_in="StepComplete")
KINDS = {"GetStatus": DO_STEP_STATUS, "GetRealStatus": LAST_SUCCESSFUL_TIME, "GetIntegerStatus": DO_STEP_STATUS,
         "GetBooleanStatus": TERMINATED, "GetStringStatus": PENDING_STATUS}


def test_the_table_covers_every_function_of_the_api():
    """All 34 functions minus the four that take no instance in a state (GetTypesPlatform,
    GetVersion, Instantiate, FreeInstance)."""
    from fmi_raw import SIGNATURES

    assert set(TABLE) == {n[len("fmi2"):] for n in SIGNATURES} - {"Instantiate", "FreeInstance"}
    assert len(SIGNATURES) + 2 == 34


def _saved(binary, shaft_angle):
    """A state saved in StepComplete, and its serialized bytes (in shaft-angle mode if asked)."""
    i = binary.instance()
    if shaft_angle:
        ok(i.SetInteger(i.vrs(binary.vr["excitation_mode"]), 1, (I * 1)(2)))
    i.initialize()
    assert i.DoStep(0.0, 1e-5, 1) == OK
    raw = i.serialized()
    s = i.save()
    return i, s, raw


@pytest.fixture(scope="module")
def saved(fault_binary):
    """A state saved in StepComplete with the default parameters, and its serialized bytes."""
    i, s, raw = _saved(fault_binary, False)
    yield s, raw
    i.FreeFMUstate(ctypes.byref(s))
    i.free()


@pytest.fixture(scope="module")
def saved_shaft(fault_binary):
    """The same in shaft-angle mode: what StepFailed's instance (a runaway) restores."""
    i, s, raw = _saved(fault_binary, True)
    yield s, raw
    i.FreeFMUstate(ctypes.byref(s))
    i.free()


def call(i, name, saved):
    """`name` with valid arguments for every state in which it may be called."""
    raw = saved[1]
    state = i.own_state
    vr = i.vrs(i.b.vr["mesh_damping_ratio"])
    none = i.vrs(0)
    if name == "SetDebugLogging":
        return i.SetDebugLogging(1, 0, None)
    if name == "SetupExperiment":
        return i.SetupExperiment(0, 0.0, 0.0, 0, 0.0)
    if name in ("EnterInitializationMode", "ExitInitializationMode", "Terminate", "Reset", "CancelStep"):
        return getattr(i, name)()
    if name == "GetReal":
        return i.GetReal(vr, 1, (D * 1)())
    if name == "GetInteger":
        return i.GetInteger(i.vrs(i.b.vr["formulation"]), 1, (I * 1)())
    if name in ("GetBoolean", "SetBoolean", "SetInteger"):
        return getattr(i, name)(none, 0, (I * 1)())
    if name in ("GetString", "SetString"):
        return getattr(i, name)(none, 0, (ctypes.c_char_p * 1)())
    if name == "SetReal":
        return i.SetReal(vr, 1, (D * 1)(0.1))
    if name == "GetFMUstate":
        s = P()
        status = i.GetFMUstate(ctypes.byref(s))
        if s:
            i.FreeFMUstate(ctypes.byref(s))
        return status
    if name == "SetFMUstate":
        return i.SetFMUstate(state)
    if name == "FreeFMUstate":
        return i.FreeFMUstate(ctypes.byref(P()))
    if name == "SerializedFMUstateSize":
        return i.SerializedFMUstateSize(state, ctypes.byref(SZ()))
    if name == "SerializeFMUstate":
        return i.SerializeFMUstate(state, ctypes.create_string_buffer(len(raw)), len(raw))
    if name == "DeSerializeFMUstate":
        s = P()
        status = i.DeSerializeFMUstate(raw, len(raw), ctypes.byref(s))
        if s:
            i.FreeFMUstate(ctypes.byref(s))
        return status
    if name == "GetDirectionalDerivative":
        return i.GetDirectionalDerivative(none, 0, none, 0, (D * 1)(), (D * 1)())
    if name in ("SetRealInputDerivatives", "GetRealOutputDerivatives"):
        return getattr(i, name)(none, 0, (I * 1)(), (D * 1)())
    if name == "DoStep":
        return i.DoStep(0.0, 1e-5, 1)
    out = {"GetRealStatus": D, "GetStringStatus": ctypes.c_char_p}.get(name, I)()
    return getattr(i, name)(KINDS[name], ctypes.byref(out))


def _step_failed(i):
    # Shaft-angle mode under a torque nothing balances: the worm runs away, and the step that
    # takes the mesh frequency beyond what the model resolves ends in fmi2Discard (issue 29;
    # 543e885 reached StepFailed with a largest step of 1e-15 s, which is now refused when
    # set). `saved_shaft` has the same fixed parameters, so that it restores as is.
    ok(i.SetInteger(i.vrs(i.b.vr["excitation_mode"]), 1, (I * 1)(2)))
    i.initialize()
    ok(i.set_real("input_torque", 1e8))
    assert i.DoStep(0.0, 1e-2, 1) == DISCARD


# How a new instance gets to each state (Instantiated: no call).
PATHS = {
    "InitializationMode": lambda i: ok(i.SetupExperiment(0, 0.0, 0.0, 0, 0.0), i.EnterInitializationMode()),
    "StepComplete": lambda i: i.initialize(),
    "Terminated": lambda i: (i.initialize(), ok(i.Terminate())),
    "StepFailed": _step_failed,
    "Error": lambda i: returns(ERROR, i.DoStep(0.0, 1e-5, 1)),  # illegal in Instantiated
    "Fatal": lambda i: (i.initialize(), returns(FATAL, i.Terminate())),
}


def reach(b, state, saved):
    """A new instance in `state`, holding its own copy of the saved state."""
    return state_tables.reach(b.instance(), state, PATHS, "fmi2Terminate", state_tables.owned(saved[1], "DeSerializeFMUstate"))


@pytest.mark.parametrize("state", sorted(ALL))
def test_every_function_in_every_reachable_state(fault_binary, saved, saved_shaft, state):
    saved = saved_shaft if state == "StepFailed" else saved
    failures = state_tables.failures_in(state, TABLE, lambda s: reach(fault_binary, s, saved),
                                        lambda i, n: call(i, n, saved), "fmi2")
    assert not failures, "\n".join(failures)


def test_a_panic_behind_a_boundary_is_fatal_logged_and_quiet(fault_binary, tmp_path):
    """Every export's boundary: a panic injected behind it is fmi2Fatal with its message logged,
    and nothing reaches the host's stderr, even with RUST_BACKTRACE=1 (run in a child process
    to watch its stderr)."""
    import subprocess
    import sys

    script = tmp_path / "panic.py"
    script.write_text(f"""
import os, sys
sys.path.insert(0, {str(os.path.dirname(__file__))!r})
from fmi_raw import Binary, OK
from pathlib import Path
b = Binary(Path({str(fault_binary.lib._name)!r}), Path({str(fault_binary_md())!r}))
i = b.instance()
i.initialize()
os.environ["FFI_FAULT_INJECT"] = "fmi2DoStep"
s = i.DoStep(0.0, 1e-5, 1)
print(s, [m for m in i.messages if m[1] == "logStatusFatal"])
""")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       env={**os.environ, "RUST_BACKTRACE": "1"})
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("4 "), r.stdout
    assert "fault injected into fmi2DoStep" in r.stdout and "fmi/src/ffi_toolkit.rs" in r.stdout, r.stdout
    assert r.stderr == "", r.stderr


def fault_binary_md():
    from conftest import ROOT

    return ROOT / "modelDescription.xml"


def test_a_panic_behind_the_native_api_is_internal_error_with_its_message(fault_binary):
    """The native wg_* API's boundary: a panic injected behind it is WG_STATUS_INTERNAL_ERROR
    (5), the model pointer stays NULL, and wg_last_error says what and where."""
    from conftest import Native, fault_native_path

    n = Native(fault_native_path())
    p = n.params()
    model = ctypes.c_void_p()
    os.environ["FFI_FAULT_INJECT"] = "wg_model_new"
    try:
        status = n.lib.wg_model_new(ctypes.byref(p), None, ctypes.byref(model))
    finally:
        del os.environ["FFI_FAULT_INJECT"]
    assert status == 5, (status, n.error())
    assert not model.value
    assert "fault injected into wg_model_new" in n.error() and "ffi_toolkit.rs" in n.error(), n.error()
    # Without the fault the same call succeeds: the boundary, not the arguments, refused it.
    assert n.lib.wg_model_new(ctypes.byref(p), None, ctypes.byref(model)) == 0
    n.lib.wg_model_free(model)


# ---------------------------------------------------------------- Model Exchange

ME_TABLE = state_tables.load("fmi2_me_state_table.toml", saved_in="EventMode")
ME_STATES = {"Instantiated", "InitializationMode", "EventMode", "ContinuousTimeMode", "Terminated", "Error", "Fatal"}


def test_the_model_exchange_table_covers_every_function():
    from fmi_raw import ME_SIGNATURES, SIGNATURES

    names = {n[len("fmi2"):] for n in {**SIGNATURES, **ME_SIGNATURES}}
    assert set(ME_TABLE) == names - {"Instantiate", "FreeInstance"}
    assert len(SIGNATURES) + len(ME_SIGNATURES) + 2 == 44


@pytest.fixture(scope="module")
def me_saved(fault_binary):
    """A Model Exchange state saved in Event Mode, and its serialized bytes."""
    i = fault_binary.instance(model_exchange=True)
    i.initialize()
    raw = i.serialized()
    s = i.save()
    yield s, raw
    i.FreeFMUstate(ctypes.byref(s))
    i.free()


def me_call(i, name, saved):
    """`name` with valid arguments, on a Model Exchange instance."""
    from fmi_raw import EventInfo

    x = (D * 16)()
    if name == "NewDiscreteStates":
        return i.NewDiscreteStates(ctypes.byref(EventInfo()))
    if name == "CompletedIntegratorStep":
        return i.CompletedIntegratorStep(1, ctypes.byref(I()), ctypes.byref(I()))
    if name == "SetTime":
        return i.SetTime(0.0)
    if name in ("SetContinuousStates", "GetDerivatives", "GetContinuousStates", "GetNominalsOfContinuousStates"):
        return getattr(i, name)(x, 16)
    if name == "GetEventIndicators":
        return i.GetEventIndicators((D * 14)(), 14)
    if name in ("EnterEventMode", "EnterContinuousTimeMode"):
        return getattr(i, name)()
    return call(i, name, saved)


ME_PATHS = {
    "InitializationMode": PATHS["InitializationMode"],
    "EventMode": lambda i: i.initialize(),
    "ContinuousTimeMode": lambda i: (i.initialize(), ok(i.EnterContinuousTimeMode())),
    "Terminated": PATHS["Terminated"],
    "Error": PATHS["Error"],  # no such step in Model Exchange
    "Fatal": PATHS["Fatal"],
}


def me_reach(b, state, saved):
    """A new Model Exchange instance in `state`, holding its own copy of the saved state."""
    return state_tables.reach(b.instance(model_exchange=True), state, ME_PATHS, "fmi2Terminate", state_tables.owned(saved[1], "DeSerializeFMUstate"))


@pytest.mark.parametrize("state", sorted(ME_STATES))
def test_every_model_exchange_function_in_every_reachable_state(fault_binary, me_saved, state):
    failures = state_tables.failures_in(state, ME_TABLE, lambda s: me_reach(fault_binary, s, me_saved),
                                        lambda i, n: me_call(i, n, me_saved), "fmi2")
    assert not failures, "\n".join(failures)
