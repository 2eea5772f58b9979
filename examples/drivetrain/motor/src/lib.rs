//! Motor.fmu: a separately excited DC motor with a PI speed controller (the drivetrain
//! example's driver, examples/drivetrain/README.md).
//!
//! Port: speed in, torque out. Two ways to place the rotor's inertia, by `rotor_inertia`:
//!
//! - **0 (the default): lumped.** The rotor turns with the driven shaft, so its inertia belongs
//!   in the gear's `worm_inertia` (a rigid coupling), and the port carries the air-gap torque
//!   k i. The current is a state, so the torque does not feed through from the speed. This is
//!   what a Co-Simulation master with an explicit coupling needs: the rotor behind a stiff
//!   coupling would have to be resolved by the communication step.
//! - **J_r > 0: in the motor**, behind a compliant coupling (stiffness k_c, damping c_c) to
//!   the driven shaft. The rotor's speed and the coupling's twist are states, the controller
//!   measures the rotor's speed, and the port carries the coupling's torque, which depends on
//!   the shaft's speed through the damper (ModelStructure says so). For Model Exchange, where
//!   the importer integrates the rotor, the coupling and the gear as one system.
//!
//! ```text
//! L di/dt = u - R i - k ω_m        u = clamp(Kp e + Ki z, ±u_max),  e = ω_ref - ω_m
//! dz/dt  = e  (held while u is saturated in the direction of e: anti-windup)
//! J_r = 0:  ω_m = ω (the input),  torque = k i
//! J_r > 0:  ω_m = ω_r,  dθ/dt = ω_r - ω,  J_r dω_r/dt = k i - torque,
//!           torque = k_c θ + c_c (ω_r - ω)
//! ```
//!
//! Model Exchange: the four states are `current`, `controller_integral`, `coupling_twist` and
//! `rotor_speed` (the last two hold their start values while J_r = 0). The clamp is
//! continuous in the states; only dz/dt jumps where the voltage saturates, and that kink is
//! left to the importer's error control (no event indicator: the drivetrain never saturates).
//!
//! Defaults: an industrial DC motor in the C1812ATZ frame of the Rockwell 1325L series, rated
//! 10 hp (7.46 kW), 1750 rpm, 500 V, 17 A (a nameplate typical of the frame, our choice), with
//! the armature constants derived by that manual's
//! "Deriving Motor Constants" rule from the frame factors Ra' = 40.5, La' = 500 and
//! WK² = 0.033 kg·m² (about ±25 % as the manual says): Ra = Ra' (Va/rpm)² = 3.31 Ω,
//! La = La' (Va/rpm)² = 40.8 mH (τe = 12.3 ms), k = (Va - Ia Ra) / ω = 2.42 V·s/rad at the
//! rated 17 A, so the rated torque is k Ia = 41 N·m, which fits the worm's torque range
//! (the gear's default 300 N·m is a test load; the drivetrain runs it at 26-35 N·m).

use fmi::simple::{Causality::*, RealModel, RealVar, Simple};

pub const SPEED: usize = 0;
pub const SETPOINT: usize = 1;
pub const TORQUE: usize = 2;
pub const CURRENT: usize = 3;
pub const VOLTAGE: usize = 4;
pub const POWER: usize = 5;
pub const R: usize = 6;
pub const L: usize = 7;
pub const K: usize = 8;
pub const U_MAX: usize = 9;
pub const KP: usize = 10;
pub const KI: usize = 11;
pub const SPEED0: usize = 12;
pub const TORQUE0: usize = 13;
pub const J_ROTOR: usize = 14;
pub const K_COUPLING: usize = 15;
pub const C_COUPLING: usize = 16;
pub const INTEGRAL: usize = 17;
pub const TWIST: usize = 18;
pub const ROTOR_SPEED: usize = 19;
pub const DER_ROTOR_SPEED: usize = 23;
pub const AIR_GAP_TORQUE: usize = 24;

/// The frame's WK² (the 1325L manual): the rotor inertia to lump or to set in `rotor_inertia`.
pub const FRAME_INERTIA: f64 = 0.033;

/// Rated speed 1750 rpm.
pub const RATED_SPEED: f64 = 1750.0 * std::f64::consts::TAU / 60.0;

#[derive(Clone, Debug)]
pub struct Motor;

impl RealModel for Motor {
    const NAME: &'static str = "Motor";
    const DESCRIPTION: &'static str =
        "DC motor (10 hp, 1750 rpm, 500 V) with a PI speed controller: speed in, air-gap torque out";
    const VARIABLES: &'static [RealVar] = &[
        RealVar::new(
            "speed",
            Input,
            "rad/s",
            157.07963267948966,
            "Shaft speed (connect the driven shaft's speed output)",
        ),
        RealVar::new(
            "speed_setpoint",
            Input,
            "rad/s",
            157.07963267948966,
            "Speed set-point of the PI controller",
        ),
        RealVar {
            depends_on: &["speed"],
            ..RealVar::new(
                "torque",
                Output,
                "N.m",
                0.0,
                "Torque on the driven shaft (connect to its torque input): the air-gap torque k i while rotor_inertia = 0, else the coupling's",
            )
        },
        RealVar::new("current", Output, "A", 0.0, "Armature current"),
        RealVar {
            depends_on: &["speed", "speed_setpoint"],
            ..RealVar::new(
                "voltage",
                Output,
                "V",
                0.0,
                "Armature voltage the controller applies (clamped to +-max_voltage)",
            )
        },
        RealVar {
            depends_on: &["speed", "speed_setpoint"],
            ..RealVar::new(
                "electrical_power",
                Output,
                "W",
                0.0,
                "Electrical power drawn, voltage times current",
            )
        },
        RealVar::new(
            "armature_resistance",
            Parameter,
            "Ohm",
            3.31,
            "Armature circuit resistance Ra",
        ),
        RealVar::new(
            "armature_inductance",
            Parameter,
            "H",
            0.0408,
            "Armature circuit inductance La",
        ),
        RealVar::new(
            "motor_constant",
            Parameter,
            "V.s/rad",
            2.42,
            "Torque and back-EMF constant k (N.m/A = V.s/rad)",
        ),
        RealVar::new(
            "max_voltage",
            Parameter,
            "V",
            500.0,
            "Largest armature voltage of the drive, either polarity",
        ),
        RealVar::new(
            "proportional_gain",
            Parameter,
            "V.s/rad",
            4.0,
            "Kp of the speed controller (V per rad/s of speed error)",
        ),
        RealVar::new(
            "integral_gain",
            Parameter,
            "V/(rad/s)",
            80.0,
            "Ki of the speed controller (V per rad of integrated speed error)",
        ),
        RealVar::new(
            "initial_speed",
            Parameter,
            "rad/s",
            157.07963267948966,
            "Speed at the start: the controller starts in equilibrium there",
        ),
        RealVar::new(
            "initial_torque",
            Parameter,
            "N.m",
            0.0,
            "Torque at the start (the load's torque at the initial speed, for a start without transient)",
        ),
        RealVar::new(
            "rotor_inertia",
            Parameter,
            "kg.m2",
            0.0,
            "Rotor inertia J_r behind the coupling (0: lumped into the driven shaft's inertia; the frame's is 0.033)",
        ),
        RealVar::new(
            "coupling_stiffness",
            Parameter,
            "N.m/rad",
            5e3,
            "Torsional stiffness k_c of the coupling from the rotor to the driven shaft (rotor_inertia > 0)",
        ),
        RealVar::new(
            "coupling_damping",
            Parameter,
            "N.m.s/rad",
            2.0,
            "Torsional damping c_c of that coupling (rotor_inertia > 0)",
        ),
        RealVar::new(
            "controller_integral",
            Local,
            "rad",
            0.0,
            "The PI controller's integrated speed error z",
        ),
        RealVar::new(
            "coupling_twist",
            Output,
            "rad",
            0.0,
            "Twist of the coupling, rotor angle minus the driven shaft's (rotor_inertia > 0)",
        ),
        RealVar::new(
            "rotor_speed",
            Output,
            "rad/s",
            0.0,
            "Speed of the rotor (rotor_inertia > 0; else its start value, the rotor turns with the shaft)",
        ),
        RealVar::derivative("der(current)", "current", "A/s", "Rate of the armature current"),
        RealVar::derivative(
            "der(controller_integral)",
            "controller_integral",
            "rad/s",
            "Rate of the controller's integral: the speed error, or 0 while anti-windup holds it",
        ),
        RealVar::derivative(
            "der(coupling_twist)",
            "coupling_twist",
            "rad/s",
            "Rate of the coupling's twist",
        ),
        RealVar::derivative("der(rotor_speed)", "rotor_speed", "rad/s2", "The rotor's acceleration"),
        RealVar::new(
            "air_gap_torque",
            Output,
            "N.m",
            0.0,
            "Electromagnetic torque k i on the rotor (equal to torque while rotor_inertia = 0)",
        ),
    ];
    const STATES: usize = 4;
    const STATE_MAGIC: [u8; 8] = *b"DCMOTOR\0";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 1.0, 1e-4);

    fn check(v: &[f64]) -> Result<(), String> {
        for (k, what) in [
            (R, "armature_resistance"),
            (L, "armature_inductance"),
            (K, "motor_constant"),
            (U_MAX, "max_voltage"),
        ] {
            if v[k] <= 0.0 {
                return Err(format!("{what} = {} must be > 0", v[k]));
            }
        }
        if v[J_ROTOR] < 0.0 || v[K_COUPLING] <= 0.0 || v[C_COUPLING] < 0.0 {
            return Err(format!(
                "the rotor needs rotor_inertia = {} >= 0, coupling_stiffness = {} > 0 and coupling_damping = {} >= 0",
                v[J_ROTOR], v[K_COUPLING], v[C_COUPLING]
            ));
        }
        if v[J_ROTOR] > 0.0 {
            let period = std::f64::consts::TAU * (v[J_ROTOR] / v[K_COUPLING]).sqrt();
            if !(1e-7..=1e4).contains(&period) {
                return Err(format!(
                    "the rotor's coupling period {period:e} s is outside [1e-7, 1e4] s"
                ));
            }
        }
        if v[KP] < 0.0 || v[KI] <= 0.0 {
            return Err("the controller needs proportional_gain >= 0 and integral_gain > 0".into());
        }
        let tau = v[L] / v[R];
        if !(1e-7..=1e3).contains(&tau) {
            return Err(format!(
                "the electrical time constant L/R = {tau:e} s is outside [1e-7, 1e3] s"
            ));
        }
        Ok(())
    }

    fn initial_states(v: &[f64]) -> Vec<f64> {
        // Equilibrium at the initial speed and torque: the integrator holds the voltage.
        let i0 = v[TORQUE0] / v[K];
        let u0 = v[R] * i0 + v[K] * v[SPEED0];
        // The coupling carries the torque with no slip: ω_r = ω.
        vec![i0, u0 / v[KI], v[TORQUE0] / v[K_COUPLING], v[SPEED0]]
    }

    fn derivatives(v: &[f64], _t: f64, x: &[f64], dx: &mut [f64]) {
        let w = measured_speed(v, x);
        let e = v[SETPOINT] - w;
        let (u, saturated) = voltage(v, x);
        dx[0] = (u - v[R] * x[0] - v[K] * w) / v[L];
        dx[1] = if saturated && u.signum() == e.signum() { 0.0 } else { e };
        if v[J_ROTOR] > 0.0 {
            dx[2] = x[3] - v[SPEED];
            dx[3] = (v[K] * x[0] - shaft_torque(v, x)) / v[J_ROTOR];
        } else {
            dx[2] = 0.0;
            dx[3] = 0.0;
        }
    }

    fn outputs(v: &mut [f64], _t: f64, x: &[f64]) {
        // The state variables (current, ...) are written by the layer.
        let (u, _) = voltage(v, x);
        v[TORQUE] = shaft_torque(v, x);
        v[AIR_GAP_TORQUE] = v[K] * x[0];
        v[VOLTAGE] = u;
        v[POWER] = u * x[0];
    }

    fn max_substep(v: &[f64]) -> f64 {
        // A twentieth of the electrical time constant, and of the controller's own; a
        // fiftieth of the rotor's period on its coupling.
        let tau_e = v[L] / v[R];
        let tau_c = v[L] / (v[R] + v[KP] * v[K]).max(v[R]);
        let rotor = if v[J_ROTOR] > 0.0 {
            std::f64::consts::TAU * (v[J_ROTOR] / v[K_COUPLING]).sqrt() / 50.0
        } else {
            f64::INFINITY
        };
        (tau_e.min(tau_c) / 20.0).min(rotor)
    }

    fn nominals(v: &[f64], n: &mut [f64]) {
        // The rated current, the integral at the rated voltage, the coupling's twist at the
        // rated torque, and the rated speed.
        let rated_current = 17.0_f64.max(v[TORQUE0].abs() / v[K]);
        n.copy_from_slice(&[
            rated_current,
            v[U_MAX] / v[KI],
            v[K] * rated_current / v[K_COUPLING],
            RATED_SPEED.max(v[SPEED0].abs()),
        ]);
    }
}

/// The speed the controller measures and the back-EMF follows: the rotor's, or the shaft's
/// while the rotor is lumped into it.
fn measured_speed(v: &[f64], x: &[f64]) -> f64 {
    if v[J_ROTOR] > 0.0 { x[3] } else { v[SPEED] }
}

/// The torque on the driven shaft.
fn shaft_torque(v: &[f64], x: &[f64]) -> f64 {
    if v[J_ROTOR] > 0.0 {
        v[K_COUPLING] * x[2] + v[C_COUPLING] * (x[3] - v[SPEED])
    } else {
        v[K] * x[0]
    }
}

/// The controller's voltage and whether it is clamped.
fn voltage(v: &[f64], x: &[f64]) -> (f64, bool) {
    let raw = v[KP] * (v[SETPOINT] - measured_speed(v, x)) + v[KI] * x[1];
    let u = raw.clamp(-v[U_MAX], v[U_MAX]);
    (u, u != raw)
}

pub type MotorFmu = Simple<Motor>;

fmi::register_fmu!(MotorFmu);

#[cfg(test)]
mod tests {
    use super::*;
    use fmi::FmuModel;

    #[test]
    fn the_model_description_passes_the_layers_check_and_declares_every_log_category() {
        let xml = fmi::simple::model_description::<Motor>();
        let diffs = fmi::simple::check_description::<Motor>(&xml);
        assert!(diffs.is_empty(), "{}", diffs.join("\n"));
        let changed = xml.replacen("unit=\"rad/s\"", "unit=\"rad\"", 1);
        assert!(!fmi::simple::check_description::<Motor>(&changed).is_empty());
    }

    #[test]
    fn the_catalogue_constants_are_consistent() {
        let v: Vec<f64> = Motor::VARIABLES.iter().map(|v| v.start).collect();
        // Rated point: 500 V, 17 A at 1750 rpm; back-EMF plus the IR drop is the voltage,
        // and the rated power 7.46 kW is torque times speed to about 5 %.
        assert!((v[K] * RATED_SPEED + 17.0 * v[R] - 500.0).abs() < 2.0);
        let power = v[K] * 17.0 * RATED_SPEED;
        assert!((power / 7460.0 - 1.0).abs() < 0.05, "{power} W");
        // The manual's electrical time constant for the frame: 12 ms.
        assert!((v[L] / v[R] - 0.012).abs() < 0.001);
    }

    #[test]
    fn with_the_rotor_in_the_motor_the_equilibrium_holds_and_a_load_slows_the_rotor_first() {
        // Model Exchange's view: states, derivatives and their variables.
        let mut m = MotorFmu::new();
        m.model_exchange().unwrap();
        m.set_real(&[J_ROTOR as u32, TORQUE0 as u32], &[FRAME_INERTIA, 20.0])
            .unwrap();
        m.enter_initialization().unwrap();
        m.exit_initialization().unwrap();
        let (mut x, mut dx) = ([0.0; 4], [0.0; 4]);
        m.continuous_states(&mut x).unwrap();
        FmuModel::derivatives(&mut m, &mut dx).unwrap();
        // i = T0 / k, the coupling twisted by T0 / k_c, the rotor at the shaft's speed: at rest.
        let v = m.values().to_vec();
        assert_eq!(x[0], 20.0 / v[K]);
        assert_eq!(x[2], 20.0 / v[K_COUPLING]);
        assert_eq!(x[3], v[SPEED]);
        assert!(dx.iter().all(|d| d.abs() < 1e-12), "{dx:?}");
        assert!((v[TORQUE] - 20.0).abs() < 1e-12 && (v[AIR_GAP_TORQUE] - 20.0).abs() < 1e-12);
        for (k, name) in [(CURRENT, 0), (INTEGRAL, 1), (TWIST, 2), (ROTOR_SPEED, 3)] {
            assert_eq!(v[k], x[name]);
        }
        // The shaft slows by 1 rad/s: the coupling's damper takes c_c at once, so the rotor
        // decelerates by c_c / J_r, and the twist grows at 1 rad/s.
        m.set_real(&[SPEED as u32], &[v[SPEED] - 1.0]).unwrap();
        FmuModel::derivatives(&mut m, &mut dx).unwrap();
        assert!((dx[2] - 1.0).abs() < 1e-12, "{dx:?}");
        assert!((dx[3] + v[C_COUPLING] / FRAME_INERTIA).abs() < 1e-9, "{dx:?}");
        assert_eq!(m.values()[DER_ROTOR_SPEED], dx[3], "der(rotor_speed) is the derivative");
        assert!((m.values()[TORQUE] - 20.0 - v[C_COUPLING]).abs() < 1e-9);
        let mut n = [0.0; 4];
        FmuModel::nominals(&mut m, &mut n).unwrap();
        assert!(n.iter().all(|&v| v > 0.0), "{n:?}");
    }

    #[test]
    fn it_starts_in_equilibrium_and_a_speed_error_drives_current() {
        // At the initial speed and torque nothing moves: i = T0 / k, u = R i + k ω.
        let mut m = MotorFmu::new();
        m.set_real(&[TORQUE0 as u32], &[20.0]).unwrap();
        m.enter_initialization().unwrap();
        m.exit_initialization().unwrap();
        let log = fmi::StepLog {
            enabled: &|_| false,
            log: &|_, _| {},
        };
        let i0 = 20.0 / m.values()[K];
        let mut t = 0.0;
        for _ in 0..100 {
            assert!(matches!(m.do_step(t, 1e-3, &log), fmi::StepOutcome::Ok));
            t += 1e-3;
        }
        assert!((m.values()[CURRENT] - i0).abs() < 1e-9 * i0, "{}", m.values()[CURRENT]);
        assert!((m.values()[TORQUE] - 20.0).abs() < 1e-9 * 20.0);
        // The shaft lags the set-point by 10 rad/s: the current rises, by about
        // Kp e / R at first (the inductance delays it).
        let setpoint = m.values()[SETPOINT] + 10.0;
        m.set_real(&[SETPOINT as u32], &[setpoint]).unwrap();
        for _ in 0..50 {
            assert!(matches!(m.do_step(t, 1e-3, &log), fmi::StepOutcome::Ok));
            t += 1e-3;
        }
        let rise = m.values()[CURRENT] - i0;
        let kp_step = m.values()[KP] * 10.0 / m.values()[R];
        assert!(rise > kp_step, "the current rose by {rise} A (Kp step {kp_step} A)");
    }
}
