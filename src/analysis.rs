//! Nonlinear analysis on the simulation API: Poincaré sections at the meshing period (from
//! the dense output), period detection by recurrence, impacts per period, extrema of xn.

use crate::error::{Error, Result};
use crate::model::{DOF, State};
use crate::params::Params;
use crate::sim::{SimOptions, Simulation};

/// Settings of one bifurcation point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointOptions {
    /// Forcing periods discarded before recording.
    pub transient_periods: u32,
    /// Forcing periods recorded (one section point each).
    pub record_periods: u32,
    /// Largest period searched for.
    pub max_period: u32,
    /// Recurrence tolerance, relative to the attractor's size.
    pub period_tolerance: f64,
    /// Dense samples per period for the extrema of xn.
    pub samples_per_period: u32,
    pub sim: SimOptions,
}

impl Default for PointOptions {
    fn default() -> Self {
        Self {
            transient_periods: 300,
            record_periods: 100,
            max_period: 16,
            period_tolerance: 1e-3,
            samples_per_period: 64,
            sim: SimOptions {
                record_events: false,
                ..SimOptions::default()
            },
        }
    }
}

impl PointOptions {
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &'static str, reason: &str| {
            Err(Error::InvalidOption {
                field,
                reason: reason.into(),
            })
        };
        if self.record_periods < 2 {
            return bad("record_periods", "must be >= 2");
        }
        if self.max_period == 0 {
            return bad("max_period", "must be >= 1");
        }
        if !(self.period_tolerance.is_finite() && self.period_tolerance > 0.0) {
            return bad("period_tolerance", "must be finite and > 0");
        }
        if self.samples_per_period == 0 {
            return bad("samples_per_period", "must be >= 1");
        }
        self.sim.validate()
    }
}

/// The response at one ω.
#[derive(Clone, Debug, PartialEq)]
pub struct PointResult {
    pub omega: f64,
    /// Section points (xn, xn') at τ_k = τ_0 + k T.
    pub section: Vec<[f64; 2]>,
    /// Smallest n <= max_period with x_{k+n} = x_k on the section; 0 if none.
    pub period: u32,
    /// Impacts (entries into flank contact) per forcing period, drive side and back side.
    pub impacts_drive_per_period: f64,
    pub impacts_back_per_period: f64,
    /// Extrema of xn over the recorded periods (dense samples and section points).
    pub xn_min: f64,
    pub xn_max: f64,
    /// State at the end, for continuation to the next ω.
    pub end_state: State,
    pub end_tau: f64,
}

impl PointResult {
    pub fn impacts_per_period(&self) -> f64 {
        self.impacts_drive_per_period + self.impacts_back_per_period
    }
}

/// Features compared for recurrence: xn, xn' and the support coordinates. The rotations are
/// left out: they have no stiffness, so an unbalanced torque makes them drift.
fn features(sim: &Simulation, tau: f64, y: &State) -> [f64; 14] {
    let (_, xn, xn_dot) = sim.model().mesh_force(tau, y);
    let mut f = [0.0; 14];
    f[0] = xn;
    f[1] = xn_dot;
    for i in 0..6 {
        f[2 + i] = y[i];
        f[8 + i] = y[DOF + i];
    }
    f
}

/// Smallest n in 1..=max_n with |p_{k+n} - p_k| <= tol · size for every k, where size is
/// the largest extent of the point cloud in any coordinate; 0 if no n qualifies.
pub fn detect_period<const K: usize>(points: &[[f64; K]], max_n: u32, tol: f64) -> u32 {
    if points.len() < 2 {
        return 0;
    }
    let mut size = 0.0f64;
    let mut magnitude = 0.0f64;
    for j in 0..K {
        let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[j]), hi.max(p[j]))
        });
        size = size.max(hi - lo);
        magnitude = magnitude.max(lo.abs()).max(hi.abs());
    }
    // A fixed point has size ~0: fall back to a scale of the values themselves.
    let scale = size.max(1e-6 * magnitude).max(1e-12);
    for n in 1..=max_n as usize {
        if n >= points.len() {
            break;
        }
        let recurs = (0..points.len() - n).all(|k| {
            let (a, b) = (&points[k], &points[k + n]);
            (0..K).all(|j| (a[j] - b[j]).abs() <= tol * scale)
        });
        if recurs {
            return n as u32;
        }
    }
    0
}

/// Runs one ω: transient, then `record_periods` section points, period and impacts.
/// `start` continues from a previous state (continuation); `None` starts from equilibrium.
pub fn run_point(params: &Params, omega: f64, start: Option<&State>, opts: &PointOptions) -> Result<PointResult> {
    opts.validate()?;
    if !(omega.is_finite() && omega > 0.0) {
        return Err(Error::InvalidArgument(format!(
            "omega = {omega} must be finite and > 0"
        )));
    }
    let mut p = params.clone();
    p.set_omega(omega)?;
    let mut sim = match start {
        Some(y) => Simulation::with_state(&p, &opts.sim, 0.0, *y)?,
        None => Simulation::new(&p, &opts.sim)?,
    };
    let period = sim.forcing_period();
    let t0 = opts.transient_periods as f64 * period;
    sim.advance_to(t0)?;
    sim.reset_impacts();
    let n = opts.record_periods as usize;
    let m = opts.samples_per_period as usize;
    let times: Vec<f64> = (0..=n * m).map(|i| t0 + i as f64 * period / m as f64).collect();
    let mut section = Vec::with_capacity(n + 1);
    let mut feats = Vec::with_capacity(n + 1);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut i = 0usize;
    let end = *times.last().expect("non-empty");
    // The sample closure cannot borrow `sim`; section features are computed from a model copy.
    let model = sim.model().clone();
    sim.sample_with(&times, end, |tau, y| {
        let (_, xn, xn_dot) = model.mesh_force(tau, y);
        lo = lo.min(xn);
        hi = hi.max(xn);
        if i.is_multiple_of(m) && i > 0 {
            section.push([xn, xn_dot]);
            feats.push((tau, *y));
        }
        i += 1;
    })?;
    let fpoints: Vec<[f64; 14]> = feats.iter().map(|(t, y)| features(&sim, *t, y)).collect();
    let imp = sim.impacts();
    Ok(PointResult {
        omega,
        period: detect_period(&fpoints, opts.max_period, opts.period_tolerance),
        section,
        impacts_drive_per_period: imp.drive_side as f64 / n as f64,
        impacts_back_per_period: imp.back_side as f64 / n as f64,
        xn_min: lo,
        xn_max: hi,
        end_state: *sim.state(),
        end_tau: sim.tau(),
    })
}
