//! One module per command. Each uses only the modules listed before it here, and the
//! crate's shared modules (`args`, `common`, `sweeps`).

pub mod bifurcation;
pub mod calibrate;
pub mod continuation;
pub mod curves;
pub mod damping;
pub mod map;
pub mod margins;
pub mod param_sweep;
pub mod resume;
pub mod simulate;
