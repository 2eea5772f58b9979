//! Dormand–Prince 5(4) (Dormand & Prince 1980): seven stages with FSAL, an embedded
//! 4th-order error estimate and Shampine's 4th-order continuous extension.

use super::dense::DenseStep;
use super::{OdeSystem, Vector};

/// Butcher tableau, with the 5th-order weights in row 7 (FSAL) and the error weights
/// `E = b5 - b4`.
pub mod tableau {
    pub const C2: f64 = 1.0 / 5.0;
    pub const C3: f64 = 3.0 / 10.0;
    pub const C4: f64 = 4.0 / 5.0;
    pub const C5: f64 = 8.0 / 9.0;
    pub const A21: f64 = 1.0 / 5.0;
    pub const A31: f64 = 3.0 / 40.0;
    pub const A32: f64 = 9.0 / 40.0;
    pub const A41: f64 = 44.0 / 45.0;
    pub const A42: f64 = -56.0 / 15.0;
    pub const A43: f64 = 32.0 / 9.0;
    pub const A51: f64 = 19372.0 / 6561.0;
    pub const A52: f64 = -25360.0 / 2187.0;
    pub const A53: f64 = 64448.0 / 6561.0;
    pub const A54: f64 = -212.0 / 729.0;
    pub const A61: f64 = 9017.0 / 3168.0;
    pub const A62: f64 = -355.0 / 33.0;
    pub const A63: f64 = 46732.0 / 5247.0;
    pub const A64: f64 = 49.0 / 176.0;
    pub const A65: f64 = -5103.0 / 18656.0;
    pub const A71: f64 = 35.0 / 384.0;
    pub const A73: f64 = 500.0 / 1113.0;
    pub const A74: f64 = 125.0 / 192.0;
    pub const A75: f64 = -2187.0 / 6784.0;
    pub const A76: f64 = 11.0 / 84.0;
    pub const E1: f64 = 71.0 / 57600.0;
    pub const E3: f64 = -71.0 / 16695.0;
    pub const E4: f64 = 71.0 / 1920.0;
    pub const E5: f64 = -17253.0 / 339200.0;
    pub const E6: f64 = 22.0 / 525.0;
    pub const E7: f64 = -1.0 / 40.0;
    // Shampine's continuous extension (order 4), in Hairer's factorised form.
    pub const D1: f64 = -12715105075.0 / 11282082432.0;
    pub const D3: f64 = 87487479700.0 / 32700410799.0;
    pub const D4: f64 = -10690763975.0 / 1880347072.0;
    pub const D5: f64 = 701980252875.0 / 199316789632.0;
    pub const D6: f64 = -1453857185.0 / 822651844.0;
    pub const D7: f64 = 69997945.0 / 29380423.0;
}

/// The order of the error estimate that steers the step size.
pub(crate) const ERROR_ORDER: u32 = 4;

/// The result of one stage sweep from `(t, y)` with slope `k1 = f(t, y)`.
#[derive(Clone, Debug)]
pub(crate) struct Dp5Step<const N: usize> {
    pub y1: Vector<N>,
    /// `f(t + h, y1)`: the next step's first stage.
    pub k7: Vector<N>,
    /// `h * Σ E_i k_i`: the difference between the 5th- and 4th-order solutions.
    pub err: Vector<N>,
    /// `h * Σ D_i k_i`: the last coefficient of the dense output.
    pub dense5: Vector<N>,
}

/// One Dormand–Prince step of size `h` (six new right-hand-side evaluations) into `out`.
/// In place: the adaptive solver keeps one boxed trial and writes every step into it, as
/// moving the 512-byte result by value (twice a step) cost 3 % of a sweep's instructions.
pub(crate) fn step_into<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    t: f64,
    y: &Vector<N>,
    k1: &Vector<N>,
    h: f64,
    out: &mut Dp5Step<N>,
) {
    use tableau::*;
    let mut k2 = Vector::<N>::zeros();
    let mut k3 = Vector::<N>::zeros();
    let mut k4 = Vector::<N>::zeros();
    let mut k5 = Vector::<N>::zeros();
    let mut k6 = Vector::<N>::zeros();
    sys.rhs(t + C2 * h, &(y + k1 * (h * A21)), &mut k2);
    sys.rhs(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h), &mut k3);
    sys.rhs(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h), &mut k4);
    sys.rhs(
        t + C5 * h,
        &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
        &mut k5,
    );
    let t1 = t + h;
    sys.rhs(
        t1,
        &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
        &mut k6,
    );
    out.y1 = y + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
    sys.rhs(t1, &out.y1, &mut out.k7);
    let k7 = &out.k7;
    out.err = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
    out.dense5 = (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h;
}

impl<const N: usize> Dp5Step<N> {
    pub fn boxed() -> Box<Self> {
        Box::new(Self {
            y1: Vector::<N>::zeros(),
            k7: Vector::<N>::zeros(),
            err: Vector::<N>::zeros(),
            dense5: Vector::<N>::zeros(),
        })
    }

    /// Makes `d` Shampine's interpolant on `[t0, t0 + h]`.
    pub fn fill_dense(&self, d: &mut DenseStep<N>, t0: f64, h: f64, y0: &Vector<N>, k1: &Vector<N>) {
        d.set_hermite_based(t0, h, y0, k1, &self.y1, &self.k7, &[self.dense5]);
    }
}
