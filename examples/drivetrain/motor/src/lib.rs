//! Motor.fmu: a separately excited DC motor with a PI speed controller (the drivetrain
//! example's driver, examples/drivetrain/README.md).
//!
//! Port: speed in, torque out. The armature current is a state, so the torque does not feed
//! through from the speed (ModelStructure says so) and a loop through the gear is no
//! algebraic loop. The rotor's inertia is not here: it turns with the worm, so the SSP adds
//! it to the gear's `worm_inertia` (a rigid coupling; the port carries the air-gap torque).
//!
//! ```text
//! L di/dt = u - R i - k ω          u = clamp(Kp e + Ki z, ±u_max),  e = ω_ref - ω
//! dz/dt  = e  (held while u is saturated in the direction of e: anti-windup)
//! torque = k i
//! ```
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
        RealVar::new(
            "torque",
            Output,
            "N.m",
            0.0,
            "Air-gap torque on the shaft, k i (connect to the driven shaft's torque input)",
        ),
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
    ];
    const STATES: usize = 2;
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
        vec![i0, u0 / v[KI]]
    }

    fn derivatives(v: &[f64], _t: f64, x: &[f64], dx: &mut [f64]) {
        let e = v[SETPOINT] - v[SPEED];
        let (u, saturated) = voltage(v, x);
        dx[0] = (u - v[R] * x[0] - v[K] * v[SPEED]) / v[L];
        dx[1] = if saturated && u.signum() == e.signum() { 0.0 } else { e };
    }

    fn outputs(v: &mut [f64], _t: f64, x: &[f64]) {
        let (u, _) = voltage(v, x);
        v[CURRENT] = x[0];
        v[TORQUE] = v[K] * x[0];
        v[VOLTAGE] = u;
        v[POWER] = u * x[0];
    }

    fn max_substep(v: &[f64]) -> f64 {
        // A twentieth of the electrical time constant, and of the controller's own.
        let tau_e = v[L] / v[R];
        let tau_c = v[L] / (v[R] + v[KP] * v[K]).max(v[R]);
        tau_e.min(tau_c) / 20.0
    }
}

/// The controller's voltage and whether it is clamped.
fn voltage(v: &[f64], x: &[f64]) -> (f64, bool) {
    let raw = v[KP] * (v[SETPOINT] - v[SPEED]) + v[KI] * x[1];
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
