//! The plane a curve lives in: two axes, each the dimensionless mesh frequency ω or one SI
//! parameter of [`wormgear::params::PARAMETERS`], with their ranges (the box). Where
//! neither axis is ω, the plane is taken at a fixed ω.
//!
//! The unknowns of a curve hold each axis scaled by its range's length (x / (x_hi − x_lo)),
//! so that one unit of arclength crosses the box along either axis and the state's unit
//! (b_c) alike.

use crate::orbits::problem::Parameter;
use wormgear::error::{Error, Result};
use wormgear::params::Params;

/// One axis of the plane.
#[derive(Clone, Debug, PartialEq)]
pub enum Axis {
    Omega,
    Si { name: &'static str, unit: &'static str },
}

impl Axis {
    /// An axis by its name: `omega`, or an SI parameter's.
    pub fn named(name: &str) -> Result<Self> {
        if name == "omega" {
            return Ok(Self::Omega);
        }
        if name == "worm_speed" {
            return Err(Error::InvalidArgument(
                "worm_speed is omega in engineers' units: use the omega axis".into(),
            ));
        }
        let spec = Params::spec(name)?;
        Ok(Self::Si {
            name: spec.name,
            unit: spec.unit,
        })
    }

    /// The name in files and on the CLI.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Omega => "omega",
            Self::Si { name, .. } => name,
        }
    }

    /// Its unit (`1`: dimensionless).
    pub fn unit(&self) -> &'static str {
        match self {
            Self::Omega => "1",
            Self::Si { unit, .. } => unit,
        }
    }
}

/// Which axis: the first (x, horizontal in the figures) or the second (y).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    X,
    Y,
}

impl Side {
    pub fn index(self) -> usize {
        match self {
            Side::X => 0,
            Side::Y => 1,
        }
    }
}

/// The plane and its box.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    pub x: Axis,
    pub y: Axis,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// The fixed ω of a plane of two SI parameters (None when an axis is ω).
    pub omega: Option<f64>,
}

fn check_range(axis: &Axis, (lo, hi): (f64, f64)) -> Result<()> {
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(Error::InvalidOption {
            field: "range",
            reason: format!("{} = {lo}:{hi} must be finite with MIN < MAX", axis.name()),
        });
    }
    if *axis == Axis::Omega && lo <= 0.0 {
        return Err(Error::InvalidOption {
            field: "range",
            reason: format!("omega = {lo}:{hi}: MIN must be > 0"),
        });
    }
    Ok(())
}

impl Plane {
    /// The plane (ω, `parameter`) over the box `omega` × `range`.
    pub fn omega_and(parameter: &str, omega: (f64, f64), range: (f64, f64)) -> Result<Self> {
        Self::new(Axis::Omega, Axis::named(parameter)?, (omega, range), None)
    }

    /// A plane of two axes; `omega` is the fixed ω when neither is ω (and must be None
    /// otherwise).
    pub fn new(x: Axis, y: Axis, (x_range, y_range): ((f64, f64), (f64, f64)), omega: Option<f64>) -> Result<Self> {
        if x == y {
            return Err(Error::InvalidArgument(format!(
                "the plane's two axes are both {}",
                x.name()
            )));
        }
        if x != Axis::Omega && y == Axis::Omega {
            return Err(Error::InvalidArgument(
                "omega is the plane's first axis (x), the parameter its second".into(),
            ));
        }
        check_range(&x, x_range)?;
        check_range(&y, y_range)?;
        match (x == Axis::Omega, omega) {
            (true, Some(w)) => {
                return Err(Error::InvalidArgument(format!(
                    "omega is an axis of the plane: a fixed omega ({w}) means nothing"
                )));
            }
            (false, None) => {
                return Err(Error::InvalidArgument(
                    "a plane of two SI parameters needs the fixed omega it is taken at".into(),
                ));
            }
            (false, Some(w)) if !(w.is_finite() && w > 0.0) => {
                return Err(Error::InvalidArgument(format!("omega = {w} must be finite and > 0")));
            }
            _ => {}
        }
        Ok(Self {
            x,
            y,
            x_range,
            y_range,
            omega,
        })
    }

    /// The axis on `side`.
    pub fn axis(&self, side: Side) -> &Axis {
        match side {
            Side::X => &self.x,
            Side::Y => &self.y,
        }
    }

    /// The range on `side`.
    pub fn range(&self, side: Side) -> (f64, f64) {
        match side {
            Side::X => self.x_range,
            Side::Y => self.y_range,
        }
    }

    /// The length of the range on `side`: the axis's scale in the unknowns.
    pub fn scale(&self, side: Side) -> f64 {
        let (lo, hi) = self.range(side);
        hi - lo
    }

    /// The parameters and the dimensionless ω at the point (x, y) of the plane.
    pub fn apply(&self, base: &Params, x: f64, y: f64) -> Result<(Params, f64)> {
        let mut p = base.clone();
        let mut omega = self.omega.unwrap_or(f64::NAN);
        for (axis, v) in [(&self.x, x), (&self.y, y)] {
            match axis {
                Axis::Omega => omega = v,
                Axis::Si { name, .. } => p.set(name, v)?,
            }
        }
        if !(omega.is_finite() && omega > 0.0) {
            return Err(Error::InvalidArgument(format!(
                "omega = {omega} must be finite and > 0"
            )));
        }
        p.set_omega(omega)?;
        p.validate()?;
        Ok((p, omega))
    }

    /// The parameters valid at the box's four corners (checked before any work).
    pub fn validate_for(&self, base: &Params) -> Result<()> {
        for x in [self.x_range.0, self.x_range.1] {
            for y in [self.y_range.0, self.y_range.1] {
                self.apply(base, x, y).map_err(|e| Error::InvalidOption {
                    field: "range",
                    reason: format!("{} = {x}, {} = {y}: {e}", self.x.name(), self.y.name()),
                })?;
            }
        }
        Ok(())
    }

    /// The one-parameter continuation along x, with the parameters at y = `y`: what the
    /// curves start from.
    pub fn along_x(&self, base: &Params, y: f64) -> Result<(Params, Parameter)> {
        let mut p = base.clone();
        if let Axis::Si { name, .. } = self.y {
            p.set(name, y)?;
        }
        let parameter = match (&self.x, self.omega) {
            (Axis::Omega, _) => Parameter::Omega,
            (Axis::Si { name, .. }, Some(w)) => Parameter::si(name, w)?,
            (Axis::Si { .. }, None) => unreachable!("checked by Plane::new"),
        };
        Ok((p, parameter))
    }

    /// Whether (x, y) lies in the box (its edges included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.x_range.0..=self.x_range.1).contains(&x) && (self.y_range.0..=self.y_range.1).contains(&y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_is_checked_before_any_work() {
        let ok = Plane::omega_and("mesh_damping_ratio", (0.3, 2.5), (0.02, 1.5)).unwrap();
        assert_eq!(ok.scale(Side::X), 2.2);
        assert!(Plane::omega_and("no_such_parameter", (0.3, 2.5), (0.02, 1.5)).is_err());
        assert!(Plane::omega_and("mesh_damping_ratio", (0.0, 2.5), (0.02, 1.5)).is_err());
        assert!(Plane::omega_and("mesh_damping_ratio", (0.3, 2.5), (1.5, 0.02)).is_err());
        assert!(Plane::omega_and("worm_speed", (0.3, 2.5), (1.0, 2.0)).is_err());
        let two = |w| {
            Plane::new(
                Axis::named("mesh_damping_ratio").unwrap(),
                Axis::named("backlash").unwrap(),
                ((0.02, 1.5), (5e-5, 2e-4)),
                w,
            )
        };
        assert!(two(None).is_err());
        assert!(two(Some(-1.0)).is_err());
        assert!(two(Some(0.8)).is_ok());
        let base = Params::default();
        let (p, w) = two(Some(0.8)).unwrap().apply(&base, 0.5, 1e-4).unwrap();
        assert_eq!((p.mesh_damping_ratio, p.backlash, w), (0.5, 1e-4, 0.8));
        // Parameters refused at a corner are refused before any work.
        let negative = Plane::omega_and("mesh_damping_ratio", (0.3, 2.5), (-0.5, 1.0)).unwrap();
        assert!(negative.validate_for(&base).is_err());
    }
}
