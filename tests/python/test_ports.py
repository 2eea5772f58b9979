"""The shaft ports and ModelStructure (issue 10, part 1): the declared dependencies of every
output against the behaviour, found by perturbing each input and watching each output."""

import math

import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

INPUTS = ["input_torque", "load_torque", "worm_speed"]


@pytest.fixture(scope="module")
def md(fmu):
    return read_model_description(fmu)


@pytest.fixture(scope="module")
def unzipped(fmu):
    return extract(fmu)


def slave(md, unzipped, **start):
    # Callbacks of our own, kept with the slave: fmpy's default logger goes through a
    # process-wide proxy that an earlier simulate_fmu(logger=...) may have left pointing at
    # a freed Python function.
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="ports")
    s.messages = []

    def logger(component, instance, status, category, message):
        s.messages.append((status, category.decode(), message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    s.keep_alive = (callbacks, logger)
    s.instantiate(callbacks=callbacks)
    s.setupExperiment(startTime=0.0)
    vr = {v.name: v for v in md.modelVariables}
    for name, value in start.items():
        v = vr[name]
        (s.setInteger if v.type in ("Integer", "Enumeration") else s.setReal)([v.valueReference], [value])
    s.enterInitializationMode()
    return s, vr


def outputs(s, md):
    values = {}
    for u in md.outputs:
        v = u.variable
        get = {"Real": s.getReal, "Integer": s.getInteger, "Boolean": s.getBoolean}[v.type]
        values[v.name] = get([v.valueReference])[0]
    return values


def observed(s, md, vr, name):
    """The outputs that change when input `name` changes by 1 % (then set back)."""
    v = vr[name].valueReference
    base = s.getReal([v])[0]
    before = outputs(s, md)
    s.setReal([v], [base * 1.01])
    after = outputs(s, md)
    s.setReal([v], [base])
    return {k for k in before if before[k] != after[k]}


def declared(md):
    return {u.variable.name: {d.name for d in (u.dependencies or [])} for u in md.outputs}


def test_every_output_declares_its_dependencies_on_inputs_only(md):
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert inputs == set(INPUTS)
    for u in md.outputs:
        assert u.dependencies is not None, f"{u.variable.name} declares no dependencies attribute"
        assert {d.name for d in u.dependencies} <= inputs
    # The shaft ports' speeds and the angles feed through from nothing but the prescribed
    # speed: a torque input never reaches a speed output in the same instant.
    deps = declared(md)
    for port in ["worm_shaft_speed", "wheel_shaft_speed", "worm_shaft_angle", "wheel_shaft_angle"]:
        assert not deps[port] & {"input_torque", "load_torque"}, port


def test_at_communication_points_the_outputs_feed_through_exactly_as_declared(md, unzipped):
    s, vr = slave(md, unzipped)
    s.exitInitializationMode()
    t = 0.0
    seen = {name: set() for name in INPUTS}
    # Several points, so that every declared path shows once (the transmission error's rate
    # term is zero at some phases).
    for k in range(3):
        for _ in range(37):
            s.doStep(t, 1e-5)
            t += 1e-5
        for name in INPUTS:
            seen[name] |= observed(s, md, vr, name)
    s.terminate()
    s.freeInstance()
    deps = declared(md)
    for out, inputs in deps.items():
        found = {name for name in INPUTS if out in seen[name]}
        assert found == inputs, f"{out}: declared {sorted(inputs)}, behaves as {sorted(found)}"


def test_in_initialization_mode_every_output_follows_the_inputs_as_initial_unknowns_say(md, unzipped):
    # In Initialization Mode the start equilibrium itself follows the torques, so the states'
    # outputs move too: InitialUnknowns therefore list no dependencies (all knowns), and the
    # direct-feedthrough outputs follow as declared.
    assert all(u.dependencies is None for u in md.initialUnknowns)
    s, vr = slave(md, unzipped)
    moved = observed(s, md, vr, "input_torque")
    s.freeInstance()
    assert {"displacement_worm_x", "static_mesh_force", "input_power"} <= moved
    deps = declared(md)
    assert {o for o, i in deps.items() if "input_torque" in i} <= moved


def test_in_shaft_angle_mode_the_torques_feed_through_as_declared(md, unzipped):
    s, vr = slave(md, unzipped, excitation_mode=2, initial_worm_speed=1000.0)
    s.exitInitializationMode()
    t = 0.0
    for _ in range(50):
        s.doStep(t, 1e-5)
        t += 1e-5
    deps = declared(md)
    for name in ["input_torque", "load_torque"]:
        for out in observed(s, md, vr, name):
            assert name in deps[out], f"{out} follows {name} undeclared"
    # The speed is the shaft's state: the prescribed speed cannot be changed mid-run.
    with pytest.raises(Exception):
        s.setReal([vr["worm_speed"].valueReference], [2000.0])
    assert "shaft-angle mode" in s.messages[-1][2], s.messages
    s.freeInstance()


def test_the_ports_report_absolute_motion_in_si(md, unzipped):
    # Prescribed mode: the worm turns at worm_speed plus its vibration, the wheel at z1/z2.
    s, vr = slave(md, unzipped)
    s.exitInitializationMode()
    t = 0.0
    for _ in range(400):
        s.doStep(t, 1e-5)
        t += 1e-5
    o = outputs(s, md)
    speed = s.getReal([vr["worm_speed"].valueReference])[0]
    assert o["worm_shaft_speed"] == pytest.approx(speed + o["rotation_rate_worm"], rel=1e-14)
    assert o["wheel_shaft_speed"] == pytest.approx(speed * 3 / 37 - o["rotation_rate_wheel"], rel=1e-12)
    assert o["worm_shaft_angle"] == pytest.approx(speed * t, rel=1e-4)
    assert o["mesh_frequency"] == pytest.approx(3 * speed, rel=1e-15)
    assert 0 <= o["mesh_phase"] < 2 * math.pi
    # The mesh torques are the mesh force's moments: a1 R1 Fm on the worm, a3 R2 Fm on the wheel.
    a1 = math.cos(math.radians(20)) * math.sin(math.atan(3 * 0.004 / 0.044))
    a3 = math.cos(math.radians(20)) * math.cos(math.atan(3 * 0.004 / 0.044))
    assert o["worm_mesh_torque"] == pytest.approx(-a1 * 0.022 * o["mesh_force"], rel=1e-12)
    assert o["wheel_mesh_torque"] == pytest.approx(a3 * 0.074 * o["mesh_force"], rel=1e-12)
    assert o["input_power"] == pytest.approx(300.0 * o["worm_shaft_speed"], rel=1e-14)
    assert o["output_power"] == pytest.approx(3700.0 * o["wheel_shaft_speed"], rel=1e-14)
    assert o["dissipated_power"] > 0 and o["stored_energy"] > 0
    s.terminate()
    s.freeInstance()
