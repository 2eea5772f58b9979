//! Curves of special points in a plane of two parameters: the folds, period doublings,
//! torus points and grazings that [`crate::orbits`] finds along one parameter, each followed as its
//! parameter and a second one vary together, with the codimension-two points on the way
//! (cusps, fold–flips, turning points, kinks where a curve meets a grazing, and where a
//! curve leaves the box).
//!
//! - [`plane`]: the two axes and the box.
//! - [`system`]: the defining system of a curve (the orbit and its special point's test
//!   function) and its Jacobian.
//! - [`point`]: the corrector for one point, and the tangent.
//! - [`codim2`]: the codimension-two tests and their refinement.
//! - [`follow`]: pseudo-arclength continuation of one curve.
//! - [`run`]: every curve of a box from the one-parameter branches at its lower edge.
//! - [`margins`]: an operating point's distances to each kind of boundary, and the
//!   parameter values that keep a speed range free of each.

pub mod codim2;
pub mod follow;
pub mod margins;
pub mod plane;
pub mod point;
pub mod run;
pub mod system;
