//! The integrators on problems with known solutions.

mod common;
use common::loglog_slope;
use wormgear::Error;
use wormgear::ode::{Direction, OdeSystem, Solver, SolverOptions, Vector, dp5_fixed, rk4_fixed};

/// Damped oscillator x'' + 2ζ x' + x = 0 (smooth, linear, analytic solution).
struct Damped {
    zeta: f64,
}

impl OdeSystem<2> for Damped {
    fn rhs(&self, _t: f64, y: &Vector<2>, dy: &mut Vector<2>) {
        dy[0] = y[1];
        dy[1] = -2.0 * self.zeta * y[1] - y[0];
    }
}

impl Damped {
    /// Solution from x(0) = 1, x'(0) = 0.
    fn exact(&self, t: f64) -> Vector<2> {
        let z = self.zeta;
        let wd = (1.0 - z * z).sqrt();
        let e = (-z * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let x = e * (c + z / wd * s);
        let v = -e * s / wd;
        Vector::<2>::new(x, v)
    }
}

#[test]
fn fixed_step_dp5_converges_at_order_5_and_rk4_at_order_4() {
    let sys = Damped { zeta: 0.1 };
    let y0 = Vector::<2>::new(1.0, 0.0);
    let t1 = 10.0;
    let exact = sys.exact(t1);
    let steps = [25usize, 50, 100, 200];
    let h: Vec<f64> = steps.iter().map(|&n| t1 / n as f64).collect();
    let e5: Vec<f64> = steps
        .iter()
        .map(|&n| (dp5_fixed(&sys, 0.0, &y0, t1, n) - exact).norm())
        .collect();
    let e4: Vec<f64> = steps
        .iter()
        .map(|&n| (rk4_fixed(&sys, 0.0, &y0, t1, n) - exact).norm())
        .collect();
    let s5 = loglog_slope(&h, &e5);
    let s4 = loglog_slope(&h, &e4);
    assert!((s5 - 5.0).abs() < 0.5, "DP5 slope {s5}, errors {e5:?}");
    assert!((s4 - 4.0).abs() < 0.5, "RK4 slope {s4}, errors {e4:?}");
}

#[test]
fn dense_output_has_local_error_of_order_5() {
    // One step of size h from the exact solution; the interpolant at mid-step against the
    // exact value. A 4th-order continuous extension has local error O(h^5); a cubic Hermite
    // fallback (wrong coefficients) would show O(h^4).
    let sys = Damped { zeta: 0.3 };
    let hs = [0.4, 0.2, 0.1, 0.05];
    let mut errs = Vec::new();
    for &h in &hs {
        let mut opts = SolverOptions::<2>::uniform(0.5, 1.0);
        opts.h_init = Some(h);
        opts.h_max = h;
        let mut s = Solver::new(&sys, 0.0, sys.exact(0.0), opts).unwrap();
        let out = s.step(&sys, 10.0).unwrap();
        assert!((out.t_end - h).abs() < 1e-15);
        let worst = [0.3, 0.5, 0.7]
            .iter()
            .map(|f| (s.dense().eval(f * h) - sys.exact(f * h)).norm())
            .fold(0.0, f64::max);
        errs.push(worst);
    }
    let slope = loglog_slope(&hs, &errs);
    assert!(
        (slope - 5.0).abs() < 0.5,
        "dense-output local slope {slope}, errors {errs:?}"
    );
}

#[test]
fn adaptive_error_follows_the_tolerance() {
    let sys = Damped { zeta: 0.05 };
    let mut last = f64::INFINITY;
    for rtol in [1e-6, 1e-8, 1e-10] {
        let mut s = Solver::new(&sys, 0.0, sys.exact(0.0), SolverOptions::uniform(rtol, rtol * 1e-2)).unwrap();
        while s.t() < 20.0 {
            s.step(&sys, 20.0).unwrap();
        }
        assert_eq!(s.t(), 20.0, "the last step lands exactly on the target");
        let err = (s.y() - sys.exact(20.0)).norm();
        assert!(err < 200.0 * rtol, "rtol {rtol}: error {err}");
        assert!(err < last / 10.0, "tightening 100x must gain 10x: {err} vs {last}");
        last = err;
    }
}

/// Piecewise-linear oscillator x'' = -f(x; B) (a spring with clearance B).
/// From x = B + A, x' = 0 the motion is known in closed form:
/// contact until t1 = π/2 (x falls through +B at speed A), free flight to -B at
/// t2 = t1 + 2B/A, back-side contact for half a period, t3 = t2 + π, free flight to +B
/// at t4 = t3 + 2B/A.
struct Clearance {
    b: f64,
}

impl OdeSystem<2> for Clearance {
    fn rhs(&self, _t: f64, y: &Vector<2>, dy: &mut Vector<2>) {
        dy[0] = y[1];
        dy[1] = -wormgear::model::dead_zone(y[0], self.b);
    }
    fn event_count(&self) -> usize {
        2
    }
    fn event_functions(&self, _t: f64, y: &Vector<2>, g: &mut [f64]) {
        g[0] = y[0] - self.b;
        g[1] = y[0] + self.b;
    }
}

#[test]
fn events_are_located_at_the_analytic_crossing_times() {
    let (b, a) = (0.5, 1.0);
    let sys = Clearance { b };
    let pi = std::f64::consts::PI;
    let t1 = pi / 2.0;
    let t2 = t1 + 2.0 * b / a;
    let t3 = t2 + pi;
    let t4 = t3 + 2.0 * b / a;
    let expected = [
        (t1, 0, Direction::Falling),
        (t2, 1, Direction::Falling),
        (t3, 1, Direction::Rising),
        (t4, 0, Direction::Rising),
    ];
    let mut s = Solver::new(
        &sys,
        0.0,
        Vector::<2>::new(b + a, 0.0),
        SolverOptions::uniform(1e-12, 1e-14),
    )
    .unwrap();
    let mut hits = Vec::new();
    while s.t() < t4 + 0.5 {
        let out = s.step(&sys, t4 + 0.5).unwrap();
        if let Some(set) = out.events {
            assert_eq!(out.t_end, set.t, "the step ends at the event");
            assert_eq!(set.len(), 1, "one surface at a time here");
            hits.extend(set.hits());
        }
    }
    assert_eq!(hits.len(), 4, "{hits:?}");
    for (hit, (t, idx, dir)) in hits.iter().zip(expected) {
        assert!((hit.t - t).abs() < 1e-10, "event {idx} at {} vs analytic {t}", hit.t);
        assert_eq!(hit.index, idx);
        assert_eq!(hit.direction, dir);
    }
    // After the four crossings the trajectory is in drive-side contact again: x = B + A sin(t - t4).
    let t = s.t();
    assert!((s.y()[0] - (b + a * (t - t4).sin())).abs() < 1e-9);
}

#[test]
fn a_step_never_straddles_a_kink() {
    // Coarse tolerance: steps are long, but each still ends at the crossing.
    let sys = Clearance { b: 0.5 };
    let mut s = Solver::new(
        &sys,
        0.0,
        Vector::<2>::new(1.5, 0.0),
        SolverOptions::uniform(1e-4, 1e-6),
    )
    .unwrap();
    let mut prev_side = (s.y()[0] - 0.5).signum();
    while s.t() < 30.0 {
        let out = s.step(&sys, 30.0).unwrap();
        // Inside the step the switching function keeps one sign (checked on the interpolant).
        let d = s.dense().clone();
        let signs: Vec<f64> = (1..20)
            .map(|i| (d.eval(out.t_start + (out.t_end - out.t_start) * i as f64 / 20.0)[0] - 0.5).signum())
            .collect();
        assert!(
            signs.windows(2).all(|w| w[0] == w[1]),
            "sign change inside [{}, {}]",
            out.t_start,
            out.t_end
        );
        if out.events.is_none() {
            assert_eq!(signs[0], prev_side);
        }
        prev_side = (s.y()[0] - 0.5).signum();
        for ev in out.events.iter().flat_map(|set| set.hits()) {
            if ev.index == 0 {
                prev_side = if ev.direction == Direction::Rising { 1.0 } else { -1.0 };
            }
        }
    }
}

/// y' = y: blows up in finite... no, exponentially; with a small divergence bound it must
/// be reported, not returned.
struct Explode;
impl OdeSystem<1> for Explode {
    fn rhs(&self, _t: f64, y: &Vector<1>, dy: &mut Vector<1>) {
        dy[0] = y[0] * y[0];
    }
}

#[test]
fn finite_time_blow_up_is_a_typed_error() {
    // y' = y², y(0) = 1 blows up at t = 1.
    let mut s = Solver::new(
        &Explode,
        0.0,
        Vector::<1>::new(1.0),
        SolverOptions::uniform(1e-8, 1e-10),
    )
    .unwrap();
    let mut steps = 0;
    let err = loop {
        match s.step(&Explode, 2.0) {
            Ok(_) => steps += 1,
            Err(e) => break e,
        }
        assert!(steps < 100_000, "no divergence reported");
    };
    assert!(err.is_divergence(), "{err}");
    assert!(
        s.t() < 1.0 + 1e-9 && s.t() > 0.99,
        "stopped near the blow-up time, at {}",
        s.t()
    );
}

#[test]
fn bad_options_and_arguments_are_rejected() {
    let sys = Damped { zeta: 0.1 };
    let y0 = sys.exact(0.0);
    for (rtol, atol) in [
        (0.0, 1e-8),
        (-1.0, 1e-8),
        (f64::NAN, 1e-8),
        (1e-6, 0.0),
        (1e-6, f64::INFINITY),
    ] {
        let e = Solver::new(&sys, 0.0, y0, SolverOptions::uniform(rtol, atol)).unwrap_err();
        assert!(matches!(e, Error::InvalidOption { .. }), "{e}");
    }
    let e = Solver::new(
        &sys,
        0.0,
        Vector::<2>::new(f64::NAN, 0.0),
        SolverOptions::uniform(1e-6, 1e-8),
    )
    .unwrap_err();
    assert!(matches!(e, Error::InvalidArgument(_)));
    let mut s = Solver::new(&sys, 1.0, y0, SolverOptions::uniform(1e-6, 1e-8)).unwrap();
    assert!(matches!(s.step(&sys, 0.5), Err(Error::InvalidArgument(_))));
    assert_eq!(s.t(), 1.0);
}
