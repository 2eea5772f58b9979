//! Helpers shared by the integration tests.
#![allow(dead_code)]
// Independent expectations use the platform's libm (clippy.toml).
#![allow(clippy::disallowed_methods)]

/// A small deterministic generator (SplitMix64), so that "random" test states are
/// reproducible without a dependency.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Least-squares slope of log(err) against log(h).
pub fn loglog_slope(h: &[f64], err: &[f64]) -> f64 {
    let xs: Vec<f64> = h.iter().map(|v| v.ln()).collect();
    let ys: Vec<f64> = err.iter().map(|v| v.ln()).collect();
    let n = xs.len() as f64;
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// The conservative set-up of docs/model.md §7: `p` with every damping, the stiffness
/// fluctuation, the transmission error and the loads at zero.
pub fn conservative(p: wormgear::Params) -> wormgear::Params {
    wormgear::Params {
        mesh_damping_ratio: 0.0,
        support_damping_ratio: 0.0,
        worm_torsional_damping_ratio: 0.0,
        wheel_torsional_damping_ratio: 0.0,
        mesh_stiffness_fluctuation: 0.0,
        transmission_error_amplitude: 0.0,
        input_torque: 0.0,
        load_torque: 0.0,
        ..p
    }
}
