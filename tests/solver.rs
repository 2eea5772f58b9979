//! The integrators on problems with known solutions.

// Independent expectations (exact solutions, the geometry by hand) use the platform's libm,
// not the one implementation the model computes with (clippy.toml).
#![allow(clippy::disallowed_methods)]

mod common;
use common::loglog_slope;
use wormgear::Error;
use wormgear::ode::{
    Direction, Method, OdeSystem, Solver, SolverOptions, Vector, dop853_fixed, dp5_fixed, rk4_fixed, tableaux,
};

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

/// A nonlinear, non-autonomous problem with a closed-form solution, so that every order
/// condition of a tableau matters (a linear autonomous test is blind to most of them):
/// u' = -2 t u², v' = v cos t, w' = u v - w  from u = v = 1, w = 0 at t = 0:
/// u = 1/(1 + t²), v = e^{sin t}; w is left to the reference.
struct Nonlinear;

impl OdeSystem<2> for Nonlinear {
    fn rhs(&self, t: f64, y: &Vector<2>, dy: &mut Vector<2>) {
        dy[0] = -2.0 * t * y[0] * y[0];
        dy[1] = y[1] * t.cos();
    }
}

impl Nonlinear {
    fn exact(t: f64) -> Vector<2> {
        Vector::<2>::new(1.0 / (1.0 + t * t), t.sin().exp())
    }
}

#[test]
fn fixed_steps_converge_at_orders_8_5_and_4_on_a_nonlinear_time_dependent_problem() {
    let y0 = Nonlinear::exact(0.0);
    let t1 = 3.0;
    let exact = Nonlinear::exact(t1);
    let slope = |steps: &[usize], f: &dyn Fn(usize) -> Vector<2>| {
        let h: Vec<f64> = steps.iter().map(|&n| t1 / n as f64).collect();
        let e: Vec<f64> = steps.iter().map(|&n| (f(n) - exact).norm()).collect();
        (loglog_slope(&h, &e), e)
    };
    let (s8, e8) = slope(&[12, 16, 24, 32], &|n| dop853_fixed(&Nonlinear, 0.0, &y0, t1, n));
    let (s5, e5) = slope(&[25, 50, 100, 200], &|n| dp5_fixed(&Nonlinear, 0.0, &y0, t1, n));
    let (s4, e4) = slope(&[25, 50, 100, 200], &|n| rk4_fixed(&Nonlinear, 0.0, &y0, t1, n));
    assert!((s8 - 8.0).abs() < 0.6, "DOP853 slope {s8}, errors {e8:?}");
    assert!((s5 - 5.0).abs() < 0.5, "DP5 slope {s5}, errors {e5:?}");
    assert!((s4 - 4.0).abs() < 0.5, "RK4 slope {s4}, errors {e4:?}");
}

/// Σ_i b_i c_i^k = 1/(k+1) and Σ_j a_ij = c_i: the conditions a transcription error of any
/// coefficient breaks.
#[test]
fn both_tableaux_satisfy_their_order_conditions() {
    use tableaux::dopri5 as d;
    let c = [0.0, d::C2, d::C3, d::C4, d::C5, 1.0, 1.0];
    let a: [&[f64]; 7] = [
        &[],
        &[d::A21],
        &[d::A31, d::A32],
        &[d::A41, d::A42, d::A43],
        &[d::A51, d::A52, d::A53, d::A54],
        &[d::A61, d::A62, d::A63, d::A64, d::A65],
        &[d::A71, 0.0, d::A73, d::A74, d::A75, d::A76],
    ];
    let b = [d::A71, 0.0, d::A73, d::A74, d::A75, d::A76, 0.0];
    for (i, row) in a.iter().enumerate() {
        let sum: f64 = row.iter().sum();
        assert!((sum - c[i]).abs() < 1e-14, "DP5 row {i}: {sum} vs c = {}", c[i]);
    }
    for k in 0..5 {
        let q: f64 = b.iter().zip(&c).map(|(b, c)| b * c.powi(k)).sum();
        assert!(
            (q - 1.0 / f64::from(k + 1)).abs() < 1e-14,
            "DP5 quadrature order {k}: {q}"
        );
    }
    let e = [d::E1, 0.0, d::E3, d::E4, d::E5, d::E6, d::E7];
    assert!(e.iter().sum::<f64>().abs() < 1e-15, "the error weights sum to zero");

    use tableaux::dop853 as t;
    for (i, row) in t::A.iter().enumerate() {
        let sum: f64 = if i == 12 {
            t::B.iter().sum()
        } else {
            row.iter().map(|(_, a)| a).sum()
        };
        assert!(
            (sum - t::C[i]).abs() < 1e-13,
            "DOP853 stage {i}: {sum} vs c = {}",
            t::C[i]
        );
        assert!(row.iter().all(|(j, _)| *j < i), "DOP853 stage {i} is explicit");
    }
    for k in 0..8 {
        let q: f64 = t::B.iter().zip(&t::C).map(|(b, c)| b * c.powi(k)).sum();
        assert!(
            (q - 1.0 / f64::from(k + 1)).abs() < 1e-13,
            "DOP853 quadrature order {k}: {q}"
        );
    }
    assert!(t::ER.iter().sum::<f64>().abs() < 1e-13);
    assert!((t::BHH.iter().map(|(_, w)| w).sum::<f64>() - 1.0).abs() < 1e-14);
}

#[test]
fn dense_outputs_have_local_errors_of_order_5_and_8() {
    // One step of size h from the exact solution; the interpolant inside the step against
    // the exact value. Dormand–Prince's quartic has local error O(h^5), DOP853's degree-7
    // extension O(h^8); a cubic Hermite fallback (wrong coefficients) would show O(h^4).
    for (method, hs, order) in [
        (Method::Dopri5, [0.4, 0.2, 0.1, 0.05f64], 5.0),
        (Method::Dop853, [0.3, 0.2, 0.15, 0.1], 8.0),
    ] {
        let mut errs = Vec::new();
        let t0 = 0.7;
        for &h in &hs {
            let mut opts = SolverOptions::<2>::uniform(0.5, 1.0).with_method(method);
            opts.h_init = Some(h);
            opts.h_max = h;
            let mut s = Solver::new(&Nonlinear, t0, Nonlinear::exact(t0), opts).unwrap();
            let out = s.step(&Nonlinear, 10.0).unwrap();
            assert!((out.t_end - t0 - h).abs() < 1e-15);
            let worst = [0.3, 0.5, 0.7]
                .iter()
                .map(|f| (s.dense(&Nonlinear).eval(t0 + f * h) - Nonlinear::exact(t0 + f * h)).norm())
                .fold(0.0, f64::max);
            errs.push(worst);
        }
        let slope = loglog_slope(&hs, &errs);
        assert!(
            (slope - order).abs() < 0.7,
            "{method:?}: dense-output local slope {slope}, errors {errs:?}"
        );
    }
}

#[test]
fn adaptive_error_follows_the_tolerance() {
    for method in [Method::Dopri5, Method::Dop853] {
        let sys = Damped { zeta: 0.05 };
        let mut last = f64::INFINITY;
        for rtol in [1e-6, 1e-8, 1e-10] {
            let opts = SolverOptions::uniform(rtol, rtol * 1e-2).with_method(method);
            let mut s = Solver::new(&sys, 0.0, sys.exact(0.0), opts).unwrap();
            while s.t() < 20.0 {
                s.step(&sys, 20.0).unwrap();
            }
            assert_eq!(s.t(), 20.0, "the last step lands exactly on the target");
            let err = (s.y() - sys.exact(20.0)).norm();
            assert!(err < 200.0 * rtol, "{method:?} rtol {rtol}: error {err}");
            assert!(
                err < last / 10.0,
                "{method:?}: tightening 100x must gain 10x: {err} vs {last}"
            );
            last = err;
        }
    }
}

#[test]
fn dop853_needs_fewer_evaluations_than_dopri5_at_tight_tolerances() {
    let y0 = Nonlinear::exact(0.0);
    let evals = |method, rtol: f64| {
        let mut s = Solver::new(
            &Nonlinear,
            0.0,
            y0,
            SolverOptions::uniform(rtol, rtol * 1e-2).with_method(method),
        )
        .unwrap();
        while s.t() < 10.0 {
            s.step(&Nonlinear, 10.0).unwrap();
        }
        let err = (s.y() - Nonlinear::exact(10.0)).norm();
        (s.stats().rhs_evals, err)
    };
    let (n5, e5) = evals(Method::Dopri5, 1e-11);
    let (n8, e8) = evals(Method::Dop853, 1e-11);
    assert!(
        n8 * 2 < n5,
        "DOP853 {n8} evaluations (error {e8:e}) against DP5 {n5} ({e5:e})"
    );
    assert!(e8 < 1e-9 && e5 < 1e-9);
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
        let d = s.dense(&sys).clone();
        let signs: Vec<f64> = (1..20)
            .map(|i| (d.eval(out.t_start + (out.t_end - out.t_start) * f64::from(i) / 20.0)[0] - 0.5).signum())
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
        for ev in out.events.iter().flat_map(wormgear::ode::EventSet::hits) {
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

/// y' = t^d: the solution is a polynomial of degree d + 1.
struct Monomial(i32);

impl OdeSystem<1> for Monomial {
    fn rhs(&self, t: f64, _y: &Vector<1>, dy: &mut Vector<1>) {
        dy[0] = t.powi(self.0);
    }
}

#[test]
fn steps_and_interpolants_are_exact_on_polynomials_up_to_their_orders() {
    // (method, highest degree the step reproduces, highest degree the interpolant does)
    for (method, step_degree, dense_degree) in [(Method::Dopri5, 5, 4), (Method::Dop853, 8, 7)] {
        for degree in 1..=step_degree + 1 {
            let sys = Monomial(degree - 1);
            let mut opts = SolverOptions::<1>::uniform(0.5, 1.0).with_method(method);
            opts.h_init = Some(1.0);
            opts.h_max = 1.0;
            let mut s = Solver::new(&sys, 0.0, Vector::<1>::new(0.0), opts).unwrap();
            s.step(&sys, 10.0).unwrap();
            let exact = |t: f64| t.powi(degree) / f64::from(degree);
            let end = (s.y()[0] - exact(1.0)).abs();
            let inside = [0.3, 0.5, 0.7]
                .iter()
                .map(|t| (s.dense(&sys).eval(*t)[0] - exact(*t)).abs())
                .fold(0.0, f64::max);
            let (step_exact, dense_exact) = (end < 1e-14, inside < 1e-14);
            assert_eq!(
                step_exact,
                degree <= step_degree,
                "{method:?} step, degree {degree}: error {end:e}"
            );
            assert_eq!(
                dense_exact,
                degree <= dense_degree,
                "{method:?} interpolant, degree {degree}: error {inside:e}"
            );
        }
    }
}
