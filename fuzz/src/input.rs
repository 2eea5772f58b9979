//! The bytes that make a sequence's choices, and the values they choose among: the
//! special reals, the edges of the model's range (issue 29), huge counts.

use std::ffi::{c_int, c_uint};
use wormgear::fmu::variables;

/// A count no array is that long: passed only where the call must be refused before it
/// reads anything (an illegal call), or with NULL arrays.
pub(crate) const HUGE_N: usize = 1 << 40;

/// The bytes that make the choices; zeros once exhausted (the sequence then ends).
pub struct Input<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Input<'a> {
    pub fn new(data: &'a [u8]) -> Input<'a> {
        Input { data, at: 0 }
    }

    /// The bytes not read yet, as an input of their own.
    pub(crate) fn rest(&self) -> Input<'a> {
        Input {
            data: self.data,
            at: self.at,
        }
    }

    pub(crate) fn exhausted(&self) -> bool {
        self.at >= self.data.len()
    }

    pub(crate) fn byte(&mut self) -> u8 {
        let b = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }

    pub(crate) fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.byte(), self.byte(), self.byte(), self.byte()])
    }

    pub(crate) fn below(&mut self, n: usize) -> usize {
        if n <= 1 { 0 } else { self.u32() as usize % n }
    }

    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        f64::from(self.u32()) / 4_294_967_296.0
    }

    pub(crate) fn percent(&mut self, p: u8) -> bool {
        self.byte() % 100 < p
    }

    pub(crate) fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }

    /// Log-uniform in [lo, hi].
    pub(crate) fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let ln = wormgear::trig::ln;
        wormgear::trig::exp(ln(lo) + self.unit() * (ln(hi) - ln(lo)))
    }
}

pub(crate) const SPECIAL_REALS: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    5e-324,
    2.2e-308,
    1e308,
    -1e308,
    1e300,
    -1.0,
    1e-300,
];

/// Values that take the model to the edges of its range, by variable (issue 29): a torque
/// nothing balances (in shaft-angle mode the worm then runs away, and a step must end in
/// fmi2Discard once the speed leaves what the model resolves), and largest steps the solver
/// cannot use (refused when set, with the smallest usable value), or just can.
pub(crate) fn edge_values(name: &str) -> &'static [f64] {
    match name {
        "input_torque" | "load_torque" => &[1e6, -1e6, 1e8],
        "solver_max_step" => &[1e-12, 1e-310, 1.5e-9, 1e-6],
        _ => &[],
    }
}

/// The values a sequence sets first, on its happy path, to reach an edge of the model's range
/// (issue 29): shaft-angle mode with a torque nothing balances (the worm runs away, and the
/// step that takes it beyond the resolvable speed must end in a discard), or a largest step
/// the solver cannot use (refused where it is set). Random values reach neither often enough:
/// each needs two settings and steps after them.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Edge {
    /// An Integer (FMI 3.0: Int64 enumeration) to set: excitation_mode = 2.
    pub(crate) integer: Option<(c_uint, c_int)>,
    /// A Real to set.
    pub(crate) real: Option<(c_uint, f64)>,
    /// A runaway: in Model Exchange the importer's states carry it (the worm's rotation
    /// rate, state 14, set far beyond its scale now and then).
    pub(crate) runaway: bool,
}

impl Edge {
    /// One in eight sequences runs away, one in twenty-five sets a tiny largest step.
    pub(crate) fn draw(input: &mut Input) -> Edge {
        let vr = |name: &str| {
            variables::variables()
                .iter()
                .find(|v| v.name == name)
                .expect("a variable of the table")
                .value_reference
        };
        match input.below(100) {
            0..=11 => Edge {
                integer: Some((variables::VR_EXCITATION, 2)),
                real: Some((vr("input_torque"), input.pick(&[1e8, -1e8]))),
                runaway: true,
            },
            12..=15 => Edge {
                integer: None,
                real: Some((vr("solver_max_step"), input.pick(edge_values("solver_max_step")))),
                runaway: false,
            },
            _ => Edge::default(),
        }
    }

    /// The setter still to call, if any.
    pub(crate) fn pending(&self, integer: &'static str, real: &'static str) -> Option<&'static str> {
        if self.integer.is_some() {
            Some(integer)
        } else if self.real.is_some() {
            Some(real)
        } else {
            None
        }
    }
}

/// A `solver_max_step` below the smallest any parameter set can use (2π / (ω_n 1e5) with
/// ω_n at most 1e8 rad/s): it must be refused when set.
pub(crate) fn unusable_max_step(vr: c_uint, value: f64) -> bool {
    let name = variables::variables()
        .iter()
        .find(|v| v.value_reference == vr)
        .map(|v| v.name.as_str());
    name == Some("solver_max_step") && value > 0.0 && value < 1e-300
}

/// The largest mesh frequency the model resolves (`fmi2SetReal` refuses a prescribed one
/// beyond it; a shaft-angle run that reaches it ends its step in fmi2Discard).
pub(crate) const MAX_OMEGA: f64 = wormgear::params::limits::MAX_OMEGA;
