//! Fixed-step integrators: classical RK4 (the comparison peer of the benchmarks) and the
//! two adaptive methods' tableaux at a fixed step (for convergence-order tests). None
//! locates events.

use super::{OdeSystem, Vector, dop853, dopri5};

/// Integrates from `t0` to `t1` in `steps` equal classical RK4 steps.
pub fn rk4_fixed<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    t0: f64,
    y0: &Vector<N>,
    t1: f64,
    steps: usize,
) -> Vector<N> {
    let steps = steps.max(1);
    let h = (t1 - t0) / steps as f64;
    let mut y = *y0;
    let (mut k1, mut k2, mut k3, mut k4) = (
        Vector::<N>::zeros(),
        Vector::<N>::zeros(),
        Vector::<N>::zeros(),
        Vector::<N>::zeros(),
    );
    for i in 0..steps {
        // Recompute t from the index so that rounding does not accumulate.
        let t = t0 + i as f64 * h;
        sys.rhs(t, &y, &mut k1);
        sys.rhs(t + 0.5 * h, &(y + k1 * (0.5 * h)), &mut k2);
        sys.rhs(t + 0.5 * h, &(y + k2 * (0.5 * h)), &mut k3);
        sys.rhs(t + h, &(y + k3 * h), &mut k4);
        y += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
    }
    y
}

/// `steps` equal steps of a method given as one FSAL step function.
fn fixed_fsal<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    t0: f64,
    y0: &Vector<N>,
    t1: f64,
    steps: usize,
    mut step: impl FnMut(&S, f64, &Vector<N>, &Vector<N>, f64) -> (Vector<N>, Vector<N>),
) -> Vector<N> {
    let steps = steps.max(1);
    let h = (t1 - t0) / steps as f64;
    let mut y = *y0;
    let mut k1 = Vector::<N>::zeros();
    sys.rhs(t0, &y, &mut k1);
    for i in 0..steps {
        (y, k1) = step(sys, t0 + i as f64 * h, &y, &k1, h);
    }
    y
}

/// Integrates from `t0` to `t1` in `steps` equal Dormand–Prince 5th-order steps.
pub fn dp5_fixed<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    t0: f64,
    y0: &Vector<N>,
    t1: f64,
    steps: usize,
) -> Vector<N> {
    let mut r = dopri5::Dp5Step::boxed();
    fixed_fsal(sys, t0, y0, t1, steps, |s, t, y, k, h| {
        dopri5::step_into(s, t, y, k, h, &mut r);
        (r.y1, r.k7)
    })
}

/// Integrates from `t0` to `t1` in `steps` equal DOP853 8th-order steps.
pub fn dop853_fixed<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    t0: f64,
    y0: &Vector<N>,
    t1: f64,
    steps: usize,
) -> Vector<N> {
    let mut r = dop853::Dop853Step::boxed();
    fixed_fsal(sys, t0, y0, t1, steps, |s, t, y, k, h| {
        dop853::step_into(s, t, y, k, h, &mut r);
        (r.y1, *r.k_end())
    })
}
