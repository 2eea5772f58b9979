//! What an orbit does over its period: the extremes of every switching function (xn ∓ b,
//! q_j ∓ bj), located on the dense output, and its impacts. A grazing is where one of those
//! extremes passes zero: the orbit starts or stops touching a surface there.

use super::variational::FlowOptions;
use wormgear::analysis::integrate_observed;
use wormgear::dof::{STATE_DIM, State};
use wormgear::error::Result;
use wormgear::model::{EVENT_COUNT, Surface, WormGearModel};
use wormgear::ode::{DenseStep, Direction, OdeSystem, Solver, SolverOptions};

/// Samples per step before the extreme is refined.
const SAMPLES: usize = 16;

/// An extreme of one switching function over the orbit: its value and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extreme {
    pub value: f64,
    pub tau: f64,
}

/// The extremes and contacts of an orbit over its period.
#[derive(Clone, Debug)]
pub struct Profile {
    /// Min and max of xn over the orbit.
    pub xn_min: f64,
    pub xn_max: f64,
    /// Min and max of each switching function, in the order of `event_functions`.
    pub g_min: [Extreme; EVENT_COUNT],
    pub g_max: [Extreme; EVENT_COUNT],
    /// Entries into flank contact over the orbit: (drive side, back side).
    pub impacts: [u32; 2],
    /// Crossings of every surface over the orbit.
    pub crossings: u32,
    /// xn at the orbit's k section points τ = jT, j = 0..k (its points on the Poincaré
    /// section, as a sweep's points.csv has them).
    pub section_xn: Vec<f64>,
    /// The state at the end of the duration (the orbit's residual is `end − y0`).
    pub end: State,
}

/// The best sample of one function so far, with the step it lies in.
struct Best {
    value: f64,
    theta: f64,
    step: Option<DenseStep<STATE_DIM>>,
}

impl Best {
    fn new() -> Self {
        Self {
            value: f64::INFINITY,
            theta: 0.0,
            step: None,
        }
    }
}

/// Golden-section search for the minimum of `f` on [a, b].
fn golden(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..60 {
        if (b - a).abs() < 1e-13 {
            break;
        }
        if fc < fd {
            b = d;
            (d, fd) = (c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            (c, fc) = (d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    if fc < fd { (c, fc) } else { (d, fd) }
}

/// Samples one step's interpolant, keeping each function's best sample with its step.
fn sample(model: &WormGearModel, dense: &DenseStep<STATE_DIM>, best: &mut [Best]) {
    let mut g = [0.0; EVENT_COUNT];
    for j in 0..=SAMPLES {
        let th = j as f64 / SAMPLES as f64;
        let y = dense.eval_theta(th);
        model.event_functions(dense.t0 + th * dense.h, &y, &mut g);
        for (k, gk) in g.iter().enumerate() {
            for (slot, v) in [(2 * k, *gk), (2 * k + 1, -*gk)] {
                if v < best[slot].value {
                    best[slot] = Best {
                        value: v,
                        theta: th,
                        step: Some(dense.clone()),
                    };
                }
            }
        }
    }
}

/// The profile of the orbit through `y0` at τ = 0 over `duration`, `sections` forcing
/// periods.
pub fn profile(model: &WormGearModel, y0: &State, duration: f64, sections: u32, o: &FlowOptions) -> Result<Profile> {
    let opts = SolverOptions::uniform(o.rtol, o.atol).with_method(o.method);
    let mut solver = Solver::new(model, 0.0, *y0, opts)?;
    // Function 2k is g_k, 2k + 1 is −g_k: one minimum search finds both extremes.
    let mut best: Vec<Best> = (0..2 * EVENT_COUNT).map(|_| Best::new()).collect();
    let (mut impacts, mut crossings) = ([0u32; 2], 0u32);
    let times: Vec<f64> = (1..sections)
        .map(|j| duration * f64::from(j) / f64::from(sections))
        .collect();
    let xn_at = |t: f64, y: &State| wormgear::analysis::features(model, t, y)[0];
    let mut section_xn = vec![xn_at(0.0, y0)];
    let mut next = 0;
    integrate_observed(model, &mut solver, duration, o.max_steps, |solver, outcome| {
        if let Some(set) = outcome.events {
            for hit in set.hits() {
                crossings += 1;
                // Contact begins where xn rises through +b or falls through −b.
                match (Surface::from_index(hit.index), hit.direction) {
                    (Surface::MeshDrive, Direction::Rising) => impacts[0] += 1,
                    (Surface::MeshBack, Direction::Falling) => impacts[1] += 1,
                    _ => {}
                }
            }
        }
        sample(model, solver.dense(model), &mut best);
        solver.emit_samples(model, &times, &mut next, |t, y| section_xn.push(xn_at(t, y)));
        Ok(())
    })?;
    let mut scratch = [0.0; EVENT_COUNT];
    let mut refined = [Extreme { value: 0.0, tau: 0.0 }; 2 * EVENT_COUNT];
    for (slot, b) in best.iter().enumerate() {
        let step = b.step.as_ref().expect("every step is sampled");
        let (k, sign) = (slot / 2, if slot % 2 == 0 { 1.0 } else { -1.0 });
        let f = |th: f64| {
            let t = step.t0 + th * step.h;
            sign * model.event_function(k, t, &step.eval_theta(th), &mut scratch)
        };
        let width = 1.0 / SAMPLES as f64;
        let (th, v) = golden(f, (b.theta - width).max(0.0), (b.theta + width).min(1.0));
        let (th, v) = if v < b.value { (th, v) } else { (b.theta, b.value) };
        refined[slot] = Extreme {
            value: sign * v,
            tau: step.t0 + th * step.h,
        };
    }
    let b = model.groups().b;
    Ok(Profile {
        xn_min: refined[0].value + b,
        xn_max: refined[1].value + b,
        g_min: std::array::from_fn(|k| refined[2 * k]),
        g_max: std::array::from_fn(|k| refined[2 * k + 1]),
        impacts,
        crossings,
        section_xn,
        end: *solver.y(),
    })
}
