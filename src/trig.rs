//! The transcendental functions of the model and the solver, each from one pure-Rust
//! implementation, so that every platform's binary computes the same bits: the platforms' C
//! math libraries (glibc, msvcrt, mingw's) differ in the last bits, and a trajectory through
//! impacts carries such differences to every digit. [`sin_cos`] of the mesh phase is this
//! module's own table-driven routine; the rest ([`exp`], [`ln`], [`pow`], [`atan`],
//! [`fma`], and sin and cos of other angles) are the `libm` crate's, a port of musl's.
//! clippy.toml forbids the platform's (`f64::sin` and the like) in the crates that build the
//! FMU and the C library.
//!
//! # The mesh phase
//!
//! sin and cos of the mesh phase are the one transcendental function of the right-hand side.
//! A profile of a sweep put libm's `sincos` at 29 % of all the time: every stage, every
//! event sample and every Illinois iteration needs the phase. This is a pure function of its
//! argument (no cache, so a restored run repeats the same bits), about 4× cheaper than libm:
//!
//! - reduce x = k Δ + r with Δ = 2π/64 (a three-part Cody–Waite split of Δ, each product
//!   exact for |k| < 2³¹), |r| ≤ Δ/2;
//! - sin r and 1 − cos r by their Taylor polynomials, truncated where the next term is below
//!   1e-19 for |r| ≤ Δ/2;
//! - combine with the table of sin, cos (2πk/64) by the addition theorem, written so that
//!   the small corrections are added last.
//!
//! The error against libm is at most 2 units in the last place (measured on 10⁶ arguments,
//! asserted ≤ 3). Beyond |x| = 10⁸ rad the reduction would lose exactness;
//! there libm is used.

/// `(sin x, cos x)` of any angle (libm's; [`sin_cos`] is the mesh phase's fast one).
pub fn sin_cos_any(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// The natural logarithm.
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// `x` to the power `y`.
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// The angle of (x, y), in (−π, π].
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

/// `a b + c` with one rounding.
pub fn fma(a: f64, b: f64, c: f64) -> f64 {
    libm::fma(a, b, c)
}

use std::f64::consts::TAU;
use std::sync::LazyLock;

const TABLE_SIZE: usize = 64;
/// 64 / 2π.
const INV_DELTA: f64 = TABLE_SIZE as f64 / TAU;
/// Adding and subtracting 1.5·2⁵² rounds any |y| < 2⁵¹ to the nearest integer.
const ROUNDER: f64 = 6_755_399_441_055_744.0;
/// Beyond this the three-part reduction is no longer exact.
const REDUCTION_LIMIT: f64 = 1e8;

/// Δ = π/32 in three parts: the first two have at most 21 significant bits, so k·Δ1 and
/// k·Δ2 are exact for |k| < 2³²; the third carries the rest (from π to 107 bits).
struct Split {
    d1: f64,
    d2: f64,
    d3: f64,
}

fn keep_high_bits(x: f64, bits: u32) -> f64 {
    // Clears all but the leading `bits` significant bits of the mantissa.
    f64::from_bits(x.to_bits() & !((1u64 << (53 - bits)) - 1))
}

struct Tables {
    sin: [f64; TABLE_SIZE],
    cos: [f64; TABLE_SIZE],
    split: Split,
}

static TABLES: LazyLock<Tables> = LazyLock::new(|| {
    // π as a double-double (hi + lo exact to about 107 bits); scaling by 1/32 is exact.
    let pi_hi = std::f64::consts::PI;
    let pi_lo = 1.224_646_799_147_353_2e-16;
    let d_hi = pi_hi / 32.0;
    let d_lo = pi_lo / 32.0;
    let d1 = keep_high_bits(d_hi, 21);
    let d2 = keep_high_bits(d_hi - d1, 21);
    let d3 = (d_hi - d1 - d2) + d_lo;
    // The table holds sin and cos of the exact nodes kΔ, not of their rounded doubles
    // (otherwise the rounding of the node would count twice): with node = fl(kΔ) and
    // e = kΔ − node from the split, sin(kΔ) = sin(node) + e cos(node) to far below an ulp.
    let mut sin = [0.0; TABLE_SIZE];
    let mut cos = [0.0; TABLE_SIZE];
    for k in 0..TABLE_SIZE {
        let kf = k as f64;
        let node = kf * d1 + kf * d2;
        let e = ((kf * d1 - node) + kf * d2) + kf * d3;
        let (s, c) = sin_cos_any(node);
        sin[k] = s + e * c;
        cos[k] = c - e * s;
    }
    Tables {
        sin,
        cos,
        split: Split { d1, d2, d3 },
    }
});

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= REDUCTION_LIMIT {
        return sin_cos_any(x);
    }
    let t = &*TABLES;
    // Round to nearest by the 1.5·2⁵² trick (f64::round is a libm call without SSE4.1).
    let k = (x * INV_DELTA + ROUNDER) - ROUNDER;
    let r = ((x - k * t.split.d1) - k * t.split.d2) - k * t.split.d3;
    let r2 = r * r;
    // sin r and q = 1 - cos r; the first omitted terms are r^11/11! and r^10/10!.
    let sin_r = r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362_880.0)))));
    let q = r2 * (0.5 + r2 * (-1.0 / 24.0 + r2 * (1.0 / 720.0 + r2 * (-1.0 / 40_320.0))));
    let i = (k as i64).rem_euclid(TABLE_SIZE as i64) as usize;
    let (s, c) = (t.sin[i], t.cos[i]);
    (s + (c * sin_r - s * q), c - (s * sin_r + c * q))
}

#[cfg(test)]
mod tests {
    // The expectations are the platform's libm, independent of the libm crate used here.
    #![allow(clippy::disallowed_methods)]
    use super::*;

    fn ulps(a: f64, b: f64) -> f64 {
        // Distance in units of the larger magnitude's last place, with a floor for values near 0.
        (a - b).abs() / (f64::EPSILON * a.abs().max(b.abs()).max(1e-3))
    }

    #[test]
    fn agrees_with_libm_to_a_few_ulps() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut worst: f64 = 0.0;
        for i in 0..1_000_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            // Mesh phases: up to 1e6 rad, plus points near the table's nodes.
            let x = if i % 4 == 0 {
                (u * 2e4).round() * TAU / 64.0 + (u - 0.5) * 1e-9
            } else {
                (u - 0.5) * 2e6 / (1.0 + f64::from(i % 7) * 100.0)
            };
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max(ulps(s, s0)).max(ulps(c, c0));
        }
        assert!(worst <= 3.0, "worst error {worst} ulp");
    }

    #[test]
    fn exact_at_special_points_and_falls_back_beyond_the_limit() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(std::f64::consts::FRAC_PI_2);
        assert!((s - 1.0).abs() < 1e-16 && c.abs() < 1e-16);
        for x in [2e8, -3e9, f64::INFINITY, f64::NAN] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = sin_cos_any(x);
            assert!(s.to_bits() == s0.to_bits() && c.to_bits() == c0.to_bits(), "{x}");
            let (s1, c1) = x.sin_cos();
            assert!(
                ulps(s, s1) <= 1.0 && ulps(c, c1) <= 1.0 || x.is_nan() || x.is_infinite(),
                "{x}"
            );
        }
    }
}
