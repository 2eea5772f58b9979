//! Figures with plotters, each written twice: PNG (bitmap backend, pure-Rust text) and SVG
//! (vector, for papers) from one generic drawing function. Text is set in DejaVu Sans,
//! embedded in the binary (the `dejavu` crate), so the plots need no system font;
//! `WORMGEAR_FONT` (a .ttf file) replaces it. One figure per file, over [`style`]:
//! - [`trajectory`]: the phase portrait and the time series of one run;
//! - [`bifurcation`](mod@bifurcation): bifurcation diagrams (one, or stacked);
//! - [`map`]: the regime map;
//! - [`continuation`]: the continued branches over the sweep;
//! - [`curves`](mod@curves): curves of special points in a plane, over the regime map.

#[macro_use]
pub mod style;
pub mod bifurcation;
pub mod continuation;
pub mod curves;
pub mod map;
pub mod trajectory;

pub use bifurcation::{Diagram, OMEGA_AXIS, bifurcation, seed_markers, stacked};
pub use map::{MapFigure, regime_map};
pub use style::{PlotError, init_font, svg_path};
pub use trajectory::{phase, time};
