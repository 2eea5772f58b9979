"""Runs the drivetrain SSP with fmpy and plots it (examples/drivetrain/README.md).

    python examples/drivetrain/drivetrain.py [--out DIR] [--step H] [--stop T]

The scenario: the motor holds 1500 rpm against the load's drag; at 0.6 s its set-point steps
down to 1000 rpm, so the controller brakes, the torque reverses and the flanks change side
(impacts); at 1.2 s the load takes a 100 N.m torque step. Writes DIR/drivetrain.csv (every
connector, SI units, a header line naming what produced it) and DIR/drivetrain.png (speeds,
mesh force, contact state, impact count and torques over time), and prints both paths.
"""

import argparse
import math
import os
import sys

import numpy as np
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd

HERE = os.path.dirname(os.path.abspath(__file__))
SSP = os.path.join(HERE, "Drivetrain.ssp")
RPM = 2 * math.pi / 60
SPEED_0 = 1500 * RPM
SPEED_1 = 1000 * RPM
STEP_TIME = 0.6


def setpoint(t):
    """The speed set-point: 1500 rpm, then 1000 rpm from STEP_TIME on."""
    return SPEED_0 if t < STEP_TIME else SPEED_1


def parameter_set(ssp=SSP):
    """The SSD's own parameter binding: fmpy's simulate_ssp applies only the set it is given."""
    ssd = read_ssd(ssp)
    return ssd.system.parameterBindings[0].parameterValues[0]


def run(step=1e-4, stop=1.6, ssp=SSP):
    """The drivetrain run as a structured numpy array (one field per connector)."""
    if not os.path.exists(ssp):
        sys.exit(f"{ssp} is missing: pack it with `cargo run --release -p fmu-pack -- --drivetrain`")
    return simulate_ssp(ssp, stop_time=stop, step_size=step, parameter_set=parameter_set(ssp),
                        input={"speed_setpoint": setpoint})


def plot(result, path, title=None):
    """Speeds, mesh force, contact state, impacts and torques over time (drivetrain_me.py's
    result has the same fields)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result["time"]
    fig, ax = plt.subplots(5, 1, sharex=True, figsize=(9, 10.5), constrained_layout=True,
                           gridspec_kw={"height_ratios": [3, 2, 1.2, 1.2, 2]})
    ratio = 37 / 3
    ax[0].plot(t, result["WormGear.worm_shaft_speed"] / RPM, label="worm shaft (motor)")
    ax[0].plot(t, result["WormGear.wheel_shaft_speed"] * ratio / RPM, label="wheel shaft x z2/z1", lw=0.8)
    ax[0].plot(t, result["speed_setpoint"] / RPM, "k--", lw=0.8, label="set-point")
    ax[0].set_ylabel("speed [rpm]")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(t, result["WormGear.mesh_force"] / 1e3, lw=0.6)
    ax[1].set_ylabel("mesh force [kN]")
    ax[2].step(t, result["WormGear.contact_state"], where="post", lw=0.8)
    ax[2].set_yticks([-1, 0, 1], ["back flank", "separated", "drive flank"])
    ax[2].set_ylim(-1.3, 1.3)
    ax[3].step(t, result["WormGear.impact_count"], where="post", color="C3", lw=1)
    ax[3].set_ylabel("impacts")
    if "Motor.air_gap_torque" in result.dtype.names:
        # The rotor in the motor (Model Exchange): its inertia takes the difference.
        ax[4].plot(t, result["Motor.air_gap_torque"], color="C2", lw=0.8, label="air-gap torque k i (on the rotor)")
    ax[4].plot(t, result["Motor.torque"], label="motor torque (on the worm shaft)")
    ax[4].plot(t, result["Load.torque"] / ratio, label="load torque x z1/z2", lw=0.8)
    ax[4].set_ylabel("torque [N.m]")
    ax[4].set_xlabel("time [s]")
    ax[4].legend(loc="lower right", fontsize=8)
    fig.suptitle(title or ("Drivetrain.ssp: DC motor, worm gear (shaft-angle mode), load; "
                           f"set-point step at {STEP_TIME} s, load step at 1.2 s"), fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_csv(path, header, result):
    """`result`'s fields as CSV under the `header` line, every value to the bit."""
    with open(path, "w") as f:
        f.write(header)
        f.write(",".join(result.dtype.names) + "\n")
        np.savetxt(f, np.column_stack([result[n] for n in result.dtype.names]), delimiter=",", fmt="%.17g")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/drivetrain", help="output directory (default: out/drivetrain)")
    parser.add_argument("--step", type=float, default=1e-4, help="communication step [s] (default: 1e-4)")
    parser.add_argument("--stop", type=float, default=1.6, help="stop time [s] (default: 1.6)")
    args = parser.parse_args()
    if not (args.step > 0 and args.stop > args.step):
        sys.exit("--step must be > 0 and --stop larger than it")
    os.makedirs(args.out, exist_ok=True)
    result = run(args.step, args.stop)
    csv = os.path.join(args.out, "drivetrain.csv")
    header = (f"# Drivetrain.ssp run by examples/drivetrain/drivetrain.py with fmpy.ssp: step {args.step} s, "
              f"stop {args.stop} s, set-point {SPEED_0:.6g} -> {SPEED_1:.6g} rad/s at {STEP_TIME} s; SI units\n")
    write_csv(csv, header, result)
    png = os.path.join(args.out, "drivetrain.png")
    plot(result, png)
    print(csv)
    print(png)


if __name__ == "__main__":
    main()
