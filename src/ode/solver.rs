//! The adaptive integrator: one accept/reject loop for either Runge–Kutta pair, with the
//! step-size controller ([`super::controller`]), the dense output ([`super::dense`]) and
//! event location ([`super::events`]) each in its own module.

use super::controller::{ControllerState, StepController};
use super::dense::DenseStep;
use super::events::{EventLocator, EventSet, MAX_SURFACES};
use super::{OdeSystem, Vector, dop853, dopri5};
use crate::codec::{Reader, Writer, invalid};
use crate::error::Error;

/// The Runge–Kutta pair.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// Dormand–Prince 5(4), 6 evaluations per step, quartic dense output: the choice for
    /// moderate tolerances.
    #[default]
    Dopri5,
    /// DOP853, order 8 with 5th- and 3rd-order estimates, 12 evaluations per step and 3 more
    /// for its order-7 dense output: fewer evaluations at tight tolerances.
    Dop853,
}

impl Method {
    /// A user's choice of pair by name: `auto` (None: chosen by the tolerance, see
    /// [`crate::simulation::SimOptions::method`]), `dopri5` or `dop853`.
    pub fn choice(name: &str) -> crate::error::Result<Option<Method>> {
        match name {
            "auto" => Ok(None),
            "dopri5" => Ok(Some(Method::Dopri5)),
            "dop853" => Ok(Some(Method::Dop853)),
            _ => Err(Error::InvalidOption {
                field: "method",
                reason: format!("`{name}`: auto, dopri5 or dop853"),
            }),
        }
    }

    /// The name of a choice ([`Method::choice`] reads it back).
    pub fn choice_name(choice: Option<Method>) -> &'static str {
        choice.map_or("auto", Method::name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Dop853 => "dop853",
        }
    }

    /// The order of the propagated solution (used by the starting-step heuristic).
    fn order(self) -> i32 {
        match self {
            Method::Dopri5 => 5,
            Method::Dop853 => 8,
        }
    }

    fn controller(self) -> StepController {
        match self {
            Method::Dopri5 => StepController::new(dopri5::ERROR_ORDER, 0.04),
            Method::Dop853 => StepController::new(dop853::ERROR_ORDER, 0.0),
        }
    }
}

/// Solver settings. Tolerances are per component.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions<const N: usize> {
    pub method: Method,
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

impl<const N: usize> SolverOptions<N> {
    /// The same `rtol` and `atol` for every component, Dormand–Prince 5(4).
    pub fn uniform(rtol: f64, atol: f64) -> Self {
        Self {
            method: Method::Dopri5,
            rtol: Vector::<N>::repeat(rtol),
            atol: Vector::<N>::repeat(atol),
            h_min: 0.0,
            h_max: f64::INFINITY,
            h_init: None,
            divergence_bound: 1e10,
            event_time_tol: 1e-14,
        }
    }

    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    pub fn validate(&self) -> Result<(), Error> {
        let bad = |field: &'static str, reason: &str| {
            Err(Error::InvalidOption {
                field,
                reason: reason.to_string(),
            })
        };
        // Below ~100 ulp no step can meet the tolerance; above 1 it means nothing.
        if self.rtol.iter().any(|r| !r.is_finite() || *r < 1e-14 || *r >= 1.0) {
            return bad("rtol", "every relative tolerance must be in [1e-14, 1)");
        }
        if self.atol.iter().any(|a| !a.is_finite() || *a < 1e-300) {
            return bad("atol", "every absolute tolerance must be finite and >= 1e-300");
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

/// What one call to [`Solver::step`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutcome {
    pub t_start: f64,
    pub t_end: f64,
    /// The surfaces that switched at the end of the step (the step was cut short at a
    /// located crossing, `t_end == events.t`, or a surface masked for chattering changed
    /// side during it).
    pub events: Option<EventSet>,
}

/// Work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolverStats {
    pub rhs_evals: u64,
    pub accepted: u64,
    pub rejected: u64,
    /// Steps that ended at a located crossing.
    pub events: u64,
    /// How often the chattering rule of [`super::events`] was applied.
    pub chatter_resolutions: u64,
}

/// Everything needed to continue an integration bit for bit: the point, the controller's
/// memory and the side of every switching surface. `f(t, y)` is recomputed on restore.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSnapshot<const N: usize> {
    pub t: f64,
    pub y: Vector<N>,
    /// The proposed next step.
    pub h: f64,
    pub controller: ControllerState,
    /// ±1 per switching surface.
    pub signs: Vec<f64>,
}

impl<const N: usize> SolverSnapshot<N> {
    /// t, y, h, the controller's memory, then the number of surfaces and their sides.
    pub fn write(&self, w: &mut Writer) {
        w.f64(self.t);
        for v in self.y.iter() {
            w.f64(*v);
        }
        w.f64(self.h);
        self.controller.write(w);
        w.u32(self.signs.len() as u32);
        for s in &self.signs {
            w.f64(*s);
        }
    }

    /// Reads a snapshot of a system with `surfaces` switching surfaces: finite numbers, a
    /// positive step, sides of ±1.
    pub fn read(r: &mut Reader, surfaces: usize) -> crate::error::Result<Self> {
        let t = r.finite()?;
        let mut y = Vector::<N>::zeros();
        for v in y.iter_mut() {
            *v = r.finite()?;
        }
        let h = r.finite()?;
        let controller = ControllerState::read(r)?;
        let n = r.u32()? as usize;
        if n != surfaces {
            return Err(invalid(format!(
                "{n} switching functions in the state, {surfaces} expected"
            )));
        }
        let signs = (0..n).map(|_| r.finite()).collect::<crate::error::Result<Vec<_>>>()?;
        if h <= 0.0 {
            return Err(invalid(
                "the serialized state holds an invalid step-size controller state",
            ));
        }
        if !signs.iter().all(|s| *s == 1.0 || *s == -1.0) {
            return Err(invalid(
                "the serialized state holds an invalid side of a switching surface",
            ));
        }
        Ok(SolverSnapshot {
            t,
            y,
            h,
            controller,
            signs,
        })
    }
}

/// A landing step ends past the predicted crossing by this fraction of the way there (the
/// extrapolation's error), so that the crossing is inside it and located.
const LANDING_MARGIN: f64 = 1e-7;
/// No landing on a crossing predicted closer than this fraction of the planned step.
const LANDING_MIN: f64 = 1e-6;
/// A crossing predicted within this fraction of the step just taken is reached by
/// extrapolating that step's interpolant.
const SNAP_MAX: f64 = 1e-3;

/// A trial step of either method.
enum Trial<const N: usize> {
    Dopri5(Box<dopri5::Dp5Step<N>>),
    Dop853(Box<dop853::Dop853Step<N>>),
}

impl<const N: usize> Trial<N> {
    fn y1(&self) -> &Vector<N> {
        match self {
            Trial::Dopri5(s) => &s.y1,
            Trial::Dop853(s) => &s.y1,
        }
    }

    fn k_end(&self) -> &Vector<N> {
        match self {
            Trial::Dopri5(s) => &s.k7,
            Trial::Dop853(s) => s.k_end(),
        }
    }
}

/// The stages of the last accepted DOP853 step, kept so that its order-7 interpolant (three
/// more evaluations) is built only when something needs it: a sample inside the step, or the
/// location of a crossing that the cheap cubic Hermite interpolant suggests.
#[derive(Clone, Debug)]
struct PendingDense<const N: usize> {
    step: Box<dop853::Dop853Step<N>>,
    t0: f64,
    h: f64,
    span: f64,
    y0: Vector<N>,
}

/// Adaptive explicit Runge–Kutta integrator with dense output and event location.
#[derive(Clone, Debug)]
pub struct Solver<const N: usize> {
    opts: SolverOptions<N>,
    t: f64,
    y: Vector<N>,
    /// `f(t, y)`: first stage of the next step (FSAL).
    k1: Vector<N>,
    /// Proposed size of the next step.
    h: f64,
    controller: StepController,
    dense: DenseStep<N>,
    /// Set while `dense` holds only the cubic Hermite stand-in of a DOP853 step.
    pending: Option<PendingDense<N>>,
    /// DOP853 steps' storage for the next trials (pending, rejected and retaken ones come
    /// back here; a single slot dropped one whenever a put-off interpolant was built while
    /// it was full, and the next trial allocated anew: 111 000 allocations in a 20-point
    /// sweep at rtol 1e-10). At most three exist at once.
    spare: Vec<Box<dop853::Dop853Step<N>>>,
    /// A Dormand–Prince step's storage for the next trial (the last one).
    spare5: Option<Box<dopri5::Dp5Step<N>>>,
    events: EventLocator,
    stats: SolverStats,
}

impl<const N: usize> Solver<N> {
    pub fn new<S: OdeSystem<N> + ?Sized>(
        sys: &S,
        t0: f64,
        y0: Vector<N>,
        opts: SolverOptions<N>,
    ) -> Result<Self, Error> {
        opts.validate()?;
        if !t0.is_finite() {
            return Err(Error::InvalidArgument(format!("initial time {t0} is not finite")));
        }
        if y0.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidArgument("initial state is not finite".into()));
        }
        let n_ev = sys.event_count();
        if n_ev > MAX_SURFACES {
            return Err(Error::InvalidArgument(format!(
                "{n_ev} switching functions; at most {MAX_SURFACES} are supported"
            )));
        }
        let mut s = Self {
            controller: opts.method.controller(),
            opts,
            t: t0,
            y: y0,
            k1: Vector::<N>::zeros(),
            h: 0.0,
            dense: DenseStep::point(t0, &y0),
            pending: None,
            spare: Vec::new(),
            spare5: None,
            events: EventLocator::new(n_ev),
            stats: SolverStats::default(),
        };
        s.restart(sys);
        Ok(s)
    }

    /// Re-initialises after the right-hand side changed discontinuously at the current
    /// point (new inputs): recomputes `f`, the sides of the surfaces and the first step.
    pub fn restart<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S) {
        self.evaluate_point(sys);
        self.events.reset(sys, self.t, &self.y);
        self.controller = self.opts.method.controller();
        self.h = match self.opts.h_init {
            Some(h) => h.min(self.opts.h_max),
            None => self.initial_step(sys),
        };
    }

    /// f at the current point; the interpolant shrinks to the point (the sides, the step
    /// size and the controller stay). Public for a system whose field depends on the sides
    /// of the surfaces as well as on the state (the variational equations), after those
    /// sides changed at a located crossing.
    pub fn evaluate_point<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S) {
        sys.rhs(self.t, &self.y, &mut self.k1);
        self.stats.rhs_evals += 1;
        self.dense.set_point(self.t, &self.y);
        self.clear_pending();
    }

    /// The sides of the switching surfaces the locator holds (±1 each, in the order of
    /// `event_functions`): after a located crossing, the side the trajectory entered, even
    /// where the state sits on the surface itself.
    pub fn event_signs(&self) -> &[f64] {
        self.events.signs()
    }

    /// Moves to a nearby point without forgetting the step size and controller state (a
    /// renormalised twin trajectory): recomputes f and re-reads the sides of the surfaces.
    pub fn jump_to<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S, t: f64, y: Vector<N>) {
        self.t = t;
        self.y = y;
        self.evaluate_point(sys);
        self.events.reset(sys, t, &y);
    }

    /// Moves the solver to a new point (for example a new initial condition) and restarts.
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
            controller: self.controller.state(),
            signs: self.events.signs().to_vec(),
        }
    }

    /// Continues from a snapshot exactly as the solver that took it would have.
    pub fn restore<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S, snap: &SolverSnapshot<N>) -> Result<(), Error> {
        let finite = snap.t.is_finite() && snap.y.iter().all(|v| v.is_finite());
        let c = &snap.controller;
        let controller_ok = snap.h.is_finite() && snap.h > 0.0 && c.err_prev.is_finite() && c.err_prev > 0.0;
        let signs_ok = snap.signs.len() == self.events.count() && snap.signs.iter().all(|s| *s == 1.0 || *s == -1.0);
        if !(finite && controller_ok && signs_ok) {
            return Err(Error::InvalidArgument("inconsistent solver snapshot".into()));
        }
        self.t = snap.t;
        self.y = snap.y;
        self.evaluate_point(sys);
        self.events.reset(sys, self.t, &self.y);
        self.events.set_signs(&snap.signs);
        self.h = snap.h;
        self.controller.restore(snap.controller);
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
    /// The interpolant of the last accepted step (built now if it was put off).
    pub fn dense<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S) -> &DenseStep<N> {
        self.finish_dense(sys);
        &self.dense
    }

    /// After a step: hands `f` every time of `times[*next..]` (ascending) the step reached,
    /// with the state there (the step's end point exactly, earlier times from the dense
    /// output), and moves `*next` past them. The one sampling loop of the crate.
    pub fn emit_samples<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        times: &[f64],
        next: &mut usize,
        mut f: impl FnMut(f64, &Vector<N>),
    ) {
        while *next < times.len() && times[*next] <= self.t {
            let t = times[*next];
            if t == self.t {
                f(t, &self.y);
            } else {
                f(t, &self.dense(sys).eval(t));
            }
            *next += 1;
        }
    }

    /// Builds a DOP853 step's order-7 interpolant that was put off.
    fn finish_dense<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S) {
        if let Some(mut p) = self.pending.take() {
            self.stats.rhs_evals += 3;
            p.step.fill_dense(sys, &mut self.dense, p.t0, p.h, &p.y0);
            self.dense.h = p.span;
            self.spare.push(p.step);
        }
    }
    pub fn stats(&self) -> SolverStats {
        SolverStats {
            chatter_resolutions: self.events.chatter_resolutions,
            ..self.stats
        }
    }
    pub fn options(&self) -> &SolverOptions<N> {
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

    /// Hairer's starting-step heuristic (one extra evaluation).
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
            crate::trig::pow(0.01 / dmax, 1.0 / f64::from(self.opts.method.order()))
        };
        (100.0 * h0).min(h1).min(self.opts.h_max)
    }

    fn attempt<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S, t0: f64, h: f64) -> Trial<N> {
        match self.opts.method {
            Method::Dopri5 => {
                self.stats.rhs_evals += 6;
                let mut s = self.spare5.take().unwrap_or_else(dopri5::Dp5Step::boxed);
                dopri5::step_into(sys, t0, &self.y, &self.k1, h, &mut s);
                Trial::Dopri5(s)
            }
            Method::Dop853 => {
                self.stats.rhs_evals += 12;
                let mut s = self.spare.pop().unwrap_or_else(dop853::Dop853Step::boxed);
                dop853::step_into(sys, t0, &self.y, &self.k1, h, &mut s);
                Trial::Dop853(s)
            }
        }
    }

    fn error_norm(&self, trial: &Trial<N>, h: f64) -> f64 {
        match trial {
            Trial::Dopri5(s) => {
                let mut acc = 0.0;
                for i in 0..N {
                    let sc = self.opts.atol[i] + self.opts.rtol[i] * self.y[i].abs().max(s.y1[i].abs());
                    let e = s.err[i] / sc;
                    acc += e * e;
                }
                (acc / N as f64).sqrt()
            }
            Trial::Dop853(s) => s.error_norm(h, &self.y, &self.opts.rtol, &self.opts.atol),
        }
    }

    /// Makes `self.dense` the interpolant of an accepted trial of size `h` from the current
    /// point, spanning `[t0, t0 + span]` (`span` is `h` up to the rounding of a step that
    /// lands on a target). A DOP853 step gets the cubic Hermite interpolant of its ends for
    /// now, and its own is built when needed ([`Solver::dense`]).
    fn fill_interpolant(&mut self, trial: Trial<N>, t0: f64, h: f64, span: f64) {
        self.clear_pending();
        match trial {
            Trial::Dopri5(s) => {
                s.fill_dense(&mut self.dense, t0, h, &self.y, &self.k1);
                self.spare5 = Some(s);
            }
            Trial::Dop853(s) => {
                self.dense
                    .set_hermite_based(t0, h, &self.y, &self.k1, &s.y1, s.k_end(), &[]);
                self.pending = Some(PendingDense {
                    step: s,
                    t0,
                    h,
                    span,
                    y0: self.y,
                });
            }
        }
        self.dense.h = span;
    }

    /// Drops the put-off interpolant, keeping its storage for the next trial.
    fn clear_pending(&mut self) {
        if let Some(p) = self.pending.take() {
            self.spare.push(p.step);
        }
    }

    /// Keeps a trial's storage for the next one.
    fn recycle(&mut self, trial: Trial<N>) {
        match trial {
            Trial::Dopri5(s) => self.spare5 = Some(s),
            Trial::Dop853(s) => self.spare.push(s),
        }
    }

    /// Keeps the last good point after a refused step end.
    fn refuse(&mut self, e: Error) -> Result<StepOutcome, Error> {
        self.dense.set_point(self.t, &self.y);
        self.clear_pending();
        Err(e)
    }

    /// Takes one accepted step towards `t_limit` (never past it). The step ends early at the
    /// first located crossing. Returns an error on divergence.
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
            return Ok(self.snap_to(t_limit));
        }
        let h_floor = self.opts.h_min.max(ulp_floor);
        let mut cut_at_kink = false;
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
            let trial = self.attempt(sys, t0, h);
            let err = self.error_norm(&trial, h);
            // Rejected: err > 1, or NaN from an overflowing trial.
            if err.is_nan() || err > 1.0 {
                self.reject(sys, (t0, h, err), &trial, &mut cut_at_kink);
                self.recycle(trial);
                if self.h < h_floor {
                    return Err(Error::StepSizeUnderflow {
                        t: t0,
                        h: self.h,
                        h_min: h_floor,
                    });
                }
                continue;
            }
            let t1 = if last { t_limit } else { t0 + h };
            match self.accept(sys, trial, (t0, h, err), t1, t_limit)? {
                Some(outcome) => return Ok(outcome),
                // The retake to a located crossing failed its own error test.
                None if self.h < h_floor => {
                    return Err(Error::StepSizeUnderflow {
                        t: t0,
                        h: self.h,
                        h_min: h_floor,
                    });
                }
                None => continue,
            }
        }
    }

    /// A target closer than rounding can resolve: the solution snaps onto it.
    fn snap_to(&mut self, t_limit: f64) -> StepOutcome {
        let t0 = self.t;
        self.t = t_limit;
        self.dense.set_point(t_limit, &self.y);
        self.clear_pending();
        StepOutcome {
            t_start: t0,
            t_end: t_limit,
            events: None,
        }
    }

    /// The next trial's size after the trial `(t0, h)` was rejected with error `err`.
    fn reject<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        (t0, h, err): (f64, f64, f64),
        trial: &Trial<N>,
        cut_at_kink: &mut bool,
    ) {
        self.stats.rejected += 1;
        self.h = self.controller.rejected(h, err);
        // A kink inside the trial makes the error grow like h² rather than like the
        // method's order, so the controller's shrink is far too timid there and the step
        // is rejected again and again. Once per step, retry up to just past the kink
        // instead: the smooth part was within the controller's step already, and the part
        // past the kink is made short enough for its error (∝ length²).
        if !*cut_at_kink
            && err.is_finite()
            && let Some(theta) = self
                .events
                .kink_fraction(sys, t0, h, &hermite(&self.y, &self.k1, trial, h))
            && theta > 0.0
        {
            *cut_at_kink = true;
            let past = (1.0 - theta) * (0.25 / err).sqrt().min(0.5);
            // (A kink at the very end gives the same trial back, and the same rejection.)
            let cut = h * (theta + past);
            if cut < h {
                self.h = self.h.max(cut);
            }
        }
    }

    /// Accepts the trial `(t0, h)` with error `err` ending at `t1`: it ends there, or at the
    /// first crossing located inside it, where the step is retaken. `None` when that retake
    /// fails its own error test (then nothing moved, and `self.h` is the retry's size).
    fn accept<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        trial: Trial<N>,
        (t0, h, err): (f64, f64, f64),
        t1: f64,
        t_limit: f64,
    ) -> Result<Option<StepOutcome>, Error> {
        let (y1, k_end) = (*trial.y1(), *trial.k_end());
        self.fill_interpolant(trial, t0, h, t1 - t0);
        let tol = self.opts.event_time_tol;
        let mut found = self.events.locate(sys, &self.dense, &y1, tol);
        if found.is_some() && self.pending.is_some() {
            // The stand-in suggested a crossing: locate it on the real interpolant.
            self.finish_dense(sys);
            found = self.events.locate(sys, &self.dense, &y1, tol);
        }
        let outcome = match found {
            None => {
                if let Err(e) = check_divergence(sys, self.opts.divergence_bound, t1, &y1) {
                    return self.refuse(e).map(Some);
                }
                self.t = t1;
                self.y = y1;
                self.k1 = k_end;
                StepOutcome {
                    t_start: t0,
                    t_end: t1,
                    events: self.events.finish_step(t1),
                }
            }
            Some(set) => match self.end_at_event(sys, t0, set)? {
                Some(outcome) => outcome,
                None => return Ok(None),
            },
        };
        self.stats.accepted += 1;
        self.h = self.controller.accepted(h, err);
        self.land_on_crossing(sys, outcome, t_limit).map(Some)
    }

    /// Looks ahead from the step just taken (`outcome`) on its extrapolated interpolant, and
    /// shortens the proposed next step to end just past the first crossing predicted inside
    /// it. A trial across a kink is rejected again and again (its error estimate sees the
    /// slope's jump at every stage past the kink, however short that part is); landing on it
    /// costs one short step and the retake at the located crossing. The decision is in the
    /// proposed step alone, so a snapshot continues bit for bit.
    ///
    /// A crossing predicted within a thousandth of the step just taken (a landing that
    /// stopped that short of its crossing) is reached at once instead: the step ends there,
    /// on the interpolant extrapolated by that sliver (its error grows with the sliver's
    /// square, as the interpolant matches f at the step's end), and the next step starts on
    /// the kink at the full proposed size. A step of that sliver would cost a step's
    /// evaluations and the controller's climb back from a tiny size.
    fn land_on_crossing<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        outcome: StepOutcome,
        t_limit: f64,
    ) -> Result<StepOutcome, Error> {
        if self.dense.t_end() != self.t {
            return Ok(outcome); // a crossing at the step's start: no interpolant ends here
        }
        let h = self.h.min(self.opts.h_max);
        // Located as precisely as the locator would (a snapped crossing is reported there).
        let tol = self.opts.event_time_tol * self.t.abs().max(1.0);
        let Some(mut set) = self.events.predicted_crossing(sys, &self.dense, h, tol) else {
            return Ok(outcome);
        };
        if self.pending.is_some() {
            // Predicted on DOP853's cubic stand-in: predict again on its own interpolant.
            self.finish_dense(sys);
            match self.events.predicted_crossing(sys, &self.dense, h, tol) {
                Some(s) => set = s,
                None => return Ok(outcome),
            }
        }
        let d = set.t - self.t;
        let taken = self.t - outcome.t_start;
        if outcome.events.is_none() && d <= SNAP_MAX * taken && set.t <= t_limit {
            return self.snap_to_crossing(sys, outcome.t_start, set);
        }
        // A crossing predicted a hair ahead just after a crossing (the old side's
        // interpolant, extrapolated past its kink) is left to the trial's own locator.
        if d > LANDING_MIN * h {
            self.h = self.h.min(d * (1.0 + LANDING_MARGIN) + tol);
        }
        Ok(outcome)
    }

    /// Ends the step that started at `t0` at the predicted crossings `set`, a sliver past
    /// the interpolant's end: the state there is the interpolant's, f is evaluated anew.
    fn snap_to_crossing<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t0: f64,
        set: EventSet,
    ) -> Result<StepOutcome, Error> {
        let y = self.dense.eval(set.t);
        if let Err(e) = check_divergence(sys, self.opts.divergence_bound, set.t, &y) {
            return self.refuse(e);
        }
        self.t = set.t;
        self.y = y;
        sys.rhs(self.t, &self.y, &mut self.k1);
        self.stats.rhs_evals += 1;
        Ok(self.switch_at(sys, t0, set))
    }

    /// The step from `t0` has ended on the crossings `set` (the current point): switches
    /// their sides and reports them.
    fn switch_at<S: OdeSystem<N> + ?Sized>(&mut self, sys: &S, t0: f64, set: EventSet) -> StepOutcome {
        self.stats.events += 1;
        let set = self
            .events
            .finish_event(sys, &self.y, set, set.t - t0, self.opts.event_time_tol);
        StepOutcome {
            t_start: t0,
            t_end: self.t,
            events: Some(set),
        }
    }

    /// Ends the step at the located crossings `set`: the step is retaken from `t0` to end
    /// there exactly, so that no stage samples the far side of the kink. The retake passes
    /// the error test too (`None`, a rejection, when it does not): the trial's estimate is
    /// not its own, as the stages past the kink can make the trial's estimate smaller than
    /// the retake's (DOP853's order-8 estimate, err5²/err3, most of all).
    fn end_at_event<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        t0: f64,
        set: EventSet,
    ) -> Result<Option<StepOutcome>, Error> {
        let he = set.t - t0;
        if he > 0.0 {
            let retake = self.attempt(sys, t0, he);
            let err = self.error_norm(&retake, he);
            if err.is_nan() || err > 1.0 {
                self.stats.rejected += 1;
                self.h = self.controller.rejected(he, err);
                self.dense.set_point(t0, &self.y);
                self.clear_pending();
                self.recycle(retake);
                return Ok(None);
            }
            if let Err(e) = check_divergence(sys, self.opts.divergence_bound, set.t, retake.y1()) {
                return self.refuse(e).map(Some);
            }
            let (y, k) = (*retake.y1(), *retake.k_end());
            self.fill_interpolant(retake, t0, he, he);
            self.t = set.t;
            self.y = y;
            self.k1 = k;
        }
        Ok(Some(self.switch_at(sys, t0, set)))
    }
}

/// The cubic Hermite interpolant of a trial from `(y0, f0)` over `h`: a guess for where a
/// rejected trial crossed a surface (its higher-order interpolant would cost evaluations).
fn hermite<const N: usize>(y0: &Vector<N>, f0: &Vector<N>, trial: &Trial<N>, h: f64) -> impl Fn(f64) -> Vector<N> {
    let diff = trial.y1() - y0;
    let bspl = f0 * h - diff;
    let c3 = diff - trial.k_end() * h - bspl;
    let y0 = *y0;
    move |th| y0 + (diff + (bspl + c3 * th) * (1.0 - th)) * th
}

/// Refuses a candidate step end that left every physical bound, or the range the system
/// can resolve ([`OdeSystem::out_of_range`]); the solver then keeps the last good point.
fn check_divergence<const N: usize, S: OdeSystem<N> + ?Sized>(
    sys: &S,
    bound: f64,
    t: f64,
    y: &Vector<N>,
) -> Result<(), Error> {
    // One comparison per component on the hot path (NaN fails it too), all of them without
    // an early exit so that they vectorize; the reason is worked out only on failure.
    if y.iter().fold(true, |ok, v| ok & (v.abs() <= bound)) {
        return match sys.out_of_range(t, y) {
            None => Ok(()),
            Some(reason) => Err(Error::Diverged { t, reason }),
        };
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
