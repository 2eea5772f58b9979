"""WormGear.fmu (FMI 2.0) and WormGear-fmi3.fmu (FMI 3.0) as Model Exchange, integrated by fmpy's
CVode (an integrator nobody here wrote): their outputs against the Co-Simulation FMU, their
contact events against Co-Simulation's event log, their impact counts, and the calls an importer
makes."""

import re

import numpy as np
import pytest
from fmpy import extract, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model

STOP = 0.01
GRID = 1e-5
OUTPUTS = ["mesh_force", "xn", "displacement_worm_x", "velocity_wheel_z", "rotation_rate_wheel",
           "worm_shaft_speed", "support_force_wheel_y", "contact_state", "impact_count"]


def co_simulation(fmu, **kw):
    """The CS run and its contact events (times in s) from the logEvents messages."""
    messages = []
    r = simulate_fmu(fmu, stop_time=STOP, output_interval=GRID, output=OUTPUTS + ["omega", "mesh_frequency"],
                     debug_logging=True, logger=lambda env, name, status, cat, msg: messages.append(
                         (cat.decode(), msg.decode())), **kw)
    omega_n = r["mesh_frequency"][0] / r["omega"][0]
    taus = [float(re.match(r"tau = ([\d.e+-]+):", m).group(1)) for c, m in messages if c == "logEvents"]
    return r, np.array(taus) / omega_n


def model_exchange(fmu, rtol, grid, **kw):
    """The ME run at the times of `grid` (the CS run's), and the times of its events (fmpy
    records two rows at an event, before and after it; at a grid time, the last is kept)."""
    r = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol, stop_time=STOP,
                     output_interval=GRID, output=OUTPUTS, **kw)
    t = r["time"]
    at_event = np.where(np.diff(t) == 0)[0]
    events = np.array([t[i] for i in at_event if abs(t[i] - round(t[i] / GRID) * GRID) > 1e-12])
    return r[[np.where(t == s)[0][-1] for s in grid]], events


def worst(a, b, names):
    return max(np.abs(a[n].astype(float) - b[n].astype(float)).max() / max(np.ptp(a[n].astype(float)), 1e-300)
               for n in names)


@pytest.fixture(scope="module")
def cs_run(fmu):
    return co_simulation(fmu)


@pytest.fixture(params=["fmu", "fmu3"])
def me_fmu(request):
    """Each archive's Model Exchange interface."""
    return request.getfixturevalue(request.param)


def test_cvode_follows_co_simulation_ever_closer_as_its_tolerance_tightens(me_fmu, cs_run):
    fmu = me_fmu
    cs, _ = cs_run
    reals = [n for n in OUTPUTS if n not in ("contact_state", "impact_count")]
    errors = {}
    for rtol in (1e-7, 1e-10):
        me, _ = model_exchange(fmu, rtol, cs["time"])
        assert np.array_equal(me["time"], cs["time"])
        errors[rtol] = worst(cs, me, reals)
        # The same contacts: the discrete outputs equal at every one of the 1001 points.
        assert np.array_equal(me["impact_count"], cs["impact_count"]), rtol
        assert me["impact_count"][-1] > 50
    # Measured here: 2.6e-5 and 3.5e-8 of each output's range.
    assert errors[1e-10] < 1e-6, errors
    assert errors[1e-10] < errors[1e-7] / 30, errors


def test_every_contact_event_is_located_where_co_simulation_locates_it(me_fmu, cs_run):
    fmu = me_fmu
    cs, cs_events = cs_run
    _, me_events = model_exchange(fmu, 1e-10, cs["time"])
    assert len(cs_events) > 100
    assert len(me_events) == len(cs_events)
    # CVode's root finder against CS's event location: within the integrators' tolerance.
    gap = np.abs(me_events - cs_events).max()
    assert gap < 1e-10, gap  # measured 1.8e-12 s (the natural period is 150 µs)


def test_shaft_angle_mode_under_model_exchange(fmu, me_fmu):
    """The phase is a state: with the shaft angle driving the mesh, ME still follows CS."""
    start = {"excitation_mode": 2}
    cs, _ = co_simulation(fmu, start_values=start)
    me, _ = model_exchange(me_fmu, 1e-10, cs["time"], start_values=start)
    assert np.array_equal(me["impact_count"], cs["impact_count"])
    assert worst(cs, me, ["mesh_force", "worm_shaft_speed", "xn"]) < 1e-6


@pytest.fixture
def me_instance(fmu, model_description):
    """An ME instance with callbacks of its own: fmpy's shared default callbacks carry a logger
    proxy that an earlier simulate_fmu in the same process can leave dangling."""
    from fmpy.fmi2 import (defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

    messages = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, cat, msg: messages.append(msg.decode()))
    callbacks.allocateMemory = defaultCallbacks.allocateMemory
    callbacks.freeMemory = defaultCallbacks.freeMemory
    m = FMU2Model(guid=model_description.guid, unzipDirectory=extract(fmu), modelIdentifier="WormGear",
                  instanceName="me")
    m.instantiate(callbacks=callbacks)
    m.messages = messages
    yield m
    m.freeInstance()


def test_the_importers_calls(me_instance, model_description):
    import ctypes

    m = me_instance
    nx, nz = model_description.numberOfContinuousStates, model_description.numberOfEventIndicators
    assert (nx, nz) == (16, 14)
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    new_iteration, terminate, _, values_changed, _, _ = m.newDiscreteStates()
    assert not (new_iteration or terminate or values_changed)
    m.enterContinuousTimeMode()
    x, nominals, dx = ((ctypes.c_double * nx)() for _ in range(3))
    z = (ctypes.c_double * nz)()
    m.getContinuousStates(x, nx)
    # The states are the displacement, rotation and rate outputs, in the order of Derivatives.
    names = [d.variable.derivative.name for d in model_description.derivatives]
    vr = {v.name: v.valueReference for v in model_description.modelVariables}
    assert list(x) == m.getReal([vr[n] for n in names])
    m.getNominalsOfContinuousStates(nominals, nx)
    assert all(n > 0 for n in nominals) and all(abs(a) < 1e3 * n for a, n in zip(x, nominals))
    m.getEventIndicators(z, nz)
    assert all(v != 0 for v in z)
    # ... and they are the indicator variables.
    indicators = [v.valueReference for v in model_description.modelVariables if v.name.startswith("indicator_")]
    assert m.getReal(indicators) == list(z)
    # The derivatives of the displacements and rotations are their rates (the next states),
    # and the rates' are the accelerations, which are variables too.
    m.getDerivatives(dx, nx)
    assert list(dx)[:8] == list(x)[8:]
    assert list(dx)[8:] == m.getReal([vr[d.variable.name] for d in model_description.derivatives[8:]])
    # Bad calls: a wrong length, a NaN time, a state of the wrong length: fmi2Error.
    with pytest.raises(FMICallException):
        m.getDerivatives(dx, nx - 1)
    assert "15 states given; this model has 16" in m.messages[-1]


def test_bad_model_exchange_calls_are_refused_with_the_reason(me_instance):
    import ctypes

    m = me_instance
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    with pytest.raises(FMICallException):
        m.setTime(float("nan"))
    assert "time NaN must be finite" in m.messages[-1]


def test_fmu_states_of_model_exchange_restore_the_point_to_the_bit(fmu, model_description, me_instance):
    """Get, set and serialize in Continuous-Time Mode: the states, the time and the latched
    modes come back (the derivatives and indicators equal to the bit), in this instance and in
    a fresh one; a Co-Simulation state is refused with the reason."""
    import ctypes

    from fmpy.fmi2 import FMU2Slave

    m = me_instance
    nx, nz = 16, 14
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    m.newDiscreteStates()
    m.enterContinuousTimeMode()

    def point(inst):
        x, dx, z = (ctypes.c_double * nx)(), (ctypes.c_double * nx)(), (ctypes.c_double * nz)()
        inst.getContinuousStates(x, nx)
        inst.getDerivatives(dx, nx)
        inst.getEventIndicators(z, nz)
        return list(x), list(dx), list(z)

    x0, dx0, _ = point(m)
    # Move to another point: a step along the field, a later time, the modes switched there.
    x1 = (ctypes.c_double * nx)(*[a + 2e-6 * d for a, d in zip(x0, dx0)])
    m.setTime(2e-6)
    m.setContinuousStates(x1, nx)
    m.enterEventMode()
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    saved_point = point(m)
    state = m.getFMUstate()
    raw = m.serializeFMUstate(state)
    m.setTime(4e-6)
    m.setContinuousStates((ctypes.c_double * nx)(*x0), nx)
    assert point(m) != saved_point
    m.setFMUstate(state)
    assert point(m) == saved_point
    other = FMU2Model(guid=model_description.guid, unzipDirectory=extract(fmu), modelIdentifier="WormGear",
                      instanceName="me2")
    other.instantiate(callbacks=m.callbacks)
    restored = other.deSerializeFMUstate(raw)
    assert other.serializeFMUstate(restored) == raw
    other.setFMUstate(restored)
    assert point(other) == saved_point
    other.freeFMUstate(restored)
    other.freeInstance()
    m.freeFMUstate(state)
    # A Co-Simulation instance's state is not this interface's.
    cs = FMU2Slave(guid=model_description.guid, unzipDirectory=extract(fmu), modelIdentifier="WormGear",
                   instanceName="cs")
    cs.instantiate()
    cs.setupExperiment(startTime=0.0)
    cs.enterInitializationMode()
    cs.exitInitializationMode()
    cs_raw = cs.serializeFMUstate(cs.getFMUstate())
    cs.freeInstance()
    with pytest.raises(FMICallException):
        m.deSerializeFMUstate(cs_raw)
    assert "FMI 2.0 Co-Simulation API and this instance is FMI 2.0 Model Exchange" in m.messages[-1]


def test_in_initialization_mode_the_point_follows_the_values_set_there(fmu, model_description, me_instance):
    """The states an importer reads in Initialization Mode are the equilibrium of the values
    set so far (here worm_speed and load_torque, set after EnterInitializationMode), the same
    bits as with those values set before it; and a state saved there deserializes (the fuzzer
    found it refused, the point kept from the entry into the mode)."""
    import ctypes

    nx = 16
    vr = {v.name: v.valueReference for v in model_description.modelVariables}
    changed = ([vr["worm_speed"], vr["load_torque"]], [150.1, 2500.0])

    def states(inst):
        x = (ctypes.c_double * nx)()
        inst.getContinuousStates(x, nx)
        return list(x)

    m = me_instance
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    before = states(m)
    m.setReal(*changed)
    after = states(m)
    assert after != before
    other = FMU2Model(guid=model_description.guid, unzipDirectory=extract(fmu), modelIdentifier="WormGear",
                      instanceName="me-set-first")
    other.instantiate(callbacks=m.callbacks)
    other.setupExperiment(startTime=0.0)
    other.setReal(*changed)
    other.enterInitializationMode()
    assert states(other) == after
    state = m.getFMUstate()
    restored = other.deSerializeFMUstate(m.serializeFMUstate(state))
    other.setFMUstate(restored)
    assert states(other) == after
    other.exitInitializationMode()
    m.exitInitializationMode()
    assert states(other) == states(m)
    other.freeFMUstate(restored)
    other.freeInstance()
    m.freeFMUstate(state)
