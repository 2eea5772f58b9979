"""The drivetrain as one system in Model Exchange: Motor.fmu, WormGear.fmu and Load.fmu, each
instantiated for Model Exchange with fmpy, integrated together by fmpy's CVode (BDF, root
finding on the gear's 14 event indicators) (examples/drivetrain/README.md).

    python examples/drivetrain/drivetrain_me.py [--out DIR] [--stop T] [--rtol R] [--interval H]

The scenario is drivetrain.py's (1500 rpm, a set-point step to 1000 rpm at 0.6 s, a 100 N.m
load step at 1.2 s), but nothing is lumped: the motor's rotor (0.033 kg.m2) stays in the motor
behind its compliant coupling to the worm, whose own inertia is the gear's default 2.9e-4
kg.m2. In Co-Simulation that stiff coupling would have to be resolved by the communication
step; here the importer's solver takes it with the gear, and there is no coupling error.

The master is the few lines an importer runs (fmpy's own simulate_fmu loop, for three FMUs):
  - the state vector is [Motor's 4, WormGear's 16, Load's 2];
  - each evaluation sets the time and the states, then resolves the connections in their
    causal order (the gear's shaft speeds are states; the motor's and the load's torques
    depend on those speeds through their couplings' dampers) and reads the derivatives;
  - at a state event (a contact), a time event (the load step) or the set-point step, all
    three enter event mode, update their discrete states until none asks for more, and CVode
    restarts there.

Writes DIR/drivetrain_me.csv (every connector, SI units, a header naming what produced it) and
DIR/drivetrain_me.png (drivetrain.py's plot), and prints both paths.
"""

import argparse
import ctypes
import math
import os
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.sundials import CVodeSolver

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import drivetrain  # noqa: E402  (the scenario, the SSD's parameters and the plot)

FMUS = {"Motor": os.path.join(HERE, "Motor.fmu"), "WormGear": os.path.join(ROOT, "WormGear.fmu"),
        "Load": os.path.join(HERE, "Load.fmu")}
ROTOR_INERTIA = 0.033  # the motor frame's WK² (examples/drivetrain/README.md)
WORM_INERTIA = 2.9e-4  # the worm alone: the gear's default

# What is recorded, per FMU (drivetrain.py's plot and the tests read these).
RECORD = {
    "Motor": ["torque", "air_gap_torque", "current", "voltage", "rotor_speed", "coupling_twist", "electrical_power"],
    "WormGear": ["worm_shaft_speed", "wheel_shaft_speed", "worm_shaft_angle", "wheel_shaft_angle", "mesh_frequency",
                 "mesh_phase", "mesh_force", "worm_mesh_torque", "wheel_mesh_torque", "input_power", "output_power",
                 "dissipated_power", "stored_energy", "input_torque", "load_torque"],
    "Load": ["torque", "load_speed", "coupling_twist", "power"],
}
RECORD_INTEGERS = {"WormGear": ["contact_state", "impact_count"]}
# The connections, in causal order: (from FMU, output) -> (to FMU, input).
CONNECTIONS = [
    (("WormGear", "worm_shaft_speed"), ("Motor", "speed")),
    (("WormGear", "wheel_shaft_speed"), ("Load", "speed")),
    (("Motor", "torque"), ("WormGear", "input_torque")),
    (("Load", "torque"), ("WormGear", "load_torque")),
]


def start_values():
    """The SSD's parameter set, with the rotor in the motor and the worm's own inertia."""
    values = {}
    for p in drivetrain.parameter_set().parameters:
        fmu, name = p.name.split(".", 1)
        values.setdefault(fmu, {})[name] = int(p.value) if p.type == "Integer" else float(p.value)
    values["WormGear"]["worm_inertia"] = WORM_INERTIA
    values["Motor"]["rotor_inertia"] = ROTOR_INERTIA
    return values


class Component:
    """One FMU instantiated for Model Exchange, with its own logger (an error message is kept
    for the exception fmpy raises)."""

    def __init__(self, name, path):
        self.name = name
        self.md = read_model_description(path)
        if self.md.modelExchange is None:
            sys.exit(f"{path} has no Model Exchange interface: repack it with `cargo run --release -p fmu-pack`")
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(
            lambda env, inst, status, cat, msg: self.messages.append(f"{self.name}: {msg.decode()}"))
        self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self.callbacks.freeMemory = defaultCallbacks.freeMemory
        self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=extract(path),
                             modelIdentifier=self.md.modelExchange.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks)
        self.nx = self.md.numberOfContinuousStates
        self.nz = self.md.numberOfEventIndicators
        self.recorded = [self.vr[n] for n in RECORD.get(name, [])]
        self.recorded_integers = [self.vr[n] for n in RECORD_INTEGERS.get(name, [])]

    def set(self, values):
        reals = {k: v for k, v in values.items() if isinstance(v, float)}
        ints = {k: v for k, v in values.items() if isinstance(v, int)}
        if reals:
            self.fmu.setReal([self.vr[k] for k in reals], list(reals.values()))
        if ints:
            self.fmu.setInteger([self.vr[k] for k in ints], list(ints.values()))


def _at(pointer, offset):
    """A pointer `offset` doubles into the array `pointer` points at."""
    address = ctypes.cast(pointer, ctypes.c_void_p).value + 8 * int(offset)
    return ctypes.cast(address, ctypes.POINTER(ctypes.c_double))


class Drivetrain:
    """The three FMUs as one ODE for fmpy's CVodeSolver: its callbacks take (pointer, length)."""

    def __init__(self, values=None, stop=None):
        values = values or start_values()
        self.parts = [Component(name, path) for name, path in FMUS.items()]
        self.by_name = {c.name: c for c in self.parts}
        self.nx = sum(c.nx for c in self.parts)
        self.nz = sum(c.nz for c in self.parts)
        self.offsets_x = np.cumsum([0] + [c.nx for c in self.parts])
        self.offsets_z = np.cumsum([0] + [c.nz for c in self.parts])
        # Each connection as ctypes arrays: one fmi2GetReal and one fmi2SetReal of one value.
        self.links = []
        for (src, out), (dst, inp) in CONNECTIONS:
            a, b = self.by_name[src], self.by_name[dst]
            self.links.append((a.fmu, (ctypes.c_uint * 1)(a.vr[out]), b.fmu, (ctypes.c_uint * 1)(b.vr[inp])))
        self.value = (ctypes.c_double * 1)()
        for c in self.parts:
            c.fmu.setupExperiment(startTime=0.0, stopTime=stop)
            c.set(values.get(c.name, {}))
            c.fmu.enterInitializationMode()
        self.connect()
        for c in self.parts:
            c.fmu.exitInitializationMode()
        self.next_time = self.update_discrete_states()
        for c in self.parts:
            c.fmu.enterContinuousTimeMode()

    # fmpy's CVodeSolver callbacks.
    def set_time(self, t):
        for c in self.parts:
            c.fmu.setTime(t)

    def get_x(self, x, n):
        for c, k in zip(self.parts, self.offsets_x):
            c.fmu.getContinuousStates(_at(x, k), c.nx)

    def set_x(self, x, n):
        for c, k in zip(self.parts, self.offsets_x):
            c.fmu.setContinuousStates(_at(x, k), c.nx)
        self.connect()

    def get_dx(self, dx, n):
        for c, k in zip(self.parts, self.offsets_x):
            c.fmu.getDerivatives(_at(dx, k), c.nx)

    def get_z(self, z, n):
        for c, k in zip(self.parts, self.offsets_z):
            if c.nz:
                c.fmu.getEventIndicators(_at(z, k), c.nz)

    def get_nominals(self, nominal, n):
        for c, k in zip(self.parts, self.offsets_x):
            c.fmu.getNominalsOfContinuousStates(_at(nominal, k), c.nx)

    def apply(self, t, discrete=False, after_event=False):
        """The system input (fmpy's Input protocol): the speed set-point. It is constant
        between events (the SSD's value sets it at the start), so only its step, an event of
        the master's, sets it: after the step (`after_event`), as fmpy does. CVode's root
        function calls this at every evaluation; it then has nothing to do."""
        if after_event:
            self.by_name["Motor"].set({"speed_setpoint": drivetrain.setpoint(t)})
            self.connect()

    def connect(self):
        """The connections in causal order, one value each."""
        for src, src_vr, dst, dst_vr in self.links:
            src.fmi2GetReal(src.component, src_vr, 1, self.value)
            dst.fmi2SetReal(dst.component, dst_vr, 1, self.value)

    def update_discrete_states(self):
        """Event mode's iteration for all three; the earliest next time event (or inf)."""
        next_time = math.inf
        for c in self.parts:
            while True:
                needed, terminate, _, _, defined, t_next = c.fmu.newDiscreteStates()
                if terminate:
                    raise RuntimeError(f"{c.name} asked to terminate: {c.messages[-3:]}")
                if defined:
                    next_time = min(next_time, t_next)
                if not needed:
                    break
        self.connect()
        return next_time

    def event(self, t, input_event):
        for c in self.parts:
            c.fmu.enterEventMode()
        if input_event:
            self.apply(t, after_event=True)
        self.next_time = self.update_discrete_states()
        for c in self.parts:
            c.fmu.enterContinuousTimeMode()

    def sample(self, t):
        row = [t, drivetrain.setpoint(t)]
        for c in self.parts:
            row += c.fmu.getReal(c.recorded)
            if c.recorded_integers:
                row += c.fmu.getInteger(c.recorded_integers)
        return tuple(row)

    def names(self):
        out = ["time", "speed_setpoint"]
        for c in self.parts:
            out += [f"{c.name}.{n}" for n in RECORD.get(c.name, []) + RECORD_INTEGERS.get(c.name, [])]
        return out

    def terminate(self):
        for c in self.parts:
            c.fmu.terminate()
            c.fmu.freeInstance()


def run(stop=1.6, rtol=1e-7, interval=1e-4, values=None):
    """The run as a structured numpy array (one field per recorded variable, at every
    multiple of `interval` and at stop), and the number of events taken."""
    system = Drivetrain(values, stop)
    solver = CVodeSolver(nx=system.nx, nz=system.nz, get_x=system.get_x, set_x=system.set_x, get_dx=system.get_dx,
                         get_z=system.get_z, get_nominals=system.get_nominals, set_time=system.set_time,
                         input=system, startTime=0.0, maxStep=interval, relativeTolerance=rtol, maxNumSteps=100000)
    rows, t, k, events = [system.sample(0.0)], 0.0, 0, 0
    try:
        while t < stop and not math.isclose(t, stop):
            grid = min((k + 1) * interval, stop)
            setpoint_step = drivetrain.STEP_TIME if t < drivetrain.STEP_TIME and not math.isclose(
                t, drivetrain.STEP_TIME) else math.inf
            target = min(grid, setpoint_step, system.next_time)
            state_event, _, t = solver.step(t, target)
            system.set_time(t)
            input_event = math.isclose(t, setpoint_step)
            time_event = math.isclose(t, system.next_time)
            if state_event or time_event or input_event:
                system.event(t, input_event)
                solver.reset(t)
                events += 1
            if math.isclose(t, grid):
                k += 1
                rows.append(system.sample(t))
    except Exception as e:
        messages = [m for c in system.parts for m in c.messages]
        raise RuntimeError(f"the drivetrain stopped at t = {t} s: {e}; last messages: {messages[-5:]}") from e
    finally:
        names = system.names()
        system.terminate()
    result = np.array(rows, dtype=[(n, np.float64) for n in names])
    return result, events


def produced_by():
    """The FMUs by name, version and GUID, for the CSV's header."""
    out = []
    for name, path in FMUS.items():
        md = read_model_description(path)
        out.append(f"{name} {md.version} {md.guid}")
    return ", ".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/drivetrain", help="output directory (default: out/drivetrain)")
    parser.add_argument("--stop", type=float, default=1.6, help="stop time [s] (default: 1.6)")
    parser.add_argument("--rtol", type=float, default=1e-7, help="CVode's relative tolerance (default: 1e-7)")
    parser.add_argument("--interval", type=float, default=1e-4,
                        help="output interval [s], also CVode's largest step (default: 1e-4)")
    args = parser.parse_args()
    if not (args.interval > 0 and args.stop > args.interval and 0 < args.rtol < 1):
        sys.exit("--interval must be > 0, --stop larger than it, and 0 < --rtol < 1")
    os.makedirs(args.out, exist_ok=True)
    result, events = run(args.stop, args.rtol, args.interval)
    csv = os.path.join(args.out, "drivetrain_me.csv")
    header = (f"# Motor.fmu, WormGear.fmu and Load.fmu in Model Exchange, integrated as one system by fmpy's CVode "
              f"(examples/drivetrain/drivetrain_me.py): rtol {args.rtol}, output every {args.interval} s, stop "
              f"{args.stop} s, {events} events; rotor_inertia {ROTOR_INERTIA} kg.m2 in the motor, worm_inertia "
              f"{WORM_INERTIA} kg.m2; set-point {drivetrain.SPEED_0:.6g} -> {drivetrain.SPEED_1:.6g} rad/s at "
              f"{drivetrain.STEP_TIME} s; FMUs {produced_by()}; SI units\n")
    drivetrain.write_csv(csv, header, result)
    png = os.path.join(args.out, "drivetrain_me.png")
    drivetrain.plot(result, png, title=f"Model Exchange, one system (fmpy CVode, rtol {args.rtol:g}): DC motor with "
                                       f"its rotor, worm gear, load; set-point and load steps")
    print(csv)
    print(png)


if __name__ == "__main__":
    main()
