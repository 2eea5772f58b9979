"""The three-FMU drivetrain: Motor.fmu -> WormGear.fmu -> Load.fmu, run two ways:
  - Co-Simulation: examples/drivetrain/Drivetrain.ssp by fmpy's simulate_ssp (the motor's
    rotor lumped into the gear's worm inertia, the explicit coupling's way to stay stable);
  - Model Exchange: examples/drivetrain/drivetrain_me.py, the three FMUs integrated as one
    system by fmpy's CVode, with the rotor in the motor behind its compliant coupling.

The scenario is examples/drivetrain/drivetrain.py's: 1500 rpm against the load's drag, a
set-point step to 1000 rpm at 0.6 s (the controller brakes: the torque reverses), a 100 N.m
load step at 1.2 s. Expectations are physics, the same for both runs: the mesh's kinematic
ratio, the torque and power balances of a gear without friction losses; then the motor's own
energy balance with its rotor, the two runs against each other, and a first-order coupling
error of the Co-Simulation.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]
DRIVETRAIN = ROOT / "examples" / "drivetrain"
sys.path.insert(0, str(DRIVETRAIN))
import drivetrain  # noqa: E402
import drivetrain_me  # noqa: E402

Z1, Z2 = 3.0, 37.0
RATIO = Z1 / Z2


@pytest.fixture(scope="module")
def ssp():
    path = DRIVETRAIN / "Drivetrain.ssp"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `cargo run --release -p fmu-pack -- --drivetrain` first")
    return str(path)


@pytest.fixture(scope="module")
def cs_run(ssp):
    return drivetrain.run(step=1e-4, stop=1.6, ssp=ssp)


@pytest.fixture(scope="module")
def me_run():
    """The Model Exchange run (CVode at rtol 1e-7, outputs every 1e-4 s) and its event count."""
    return drivetrain_me.run(stop=1.6, rtol=1e-7, interval=1e-4)


@pytest.fixture(params=["co-simulation", "model-exchange"])
def run(request):
    """Each run: the physics tests hold for both."""
    if request.param == "co-simulation":
        return request.getfixturevalue("cs_run")
    return request.getfixturevalue("me_run")[0]


def window(result, a, b):
    t = result["time"]
    return (t >= a) & (t < b)


@pytest.mark.parametrize("name", ["Motor.fmu", "Load.fmu"])
def test_the_companion_fmus_validate_clean(name):
    assert validate_fmu(str(DRIVETRAIN / name)) == []


def test_the_ssp_holds_the_structure_and_the_three_fmus(ssp):
    import zipfile
    names = set(zipfile.ZipFile(ssp).namelist())
    assert names == {"SystemStructure.ssd", "resources/Motor.fmu", "resources/WormGear.fmu", "resources/Load.fmu"}
    for fmu in ["Motor", "WormGear", "Load"]:
        with zipfile.ZipFile(ssp) as z, z.open(f"resources/{fmu}.fmu") as f:
            inner = Path(f"/tmp/wormgear-ssp-{fmu}.fmu")
            inner.write_bytes(f.read())
        assert validate_fmu(str(inner)) == [], fmu


def crossings(result, a, b):
    """Times in [a, b) where the mesh phase wraps through 0, by linear interpolation, and
    the shaft angles there: windows between such points hold whole mesh periods, so the
    transmission error's angle ripple cancels."""
    t, phase = result["time"], result["WormGear.mesh_phase"]
    th1, th2 = result["WormGear.worm_shaft_angle"], result["WormGear.wheel_shaft_angle"]
    out = []
    for k in np.nonzero((phase[1:] < phase[:-1]) & (t[1:] >= a) & (t[1:] < b))[0]:
        before, after = phase[k] - 2 * math.pi, phase[k + 1]
        s = -before / (after - before)
        interp = lambda x: x[k] + s * (x[k + 1] - x[k])
        out.append((interp(t), interp(th1), interp(th2)))
    return out


def test_steady_state_the_wheel_turns_at_the_ratio_and_the_torques_balance(run):
    # Whole mesh periods between 0.2 s (the start transient has died) and the step.
    points = crossings(run, 0.2, 0.59)
    (t0, a0, b0), (t1, a1, b1) = points[0], points[-1]
    assert t1 - t0 > 0.3 and len(points) > 20, len(points)
    worm_speed, wheel_speed = (a1 - a0) / (t1 - t0), (b1 - b0) / (t1 - t0)
    assert abs(worm_speed / (1500 * drivetrain.RPM) - 1) < 1e-3, "the motor holds its set-point"
    assert abs(wheel_speed / (worm_speed * RATIO) - 1) < 1e-6, (wheel_speed, worm_speed * RATIO)
    # docs/model.md §6: without friction the mesh carries Tg / (a1 R1) = Te / (a3 R2), so the
    # mean motor torque is the load torque times z1/z2 (the dampers' power is ~1e-3 W here).
    m = window(run, t0, t1)
    motor, load = run["Motor.torque"][m].mean(), run["Load.torque"][m].mean()
    assert abs(motor / (load * RATIO) - 1) < 1e-3, (motor, load * RATIO)


def test_power_balance_over_the_set_point_step(run):
    # Input - output = d(stored)/dt + dissipated, integrated over the braking transient.
    m = window(run, 0.55, 0.75)
    t = run["time"][m]
    net = run["WormGear.input_power"][m] - run["WormGear.output_power"][m] - run["WormGear.dissipated_power"][m]
    work = np.trapezoid(net, t)
    stored = run["WormGear.stored_energy"][m]
    change = stored[-1] - stored[0]
    speed = run["WormGear.worm_shaft_speed"][m]
    assert speed[-1] < 0.7 * speed[0], "the window must hold the deceleration"
    # The gear's kinetic energy drops with it (by about 2.8 J with the worm's own inertia,
    # by about 230 J with the motor's rotor lumped into it).
    assert change < -2, change
    assert abs(work - change) < 1e-3 * abs(change), (work, change)


def test_the_set_point_step_drives_the_mesh_frequency_and_the_impacts(run):
    t = run["time"]
    speed, mesh = run["WormGear.worm_shaft_speed"], run["WormGear.mesh_frequency"]
    assert np.allclose(mesh, Z1 * speed, rtol=1e-14, atol=0), "the mesh frequency is the shaft's"
    before, after = window(run, 0.2, 0.6), window(run, 0.9, 1.2)
    assert abs(mesh[before].mean() / (Z1 * 1500 * drivetrain.RPM) - 1) < 1e-3
    assert abs(mesh[after].mean() / (Z1 * 1000 * drivetrain.RPM) - 1) < 1e-3
    impacts = run["WormGear.impact_count"]
    assert impacts[t < 0.6][-1] == impacts[(t > 0.2) & (t < 0.6)][0], "no impact in the steady state"
    assert impacts[t < 0.9][-1] > impacts[t < 0.6][-1], "the braking torque reversal makes the flanks impact"
    contact = run["WormGear.contact_state"]
    assert (contact[(t > 0.6) & (t < 0.9)] == -1).any(), "the back flank takes the braking torque"
    assert (contact[after] == 1).all(), "and the drive flank the load again"


def motor_parameters(*names):
    """Motor.fmu's start values of `names`, from its model description."""
    start = {v.name: v.start for v in read_model_description(str(DRIVETRAIN / "Motor.fmu")).modelVariables}
    return [float(start[n]) for n in names]


def test_with_the_rotor_in_the_motor_the_motors_energy_balances_over_the_braking(me_run):
    # Electrical input u i = R i² + d/dt(L i²/2 + J_r ω_r²/2 + k_c θ²/2) + c_c (ω_r - ω)² + T ω:
    # the rotor's kinetic energy is the motor's, released through the coupling into the worm.
    run, _ = me_run
    R, L, kc, cc = motor_parameters("armature_resistance", "armature_inductance", "coupling_stiffness",
                                    "coupling_damping")
    J = drivetrain_me.ROTOR_INERTIA
    m = window(run, 0.55, 0.75)
    t, i, u = run["time"][m], run["Motor.current"][m], run["Motor.voltage"][m]
    wr, twist, torque = run["Motor.rotor_speed"][m], run["Motor.coupling_twist"][m], run["Motor.torque"][m]
    w = run["WormGear.worm_shaft_speed"][m]
    stored = 0.5 * L * i**2 + 0.5 * J * wr**2 + 0.5 * kc * twist**2
    change = stored[-1] - stored[0]
    # The rotor slows from 1500 to about 1000 rpm: J (ω0² - ω1²)/2 is about 220 J.
    assert change < -200, change
    net = np.trapezoid(u * i - R * i**2 - cc * (wr - w) ** 2 - torque * w, t)
    assert abs(net - change) < 1e-3 * abs(change), (net, change)


def test_model_exchange_and_co_simulation_agree_where_the_coupling_does_not_matter(cs_run, me_run):
    me, events = me_run
    assert events > 10, "contacts, the set-point step and the load step are events"
    # The steady states are the drag's equilibria: the lumped rotor and the rotor behind a
    # coupling give the same speeds and torques (means over 0.2-0.3 s windows, which hold
    # whole ripple periods up to a few 1e-5).
    for a, b in [(0.3, 0.59), (0.9, 1.19), (1.4, 1.6)]:
        for name in ["WormGear.worm_shaft_speed", "WormGear.wheel_shaft_speed", "Load.torque",
                     "WormGear.mesh_force"]:
            x, y = me[name][window(me, a, b)].mean(), cs_run[name][window(cs_run, a, b)].mean()
            assert abs(x / y - 1) < 1e-4, (name, a, b, x, y)
    # The braking transient (tens of ms) is slow against the rotor's coupling mode (about
    # 115 Hz): the air-gap torque's peak is the lumped run's motor torque peak within 3 %,
    # while the coupling passes on only what the worm needs.
    m_me, m_cs = window(me, 0.55, 0.75), window(cs_run, 0.55, 0.75)
    peak_me, peak_cs = me["Motor.air_gap_torque"][m_me].min(), cs_run["Motor.torque"][m_cs].min()
    assert peak_cs < -40, peak_cs
    assert abs(peak_me / peak_cs - 1) < 0.03, (peak_me, peak_cs)
    assert me["Motor.torque"][m_me].min() > 0.5 * peak_cs
    assert me["WormGear.impact_count"][-1] == cs_run["WormGear.impact_count"][-1]


def test_two_communication_steps_agree_to_the_coupling_error(ssp):
    # fmpy couples by zero-order hold (Jacobi): every exchanged torque lags by about h/2, so
    # runs at h1 and h2 differ by about (h1 - h2)/2 times the torque's rate. The motor
    # torque (a current, smooth) has |dT/dt| up to about 8 kN.m/s in the braking step:
    # 1e-4 and 5e-5 s then differ by up to about 0.2 N.m.
    h1, h2 = 1e-4, 5e-5
    a = drivetrain.run(step=h1, stop=1.0, ssp=ssp)
    b = drivetrain.run(step=h2, stop=1.0, ssp=ssp)
    grid = a["time"][(a["time"] > 0.2) & (a["time"] < 0.99)]
    ta = np.interp(grid, a["time"], a["Motor.torque"])
    tb = np.interp(grid, b["time"], b["Motor.torque"])
    rate = np.abs(np.gradient(b["Motor.torque"], b["time"]))[(b["time"] > 0.2) & (b["time"] < 0.99)].max()
    expected = (h1 - h2) / 2 * rate
    diff = np.abs(ta - tb).max()
    assert 0.1 * expected < diff < 3 * expected, f"torques differ by {diff:.3g} N.m, expected about {expected:.3g}"
    # And the steady state after the step agrees far better: the hold's error averages out.
    sa = np.interp(grid, a["time"], a["WormGear.worm_shaft_speed"])[grid > 0.9].mean()
    sb = np.interp(grid, b["time"], b["WormGear.worm_shaft_speed"])[grid > 0.9].mean()
    assert abs(sa / sb - 1) < 1e-4, (sa, sb)
