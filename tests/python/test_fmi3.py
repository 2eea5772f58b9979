"""WormGear-fmi3.fmu (FMI 3.0 Co-Simulation) through fmpy: validation, its description against
the FMI 2.0 one (both written from the one variable table), the default experiment against the
FMI 2.0 FMU, and FMU states."""

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

# FMI 2.0 type -> FMI 3.0 type (an Enumeration stays one; FMI 3.0 reads it as Int64).
TYPE3 = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "Enumeration": "Enumeration"}


@pytest.fixture(scope="module")
def md3(fmu3):
    return read_model_description(fmu3)


def test_validate_fmu_finds_no_problems(fmu3):
    assert validate_fmu(fmu3) == []


def test_the_description_is_the_fmi2_description_in_fmi3_terms(md3, model_description):
    md2 = model_description
    assert md3.fmiVersion == "3.0"
    assert md3.instantiationToken == md2.guid
    assert md3.coSimulation.modelIdentifier == md2.coSimulation.modelIdentifier
    cs = md3.coSimulation
    # (fmpy names both versions' attributes in FMI 2.0's spelling)
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.canHandleVariableCommunicationStepSize
    assert not cs.hasEventMode and not cs.providesIntermediateUpdate
    independent = [v for v in md3.modelVariables if v.causality == "independent"]
    assert [(v.name, v.type, v.unit) for v in independent] == [("time", "Float64", "s")]
    rest = [v for v in md3.modelVariables if v.causality != "independent"]
    assert len(rest) == len(md2.modelVariables)
    for v2, v3 in zip(md2.modelVariables, rest):
        assert (v3.name, v3.valueReference, v3.causality, v3.variability) == (
            v2.name, v2.valueReference, v2.causality, v2.variability)
        assert v3.type == TYPE3[v2.type], v2.name
        declared = [getattr(v.declaredType, "name", None) for v in (v2, v3)]
        assert (v3.unit, v3.displayUnit, declared[1]) == (v2.unit, v2.displayUnit, declared[0]), v2.name
        if v2.start is not None:
            assert v3.start == v2.start or float(v3.start) == float(v2.start), v2.name
    vrs = {len(set(v.valueReference for v in md3.modelVariables))}
    assert vrs == {len(md3.modelVariables)}, "FMI 3.0 value references are unique"
    outputs2 = [(u.variable.name, sorted(d.name for d in u.dependencies)) for u in md2.outputs]
    outputs3 = [(u.variable.name, sorted(d.name for d in u.dependencies)) for u in md3.outputs]
    assert outputs3 == outputs2
    assert [u.variable.name for u in md3.initialUnknowns] == [u.variable.name for u in md2.initialUnknowns]
    # Model Exchange: the same states in the same order, the same event indicators.
    assert [d.variable.name for d in md3.derivatives] == [d.variable.name for d in md2.derivatives]
    assert [d.variable.derivative.name for d in md3.derivatives] == [d.variable.derivative.name for d in md2.derivatives]
    assert len(md3.eventIndicators) == md2.numberOfEventIndicators == 14
    units2 = {u.name: [(d.name, d.factor) for d in u.displayUnits] for u in md2.unitDefinitions}
    units3 = {u.name: [(d.name, d.factor) for d in u.displayUnits] for u in md3.unitDefinitions}
    assert units3 == units2


def relative_difference(a, b):
    """max |a - b| over each output's range, the worst output."""
    worst = 0.0
    for name in a.dtype.names[1:]:
        x, y = a[name].astype(float), b[name].astype(float)
        span = max(np.ptp(x), np.abs(x).max(), 1e-300)
        worst = max(worst, np.abs(x - y).max() / span)
    return worst


def test_the_default_experiment_agrees_with_fmi2(fmu, fmu3):
    r2 = simulate_fmu(fmu)
    r3 = simulate_fmu(fmu3)
    assert r2.dtype.names == r3.dtype.names and len(r2) == len(r3) > 100
    assert np.array_equal(r2["time"], r3["time"])
    assert relative_difference(r2, r3) <= 1e-9
    # Not a constant run: the gear meshes, its force changes sign over the experiment.
    assert np.ptp(r3["mesh_force"]) > 0


def instance(fmu3, md3, name="wg3"):
    s = FMU3Slave(guid=md3.instantiationToken, unzipDirectory=extract(fmu3),
                  modelIdentifier=md3.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    return s


def run(s, vrs, t, h, n):
    rows = []
    for _ in range(n):
        event, terminate, early, last = s.doStep(t, h)
        assert (event, terminate, early) == (False, False, False)
        t += h
        assert last == t
        rows.append(s.getFloat64(vrs))
    return t, rows


def test_fmu_states_get_set_and_serialize_bit_identically(fmu3, md3):
    outputs = [v.valueReference for v in md3.modelVariables if v.causality == "output" and v.type == "Float64"]
    s = instance(fmu3, md3)
    s.enterInitializationMode()
    s.exitInitializationMode()
    h = 1e-4
    t, _ = run(s, outputs, 0.0, h, 20)
    state = s.getFMUState()
    raw = s.serializeFMUState(state)
    t_end, ahead = run(s, outputs, t, h, 30)
    # Back to the saved state: the same 30 steps again, to the bit.
    s.setFMUState(state)
    assert run(s, outputs, t, h, 30) == (t_end, ahead)
    # Through bytes, in a fresh instance: the same again, and the same bytes back.
    other = instance(fmu3, md3, "wg3b")
    restored = other.deserializeFMUState(raw)
    assert other.serializeFMUState(restored) == raw
    other.setFMUState(restored)
    assert run(other, outputs, t, h, 30) == (t_end, ahead)
    for fmu_state, owner in ((state, s), (restored, other)):
        owner.freeFMUState(fmu_state)
    s.terminate()
    s.freeInstance()
    other.terminate()
    other.freeInstance()


def test_an_fmi2_state_is_refused_with_the_reason(fmu, fmu3, md3, model_description):
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave

    s2 = FMU2Slave(guid=model_description.guid, unzipDirectory=extract(fmu),
                   modelIdentifier="WormGear", instanceName="wg2")
    s2.instantiate()
    s2.setupExperiment(startTime=0.0)
    s2.enterInitializationMode()
    s2.exitInitializationMode()
    raw2 = s2.serializeFMUstate(s2.getFMUstate())
    messages = []
    s3 = FMU3Slave(guid=md3.instantiationToken, unzipDirectory=extract(fmu3), modelIdentifier="WormGear",
                   instanceName="wg3c")
    s3.instantiate(logMessage=lambda env, status, category, message: messages.append(message.decode()))
    with pytest.raises(FMICallException):
        s3.deserializeFMUState(raw2)
    assert "serialized through the FMI 2.0 Co-Simulation API and this instance is FMI 3.0 Co-Simulation" in \
        messages[-1], messages
    s3.freeInstance()
    s2.freeInstance()


def test_a_state_of_another_instance_is_refused_with_the_reason(fmu3, md3):
    """A state belongs to the instance that saved it (calls on two instances may run on two
    threads: following another's state would alias it). Its bytes move it."""
    from fmpy.fmi1 import FMICallException

    # One unzipped copy, so one shared library (a second extract() would load a second
    # library, whose registry knows neither instance's states).
    unzipped = extract(fmu3)
    a = FMU3Slave(guid=md3.instantiationToken, unzipDirectory=unzipped, modelIdentifier="WormGear",
                  instanceName="wg3-owner")
    a.instantiate()
    a.enterInitializationMode()
    a.exitInitializationMode()
    state = a.getFMUState()
    raw = a.serializeFMUState(state)
    messages = []
    b = FMU3Slave(guid=md3.instantiationToken, unzipDirectory=unzipped, modelIdentifier="WormGear",
                  instanceName="wg3-other")
    b.instantiate(logMessage=lambda env, status, category, message: messages.append(message.decode()))
    b.enterInitializationMode()
    b.exitInitializationMode()
    for call in (lambda: b.setFMUState(state), lambda: b.serializeFMUState(state), lambda: b.freeFMUState(state)):
        messages.clear()
        with pytest.raises(FMICallException):
            call()
        assert "is an FMU state of another instance" in messages[-1], messages
    assert a.serializeFMUState(state) == raw
    mine = b.deserializeFMUState(raw)
    b.setFMUState(mine)
    b.freeFMUState(mine)
    a.setFMUState(state)
    a.freeFMUState(state)
    for i in (a, b):
        i.terminate()
        i.freeInstance()
