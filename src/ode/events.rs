//! Event location on the switching functions g_k(t, y) of a piecewise-smooth system.
//!
//! The locator keeps, for every surface, the side the trajectory is on (`sign`). That side
//! changes **only** through a located crossing (or a restart), never by re-reading a
//! switching function that sits a rounding error away from zero: re-reading is what let
//! two surfaces at the same instant take turns forever.
//!
//! After each trial step the switching functions are sampled at θ = 1/3, 2/3 and 1 of the
//! step (so that a crossing and recrossing inside one step, a grazing, is still seen). In
//! the first sample interval that shows a sign change, every surface that changed sign is
//! located by the Illinois iteration; the earliest root t* ends the step.
//!
//! After a step, `EventLocator::predicted_crossing` looks ahead on its interpolant,
//! extrapolated, for the solver to end the next step on the first crossing (a trial across a
//! kink is rejected however little of it lies past the kink).
//!
//! Rules that keep this finite:
//! - **Simultaneous crossings switch together.** Every surface whose root lies within the
//!   resolvable time `Δ = 16 · time_tol` of t* switches at t*, in one [`EventSet`].
//! - **A switched surface is not detected again at the same instant.** Its new side is
//!   recorded even if the state is a rounding error short of the surface, and the next step
//!   starts from that side.
//! - **Chattering.** If more than `2 n + 2` consecutive steps (n surfaces) end in events
//!   shorter than Δ (each surface may switch and, at a tangency, switch back at one instant,
//!   so fewer are legitimate), the surfaces involved are not located during the next step.
//!   Their sides are re-read at its end and any change is reported there, one step late.
//!   Because the right-hand side is continuous across every surface here (a dead zone is
//!   continuous, only its slope jumps), this costs local accuracy at one kink, never
//!   correctness, and the error controller still sees the kink.

use super::dense::DenseStep;
use super::{OdeSystem, Vector};

/// Direction of a switching function's sign change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// `g` went from negative to positive.
    Rising,
    /// `g` went from positive to negative.
    Falling,
}

impl Direction {
    pub fn sign(self) -> f64 {
        match self {
            Direction::Rising => 1.0,
            Direction::Falling => -1.0,
        }
    }
}

/// A located crossing of switching function `index`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventHit {
    pub t: f64,
    pub index: usize,
    pub direction: Direction,
}

/// The surfaces that switched together at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventSet {
    pub t: f64,
    /// Bit k: surface k switched.
    pub switched: u64,
    /// Bit k: surface k switched from negative to positive.
    pub rising: u64,
}

impl EventSet {
    /// The crossings, in surface order.
    pub fn hits(&self) -> impl Iterator<Item = EventHit> + '_ {
        (0..64).filter(|k| self.switched >> k & 1 == 1).map(|k| EventHit {
            t: self.t,
            index: k,
            direction: if self.rising >> k & 1 == 1 {
                Direction::Rising
            } else {
                Direction::Falling
            },
        })
    }

    pub fn len(&self) -> u32 {
        self.switched.count_ones()
    }

    pub fn is_empty(&self) -> bool {
        self.switched == 0
    }
}

/// Fractions of a step at which the switching functions are sampled.
const SAMPLES: [f64; 3] = [1.0 / 3.0, 2.0 / 3.0, 1.0];
/// The resolvable time, in multiples of the location tolerance.
const RESOLVABLE: f64 = 16.0;
/// Most surfaces supported (one bit each in an [`EventSet`]).
pub const MAX_SURFACES: usize = 64;

#[derive(Clone, Debug)]
pub(crate) struct EventLocator {
    /// ±1: the side of every surface the trajectory is on.
    sign: Vec<f64>,
    /// g at the current point (the next step's start).
    g_now: Vec<f64>,
    /// g at the latest sample (at the step end after a step without event).
    g_buf: Vec<f64>,
    /// g at the left end of the current sample interval.
    g_left: Vec<f64>,
    /// Bounds on each g's change within the step being screened.
    travel: Vec<f64>,
    /// `g_buf` holds g at the start of the step that ended at the current point (after
    /// [`EventLocator::finish_step`]), so that the look-ahead can see which surfaces close in.
    secant: bool,
    scratch: Vec<f64>,
    /// Consecutive event steps shorter than the resolvable time, and who fired in them.
    burst: u32,
    burst_mask: u64,
    /// Surfaces not located during the current step (chattering).
    masked: u64,
    /// How often the chattering rule was applied.
    pub chatter_resolutions: u64,
}

impl EventLocator {
    pub fn new(n: usize) -> Self {
        Self {
            sign: vec![1.0; n],
            g_now: vec![0.0; n],
            g_buf: vec![0.0; n],
            g_left: vec![0.0; n],
            travel: vec![0.0; n],
            secant: false,
            scratch: vec![0.0; n],
            burst: 0,
            burst_mask: 0,
            masked: 0,
            chatter_resolutions: 0,
        }
    }

    pub fn count(&self) -> usize {
        self.sign.len()
    }

    pub fn signs(&self) -> &[f64] {
        &self.sign
    }

    /// Takes the sides from a snapshot (they may differ from the signs of g by rounding
    /// right after a located crossing). `g_now` must be current.
    pub fn set_signs(&mut self, signs: &[f64]) {
        self.sign.copy_from_slice(signs);
    }

    /// Re-reads every side at `(t, y)`, after a restart: a surface exactly at zero keeps its
    /// side. Forgets any chattering history.
    pub fn reset<S: OdeSystem<N> + ?Sized, const N: usize>(&mut self, sys: &S, t: f64, y: &Vector<N>) {
        self.evaluate(sys, t, y);
        for (s, g) in self.sign.iter_mut().zip(&self.g_now) {
            if *g != 0.0 {
                *s = g.signum();
            }
        }
        self.burst = 0;
        self.burst_mask = 0;
        self.masked = 0;
    }

    /// g at `(t, y)` into `g_now`, sides unchanged (a renormalised twin keeps its sides).
    pub fn evaluate<S: OdeSystem<N> + ?Sized, const N: usize>(&mut self, sys: &S, t: f64, y: &Vector<N>) {
        self.secant = false;
        if !self.sign.is_empty() {
            sys.event_functions(t, y, &mut self.g_now);
        }
    }

    /// Finds the earliest crossing inside `dense`, whose end state is `y1` (sampled
    /// exactly, not interpolated). Without one, `g_buf` holds g at `(t_end, y1)`.
    pub fn locate<S: OdeSystem<N> + ?Sized, const N: usize>(
        &mut self,
        sys: &S,
        dense: &DenseStep<N>,
        y1: &Vector<N>,
        time_tol: f64,
    ) -> Option<EventSet> {
        let n = self.sign.len();
        if n == 0 {
            return None;
        }
        if self.out_of_reach(sys, dense) {
            // No surface can be reached inside the step: the samples could not show a
            // crossing, and only the end is needed (the next step's start).
            sys.event_functions(dense.t_end(), y1, &mut self.g_buf);
            return None;
        }
        let tol = time_tol * dense.t0.abs().max(1.0);
        self.g_left.copy_from_slice(&self.g_now);
        let mut th_left = 0.0;
        for &th in &SAMPLES {
            let (t, y) = if th == 1.0 {
                (dense.t_end(), *y1)
            } else {
                (dense.t0 + th * dense.h, dense.eval_theta(th))
            };
            sys.event_functions(t, &y, &mut self.g_buf);
            let bracket = Bracket {
                masked: self.masked,
                sign: &self.sign,
                left: (th_left, &self.g_left),
                right: (th, &self.g_buf),
            };
            let state = |x: f64| (dense.t0 + x * dense.h, dense.eval_theta(x));
            let Some(thetas) = bracket.refine(sys, state, &mut self.scratch, tol / dense.h) else {
                self.g_left.copy_from_slice(&self.g_buf);
                th_left = th;
                continue;
            };
            let (roots, first) = times(&thetas[..n], |x| dense.t0 + x * dense.h);
            // Roots in later sample intervals cannot be earlier than these.
            return Some(self.event_set(&roots[..n], first, tol));
        }
        None
    }

    /// Whether every surface stays out of reach along `dense`: each g's distance from its
    /// surface at the start exceeds the system's bound on its travel (with a margin for the
    /// rounding of the samples, so that a skipped sample could not have shown a crossing).
    fn out_of_reach<S: OdeSystem<N> + ?Sized, const N: usize>(&mut self, sys: &S, dense: &DenseStep<N>) -> bool {
        if !sys.event_travel(dense, &mut self.travel) {
            return false;
        }
        let n = self.sign.len();
        let (g, sides, travel) = (&self.g_now[..n], &self.sign[..n], &self.travel[..n]);
        let clear = |k: usize| g[k] * sides[k] > 1.000_001 * travel[k] + 1e-12 * (1.0 + g[k].abs());
        if self.masked == 0 {
            // Every surface, without an early exit, so that it vectorizes (after every step).
            (0..n).fold(true, |all, k| all & clear(k))
        } else {
            (0..n).all(|k| self.masked >> k & 1 == 1 || clear(k))
        }
    }

    /// Where the first surface crossed inside a rejected trial, as a fraction of the trial:
    /// the switching functions are sampled at a quarter, a half, three quarters and the end
    /// of the trial `[t0, t0 + h]` on `guess` (an interpolant of the trial in θ, the cubic
    /// Hermite one is enough), and the root
    /// is found on `guess` (Illinois) in the first quarter that shows a change of side;
    /// `None` when no side changed.
    pub fn kink_fraction<S: OdeSystem<N> + ?Sized, const N: usize>(
        &mut self,
        sys: &S,
        t0: f64,
        h: f64,
        guess: &impl Fn(f64) -> Vector<N>,
    ) -> Option<f64> {
        let n = self.sign.len();
        if n == 0 {
            return None;
        }
        self.g_left.copy_from_slice(&self.g_now);
        let mut th_left = 0.0;
        for th in [0.25, 0.5, 0.75, 1.0] {
            sys.event_functions(t0 + th * h, &guess(th), &mut self.scratch);
            let bracket = Bracket {
                masked: self.masked,
                sign: &self.sign,
                left: (th_left, &self.g_left),
                right: (th, &self.scratch),
            };
            if let Some(thetas) = bracket.refine(sys, |x| (t0 + x * h, guess(x)), &mut self.g_buf, 1e-6) {
                return thetas[..n].iter().copied().filter(|x| x.is_finite()).reduce(f64::min);
            }
            self.g_left.copy_from_slice(&self.scratch);
            th_left = th;
        }
        None
    }

    /// The first crossing predicted on `[t1, t1 + h]` by extrapolating `last`, the
    /// interpolant of the step that ended at `t1`: sampled at half and all of `h`, and the
    /// root refined on the extrapolation to `time_tol`. `None` if no crossing is predicted,
    /// there is no previous step, or (after a step without event) no surface is closing in
    /// fast enough to be reached within `h` (then nothing is sampled).
    pub fn predicted_crossing<S: OdeSystem<N> + ?Sized, const N: usize>(
        &mut self,
        sys: &S,
        last: &DenseStep<N>,
        h: f64,
        time_tol: f64,
    ) -> Option<EventSet> {
        let n = self.sign.len();
        if n == 0 || last.h <= 0.0 || h <= 0.0 {
            return None;
        }
        // Fractions of `h` to sample: half and all of it, and first, where the closing rates
        // put the earliest crossing, half as far again (a sample only at half the step would
        // miss a crossing near its start where the extrapolation crosses back).
        let mut samples = [0.5, 0.5, 1.0];
        if self.secant {
            // g at the step's start is in g_buf: a surface is near when its distance is
            // within twice what its closing rate over the last step covers in `h` (the
            // prediction is an economy: one it misses costs the rejection it would save).
            let scale = h / last.h;
            let closes_in = |(g1, g0, side): (f64, f64, f64)| g1 * side <= 2.0 * scale * (g0 - g1) * side;
            // First a plain pass the optimizer vectorizes (this runs after every step), then
            // the rare near case in detail.
            let (g1, g0, sides) = (&self.g_now[..n], &self.g_buf[..n], &self.sign[..n]);
            let mut any = false;
            for k in 0..n {
                any |= closes_in((g1[k], g0[k], sides[k]));
            }
            if !any {
                return None;
            }
            let mut soonest = f64::INFINITY;
            for k in 0..n {
                let (g1, g0, side) = (self.g_now[k], self.g_buf[k], self.sign[k]);
                if self.masked >> k & 1 == 0 && closes_in((g1, g0, side)) {
                    soonest = soonest.min(g1 * side / ((g0 - g1) * side * scale));
                }
            }
            if soonest == f64::INFINITY {
                return None;
            }
            samples[0] = (1.5 * soonest).min(0.5);
        }
        let t1 = last.t_end();
        let at = |th: f64| t1 + th * h;
        self.g_left.copy_from_slice(&self.g_now);
        let mut th_left = 0.0;
        for th in samples {
            if th <= th_left {
                continue;
            }
            sys.event_functions(at(th), &last.eval(at(th)), &mut self.scratch);
            let bracket = Bracket {
                masked: self.masked,
                sign: &self.sign,
                left: (th_left, &self.g_left),
                right: (th, &self.scratch),
            };
            if let Some(thetas) = bracket.refine(sys, |x| (at(x), last.eval(at(x))), &mut self.g_buf, time_tol / h) {
                let (roots, first) = times(&thetas[..n], at);
                return Some(self.event_set(&roots[..n], first, time_tol));
            }
            std::mem::swap(&mut self.g_left, &mut self.scratch);
            th_left = th;
        }
        None
    }

    /// The surfaces whose roots lie within the resolvable time of the earliest, `first`, as
    /// one set (they switch together).
    fn event_set(&self, roots: &[f64], first: f64, tol: f64) -> EventSet {
        let mut set = EventSet {
            t: first,
            switched: 0,
            rising: 0,
        };
        for (k, r) in roots.iter().enumerate() {
            if *r <= first + RESOLVABLE * tol {
                set.switched |= 1 << k;
                if self.sign[k] < 0.0 {
                    set.rising |= 1 << k;
                }
            }
        }
        set
    }

    /// Ends a step without a located event at `(t1, y1)`: `g_buf` (from [`locate`]) becomes
    /// current. Surfaces that were masked for chattering are re-read; a changed side is
    /// reported as a crossing at `t1`.
    pub fn finish_step(&mut self, t1: f64) -> Option<EventSet> {
        std::mem::swap(&mut self.g_now, &mut self.g_buf);
        self.secant = true;
        self.burst = 0;
        self.burst_mask = 0;
        self.take_masked(t1)
    }

    /// Ends a step at a located event, at the point `(t, y)` the step was retaken to:
    /// switches the surfaces of `set` and applies the chattering rule. `step_len` is the
    /// length of the step that ended there. Returns `set` with any masked surface whose side
    /// changed added to it.
    pub fn finish_event<S: OdeSystem<N> + ?Sized, const N: usize>(
        &mut self,
        sys: &S,
        y: &Vector<N>,
        mut set: EventSet,
        step_len: f64,
        time_tol: f64,
    ) -> EventSet {
        self.evaluate(sys, set.t, y);
        for k in 0..self.sign.len() {
            if set.switched >> k & 1 == 1 {
                self.sign[k] = -self.sign[k];
            }
        }
        if let Some(extra) = self.take_masked(set.t) {
            set.switched |= extra.switched;
            set.rising |= extra.rising;
        }
        let resolvable = RESOLVABLE * time_tol * set.t.abs().max(1.0);
        if step_len <= resolvable {
            self.burst += 1;
            self.burst_mask |= set.switched;
            if self.burst as usize > 2 * self.sign.len() + 2 {
                self.masked = self.burst_mask;
                self.burst = 0;
                self.burst_mask = 0;
                self.chatter_resolutions += 1;
            }
        } else {
            self.burst = 0;
            self.burst_mask = 0;
        }
        set
    }

    /// Re-reads the sides of the masked surfaces from `g_now` and unmasks them.
    fn take_masked(&mut self, t: f64) -> Option<EventSet> {
        if self.masked == 0 {
            return None;
        }
        let mut set = EventSet {
            t,
            switched: 0,
            rising: 0,
        };
        for k in 0..self.sign.len() {
            let g = self.g_now[k];
            if self.masked >> k & 1 == 1 && g * self.sign[k] < 0.0 {
                set.switched |= 1 << k;
                if g > 0.0 {
                    set.rising |= 1 << k;
                }
                self.sign[k] = g.signum();
            }
        }
        self.masked = 0;
        (!set.is_empty()).then_some(set)
    }
}

/// Two samples of the switching functions along a step, at fractions `left.0` and `right.0`:
/// what the three locators (inside a step, predicted beyond it, and a rejected trial's kink)
/// bracket their roots between.
struct Bracket<'a> {
    masked: u64,
    /// The side each surface is recorded on.
    sign: &'a [f64],
    left: (f64, &'a [f64]),
    right: (f64, &'a [f64]),
}

impl Bracket<'_> {
    /// The root (a fraction of the step) of every unmasked surface that left its recorded
    /// side between the samples, refined by Illinois to `tol` on `g_k(state(x))` (`state`:
    /// the time and state at fraction `x`; `scratch`: room for every g); infinite for the
    /// others. `None` if no surface crossed.
    fn refine<S: OdeSystem<N> + ?Sized, const N: usize>(
        &self,
        sys: &S,
        state: impl Fn(f64) -> (f64, Vector<N>),
        scratch: &mut [f64],
        tol: f64,
    ) -> Option<[f64; MAX_SURFACES]> {
        let ((th0, g0), (th1, g1)) = (self.left, self.right);
        let mut thetas = [f64::INFINITY; MAX_SURFACES];
        let mut any = false;
        for (k, theta) in thetas.iter_mut().enumerate().take(self.sign.len()) {
            let side = self.sign[k];
            if self.masked >> k & 1 == 1 || g1[k] * side >= 0.0 {
                continue;
            }
            // The left end is on the recorded side by the invariant, even when g there is a
            // rounding error short of (or exactly on) the surface.
            let gl = if g0[k] * side > 0.0 {
                g0[k]
            } else {
                side * f64::MIN_POSITIVE
            };
            let g = |x: f64| {
                let (t, y) = state(x);
                sys.event_function(k, t, &y, scratch)
            };
            *theta = illinois(g, th0, gl, th1, g1[k], tol);
            any = true;
        }
        any.then_some(thetas)
    }
}

/// The roots' times (`time` of each fraction; the uncrossed stay infinite) and the first.
fn times(thetas: &[f64], time: impl Fn(f64) -> f64) -> ([f64; MAX_SURFACES], f64) {
    let mut roots = [f64::INFINITY; MAX_SURFACES];
    let mut first = f64::INFINITY;
    for (root, &x) in roots.iter_mut().zip(thetas) {
        if x.is_finite() {
            *root = time(x);
            first = first.min(*root);
        }
    }
    (roots, first)
}

/// Illinois (modified regula falsi) on a bracket `[a, b]` with `fa`, `fb` of opposite
/// signs. Returns a point on the `b` side of the root (the post-crossing side) within `tol`.
pub fn illinois(mut f: impl FnMut(f64) -> f64, mut a: f64, mut fa: f64, mut b: f64, mut fb: f64, tol: f64) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// One surface, g = y.
    struct Plane;
    impl OdeSystem<1> for Plane {
        fn rhs(&self, _t: f64, _y: &Vector<1>, dy: &mut Vector<1>) {
            dy[0] = 1.0;
        }
        fn event_count(&self) -> usize {
            1
        }
        fn event_functions(&self, _t: f64, y: &Vector<1>, g: &mut [f64]) {
            g[0] = y[0];
        }
    }

    #[test]
    fn chattering_masks_the_surfaces_of_a_burst_for_one_step_then_rereads_them() {
        let mut loc = EventLocator::new(1);
        let y = Vector::<1>::new(-1.0);
        loc.reset(&Plane, 0.0, &y);
        assert_eq!(loc.signs(), &[-1.0]);
        let set = EventSet {
            t: 0.0,
            switched: 1,
            rising: 1,
        };
        // 2 n + 2 = 4 zero-length events are tolerated (switch, switch back, ...).
        for _ in 0..4 {
            loc.finish_event(&Plane, &y, set, 0.0, 1e-14);
            assert_eq!(loc.masked, 0);
        }
        // The fifth in a row masks the surface.
        loc.finish_event(&Plane, &y, set, 0.0, 1e-14);
        assert_eq!(loc.masked, 1);
        assert_eq!(loc.chatter_resolutions, 1);
        // A masked surface is not located: a step across it finds nothing...
        let side = loc.signs()[0];
        let y1 = Vector::<1>::new(-side * 2.0);
        let mut dense = DenseStep::point(0.0, &y1);
        dense.set_hermite_based(
            0.0,
            1.0,
            &Vector::<1>::new(side),
            &Vector::<1>::new(0.0),
            &y1,
            &Vector::<1>::new(0.0),
            &[],
        );
        // (a cubic Hermite interpolant is enough for the locator)
        let found = loc.locate(&Plane, &dense, &y1, 1e-14);
        assert!(found.is_none());
        // ...and at the step end its side is re-read and the change reported there.
        let set = loc.finish_step(1.0).expect("the masked surface changed side");
        assert_eq!((set.t, set.switched), (1.0, 1));
        assert_eq!(loc.signs()[0], -side);
        assert_eq!(loc.masked, 0);
    }

    #[test]
    fn a_real_step_between_zero_length_events_resets_the_burst() {
        let mut loc = EventLocator::new(1);
        let y = Vector::<1>::new(-1.0);
        loc.reset(&Plane, 0.0, &y);
        let set = EventSet {
            t: 0.0,
            switched: 1,
            rising: 1,
        };
        for _ in 0..20 {
            for _ in 0..4 {
                loc.finish_event(&Plane, &y, set, 0.0, 1e-14);
            }
            loc.finish_event(&Plane, &y, set, 0.5, 1e-14);
        }
        assert_eq!(loc.chatter_resolutions, 0);
    }
}
