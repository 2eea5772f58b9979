//! The dead zones: the force law f(X; B), its potential, the contact regions, and which
//! branch of each dead zone the forces follow. The model as written takes the branch
//! of the region the state is in ([`Actual`]): the field has kinks at the switching
//! surfaces, which the solver's event location handles. Model Exchange hands the
//! integration to the importer, whose solver must see a smooth field between events, so
//! there the branches are latched ([`Modes`]): each dead zone keeps its branch, extended
//! linearly beyond the kink, until the importer's event handling switches it (only in event
//! mode). The field is continuous across every surface, so the latching changes the
//! trajectory only by how late an event is handled.

/// Dead zone f(X; B) (docs/model.md §2): the spring force of a clearance of half-width B.
///
/// Written as x minus x clamped to [−B, B], without a branch, so that the right-hand side is
/// straight-line code that vectorizes. It is the three-case formula to the bit for every
/// finite x: x − B beyond B, x − (−B) = x + B below −B, and x − x = +0 inside.
#[inline]
pub fn dead_zone(x: f64, b: f64) -> f64 {
    let above = if x < -b { -b } else { x };
    let clamped = if above > b { b } else { above };
    x - clamped
}

/// Potential of the dead-zone spring, V(X; B) = (|X| - B)² / 2 outside the clearance.
#[inline]
pub fn dead_zone_potential(x: f64, b: f64) -> f64 {
    let d = x.abs() - b;
    if d > 0.0 { 0.5 * d * d } else { 0.0 }
}

/// Which side of the backlash the teeth are on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Contact {
    /// xn < -b: back-side flank contact.
    BackSide = -1,
    /// |xn| <= b: teeth separated.
    Separated = 0,
    /// xn > b: drive-side flank contact.
    DriveSide = 1,
}

impl Contact {
    pub fn of(xn: f64, b: f64) -> Self {
        if xn > b {
            Contact::DriveSide
        } else if xn < -b {
            Contact::BackSide
        } else {
            Contact::Separated
        }
    }
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// The dead zones: the mesh (index 0) and the six supports (1..=6, as x1, y1, z1, x2, y2, z2).
pub const ZONES: usize = 7;

/// How a dead zone's force and potential are evaluated.
pub trait Branches {
    /// The force f(x; b) of zone `k`.
    fn force(&self, k: usize, x: f64, b: f64) -> f64;
    /// Its potential V(x; b), with V' = f.
    fn potential(&self, k: usize, x: f64, b: f64) -> f64;
}

/// The branch of the region the state is in: the model as written.
pub struct Actual;

impl Branches for Actual {
    #[inline(always)]
    fn force(&self, _: usize, x: f64, b: f64) -> f64 {
        dead_zone(x, b)
    }
    #[inline(always)]
    fn potential(&self, _: usize, x: f64, b: f64) -> f64 {
        dead_zone_potential(x, b)
    }
}

/// Latched branches, one per zone: drive side (x > b: x − b), separated (0), back side
/// (x < −b: x + b), each extended beyond its kink.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Modes(pub [Contact; ZONES]);

impl Modes {
    /// The branches of the regions `x[k]` are in (`b[k]`: the half-width), and on a surface
    /// (x = ±b exactly) the branch the motion `v[k]` heads into: so that a state put exactly
    /// on a kink by an event starts on the side it goes to.
    pub fn of(x: &[f64; ZONES], v: &[f64; ZONES], b: &[f64; ZONES]) -> Modes {
        Modes(std::array::from_fn(|k| {
            let (x, v, b) = (x[k], v[k], b[k]);
            match Contact::of(x, b) {
                Contact::Separated if x == b && v > 0.0 => Contact::DriveSide,
                Contact::Separated if x == -b && v < 0.0 => Contact::BackSide,
                c => c,
            }
        }))
    }
}

impl Branches for Modes {
    #[inline]
    fn force(&self, k: usize, x: f64, b: f64) -> f64 {
        match self.0[k] {
            Contact::DriveSide => x - b,
            Contact::Separated => 0.0,
            Contact::BackSide => x + b,
        }
    }
    #[inline]
    fn potential(&self, k: usize, x: f64, b: f64) -> f64 {
        let d = self.force(k, x, b);
        0.5 * d * d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latched_branches_agree_with_the_model_in_their_region_and_extend_it_beyond() {
        let b = 0.5;
        for &(x, mode) in &[
            (0.9, Contact::DriveSide),
            (0.1, Contact::Separated),
            (-0.7, Contact::BackSide),
        ] {
            let mut m = Modes([Contact::Separated; ZONES]);
            m.0[0] = mode;
            assert_eq!(m.force(0, x, b).to_bits(), Actual.force(0, x, b).to_bits());
            assert_eq!(m.potential(0, x, b).to_bits(), Actual.potential(0, x, b).to_bits());
        }
        // Latched in contact, inside the clearance: the spring's linear extension pulls.
        let m = Modes([Contact::DriveSide; ZONES]);
        assert_eq!(m.force(0, 0.2, b), 0.2 - 0.5);
        assert_eq!(Actual.force(0, 0.2, b), 0.0);
    }

    #[test]
    fn on_a_surface_the_branch_is_where_the_motion_goes() {
        let b = [0.5; ZONES];
        let mut x = [0.0; ZONES];
        let mut v = [0.0; ZONES];
        x[0] = 0.5;
        v[0] = 1.0;
        x[1] = 0.5;
        v[1] = -1.0;
        x[2] = -0.5;
        v[2] = -2.0;
        let m = Modes::of(&x, &v, &b);
        assert_eq!(m.0[0], Contact::DriveSide);
        assert_eq!(m.0[1], Contact::Separated);
        assert_eq!(m.0[2], Contact::BackSide);
        assert_eq!(m.0[3], Contact::Separated);
    }
}
