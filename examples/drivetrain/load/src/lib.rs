//! Load.fmu: a driven machine (an inertia with viscous and quadratic drag and a load-torque
//! step, such as a conveyor drum or a mixer) behind a compliant shaft coupling.
//!
//! Port: speed in, torque out. The coupling's twist and the load's speed are states, so the
//! load has its own inertia while the port keeps the torque-out causality the gear's
//! speed-out port needs; the torque depends on the input speed only through the coupling's
//! damper (declared in ModelStructure).
//!
//! ```text
//! dθ/dt = ω_in - ω            J dω/dt = T - c1 ω - c2 ω|ω| - T_step (t >= t_step)
//! T = k θ + c (ω_in - ω)      (the torque on the driving shaft, positive when it resists)
//! ```
//!
//! Model Exchange: the states are `coupling_twist` and `load_speed`; the load step is a time
//! event at `step_time`.
//!
//! Defaults: a 2 kg·m² drum taking 320 N·m at 122 rpm (12.7 rad/s: 127 N·m viscous, 193 N·m
//! quadratic), a 100 N·m step at 1.2 s, and a coupling of 20 kN·m/rad (a flexible jaw
//! coupling) with 40 N·m·s/rad of damping.

use fmi::simple::{Causality::*, RealModel, RealVar, Simple};

pub const SPEED: usize = 0;
pub const TORQUE: usize = 1;
pub const LOAD_SPEED: usize = 2;
pub const TWIST: usize = 3;
pub const POWER: usize = 4;
pub const J: usize = 5;
pub const C1: usize = 6;
pub const C2: usize = 7;
pub const STEP: usize = 8;
pub const STEP_TIME: usize = 9;
pub const K: usize = 10;
pub const C: usize = 11;
pub const SPEED0: usize = 12;

#[derive(Clone, Debug)]
pub struct Load;

/// Drag of the load at speed ω.
pub fn drag(v: &[f64], w: f64) -> f64 {
    v[C1] * w + v[C2] * w * w.abs()
}

impl RealModel for Load {
    const NAME: &'static str = "Load";
    const DESCRIPTION: &'static str = "Driven inertia with viscous and quadratic drag and a load-torque step, behind a compliant coupling: speed in, torque out";
    const VARIABLES: &'static [RealVar] = &[
        RealVar::new(
            "speed",
            Input,
            "rad/s",
            12.736186433472135,
            "Speed of the driving shaft (connect the wheel shaft's speed output)",
        ),
        RealVar {
            depends_on: &["speed"],
            ..RealVar::new(
                "torque",
                Output,
                "N.m",
                0.0,
                "Coupling torque on the driving shaft, positive when it resists (connect to the wheel's load torque input)",
            )
        },
        RealVar::new("load_speed", Output, "rad/s", 0.0, "Speed of the load's inertia"),
        RealVar::new(
            "coupling_twist",
            Output,
            "rad",
            0.0,
            "Twist of the coupling, driving shaft angle minus the load's",
        ),
        RealVar {
            depends_on: &["speed"],
            ..RealVar::new(
                "power",
                Output,
                "W",
                0.0,
                "Power taken from the driving shaft, torque times speed",
            )
        },
        RealVar::new("inertia", Parameter, "kg.m2", 2.0, "Inertia J of the load"),
        RealVar::new(
            "viscous_drag",
            Parameter,
            "N.m.s/rad",
            10.0,
            "Viscous drag coefficient c1",
        ),
        RealVar::new(
            "quadratic_drag",
            Parameter,
            "N.m.s2/rad2",
            1.19,
            "Quadratic drag coefficient c2",
        ),
        RealVar::new(
            "step_torque",
            Parameter,
            "N.m",
            100.0,
            "Extra load torque from step_time on",
        ),
        RealVar::new("step_time", Parameter, "s", 1.2, "When the load-torque step comes"),
        RealVar::new(
            "coupling_stiffness",
            Parameter,
            "N.m/rad",
            2e4,
            "Torsional stiffness k of the coupling",
        ),
        RealVar::new(
            "coupling_damping",
            Parameter,
            "N.m.s/rad",
            40.0,
            "Torsional damping c of the coupling",
        ),
        RealVar::new(
            "initial_speed",
            Parameter,
            "rad/s",
            12.736186433472135,
            "Load speed at the start; the coupling starts twisted by the drag there",
        ),
        RealVar::derivative(
            "der(coupling_twist)",
            "coupling_twist",
            "rad/s",
            "Rate of the coupling's twist",
        ),
        RealVar::derivative("der(load_speed)", "load_speed", "rad/s2", "The load's acceleration"),
    ];
    const STATES: usize = 2;
    const STATE_MAGIC: [u8; 8] = *b"DRIVLOAD";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 2.0, 1e-4);

    fn check(v: &[f64]) -> Result<(), String> {
        for (k, what) in [(J, "inertia"), (K, "coupling_stiffness")] {
            if v[k] <= 0.0 {
                return Err(format!("{what} = {} must be > 0", v[k]));
            }
        }
        for (k, what) in [(C1, "viscous_drag"), (C2, "quadratic_drag"), (C, "coupling_damping")] {
            if v[k] < 0.0 {
                return Err(format!("{what} = {} must be >= 0", v[k]));
            }
        }
        let period = std::f64::consts::TAU * (v[J] / v[K]).sqrt();
        if !(1e-7..=1e4).contains(&period) {
            return Err(format!("the coupling's period {period:e} s is outside [1e-7, 1e4] s"));
        }
        Ok(())
    }

    fn initial_states(v: &[f64]) -> Vec<f64> {
        // Steady at the initial speed: the coupling carries the drag.
        vec![drag(v, v[SPEED0]) / v[K], v[SPEED0]]
    }

    fn derivatives(v: &[f64], t: f64, x: &[f64], dx: &mut [f64]) {
        let torque = coupling_torque(v, x);
        let step = if t >= v[STEP_TIME] { v[STEP] } else { 0.0 };
        dx[0] = v[SPEED] - x[1];
        dx[1] = (torque - drag(v, x[1]) - step) / v[J];
    }

    fn outputs(v: &mut [f64], _t: f64, x: &[f64]) {
        let torque = coupling_torque(v, x);
        // The state variables (load_speed, coupling_twist) are written by the layer.
        v[TORQUE] = torque;
        v[POWER] = torque * v[SPEED];
    }

    fn max_substep(v: &[f64]) -> f64 {
        // A fiftieth of the coupling's period (the load side alone) and a tenth of its
        // damping time J / c.
        let period = std::f64::consts::TAU * (v[J] / v[K]).sqrt();
        let damping = if v[C] > 0.0 { v[J] / v[C] } else { f64::INFINITY };
        (period / 50.0).min(damping / 10.0)
    }

    fn nominals(v: &[f64], n: &mut [f64]) {
        // The twist that carries the drag and the step at the start speed, and that speed.
        let torque = drag(v, v[SPEED0]).abs() + v[STEP].abs();
        let speed = v[SPEED0].abs().max(1.0);
        n.copy_from_slice(&[(torque / v[K]).max(1e-9), speed]);
    }

    fn next_time_event(v: &[f64], t: f64) -> Option<f64> {
        // The load step: the importer stops there, so no step straddles the jump.
        (t < v[STEP_TIME]).then_some(v[STEP_TIME])
    }
}

fn coupling_torque(v: &[f64], x: &[f64]) -> f64 {
    v[K] * x[0] + v[C] * (v[SPEED] - x[1])
}

pub type LoadFmu = Simple<Load>;

fmi::register_fmu!(LoadFmu);

#[cfg(test)]
mod tests {
    use super::*;
    use fmi::FmuModel;

    #[test]
    fn the_model_description_passes_the_layers_check_and_declares_every_log_category() {
        let xml = fmi::simple::model_description::<Load>();
        let diffs = fmi::simple::check_description::<Load>(&xml);
        assert!(diffs.is_empty(), "{}", diffs.join("\n"));
        let changed = xml.replacen("unit=\"rad/s\"", "unit=\"rad\"", 1);
        assert!(!fmi::simple::check_description::<Load>(&changed).is_empty());
    }

    #[test]
    fn a_driven_load_settles_where_the_coupling_carries_the_drag_and_the_step() {
        let mut m = LoadFmu::new();
        m.set_real(&[STEP_TIME as u32], &[0.0]).unwrap();
        m.enter_initialization().unwrap();
        m.exit_initialization().unwrap();
        let log = fmi::StepLog {
            enabled: &|_| false,
            log: &|_, _| {},
        };
        let mut t = 0.0;
        for _ in 0..3000 {
            assert!(matches!(m.do_step(t, 1e-3, &log), fmi::StepOutcome::Ok));
            t += 1e-3;
        }
        // The shaft holds 12.74 rad/s: the load follows it and the coupling carries the
        // drag plus the step, 127.4 + 193.1 + 100 N.m.
        let v = m.values();
        let w = v[SPEED];
        let expected = 10.0 * w + 1.19 * w * w + 100.0;
        assert!((v[LOAD_SPEED] - w).abs() < 1e-6 * w, "{}", v[LOAD_SPEED]);
        assert!(
            (v[TORQUE] - expected).abs() < 1e-6 * expected,
            "{} vs {expected}",
            v[TORQUE]
        );
        assert!((v[POWER] - expected * w).abs() < 1e-6 * expected * w);
    }
}
