//! Studies built on the simulation API: Poincaré sections, period and chaos classification
//! ([`analysis`]), adaptive settling ([`settle`]) and bifurcation sweeps with continuation
//! ([`bifurcation`]), and regime maps of ω against one more parameter ([`regime`]).

pub mod analysis;
pub mod bifurcation;
pub mod regime;
pub mod settle;
