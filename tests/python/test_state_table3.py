"""Every function of FMI 3.0 (fmi3Functions.h) that acts on an instance, in every state this
Co-Simulation FMU can reach, against the standard's table.

The expectations are one table, tests/data/fmi3_cs_state_table.toml, written from the standard
(FMI 3.0.2 sections 2.3.1 and 4.2, cited there with what this FMU adds where the standard leaves
a choice). Which functions exist comes from the standard's own header as fmpy installs it
(fmpy/c-code/fmi3FunctionTypes.h), not from this repository.
"""

import ctypes
import os
import re
import zipfile
from pathlib import Path

import pytest

from fmi3_raw import LOG, SIGNATURES, TYPES, Binary3, B, D, P, S, SZ
import state_tables
from state_tables import ok, returns
from fmi_raw import DISCARD, ERROR, FATAL, OK

# Co-Simulation's reachable states (Model Exchange's are below).
ALL = {"Instantiated", "InitializationMode", "StepMode", "StepDiscarded", "Terminated", "Error", "Fatal"}
INSTANCE_FREE = {"GetVersion", "InstantiateModelExchange", "InstantiateCoSimulation",
                 "InstantiateScheduledExecution", "FreeInstance"}


TABLE = state_tables.load("fmi3_cs_state_table.toml", saved_in="StepMode")


def standard_functions():
    """The function names of FMI 3.0, from the standard's header (one `fmi3<Name>TYPE` each)."""
    import fmpy

    header = Path(fmpy.__file__).parent / "c-code" / "fmi3FunctionTypes.h"
    return set(re.findall(r"\bfmi3(\w+)TYPE\b", header.read_text()))


def test_the_table_covers_every_function_of_the_standard():
    names = standard_functions()
    assert len(names) == 75, sorted(names)
    assert set(TABLE) == names - INSTANCE_FREE
    assert {n[len("fmi3"):] for n in SIGNATURES} == names


@pytest.fixture(scope="module")
def fmu3_description(fmu3, tmp_path_factory):
    d = tmp_path_factory.mktemp("fmu3")
    zipfile.ZipFile(fmu3).extractall(d)
    return d / "modelDescription.xml"


@pytest.fixture(scope="module")
def fault3(fault_binary, fmu3_description):
    """The fault-injection library's FMI 3.0 functions (every export is in the binary)."""
    return Binary3(Path(fault_binary.lib._name), fmu3_description)


def test_the_binary_exports_every_function_of_the_standard(fault3):
    missing = [n for n in standard_functions() if not hasattr(fault3.lib, "fmi3" + n)]
    assert not missing, missing


def _saved(binary, shaft_angle):
    """A state saved in Step Mode, and its serialized bytes (in shaft-angle mode if asked)."""
    i = binary.instance()
    if shaft_angle:
        ok(i.set("Int64", excitation_mode=2))
    i.initialize()
    assert i.step(0.0, 1e-5)[0] == OK
    raw = i.serialized()
    s = P()
    assert i.GetFMUState(ctypes.byref(s)) == OK
    return i, s, raw


@pytest.fixture(scope="module")
def saved(fault3):
    """A state saved in Step Mode with the default parameters, and its serialized bytes."""
    i, s, raw = _saved(fault3, False)
    yield s, raw
    i.FreeFMUState(ctypes.byref(s))
    i.free()


@pytest.fixture(scope="module")
def saved_shaft(fault3):
    """The same in shaft-angle mode: what Step Discarded's instance (a runaway) restores."""
    i, s, raw = _saved(fault3, True)
    yield s, raw
    i.FreeFMUState(ctypes.byref(s))
    i.free()


def default_args(name):
    """Valid arguments for a function whose list may be empty: NULL instance-free pointers are
    1-element buffers, counts 0, flags false."""
    args = []
    for t in SIGNATURES["fmi3" + name][0][1:]:
        if t in (P, S):
            args.append(None)
        elif issubclass(t, ctypes._Pointer):
            args.append((t._type_ * 1)())
        elif t is B:
            args.append(False)
        elif t is D:
            args.append(0.0)
        else:
            args.append(0)
    return args


def call(i, name, saved):
    """`name` with valid arguments for every state in which it may be called."""
    raw = saved[1]
    state = i.own_state
    vr = i.vrs(i.b.vr["mesh_damping_ratio"])
    if name == "SetDebugLogging":
        return i.SetDebugLogging(True, 0, None)
    if name == "EnterInitializationMode":
        return i.EnterInitializationMode(False, 0.0, 0.0, False, 0.0)
    if name == "GetFloat64":
        return i.GetFloat64(vr, 1, (D * 1)(), 1)
    if name == "SetFloat64":
        return i.SetFloat64(vr, 1, (D * 1)(0.1), 1)
    if name == "GetFMUState":
        s = P()
        status = i.GetFMUState(ctypes.byref(s))
        if s:
            i.FreeFMUState(ctypes.byref(s))
        return status
    if name == "SetFMUState":
        return i.SetFMUState(state)
    if name == "SerializedFMUStateSize":
        return i.SerializedFMUStateSize(state, ctypes.byref(SZ()))
    if name == "SerializeFMUState":
        return i.SerializeFMUState(state, ctypes.create_string_buffer(len(raw)), len(raw))
    if name == "DeserializeFMUState":
        s = P()
        status = i.DeserializeFMUState(raw, len(raw), ctypes.byref(s))
        if s:
            i.FreeFMUState(ctypes.byref(s))
        return status
    if name == "FreeFMUState":
        return i.FreeFMUState(ctypes.byref(P()))
    if name == "DoStep":
        return i.step(0.0, 1e-5)[0]
    if name in ("GetNumberOfVariableDependencies", "GetVariableDependencies"):
        return getattr(i, name)(i.b.vr["mesh_force"], *default_args(name)[1:])
    return getattr(i, name)(*default_args(name))


def _step_discarded(i):
    # Shaft-angle mode under a torque nothing balances: the worm runs away, and the step that
    # takes the mesh frequency beyond what the model resolves is fmi3Discard, with
    # terminateSimulation (issue 29; 543e885 used a largest step of 1e-15 s, now refused when
    # set). `saved_shaft` has the same fixed parameters, so that it restores as is.
    ok(i.set("Int64", excitation_mode=2))
    i.initialize()
    ok(i.set("Float64", input_torque=1e8))
    s, event, terminate, early, last = i.step(0.0, 1e-2)
    assert (s, event, terminate, early) == (DISCARD, False, True, False), i.messages[-1:]
    assert 0.0 <= last < 1e-2  # where the model stays


# How a new instance gets to each state (Instantiated: no call).
PATHS = {
    "InitializationMode": lambda i: ok(i.EnterInitializationMode(False, 0.0, 0.0, False, 0.0)),
    "StepMode": lambda i: i.initialize(),
    "Terminated": lambda i: (i.initialize(), ok(i.Terminate())),
    "StepDiscarded": _step_discarded,
    "Error": lambda i: returns(ERROR, i.step(0.0, 1e-5)[0]),  # illegal in Instantiated
    "Fatal": lambda i: (i.initialize(), returns(FATAL, i.Terminate())),
}


def reach(b, state, saved):
    """A new instance in `state`, holding its own copy of the saved state."""
    i = b.instance()
    assert i.c, i.messages
    return state_tables.reach(i, state, PATHS, "fmi3Terminate", state_tables.owned(saved[1], "DeserializeFMUState"))


@pytest.mark.parametrize("state", sorted(ALL))
def test_every_function_in_every_reachable_state(fault3, saved, saved_shaft, state):
    saved = saved_shaft if state == "StepDiscarded" else saved
    failures = state_tables.failures_in(state, TABLE, lambda s: reach(fault3, s, saved), lambda i, n: call(i, n, saved),
                                        "fmi3")
    assert not failures, "\n".join(failures)


def test_typed_getters_refuse_another_types_value_references(fault3):
    """FMI 3.0 has a getter per type: an Enumeration is read with fmi3GetInt64 only, a Float64
    with fmi3GetFloat64 only; the time is a Float64 the layer answers for."""
    i = fault3.instance()
    i.initialize()
    assert fault3.type["formulation"] == "Enumeration" and fault3.type["time"] == "Float64"
    assert i.get("Int64", "formulation", "excitation_mode") == (OK, [1, 1])
    assert i.get("Int32", "formulation")[0] == ERROR
    assert "is a variable of type Enumeration, not Int32" in i.messages[-1][2], i.messages[-1]
    i.free()
    i = fault3.instance()
    i.initialize()
    assert i.get("Float64", "time", "mesh_damping_ratio") == (OK, [0.0, fault3.start["mesh_damping_ratio"]])
    assert i.step(0.0, 2.5e-4)[0] == OK
    status, (t, force) = i.get("Float64", "time", "mesh_force")
    assert status == OK and t == 2.5e-4
    # The same force as a read without the time (the slow path reads one by one).
    assert i.get("Float64", "mesh_force") == (OK, [force])
    assert i.set("Float64", time=1.0) == ERROR
    assert "independent variable" in i.messages[-1][2]
    i.free()


def test_scalars_only_and_out_of_range_enumerations(fault3):
    i = fault3.instance()
    i.initialize()
    out = (D * 2)()
    assert i.GetFloat64(i.vrs(i.b.vr["mesh_force"]), 1, out, 2) == ERROR
    assert "every variable of this FMU is a scalar" in i.messages[-1][2]
    i.free()
    i = fault3.instance()
    vals = (TYPES["Int64"] * 1)(1 << 40)
    assert i.SetInt64(i.vrs(i.b.vr["formulation"]), 1, vals, 1) == ERROR
    assert "no item of its enumeration" in i.messages[-1][2]
    i.free()
    i = fault3.instance()
    assert i.set("Int64", formulation=2) == OK and i.get("Int64", "formulation")[0] == ERROR  # Instantiated
    i.free()


def test_instantiation_refuses_event_mode_and_a_wrong_token(fault3):
    assert not fault3.instance(event_mode=True).c
    i = fault3.instance(token=b"{00000000-0000-0000-0000-000000000000}")
    assert not i.c and "does not match" in i.messages[-1][2], i.messages
    messages = []
    log = LOG(lambda env, status, category, message: messages.append(message.decode()))
    args = (b"se", fault3.token, b"", False, False, None, log, None, None, None)
    assert not fault3.lib.fmi3InstantiateScheduledExecution(*args)
    assert "no Scheduled Execution interface" in messages[-1], messages
    me = fault3.lib.fmi3InstantiateModelExchange(b"me", fault3.token, b"", False, False, None, log)
    assert me
    fault3.lib.fmi3FreeInstance(me)


# ---------------------------------------------------------------- Model Exchange

ME_TABLE = state_tables.load("fmi3_me_state_table.toml", saved_in="EventMode")
ME_STATES = {"Instantiated", "InitializationMode", "EventMode", "ContinuousTimeMode", "Terminated", "Error", "Fatal"}


def test_the_model_exchange_table_covers_every_function_of_the_standard():
    assert set(ME_TABLE) == standard_functions() - INSTANCE_FREE


@pytest.fixture(scope="module")
def me_saved(fault3):
    """A Model Exchange state saved in Event Mode, and its serialized bytes."""
    i = fault3.instance(model_exchange=True)
    i.initialize()
    raw = i.serialized()
    s = P()
    assert i.GetFMUState(ctypes.byref(s)) == OK
    yield s, raw
    i.FreeFMUState(ctypes.byref(s))
    i.free()


def me_call(i, name, saved):
    """`name` with valid arguments, on a Model Exchange instance."""
    if name in ("SetContinuousStates", "GetContinuousStateDerivatives", "GetContinuousStates",
                "GetNominalsOfContinuousStates"):
        return getattr(i, name)((D * 16)(), 16)
    if name == "GetEventIndicators":
        return i.GetEventIndicators((D * 14)(), 14)
    if name == "SetTime":
        return i.SetTime(0.0)
    if name == "CompletedIntegratorStep":
        return i.CompletedIntegratorStep(True, ctypes.byref(B()), ctypes.byref(B()))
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
    i = b.instance(model_exchange=True)
    assert i.c, i.messages
    return state_tables.reach(i, state, ME_PATHS, "fmi3Terminate", state_tables.owned(saved[1], "DeserializeFMUState"))


@pytest.mark.parametrize("state", sorted(ME_STATES))
def test_every_model_exchange_function_in_every_reachable_state(fault3, me_saved, state):
    failures = state_tables.failures_in(state, ME_TABLE, lambda s: me_reach(fault3, s, me_saved),
                                        lambda i, n: me_call(i, n, me_saved), "fmi3")
    assert not failures, "\n".join(failures)
