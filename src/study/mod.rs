//! Studies built on the simulation API: Poincaré sections, period and chaos classification
//! ([`analysis`]), adaptive settling ([`settle`]) and bifurcation sweeps with continuation
//! ([`bifurcation`]).

pub mod analysis;
pub mod bifurcation;
pub mod settle;
