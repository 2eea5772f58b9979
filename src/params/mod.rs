//! SI parameters (docs/model.md §5) and their dimensionless groups (§4):
//! - [`table`]: the one table of parameters (name, symbol, unit, default, rule,
//!   description), the [`Params`] struct it makes, and setting, reading and validating it;
//! - [`groups`]: the dimensionless [`Groups`] of a parameter set, and the ranges of a model
//!   that can run ([`limits`]).

pub mod groups;
pub mod table;

pub use groups::{Groups, limits};
pub use table::*;
