//! # wormgear-study
//!
//! Studies of the worm-gear model of the `wormgear` crate: bifurcation sweeps with
//! continuation, regime maps, their figures and their saved files. The CLI (`wormgear-cli`)
//! and the Python package both run these, so that they give the same bytes.
//!
//! Every module uses only modules above it in this list:
//! - [`analysis`], [`settle`]: one point's classification (re-exported from `wormgear`,
//!   where the C API's `wg_bifurcation_point` needs them).
//! - [`params_file`]: parameters as TOML, and the shipped presets.
//! - [`settings`]: the settings of a sweep, declared once (names, defaults, help).
//! - [`bifurcation`]: sweeps along ω or a parameter with continuation, and the detection of
//!   grazing, jumps, period doubling and chaos.
//! - [`regime`]: regime maps, ω against one more parameter, a column at a time.
//! - [`orbits`]: periodic orbits by shooting, their Floquet multipliers, and their
//!   continuation with folds, period doublings, Neimark–Sacker points and grazings.
//! - [`curves`]: curves of special points in a plane of two parameters, and an operating
//!   point's design margins.
//! - [`calibrate`]: free parameters fitted so that special points land on targets.
//! - [`plot`]: every figure, PNG and SVG from one drawing function.
//! - [`files`]: the saved files, one type each: run.toml, resume.toml, the sweep CSVs, the
//!   map's files, a continuation's branch.csv and special_points.csv.

#![forbid(unsafe_code)]

pub use wormgear::{analysis, settle};

pub mod bifurcation;
pub mod calibrate;
pub mod curves;
pub mod files;
pub mod orbits;
pub mod params_file;
pub mod plot;
pub mod regime;
pub mod settings;

/// The version of the library that computed the results (every output says it).
pub const VERSION: &str = wormgear::VERSION;

/// The git commit this crate was built from (`-modified` when the tree had uncommitted
/// changes; `unknown` outside a git checkout), for the provenance of every saved file.
pub const COMMIT: &str = env!("WORMGEAR_GIT_COMMIT");
