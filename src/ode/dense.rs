//! Continuous (dense) output of one accepted step.
//!
//! Both methods use Hairer's factorised form: with θ = (t − t0)/h and θ' = 1 − θ,
//!
//! ```text
//! y(θ) = r0 + θ (r1 + θ' (r2 + θ (r3 + θ' (r4 + θ (r5 + θ' (r6 + θ r7))))))
//! ```
//!
//! where r0..r3 make the cubic Hermite interpolant of (y0, f0, y1, f1) and the further
//! coefficients raise the order: one for Dormand–Prince 5(4) (Shampine's quartic, local
//! error O(h⁵)), four for DOP853 (order 7). The interpolant matches y and f at both ends,
//! so it is C¹ across steps.

use super::Vector;

/// Largest number of coefficients (DOP853's degree-7 polynomial).
const MAX_COEFF: usize = 8;

#[derive(Clone, Debug, PartialEq)]
pub struct DenseStep<const N: usize> {
    pub t0: f64,
    pub h: f64,
    len: usize,
    coeff: [Vector<N>; MAX_COEFF],
}

impl<const N: usize> DenseStep<N> {
    /// Makes this the interpolant built on the cubic Hermite part of (y0, k1 = f0, y1,
    /// k_end = f1) and the method's higher-order coefficients `extra`. In place, and only the
    /// coefficients in use are written: this runs after every accepted step.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn set_hermite_based(
        &mut self,
        t0: f64,
        h: f64,
        y0: &Vector<N>,
        k1: &Vector<N>,
        y1: &Vector<N>,
        k_end: &Vector<N>,
        extra: &[Vector<N>],
    ) {
        debug_assert!(extra.len() <= MAX_COEFF - 4);
        let diff = y1 - y0;
        let bspl = k1 * h - diff;
        self.coeff[0] = *y0;
        self.coeff[1] = diff;
        self.coeff[2] = bspl;
        self.coeff[3] = diff - k_end * h - bspl;
        self.coeff[4..4 + extra.len()].copy_from_slice(extra);
        self.t0 = t0;
        self.h = h;
        self.len = 4 + extra.len();
    }

    /// A zero-length step at `(t, y)`.
    pub(crate) fn point(t: f64, y: &Vector<N>) -> Self {
        let mut coeff = [Vector::<N>::zeros(); MAX_COEFF];
        coeff[0] = *y;
        Self {
            t0: t,
            h: 0.0,
            len: 1,
            coeff,
        }
    }

    /// Shrinks to the zero-length step at `(t, y)`, in place.
    pub(crate) fn set_point(&mut self, t: f64, y: &Vector<N>) {
        self.coeff[0] = *y;
        self.t0 = t;
        self.h = 0.0;
        self.len = 1;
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

    /// A bound on how far each component moves within the step: |y_i(θ) − y_i(0)| for every
    /// θ in [0, 1] is at most the sum of the magnitudes of its coefficients past the first
    /// (each factor θ and 1 − θ of the factorised form is at most 1). Whole vectors, so that
    /// it vectorizes: the event screening asks after every step.
    #[inline]
    pub fn travels(&self) -> Vector<N> {
        let mut sum = Vector::<N>::zeros();
        for c in &self.coeff[1..self.len.max(1)] {
            for (s, x) in sum.iter_mut().zip(c.iter()) {
                *s += x.abs();
            }
        }
        sum
    }

    /// The interpolated state at the fraction `th` of the step.
    #[inline]
    pub fn eval_theta(&self, th: f64) -> Vector<N> {
        let th1 = 1.0 - th;
        let c = &self.coeff;
        // Unrolled per degree: this runs at every event sample and Illinois iteration.
        match self.len {
            // DOP853's cubic Hermite stand-in, until its own interpolant is built.
            4 => c[0] + (c[1] + (c[2] + c[3] * th) * th1) * th,
            5 => c[0] + (c[1] + (c[2] + (c[3] + c[4] * th1) * th) * th1) * th,
            8 => {
                let inner = c[4] + (c[5] + (c[6] + c[7] * th) * th1) * th;
                c[0] + (c[1] + (c[2] + (c[3] + inner * th1) * th) * th1) * th
            }
            _ => c[0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cubic_hermite_stand_in_is_exact_on_cubics() {
        // y = 1 - 2t + 3t² + t³ on [0.5, 0.5 + 0.8] (found returning y0 inside the step: the
        // DOP853 stand-in's samples then never showed a crossing inside a step).
        let y = |t: f64| Vector::<1>::new(1.0 - 2.0 * t + 3.0 * t * t + t * t * t);
        let f = |t: f64| Vector::<1>::new(-2.0 + 6.0 * t + 3.0 * t * t);
        let (t0, h) = (0.5, 0.8);
        let mut d = DenseStep::point(t0, &y(t0));
        d.set_hermite_based(t0, h, &y(t0), &f(t0), &y(t0 + h), &f(t0 + h), &[]);
        for k in 0..=8 {
            let t = t0 + h * f64::from(k) / 8.0;
            assert!((d.eval(t)[0] - y(t)[0]).abs() < 1e-13, "t = {t}");
        }
    }
}
