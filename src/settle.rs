//! One point of a bifurcation diagram, run until its answer is known: an adaptive transient
//! that ends when the Poincaré section has settled, a record that goes on until the period
//! is confirmed or chaos is established, and an honest status when neither happens.
//!
//! # The criterion
//!
//! Section points p_k are compared on 14 features: xn, xn′ and the six support coordinates
//! and velocities (the rotations have no stiffness and drift under an unbalanced torque).
//! Differences are measured relative to the attractor's size S, the largest range of any
//! feature over the window's dense samples (a period-1 section cloud has no size of its own).
//!
//! - **Settled with period n** (the smallest n ≤ `max_period` that qualifies): with blocks of
//!   L = n·⌈4/n⌉ periods, the largest residual |p_k − p_{k−n}| / S in the last block, R, and in
//!   the block before, R′, satisfy R ≤ τ_s and R·ρ/(1 − ρ) ≤ τ_s with ρ = R/R′, the estimated
//!   drift still to come if the residuals keep shrinking geometrically; or R is below the
//!   noise floor max(1e-6, 10·rtol). τ_s is a tenth of the recurrence tolerance, so a settled
//!   orbit is classified by the recurrence test with room to spare, and a slowly decaying
//!   transient near a bifurcation (ρ → 1) is not taken for a period.
//! - **The transient's length.** It ends when the section has settled; otherwise at
//!   `transient_max`, unless it is *visibly converging* towards some period n: the largest
//!   residual at n falls by 10 % or more over each of three consecutive windows of 32 (or
//!   96) periods, a decay rather than the scatter of chaos. Such a slow spiral (a multiplier
//!   near the unit circle, near a bifurcation) runs on up to `transient_converging_max`.
//!   A transient that after `chaotic_transient` periods is far from any recurrence (every
//!   candidate's residual above 10× the tolerance) and not converging is recorded at once.
//! - **Confirmed**: after settling, the record holds max(`record_min`, 4 n) periods and every
//!   one of them recurs with the period (the recurrence test of
//!   [`analysis::detect_period`]). A record that fails is continued as unsettled.
//! - **Chaotic**: the record of an unsettled point carries a twin trajectory (Benettin). Its
//!   per-period growth rates are averaged in blocks of `lyapunov_block` periods (the first
//!   block, where the twin aligns with the most expanding direction, is dropped); λ is their
//!   mean and its uncertainty twice the standard error of the block means. Chaos is declared
//!   when λ − 2 SE exceeds [`CHAOS_THRESHOLD`], checked after every block.
//! - **Late settling**: the record of an unsettled point is checked after every block; if
//!   the section settles there, the record restarts (what came before was transient).
//! - **At `record_max`**, a record that recurs with period n counts as periodic unless a proper
//!   divisor d of n is still visibly converging (a slow spiral towards a period-d orbit recurs
//!   at a multiple of d before it recurs at d). With no period: quasi-periodic if λ + 2 SE is
//!   below the threshold and the section is not converging. Everything else is
//!   **unsettled**, with no period.
//!
//! The twin runs only where it decides something ([`LyapunovMode::Auto`]): periodic points
//! report no exponent. [`LyapunovMode::Always`] runs it on every record (then a periodic
//! record holds at least four blocks, so that λ has an uncertainty).

use crate::analysis::{self, CHAOS_THRESHOLD, Motion, features, renormalise, twin_direction};
use crate::error::{Error, ErrorKind, Result};
use crate::model::{State, WormGearModel};
use crate::params::Params;
use crate::simulation::{SimOptions, Simulation};

/// Number of features compared per section point.
pub const FEATURES: usize = 14;

/// When the Lyapunov twin runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LyapunovMode {
    /// Only on records that did not settle to a period (where λ decides chaos).
    #[default]
    Auto,
    /// On every record.
    Always,
    /// Never (no chaos can be declared).
    Never,
}

impl LyapunovMode {
    pub fn name(self) -> &'static str {
        match self {
            LyapunovMode::Auto => "auto",
            LyapunovMode::Always => "always",
            LyapunovMode::Never => "never",
        }
    }

    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "auto" => Ok(LyapunovMode::Auto),
            "always" => Ok(LyapunovMode::Always),
            "never" => Ok(LyapunovMode::Never),
            _ => Err(Error::InvalidOption {
                field: "lyapunov",
                reason: format!("`{name}`: auto, always or never"),
            }),
        }
    }
}

/// How the transient and the record end.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Settling {
    /// By the criterion of this module, within the bounds of [`PointOptions`].
    #[default]
    Adaptive,
    /// Exactly `transient_max` then `record_max` periods (a reference run).
    Fixed,
}

impl Settling {
    pub fn name(self) -> &'static str {
        match self {
            Settling::Adaptive => "adaptive",
            Settling::Fixed => "fixed",
        }
    }

    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "adaptive" => Ok(Settling::Adaptive),
            "fixed" => Ok(Settling::Fixed),
            _ => Err(Error::InvalidOption {
                field: "settling",
                reason: format!("`{name}`: adaptive or fixed"),
            }),
        }
    }
}

/// Settings of one bifurcation point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointOptions {
    pub settling: Settling,
    /// Bounds of the transient (forcing periods): it ends when the section has settled, and
    /// at `transient_max` unless it is visibly converging (then it may run on up to
    /// `transient_converging_max`).
    pub transient_min: u32,
    pub transient_max: u32,
    pub transient_converging_max: u32,
    /// After this many periods, a transient far from any recurrence (every candidate period's
    /// residual above ten times the tolerance over the last 32 periods) that is not
    /// converging is recorded at once, with the twin (it looks chaotic; the record still
    /// restarts if the section settles later). At least `transient_min`.
    pub chaotic_transient: u32,
    /// Bounds of the record (forcing periods, one section point each).
    pub record_min: u32,
    pub record_max: u32,
    /// Largest period searched for.
    pub max_period: u32,
    /// Recurrence tolerance, relative to the attractor's size.
    pub period_tolerance: f64,
    /// Dense samples per period for the extrema of xn and the attractor's size.
    pub samples_per_period: u32,
    pub lyapunov: LyapunovMode,
    /// Initial separation of the twin trajectory (units of b_c).
    pub lyapunov_d0: f64,
    /// Periods per block of the Lyapunov statistics.
    pub lyapunov_block: u32,
    /// Largest number of solver steps per forcing period: a point that needs more fails
    /// (`failed: step budget`) instead of holding up the sweep.
    pub max_steps_per_period: u64,
    /// Largest number of solver steps for the whole point (the trajectory, and the twin
    /// separately): a bound on its run time whatever the period (a tiny ω has a huge one).
    pub max_steps_per_point: u64,
    pub sim: SimOptions,
}

impl Default for PointOptions {
    fn default() -> Self {
        Self {
            settling: Settling::Adaptive,
            transient_min: 0,
            transient_max: 300,
            transient_converging_max: 1500,
            chaotic_transient: 100,
            record_min: 8,
            record_max: 400,
            max_period: 16,
            period_tolerance: 1e-3,
            samples_per_period: 32,
            lyapunov: LyapunovMode::Auto,
            lyapunov_d0: 1e-7,
            lyapunov_block: 10,
            max_steps_per_period: 200_000,
            max_steps_per_point: 20_000_000,
            sim: SimOptions {
                record_events: false,
                ..SimOptions::default()
            },
        }
    }
}

impl PointOptions {
    /// The fixed transient and record of a reference run.
    pub fn fixed(transient: u32, record: u32) -> Self {
        Self {
            settling: Settling::Fixed,
            transient_min: transient,
            transient_max: transient,
            transient_converging_max: transient,
            chaotic_transient: transient,
            record_min: record,
            record_max: record,
            ..Self::default()
        }
    }

    pub fn validate(&self) -> Result<()> {
        let bad = |field: &'static str, reason: &str| {
            Err(Error::InvalidOption {
                field,
                reason: reason.into(),
            })
        };
        if self.transient_min > self.transient_max {
            return bad("transient_min", "must be <= transient_max");
        }
        if self.transient_converging_max < self.transient_max {
            return bad("transient_converging_max", "must be >= transient_max");
        }
        if self.record_min < 2 {
            return bad("record_min", "must be >= 2");
        }
        if self.record_min > self.record_max {
            return bad("record_min", "must be <= record_max");
        }
        if self.max_period == 0 {
            return bad("max_period", "must be >= 1");
        }
        if !(self.period_tolerance.is_finite() && self.period_tolerance > 0.0 && self.period_tolerance < 1.0) {
            return bad("period_tolerance", "must be in (0, 1)");
        }
        if self.samples_per_period == 0 {
            return bad("samples_per_period", "must be >= 1");
        }
        if !(self.lyapunov_d0.is_finite() && self.lyapunov_d0 > 0.0) {
            return bad("lyapunov_d0", "must be finite and > 0");
        }
        if self.lyapunov_block < 2 {
            return bad("lyapunov_block", "must be >= 2");
        }
        if self.max_steps_per_period == 0 || self.max_steps_per_point == 0 {
            return bad("max_steps_per_period", "the step budgets must be >= 1");
        }
        self.sim.validate()
    }
}

/// How far a point got.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// The classification is established by the criterion.
    Ok,
    /// Neither a period nor chaos was established within the bounds.
    Unsettled,
    /// The integration failed (divergence, step budget, ...).
    Failed(Failure),
}

/// Why a point failed: the kind (whose label is the `status` column's `failed: LABEL`) and
/// the whole message.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    pub kind: ErrorKind,
    pub message: String,
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Self {
            kind: e.kind(),
            message: e.to_string(),
        }
    }
}

impl Status {
    /// `ok`, `unsettled` or `failed: reason` (the `status` column of summary.csv): a short
    /// reason; [`Status::detail`] has the whole message.
    pub fn label(&self) -> String {
        match self {
            Status::Ok => "ok".into(),
            Status::Unsettled => "unsettled".into(),
            Status::Failed(f) => format!("failed: {}", f.kind.label()),
        }
    }

    /// The status a [`Status::label`] names, with `detail` as a failure's message (the label
    /// holds only its kind); `None` for a label no status has.
    pub fn from_label(label: &str, detail: &str) -> Option<Self> {
        match label {
            "ok" => Some(Status::Ok),
            "unsettled" => Some(Status::Unsettled),
            _ => {
                let kind = ErrorKind::from_label(label.strip_prefix("failed: ")?)?;
                Some(Status::Failed(Failure {
                    kind,
                    message: detail.to_string(),
                }))
            }
        }
    }

    /// The full message of a failure ("" otherwise).
    pub fn detail(&self) -> String {
        match self {
            Status::Failed(f) => f.message.clone(),
            _ => String::new(),
        }
    }

    pub fn failed(&self) -> bool {
        matches!(self, Status::Failed(_))
    }
}

/// The largest Lyapunov exponent with its uncertainty (per unit τ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LyapunovEstimate {
    pub mean: f64,
    /// Twice the standard error of the block means (infinite with fewer than 3 blocks).
    pub half_width: f64,
}

/// The response at one ω.
#[derive(Clone, Debug, PartialEq)]
pub struct PointResult {
    pub omega: f64,
    pub status: Status,
    pub motion: Motion,
    /// Section points (xn, xn′) of the record.
    pub section: Vec<[f64; 2]>,
    /// The period (0 unless the motion is periodic).
    pub period: u32,
    pub lyapunov: Option<LyapunovEstimate>,
    /// Impacts (entries into flank contact) per forcing period over the record: both
    /// flanks together, and (drive side, back side) where they were counted apart (a point
    /// read back from a summary.csv, which holds the total only, has no split).
    pub impacts_per_period: f64,
    pub impacts_by_side: Option<[f64; 2]>,
    /// Extrema of xn over the record (dense samples and section points).
    pub xn_min: f64,
    pub xn_max: f64,
    pub transient_periods: u32,
    pub record_periods: u32,
    /// State at the end, for continuation to the next ω.
    pub end_state: State,
    pub end_tau: f64,
}

impl PointResult {
    pub fn motion(&self) -> Motion {
        self.motion
    }
    /// A point whose integration failed: no data, the reason in the status.
    pub fn failed(omega: f64, error: Error) -> Self {
        Self {
            omega,
            status: Status::Failed(error.into()),
            motion: Motion::Undetermined,
            section: Vec::new(),
            period: 0,
            lyapunov: None,
            impacts_per_period: f64::NAN,
            impacts_by_side: None,
            xn_min: f64::NAN,
            xn_max: f64::NAN,
            transient_periods: 0,
            record_periods: 0,
            end_state: State::zeros(),
            end_tau: 0.0,
        }
    }
}

/// What one forcing period contributed.
#[derive(Clone, Copy)]
struct PeriodData {
    section: [f64; FEATURES],
    lo: [f64; FEATURES],
    hi: [f64; FEATURES],
}

/// Section features and their per-period ranges, oldest first.
#[derive(Default)]
struct History {
    periods: Vec<PeriodData>,
    /// The lowest and highest value of each feature over the last w periods, at index w − 1
    /// (rebuilt by [`History::settled`] at each call: every candidate period's window is one
    /// lookup, where a scan of the window per candidate was a few percent of a sweep).
    extremes: Vec<([f64; FEATURES], [f64; FEATURES])>,
}

/// The lowest and highest value of each feature, none yet.
const NO_EXTREMES: ([f64; FEATURES], [f64; FEATURES]) = ([f64::INFINITY; FEATURES], [f64::NEG_INFINITY; FEATURES]);

/// Widens `(lo, hi)` to take in the values from `low` to `high`.
fn widen((lo, hi): &mut ([f64; FEATURES], [f64; FEATURES]), low: &[f64; FEATURES], high: &[f64; FEATURES]) {
    for j in 0..FEATURES {
        lo[j] = lo[j].min(low[j]);
        hi[j] = hi[j].max(high[j]);
    }
}

/// The attractor's size from the features' extremes: the largest feature range.
fn size_of((lo, hi): &([f64; FEATURES], [f64; FEATURES])) -> f64 {
    let mut size = 0.0f64;
    let mut magnitude = 0.0f64;
    for j in 0..FEATURES {
        size = size.max(hi[j] - lo[j]);
        magnitude = magnitude.max(lo[j].abs()).max(hi[j].abs());
    }
    size.max(1e-6 * magnitude).max(1e-12)
}

impl History {
    fn push(&mut self, data: PeriodData) {
        self.periods.push(data);
    }

    fn len(&self) -> usize {
        self.periods.len()
    }

    /// The attractor's size over the last `len` periods: the largest feature range.
    fn scale(&self, len: usize) -> f64 {
        let mut acc = NO_EXTREMES;
        for d in &self.periods[self.periods.len() - len..] {
            widen(&mut acc, &d.lo, &d.hi);
        }
        size_of(&acc)
    }

    /// max_j |p_k − p_{k−n}| / scale.
    fn residual(&self, k: usize, n: usize, scale: f64) -> f64 {
        let (a, b) = (&self.periods[k].section, &self.periods[k - n].section);
        (0..FEATURES).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max) / scale
    }

    /// The smallest period n at which the last periods have settled (module docs).
    fn settled(&mut self, max_period: u32, settle_tol: f64, noise: f64) -> Option<u32> {
        let len = self.len();
        // The largest window's scale bounds every smaller one's from above, so a last
        // residual beyond the tolerance on it rules a candidate out cheaply.
        let window = |n: usize| 2 * n * 4usize.div_ceil(n) + n;
        let widest = len.min((1..=max_period as usize).map(window).max().unwrap_or(0));
        if widest < 2 {
            return None;
        }
        self.extremes.clear();
        let mut acc = NO_EXTREMES;
        for d in self.periods[len - widest..].iter().rev() {
            widen(&mut acc, &d.lo, &d.hi);
            self.extremes.push(acc);
        }
        let coarse = size_of(&self.extremes[widest - 1]);
        (1..=max_period as usize).find_map(|n| {
            let block = n * 4usize.div_ceil(n);
            if len < window(n) || self.residual(len - 1, n, coarse) > settle_tol.max(noise) {
                return None;
            }
            let scale = size_of(&self.extremes[window(n) - 1]);
            let max_over = |from: usize| {
                (from..from + block)
                    .map(|k| self.residual(k, n, scale))
                    .fold(0.0, f64::max)
            };
            let recent = max_over(len - block);
            let before = max_over(len - 2 * block);
            if recent <= noise {
                return Some(n as u32);
            }
            let rho = if before > 0.0 { recent / before } else { 0.0 };
            let ok = recent <= settle_tol && rho < 1.0 && recent * rho / (1.0 - rho) <= settle_tol;
            ok.then_some(n as u32)
        })
    }
}

/// Periods per window of the convergence trend: a short window for fast decays, a long one
/// for slow spirals (a complex multiplier near the unit circle makes the residual oscillate
/// over tens of periods).
const TREND_WINDOWS: [usize; 2] = [32, 96];

impl History {
    /// Whether the transient is visibly converging to a period-n orbit: for a window length
    /// W of [`TREND_WINDOWS`], the largest residual |p_k − p_{k−n}| in each of the last three
    /// windows falls by at least 10 % from one window to the next (a decay, not the scatter
    /// of chaos).
    fn converging_at(&self, n: usize) -> bool {
        let len = self.len();
        TREND_WINDOWS.iter().any(|&w| {
            if len < 3 * w + n {
                return false;
            }
            let scale = self.scale(3 * w + n);
            let maxima: Vec<f64> = (0..3)
                .map(|i| {
                    let from = len - (3 - i) * w;
                    (from..from + w).map(|k| self.residual(k, n, scale)).fold(0.0, f64::max)
                })
                .collect();
            maxima[1] <= 0.9 * maxima[0] && maxima[2] <= 0.9 * maxima[1]
        })
    }

    /// How close the last 32 periods come to recurring: the smallest, over the candidate
    /// periods, of the largest residual.
    fn nearest_recurrence(&self, max_period: u32) -> f64 {
        let w = TREND_WINDOWS[0];
        let len = self.len();
        (1..=max_period as usize)
            .filter(|n| len >= w + n)
            .map(|n| {
                let scale = self.scale(w + n);
                (len - w..len).map(|k| self.residual(k, n, scale)).fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The smallest candidate period towards which the transient is visibly converging.
    fn converging(&self, max_period: u32) -> Option<u32> {
        (1..=max_period).find(|&n| self.converging_at(n as usize))
    }

    /// Whether a period-n recurrence found at the end of a run, not confirmed by the settling
    /// test, can be trusted: not while the residual at a proper divisor d of n is still
    /// shrinking. A slow spiral towards a period-d orbit recurs at a multiple of d within the
    /// tolerance before it recurs at d itself (the "period 8 that became period 2").
    fn recurrence_trusted(&self, n: u32) -> bool {
        (1..n)
            .filter(|d| n.is_multiple_of(*d))
            .all(|d| !self.converging_at(d as usize))
    }
}

/// The record: section points, features, ranges, impacts and the twin's growth rates.
struct Record {
    start_period: u32,
    data: Vec<PeriodData>,
    growth: Vec<f64>,
}

impl Record {
    /// The section points fill a closed curve ([`analysis::fills_closed_curve`]): with λ
    /// consistent with 0, the evidence for a torus. Without it such a record is undetermined
    /// (a period beyond the largest tested, a cascade's accumulation, the edge of chaos).
    fn fills_closed_curve(&self) -> bool {
        let points: Vec<[f64; FEATURES]> = self.data.iter().map(|d| d.section).collect();
        analysis::fills_closed_curve(&points)
    }

    fn new(start_period: u32) -> Self {
        Self {
            start_period,
            data: Vec::new(),
            growth: Vec::new(),
        }
    }

    fn len(&self) -> usize {
        self.data.len()
    }

    fn ranges(&self) -> [f64; FEATURES] {
        std::array::from_fn(|j| {
            let lo = self.data.iter().map(|d| d.lo[j]).fold(f64::INFINITY, f64::min);
            let hi = self.data.iter().map(|d| d.hi[j]).fold(f64::NEG_INFINITY, f64::max);
            hi - lo
        })
    }

    fn period(&self, opts: &PointOptions) -> u32 {
        let feats: Vec<[f64; FEATURES]> = self.data.iter().map(|d| d.section).collect();
        analysis::detect_period(&feats, opts.max_period, opts.period_tolerance, Some(&self.ranges()))
    }

    /// λ per unit τ with twice the standard error of the block means, from the growth rates
    /// (ln of the separation ratio per period of length `period`).
    fn lyapunov(&self, block: usize, period: f64) -> Option<LyapunovEstimate> {
        if self.growth.is_empty() {
            return None;
        }
        let blocks: Vec<f64> = self
            .growth
            .chunks_exact(block)
            .skip(1)
            .map(|b| b.iter().sum::<f64>() / (block as f64 * period))
            .collect();
        if blocks.len() < 3 {
            let mean = self.growth.iter().sum::<f64>() / (self.growth.len() as f64 * period);
            return Some(LyapunovEstimate {
                mean,
                half_width: f64::INFINITY,
            });
        }
        let nb = blocks.len() as f64;
        let mean = blocks.iter().sum::<f64>() / nb;
        let var = blocks.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / (nb - 1.0);
        Some(LyapunovEstimate {
            mean,
            half_width: 2.0 * (var / nb).sqrt(),
        })
    }
}

/// What is being waited for.
#[derive(Clone, Copy, PartialEq)]
enum Phase {
    Transient,
    /// Settled with this period; the record confirms it.
    Confirm(u32),
    /// Not settled: the record looks for a late settling or chaos.
    Probe,
}

/// Integrates one forcing period ending at `t_end`, sampling the features densely.
fn advance_period(
    sim: &mut Simulation,
    model: &WormGearModel,
    t_end: f64,
    period: f64,
    samples: usize,
) -> Result<PeriodData> {
    let t0 = t_end - period;
    // The last sample is the period's end exactly (the section point).
    let times: Vec<f64> = (1..=samples)
        .map(|j| {
            if j == samples {
                t_end
            } else {
                t0 + j as f64 / samples as f64 * period
            }
        })
        .collect();
    let mut range = NO_EXTREMES;
    sim.sample_with(&times, t_end, |tau, y| {
        let f = features(model, tau, y);
        widen(&mut range, &f, &f);
    })?;
    let (lo, hi) = range;
    Ok(PeriodData {
        section: features(model, t_end, sim.state()),
        lo,
        hi,
    })
}

/// Runs one ω until its classification is settled (see the module docs). `start`
/// continues from a previous state (continuation); `None` starts from the static
/// equilibrium.
pub fn run_point(params: &Params, omega: f64, start: Option<&State>, opts: &PointOptions) -> Result<PointResult> {
    let mut s = Settler::new(params, omega, start, opts)?;
    let motion = s.run()?;
    Ok(s.result(omega, motion))
}

/// What one forcing period decided.
enum Verdict {
    /// Go on with the next period.
    Next,
    /// The classification is known.
    Done(Motion),
}

/// One point on its way to a classification: the trajectory, the section's history, the
/// record and the twin, and the phase it is in. [`Settler::run`] advances one forcing
/// period at a time and asks the phase's method what that period decided.
struct Settler<'a> {
    opts: &'a PointOptions,
    params: Params,
    sim_opts: SimOptions,
    sim: Simulation,
    model: WormGearModel,
    period: f64,
    /// The twin's starting direction (all components, the neutral rotation projected out).
    dir: State,
    /// The settling test's tolerance and noise floor.
    settle_tol: f64,
    noise: f64,
    fixed: bool,
    /// Periods of transient and record the point may take in all.
    budget: u32,
    history: History,
    record: Option<Record>,
    twin: Option<Simulation>,
    phase: Phase,
    k: u32,
}

impl<'a> Settler<'a> {
    fn new(params: &Params, omega: f64, start: Option<&State>, opts: &'a PointOptions) -> Result<Self> {
        opts.validate()?;
        if !(omega.is_finite() && omega > 0.0) {
            return Err(Error::InvalidArgument(format!(
                "omega = {omega} must be finite and > 0"
            )));
        }
        let mut p = params.clone();
        p.set_omega(omega)?;
        let mut sim_opts = opts.sim.clone();
        sim_opts.max_steps = opts.max_steps_per_period;
        let mut sim = match start {
            Some(y) => Simulation::with_state(&p, &sim_opts, 0.0, *y)?,
            None => Simulation::new(&p, &sim_opts)?,
        };
        sim.limit_total_steps(Some(opts.max_steps_per_point));
        let model = sim.model().clone();
        let period = sim.forcing_period();
        // An explicit solver needs some ten steps per natural period (2π in τ) at the least:
        // a forcing period that spans more natural periods than the budget allows is
        // refused at once, not after the whole point budget has been spent.
        let fewest_steps = 10.0 * period / std::f64::consts::TAU;
        if fewest_steps > opts.max_steps_per_period as f64 {
            return Err(Error::InvalidArgument(format!(
                "omega = {omega}: a forcing period spans {:.3e} natural periods and needs at least {fewest_steps:.3e} steps, beyond max_steps_per_period = {}",
                period / std::f64::consts::TAU,
                opts.max_steps_per_period
            )));
        }
        let dir = twin_direction(|d: &mut State| model.remove_neutral_rotation(d))?;
        let mut s = Self {
            opts,
            params: p,
            sim_opts,
            sim,
            model,
            period,
            dir,
            settle_tol: opts.period_tolerance / 10.0,
            noise: (10.0 * opts.sim.rtol).max(1e-6),
            fixed: opts.settling == Settling::Fixed,
            budget: opts.transient_converging_max + opts.record_max,
            history: History::default(),
            record: None,
            twin: None,
            phase: Phase::Transient,
            k: 0,
        };
        if opts.transient_max == 0 {
            s.start_record(opts.lyapunov != LyapunovMode::Never)?;
            s.phase = Phase::Probe;
        }
        Ok(s)
    }

    /// A twin d0 away from the trajectory, along the projected diagonal.
    fn new_twin(&self) -> Result<Simulation> {
        let d0 = self.opts.lyapunov_d0;
        let mut twin = Simulation::with_state(
            &self.params,
            &self.sim_opts,
            self.sim.tau(),
            self.sim.state() + self.dir * d0,
        )?;
        twin.limit_total_steps(Some(self.opts.max_steps_per_point));
        Ok(twin)
    }

    /// Starts the record here (and the impact count with it), with or without the twin.
    fn start_record(&mut self, with_twin: bool) -> Result<()> {
        self.sim.reset_impacts();
        self.twin = if with_twin { Some(self.new_twin()?) } else { None };
        self.record = Some(Record::new(self.k));
        Ok(())
    }

    fn run(&mut self) -> Result<Motion> {
        loop {
            let rec_len = self.advance()?;
            let verdict = match self.phase {
                Phase::Transient => self.transient()?,
                Phase::Confirm(n) if !self.fixed => self.confirm(n, rec_len)?,
                _ => Verdict::Next,
            };
            if let Verdict::Done(m) = verdict {
                return Ok(m);
            }
            if self.fixed {
                if let Some(m) = self.fixed_end(rec_len) {
                    return Ok(m);
                }
                continue;
            }
            if self.phase == Phase::Probe
                && rec_len >= self.opts.record_min as usize
                && rec_len.is_multiple_of(self.opts.lyapunov_block as usize)
                && let Verdict::Done(m) = self.probe(rec_len)?
            {
                return Ok(m);
            }
            if self.k >= self.budget + self.opts.record_max {
                return Ok(Motion::Undetermined);
            }
        }
    }

    /// Integrates the next forcing period, into the history and the record (with the twin
    /// renormalised at its end); returns the record's length before any phase change.
    fn advance(&mut self) -> Result<usize> {
        self.k += 1;
        let t_end = f64::from(self.k) * self.period;
        let samples = self.opts.samples_per_period as usize;
        let data = advance_period(&mut self.sim, &self.model, t_end, self.period, samples)?;
        self.history.push(data);
        if let Some(rec) = self.record.as_mut() {
            rec.data.push(data);
            if let Some(tw) = self.twin.as_mut() {
                tw.advance_to(t_end)?;
                let project = |d: &mut State| self.model.remove_neutral_rotation(d);
                let (ln, next) = renormalise(self.sim.state(), tw.state(), self.opts.lyapunov_d0, &self.dir, project);
                rec.growth.push(ln);
                tw.nudge_state(t_end, next)?;
            }
        }
        Ok(self.record.as_ref().map_or(0, Record::len))
    }

    /// The transient ends when the section has settled, or at its bounds (later for a
    /// visibly converging one, at once for one far from any recurrence): the record starts.
    fn transient(&mut self) -> Result<Verdict> {
        let (o, k, fixed) = (self.opts, self.k, self.fixed);
        let settled = if fixed || k < o.transient_min {
            None
        } else {
            self.history.settled(o.max_period, self.settle_tol, self.noise)
        };
        // Checked every 32 periods.
        let at_check = k.is_multiple_of(TREND_WINDOWS[0] as u32);
        let extended_max = o.transient_converging_max;
        // A transient that is visibly converging may run on, up to `transient_converging_max`.
        let converging = settled.is_none()
            && !fixed
            && k >= o.transient_max
            && k < extended_max
            && at_check
            && self.history.converging(o.max_period).is_some();
        let chaotic_looking = !fixed
            && settled.is_none()
            && k >= o.chaotic_transient.max(o.transient_min)
            && k < o.transient_max
            && at_check
            && self.history.nearest_recurrence(o.max_period) > 10.0 * o.period_tolerance
            && self.history.converging(o.max_period).is_none();
        let give_up =
            chaotic_looking || k >= o.transient_max && !converging && (fixed || at_check || k >= extended_max);
        if settled.is_some() || give_up {
            let with_twin = match o.lyapunov {
                LyapunovMode::Always => true,
                LyapunovMode::Never => false,
                LyapunovMode::Auto => settled.is_none() || fixed,
            };
            self.start_record(with_twin)?;
            self.phase = settled.map_or(Phase::Probe, Phase::Confirm);
        }
        Ok(Verdict::Next)
    }

    /// Settled with period n: the record confirms it over max(record_min, 4n) periods, or
    /// goes on as unsettled (with the twin).
    fn confirm(&mut self, n: u32, rec_len: usize) -> Result<Verdict> {
        let o = self.opts;
        // With the twin asked for everywhere, long enough for λ's blocks too.
        let for_lyapunov = if self.twin.is_some() { 4 * o.lyapunov_block } else { 0 };
        let needed = o.record_min.max(4 * n).max(for_lyapunov) as usize;
        if rec_len < needed {
            return Ok(Verdict::Next);
        }
        let found = self.record.as_ref().expect("recording").period(o);
        if found > 0 {
            return Ok(Verdict::Done(Motion::Periodic(found)));
        }
        // The record does not recur: keep it and look further, with the twin.
        self.phase = Phase::Probe;
        if self.twin.is_none() && o.lyapunov != LyapunovMode::Never {
            self.twin = Some(self.new_twin()?);
            self.record.as_mut().expect("recording").growth.clear();
        }
        Ok(Verdict::Next)
    }

    /// A fixed run ends at `record_max` recorded periods, classified by period and λ.
    fn fixed_end(&self, rec_len: usize) -> Option<Motion> {
        if rec_len < self.opts.record_max as usize {
            return None;
        }
        let rec = self.record.as_ref().expect("recording");
        let n = rec.period(self.opts);
        let lyap = rec.lyapunov(self.opts.lyapunov_block as usize, self.period);
        Some(if n > 0 {
            Motion::Periodic(n)
        } else {
            match lyap {
                Some(l) if l.mean > CHAOS_THRESHOLD => Motion::Chaotic,
                Some(_) if rec.fills_closed_curve() => Motion::QuasiPeriodic,
                _ => Motion::Undetermined,
            }
        })
    }

    /// An unsettled record, after each block: a late settling restarts it (what came before
    /// was transient, if the budget still allows the confirmation); λ's bound may establish
    /// chaos; at the bounds the record's recurrence or λ decide, else it is undetermined.
    fn probe(&mut self, rec_len: usize) -> Result<Verdict> {
        let o = self.opts;
        if let Some(n) = self.history.settled(o.max_period, self.settle_tol, self.noise)
            && self.k + o.record_min.max(4 * n) <= self.budget
        {
            self.start_record(o.lyapunov == LyapunovMode::Always)?;
            self.phase = Phase::Confirm(n);
            return Ok(Verdict::Next);
        }
        let rec = self.record.as_ref().expect("recording");
        let lyap = rec.lyapunov(o.lyapunov_block as usize, self.period);
        if let Some(l) = lyap
            && l.mean - l.half_width > CHAOS_THRESHOLD
        {
            return Ok(Verdict::Done(Motion::Chaotic));
        }
        if rec_len < o.record_max as usize && self.k < self.budget {
            return Ok(Verdict::Next);
        }
        let n = rec.period(o);
        let converging = self.history.converging(o.max_period).is_some();
        Ok(Verdict::Done(if n > 0 && self.history.recurrence_trusted(n) {
            // Recurrent over the whole record, though not settled by the strict test.
            Motion::Periodic(n)
        } else if n > 0 {
            // A slow transient that happens to recur within the tolerance.
            Motion::Undetermined
        } else {
            match lyap {
                Some(l) if l.mean + l.half_width < CHAOS_THRESHOLD && !converging && rec.fills_closed_curve() => {
                    Motion::QuasiPeriodic
                }
                _ => Motion::Undetermined,
            }
        }))
    }

    /// The point's result once `motion` is known.
    fn result(self, omega: f64, motion: Motion) -> PointResult {
        let rec = self.record.expect("a classification ends a record");
        let n = rec.len() as f64;
        let imp = self.sim.impacts();
        let xn_min = rec.data.iter().map(|d| d.lo[0]).fold(f64::INFINITY, f64::min);
        let xn_max = rec.data.iter().map(|d| d.hi[0]).fold(f64::NEG_INFINITY, f64::max);
        PointResult {
            omega,
            status: if motion == Motion::Undetermined {
                Status::Unsettled
            } else {
                Status::Ok
            },
            motion,
            section: rec.data.iter().map(|d| [d.section[0], d.section[1]]).collect(),
            period: match motion {
                Motion::Periodic(n) => n,
                _ => 0,
            },
            lyapunov: rec.lyapunov(self.opts.lyapunov_block as usize, self.period),
            impacts_per_period: imp.drive_side as f64 / n + imp.back_side as f64 / n,
            impacts_by_side: Some([imp.drive_side as f64 / n, imp.back_side as f64 / n]),
            xn_min,
            xn_max,
            transient_periods: rec.start_period,
            record_periods: rec.len() as u32,
            end_state: *self.sim.state(),
            end_tau: self.sim.tau(),
        }
    }
}
