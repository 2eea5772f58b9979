//! The generalised coordinates of the pair and the layout of its state vector, which the
//! parameters (naming the support of each coordinate), the model and every output share.

use crate::ode::Vector;

/// Degrees of freedom: three translations of each body, and the two rotations.
pub const DOF: usize = 8;
/// The state: the coordinates, then their τ-derivatives.
pub const STATE_DIM: usize = 2 * DOF;
pub type State = Vector<STATE_DIM>;

/// Names of the generalised coordinates, in state order.
pub const COORDINATES: [&str; DOF] = ["x1", "y1", "z1", "x2", "y2", "z2", "u1", "u2"];
