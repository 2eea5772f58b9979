//! Adaptive Dormand–Prince 5(4) with dense output and event location.

use super::{OdeSystem, Vector, dp5_step};
use crate::error::Error;

/// Solver settings. Tolerances are per component.
#[derive(Clone, Debug, PartialEq)]
pub struct Dopri5Options<const N: usize> {
    pub rtol: Vector<N>,
    pub atol: Vector<N>,
    /// Smallest step the controller may propose before the run is declared divergent.
    /// A value of 0 means "a few ulps of t".
    pub h_min: f64,
    /// Largest step (for the gear pair: a fraction of the forcing period).
    pub h_max: f64,
    /// First step; `None` lets the solver choose (Hairer's starting-step heuristic).
    pub h_init: Option<f64>,
    /// Any state component beyond this magnitude is reported as divergence. The state is
    /// dimensionless here, so the default 1e10 is far beyond any physical response.
    pub divergence_bound: f64,
    /// Event times are located to `event_time_tol * max(1, |t|)`.
    pub event_time_tol: f64,
}

impl<const N: usize> Dopri5Options<N> {
    /// The same `rtol` and `atol` for every component.
    pub fn uniform(rtol: f64, atol: f64) -> Self {
        Self {
            rtol: Vector::<N>::repeat(rtol),
            atol: Vector::<N>::repeat(atol),
            h_min: 0.0,
            h_max: f64::INFINITY,
            h_init: None,
            divergence_bound: 1e10,
            event_time_tol: 1e-14,
        }
    }

    pub fn validate(&self) -> Result<(), Error> {
        let bad = |field: &'static str, reason: &str| {
            Err(Error::InvalidOption {
                field,
                reason: reason.to_string(),
            })
        };
        if self.rtol.iter().any(|r| !r.is_finite() || *r <= 0.0 || *r >= 1.0) {
            return bad("rtol", "every relative tolerance must be in (0, 1)");
        }
        if self.atol.iter().any(|a| !a.is_finite() || *a <= 0.0) {
            return bad("atol", "every absolute tolerance must be finite and > 0");
        }
        if !(self.h_min.is_finite() && self.h_min >= 0.0) {
            return bad("h_min", "must be finite and >= 0");
        }
        if self.h_max.is_nan() || self.h_max <= self.h_min {
            return bad("h_max", "must be > h_min");
        }
        if let Some(h) = self.h_init
            && !(h.is_finite() && h > 0.0)
        {
            return bad("h_init", "must be finite and > 0");
        }
        if self.divergence_bound.is_nan() || self.divergence_bound <= 0.0 {
            return bad("divergence_bound", "must be > 0");
        }
        if !(self.event_time_tol.is_finite() && self.event_time_tol > 0.0) {
            return bad("event_time_tol", "must be finite and > 0");
        }
        Ok(())
    }
}

/// Direction of a switching function's sign change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// `g` went from negative to positive.
    Rising,
    /// `g` went from positive to negative.
    Falling,
}

impl Direction {
    fn sign(self) -> f64 {
        match self {
            Direction::Rising => 1.0,
            Direction::Falling => -1.0,
        }
    }
}

/// A located root of switching function `index`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventHit {
    pub t: f64,
    pub index: usize,
    pub direction: Direction,
}

/// What one call to [`Dopri5::step`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutcome {
    pub t_start: f64,
    pub t_end: f64,
    /// The step was cut short at this event (`t_end == event.t`).
    pub event: Option<EventHit>,
}

/// Work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolverStats {
    pub rhs_evals: u64,
    pub accepted: u64,
    pub rejected: u64,
    pub events: u64,
}

/// The continuous extension of the last accepted step: Shampine's 4th-order interpolant
/// (local error O(h^5)), C¹ across steps because it matches `y` and `f` at both ends.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseStep<const N: usize> {
    pub t0: f64,
    pub h: f64,
    coeff: [Vector<N>; 5],
}

impl<const N: usize> DenseStep<N> {
    fn new(t0: f64, h: f64, y0: &Vector<N>, k1: &Vector<N>, y1: &Vector<N>, k7: &Vector<N>, d5: Vector<N>) -> Self {
        let diff = y1 - y0;
        let bspl = k1 * h - diff;
        let c3 = diff - k7 * h - bspl;
        Self {
            t0,
            h,
            coeff: [*y0, diff, bspl, c3, d5],
        }
    }

    /// A zero-length step at `(t, y)`.
    fn point(t: f64, y: &Vector<N>) -> Self {
        let z = Vector::<N>::zeros();
        Self {
            t0: t,
            h: 0.0,
            coeff: [*y, z, z, z, z],
        }
    }

    pub fn t_end(&self) -> f64 {
        self.t0 + self.h
    }

    /// The interpolated state at `t` (meant for `t` inside the step; it extrapolates outside).
    pub fn eval(&self, t: f64) -> Vector<N> {
        if self.h == 0.0 {
            return self.coeff[0];
        }
        self.eval_theta((t - self.t0) / self.h)
    }

    fn eval_theta(&self, th: f64) -> Vector<N> {
        let th1 = 1.0 - th;
        let [c0, c1, c2, c3, c4] = &self.coeff;
        c0 + (c1 + (c2 + (c3 + c4 * th1) * th) * th1) * th
    }
}

// PI step-size controller constants (Hairer, Nørsett & Wanner, II.4).
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
const SAFETY: f64 = 0.9;
/// ln(1e-4): facold is bounded below by 1e-4.
const LN_FACOLD_MIN: f64 = -9.210340371976184;
const FAC_MAX_SHRINK: f64 = 5.0; // h may shrink by at most 5x per step
const FAC_MAX_GROW: f64 = 0.1; // and grow by at most 10x
/// Interior points of each step at which switching functions are sampled, so that a
/// crossing and recrossing inside one step (grazing) is still seen.
const EVENT_SAMPLES: [f64; 3] = [1.0 / 3.0, 2.0 / 3.0, 1.0];

/// Everything needed to continue an integration bit for bit: the point, the controller's
/// memory and the side of every switching surface. `f(t, y)` is recomputed on restore.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSnapshot<const N: usize> {
    pub t: f64,
    pub y: Vector<N>,
    pub h: f64,
    pub facold: f64,
    pub last_rejected: bool,
    pub g_sign: Vec<f64>,
}

/// Adaptive Dormand–Prince 5(4) integrator state.
#[derive(Clone, Debug)]
pub struct Dopri5<const N: usize> {
    opts: Dopri5Options<N>,
    t: f64,
    y: Vector<N>,
    /// `f(t, y)`: first stage of the next step (FSAL).
    k1: Vector<N>,
    /// Proposed size of the next step.
    h: f64,
    facold: f64,
    /// ln(facold), so that the controller needs one logarithm per step.
    ln_facold: f64,
    last_rejected: bool,
    dense: DenseStep<N>,
    /// Sign (+1/-1) of every switching function on the side the trajectory is on.
    /// After a located crossing it holds the new side even if the state is a rounding
    /// error short of the surface, which prevents re-detecting the same crossing.
    g_sign: Vec<f64>,
    /// Switching-function values at the current point.
    g_now: Vec<f64>,
    g_buf: Vec<f64>,
    root_buf: Vec<f64>,
    stats: SolverStats,
}

impl<const N: usize> Dopri5<N> {
    pub fn new<S: OdeSystem<N> + ?Sized>(
        sys: &S,
        t0: f64,
        y0: Vector<N>,
        opts: Dopri5Options<N>,
    ) -> Result<Self, Error> {
        opts.validate()?;
        if !t0.is_finite() {
            return Err(Error::InvalidArgument(format!("initial time {t0} is not finite")));
        }
        if y0.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidArgument("initial state is not finite".into()));
        }
        let n_ev = sys.event_count();
        if n_ev > 64 {
            return Err(Error::InvalidArgument(format!(
                "{n_ev} switching functions; at most 64 are supported"
            )));
        }
        let mut s = Self {
            opts,
            t: t0,
            y: y0,
            k1: Vector::<N>::zeros(),
            h: 0.0,
            facold: 1e-4,
            ln_facold: LN_FACOLD_MIN,
            last_rejected: false,
            dense: DenseStep::point(t0, &y0),
            g_sign: vec![1.0; n_ev],
            g_now: vec![0.0; n_ev],
            g_buf: vec![0.0; n_ev],
            root_buf: vec![0.0; n_ev],
            stats: SolverStats::default(),
        };
        s.restart(sys);
        Ok(s)
    }

    /// Re-initialises after the right-hand side changed discontinuously at the current
    /// point (new inputs): recomputes `f`, the switching-function signs and the first step.
    pub fn restart<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S) {
        self.evaluate_point(sys);
        self.facold = 1e-4;
        self.ln_facold = LN_FACOLD_MIN;
        self.last_rejected = false;
        self.h = match self.opts.h_init {
            Some(h) => h.min(self.opts.h_max),
            None => self.initial_step(sys),
        };
    }

    /// f, the switching functions and their signs at the current point; the interpolant
    /// shrinks to the point.
    fn evaluate_point<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S) {
        sys.rhs(self.t, &self.y, &mut self.k1);
        self.stats.rhs_evals += 1;
        self.refresh_signs(sys, None);
        self.dense = DenseStep::point(self.t, &self.y);
    }

    /// Moves to a nearby point without forgetting the step size and controller state (a
    /// renormalised twin trajectory): recomputes f and the switching-function signs only.
    pub fn jump_to<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S, t: f64, y: Vector<N>) {
        self.t = t;
        self.y = y;
        self.evaluate_point(sys);
    }

    /// Moves the solver to a new point (for example a restored snapshot) and restarts.
    pub fn reset<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S, t: f64, y: Vector<N>) {
        self.t = t;
        self.y = y;
        self.restart(sys);
    }

    pub fn snapshot(&self) -> SolverSnapshot<N> {
        SolverSnapshot {
            t: self.t,
            y: self.y,
            h: self.h,
            facold: self.facold,
            last_rejected: self.last_rejected,
            g_sign: self.g_sign.clone(),
        }
    }

    /// Continues from a snapshot exactly as the solver that took it would have.
    pub fn restore<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S, snap: &SolverSnapshot<N>) -> Result<(), Error> {
        let finite = snap.t.is_finite() && snap.y.iter().all(|v| v.is_finite());
        let controller_ok = snap.h.is_finite() && snap.h > 0.0 && snap.facold.is_finite() && snap.facold > 0.0;
        let signs_ok = snap.g_sign.len() == self.g_sign.len() && snap.g_sign.iter().all(|s| *s == 1.0 || *s == -1.0);
        if !(finite && controller_ok && signs_ok) {
            return Err(Error::InvalidArgument("inconsistent solver snapshot".into()));
        }
        self.t = snap.t;
        self.y = snap.y;
        self.evaluate_point(sys);
        // The side of each surface is the snapshot's (it may differ from the signs of g by
        // rounding right after a located crossing).
        self.g_sign.copy_from_slice(&snap.g_sign);
        self.h = snap.h;
        self.facold = snap.facold;
        self.ln_facold = if snap.facold > 1e-4 {
            snap.facold.ln()
        } else {
            LN_FACOLD_MIN
        };
        self.last_rejected = snap.last_rejected;
        Ok(())
    }

    pub fn t(&self) -> f64 {
        self.t
    }
    pub fn y(&self) -> &Vector<N> {
        &self.y
    }
    /// `f(t, y)` at the current point.
    pub fn dy(&self) -> &Vector<N> {
        &self.k1
    }
    pub fn dense(&self) -> &DenseStep<N> {
        &self.dense
    }
    pub fn stats(&self) -> SolverStats {
        self.stats
    }
    pub fn options(&self) -> &Dopri5Options<N> {
        &self.opts
    }
    /// Proposed size of the next step.
    pub fn next_step_size(&self) -> f64 {
        self.h
    }
    /// Changes the maximum step (the forcing period may change between steps).
    pub fn set_h_max(&mut self, h_max: f64) -> Result<(), Error> {
        let mut o = self.opts.clone();
        o.h_max = h_max;
        o.validate()?;
        self.opts = o;
        self.h = self.h.min(h_max);
        Ok(())
    }

    fn error_norm(&self, err: &Vector<N>, y0: &Vector<N>, y1: &Vector<N>) -> f64 {
        let mut acc = 0.0;
        for i in 0..N {
            let sc = self.opts.atol[i] + self.opts.rtol[i] * y0[i].abs().max(y1[i].abs());
            let e = err[i] / sc;
            acc += e * e;
        }
        (acc / N as f64).sqrt()
    }

    /// Hairer's starting-step heuristic (two extra evaluations).
    fn initial_step<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S) -> f64 {
        let scale = |i: usize, y: &Vector<N>| self.opts.atol[i] + self.opts.rtol[i] * y[i].abs();
        let norm = |v: &Vector<N>, y: &Vector<N>| {
            ((0..N).map(|i| (v[i] / scale(i, y)).powi(2)).sum::<f64>() / N as f64).sqrt()
        };
        let d0 = norm(&self.y, &self.y);
        let d1 = norm(&self.k1, &self.y);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(self.opts.h_max);
        let y1 = self.y + self.k1 * h0;
        let mut f1 = Vector::<N>::zeros();
        sys.rhs(self.t + h0, &y1, &mut f1);
        self.stats.rhs_evals += 1;
        let d2 = norm(&(f1 - self.k1), &self.y) / h0;
        let dmax = d1.max(d2);
        let h1 = if dmax <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dmax).powf(0.2)
        };
        (100.0 * h0).min(h1).min(self.opts.h_max)
    }

    /// Sets `g_sign` from the switching functions at the current point; `fired` keeps the
    /// post-crossing side of a surface that was just located.
    fn refresh_signs<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S, fired: Option<EventHit>) {
        if self.g_sign.is_empty() {
            return;
        }
        sys.event_functions(self.t, &self.y, &mut self.g_now);
        for (s, g) in self.g_sign.iter_mut().zip(&self.g_now) {
            if *g != 0.0 {
                *s = g.signum();
            }
        }
        if let Some(ev) = fired {
            self.g_sign[ev.index] = ev.direction.sign();
        }
    }

    /// Takes the switching-function values `locate_event` left in `g_buf` (at the step end)
    /// as the current ones.
    fn adopt_end_values(&mut self) {
        std::mem::swap(&mut self.g_now, &mut self.g_buf);
        for (s, g) in self.g_sign.iter_mut().zip(&self.g_now) {
            if *g != 0.0 {
                *s = g.signum();
            }
        }
    }

    /// Takes one accepted step towards `t_limit` (never past it). The step ends early at the
    /// first located event. Returns an error on divergence.
    pub fn step<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S, t_limit: f64) -> Result<StepOutcome, Error> {
        if t_limit.is_nan() || t_limit < self.t {
            return Err(Error::InvalidArgument(format!(
                "target time {t_limit} is before the current time {}",
                self.t
            )));
        }
        let t0 = self.t;
        let ulp_floor = 16.0 * f64::EPSILON * t0.abs().max(1.0);
        if t_limit - t0 <= ulp_floor {
            // Closer than rounding can resolve: snap onto the target.
            self.t = t_limit;
            self.dense = DenseStep::point(t_limit, &self.y);
            return Ok(StepOutcome {
                t_start: t0,
                t_end: t_limit,
                event: None,
            });
        }
        let h_floor = self.opts.h_min.max(ulp_floor);
        loop {
            let remaining = t_limit - t0;
            let mut h = self.h.min(self.opts.h_max);
            // Stretch by up to 1 % rather than leave a sliver before the target.
            let last = h * 1.01 >= remaining;
            if last {
                h = remaining;
            }
            if h < h_floor && !last {
                return Err(Error::StepSizeUnderflow {
                    t: t0,
                    h,
                    h_min: h_floor,
                });
            }
            let s = dp5_step(sys, t0, &self.y, &self.k1, h);
            self.stats.rhs_evals += 6;
            let err = self.error_norm(&s.err, &self.y, &s.y1);
            if err.is_nan() || err > 1.0 {
                // Rejected (err > 1 or NaN from an overflowing trial).
                self.stats.rejected += 1;
                self.last_rejected = true;
                let shrink = if err.is_finite() {
                    FAC_MAX_SHRINK.min(err.powf(EXPO1) / SAFETY)
                } else {
                    FAC_MAX_SHRINK
                };
                self.h = h / shrink;
                if self.h < h_floor {
                    return Err(Error::StepSizeUnderflow {
                        t: t0,
                        h: self.h,
                        h_min: h_floor,
                    });
                }
                continue;
            }
            // Accepted: PI controller proposal for the next step.
            // err^EXPO1 / facold^BETA with one logarithm: ln(facold) is kept from the last step.
            let ln_err = err.max(1e-300).ln();
            let fac = ((EXPO1 * ln_err - BETA * self.ln_facold).exp() / SAFETY).clamp(FAC_MAX_GROW, FAC_MAX_SHRINK);
            let mut h_new = h / fac;
            if self.last_rejected {
                h_new = h_new.min(h);
            }
            // Computed exactly as `restore` does, so that a restored run continues bit for bit.
            (self.facold, self.ln_facold) = if err > 1e-4 {
                (err, ln_err)
            } else {
                (1e-4, LN_FACOLD_MIN)
            };
            self.last_rejected = false;
            self.stats.accepted += 1;
            let t1 = if last { t_limit } else { t0 + h };
            let dense = DenseStep::new(t0, t1 - t0, &self.y, &self.k1, &s.y1, &s.k7, s.dense5);
            let event = self.locate_event(sys, &dense, &s.y1);
            let outcome = match event {
                None => {
                    self.check_divergence(t1, &s.y1)?;
                    self.t = t1;
                    self.y = s.y1;
                    self.k1 = s.k7;
                    self.dense = dense;
                    self.adopt_end_values();
                    StepOutcome {
                        t_start: t0,
                        t_end: t1,
                        event: None,
                    }
                }
                Some(ev) => {
                    self.stats.events += 1;
                    let he = ev.t - t0;
                    if he > 0.0 {
                        // Retake the step so that no stage samples the far side of the kink.
                        let r = dp5_step(sys, t0, &self.y, &self.k1, he);
                        self.stats.rhs_evals += 6;
                        self.check_divergence(ev.t, &r.y1)?;
                        self.dense = DenseStep::new(t0, he, &self.y, &self.k1, &r.y1, &r.k7, r.dense5);
                        self.t = ev.t;
                        self.y = r.y1;
                        self.k1 = r.k7;
                    }
                    self.refresh_signs(sys, Some(ev));
                    StepOutcome {
                        t_start: t0,
                        t_end: self.t,
                        event: Some(ev),
                    }
                }
            };
            self.h = h_new;
            return Ok(outcome);
        }
    }

    /// Refuses a candidate step end that left every physical bound; the solver then keeps
    /// the last good point.
    fn check_divergence(&self, t: f64, y: &Vector<N>) -> Result<(), Error> {
        // One comparison per component on the hot path (NaN fails it too); the reason is
        // worked out only on failure.
        let bound = self.opts.divergence_bound;
        if y.iter().all(|v| v.abs() <= bound) {
            return Ok(());
        }
        let worst = y
            .iter()
            .fold(0.0_f64, |m, v| if v.is_nan() { f64::NAN } else { m.max(v.abs()) });
        let reason = if worst.is_finite() {
            format!("a state component reached {worst:.3e}, beyond the divergence bound {bound:.1e}")
        } else {
            "the state is no longer finite".to_string()
        };
        Err(Error::Diverged { t, reason })
    }

    /// Finds the earliest sign change of any switching function inside `dense`.
    /// Without an event, `g_buf` holds the switching functions at the step end `(t1, y1)`
    /// afterwards (the last sample is taken on `y1` itself, not on the interpolant).
    fn locate_event<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        dense: &DenseStep<N>,
        y1: &Vector<N>,
    ) -> Option<EventHit> {
        let n = self.g_sign.len();
        if n == 0 {
            return None;
        }
        let tol = self.opts.event_time_tol * dense.t0.abs().max(1.0);
        let mut best: Option<EventHit> = None;
        // g at the left end of the current sample interval, per surface.
        self.root_buf.copy_from_slice(&self.g_now);
        let mut th_left = 0.0;
        for &th in &EVENT_SAMPLES {
            let (t, y) = if th == 1.0 {
                (dense.t_end(), *y1)
            } else {
                (dense.t0 + th * dense.h, dense.eval_theta(th))
            };
            sys.event_functions(t, &y, &mut self.g_buf);
            for k in 0..n {
                let g = self.g_buf[k];
                let expected = self.g_sign[k];
                if g * expected < 0.0 {
                    // Left end keeps the side we were on (a signed zero at the start).
                    let gl = if self.root_buf[k] * expected > 0.0 {
                        self.root_buf[k]
                    } else {
                        expected * f64::MIN_POSITIVE
                    };
                    let scratch = &mut self.g_now;
                    let th_root = illinois(
                        |x| {
                            let yy = dense.eval_theta(x);
                            sys.event_functions(dense.t0 + x * dense.h, &yy, scratch);
                            scratch[k]
                        },
                        th_left,
                        gl,
                        th,
                        g,
                        tol / dense.h,
                    );
                    let t_root = dense.t0 + th_root * dense.h;
                    let direction = if expected < 0.0 {
                        Direction::Rising
                    } else {
                        Direction::Falling
                    };
                    if best.is_none_or(|b| t_root < b.t) {
                        best = Some(EventHit {
                            t: t_root,
                            index: k,
                            direction,
                        });
                    }
                } else {
                    self.root_buf[k] = g;
                }
            }
            th_left = th;
            if best.is_some() {
                // Roots in later sample intervals cannot be earlier than this one.
                break;
            }
        }
        best
    }
}

/// Illinois (modified regula falsi) on a bracket `[a, b]` with `fa`, `fb` of opposite
/// signs. Returns a point on the `b` side of the root (the post-crossing side) within `tol`.
fn illinois(mut f: impl FnMut(f64) -> f64, mut a: f64, mut fa: f64, mut b: f64, mut fb: f64, tol: f64) -> f64 {
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= tol {
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        if fc == 0.0 {
            // Exactly on the surface: step a hair past it, onto the new side.
            return c + (b - c).signum() * tol.min((b - c).abs());
        }
        if fc.signum() == fb.signum() {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    b
}
