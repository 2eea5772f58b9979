//! A continuation's branch.csv (one row per orbit of every branch, the refined special
//! points in their place along the branch) and special_points.csv (one row per special
//! point).
//!
//! Columns without a unit suffix are dimensionless: ω, xn and the state in units of b_c, the
//! state's rates per unit τ = ω_n t. The continuation parameter comes first, by its name
//! (`omega`, or an SI parameter at the fixed ω of the `omega` column); `worm_rpm` and
//! `mesh_hz` give ω in engineers' units. Multipliers are listed by decreasing modulus, each
//! as a modulus and an argument (radians, in (−π, π]).

use super::{CsvTable, num};
use crate::orbits::branch::{Branch, Ending};
use crate::orbits::corrector::BranchPoint;
use crate::orbits::diagram::Diagram;
use crate::orbits::problem::Parameter;
use crate::orbits::special::SpecialPoint;
use nalgebra::Complex;
use wormgear::dof::{COORDINATES, STATE_DIM};
use wormgear::params::Params;

/// The multipliers across the rotations' neutral direction.
const MULTIPLIERS: usize = STATE_DIM - 1;

/// An argument without the sign of a zero (a real positive multiplier has argument 0).
fn arg(m: &Complex<f64>) -> f64 {
    let a = m.arg();
    if a == 0.0 { 0.0 } else { a }
}

fn units_header(parameter: &Parameter) -> Vec<String> {
    let mut h = Vec::new();
    if let Parameter::Si { .. } = parameter {
        h.push("omega".into());
    }
    h.extend(["worm_rpm".into(), "mesh_hz".into()]);
    h
}

fn units(params: &Params, parameter: &Parameter, lambda: f64) -> Vec<String> {
    let omega = match parameter {
        Parameter::Omega => lambda,
        Parameter::Si { omega, .. } => *omega,
    };
    // Engineers' units of the parameters at this point (ω_n may depend on an SI parameter).
    let p = parameter
        .apply(params, lambda)
        .map(|(p, _)| p)
        .unwrap_or_else(|_| params.clone());
    let (rpm, hz) = p.engineering_units(omega);
    let mut v = Vec::new();
    if let Parameter::Si { .. } = parameter {
        v.push(omega.to_string());
    }
    v.extend([rpm.to_string(), hz.to_string()]);
    v
}

fn branch_header(parameter: &Parameter) -> Vec<String> {
    let mut h: Vec<String> = [
        parameter.name(),
        "branch",
        "period",
        "kind",
        "stable",
        "unstable_multipliers",
    ]
    .iter()
    .map(ToString::to_string)
    .collect();
    h.extend(["xn", "xn_min", "xn_max", "impacts_drive", "impacts_back"].map(String::from));
    h.extend(COORDINATES.iter().map(ToString::to_string));
    h.extend(COORDINATES.iter().map(|c| format!("{c}_dot")));
    for i in 1..=MULTIPLIERS {
        h.push(format!("mu{i}_modulus"));
        h.push(format!("mu{i}_argument"));
    }
    h.extend(["liouville_error", "residual", "newton_iterations"].map(String::from));
    h.extend(units_header(parameter));
    h
}

fn point_row(params: &Params, parameter: &Parameter, b: &Branch, p: &BranchPoint, kind: &str) -> Vec<String> {
    let mut v = vec![
        p.lambda.to_string(),
        b.id.to_string(),
        b.period.to_string(),
        kind.to_string(),
        p.stable().to_string(),
        p.unstable_count().to_string(),
        num(p.profile.section_xn[0]),
        num(p.profile.xn_min),
        num(p.profile.xn_max),
        p.profile.impacts[0].to_string(),
        p.profile.impacts[1].to_string(),
    ];
    v.extend(p.y().iter().map(ToString::to_string));
    for m in &p.multipliers {
        v.push(m.norm().to_string());
        v.push(arg(m).to_string());
    }
    v.extend([num(p.liouville_error), num(p.residual), p.newton_iterations.to_string()]);
    v.extend(units(params, parameter, p.lambda));
    v
}

/// The label of a branch's own point `i`: where it was born or ended.
fn end_label(b: &Branch, i: usize) -> &'static str {
    let last = i + 1 == b.points.len();
    match (i, last) {
        (0, _) if b.parent.is_some() => "PD",
        (0, _) if matches!(b.start_ending, Some(Ending::Bound(_))) => "EP",
        (_, true) if matches!(b.ending, Ending::Bound(_)) => "EP",
        (_, true) if b.ending == Ending::Collapsed => "PD",
        _ => "",
    }
}

/// branch.csv: every branch's points in order, each refined special point after the point
/// it was found after. A collapse is the last point of its branch (labelled PD: it is the
/// period doubling of the branch of half the period), not a row of its own.
pub fn branch_csv(params: &Params, parameter: &Parameter, d: &Diagram) -> String {
    let mut t = CsvTable::new(branch_header(parameter));
    for b in &d.branches {
        for (i, p) in b.points.iter().enumerate() {
            t.row(point_row(params, parameter, b, p, end_label(b, i)));
            for sp in b.special_after(i) {
                t.row(point_row(params, parameter, b, &sp.point, sp.kind.label()));
            }
        }
    }
    t.text()
}

fn special_header(parameter: &Parameter) -> Vec<String> {
    let mut h: Vec<String> = [
        "kind",
        parameter.name(),
        "branch",
        "period",
        "multiplier_modulus",
        "multiplier_argument",
        "surface",
        "refined_to",
        "xn",
        "xn_min",
        "xn_max",
        "stable_before",
        "stable_after",
    ]
    .iter()
    .map(ToString::to_string)
    .collect();
    h.extend(units_header(parameter));
    h
}

fn special_row(params: &Params, parameter: &Parameter, b: &Branch, sp: &SpecialPoint) -> Vec<String> {
    let p = &sp.point;
    let (modulus, argument) = sp
        .multiplier
        .map(|m| (m.norm().to_string(), arg(&m).to_string()))
        .unwrap_or_default();
    let mut v = vec![
        sp.kind.label().to_string(),
        p.lambda.to_string(),
        b.id.to_string(),
        b.period.to_string(),
        modulus,
        argument,
        sp.kind.surface_label(),
        format!("{:.1e}", sp.refined_to),
        num(p.profile.section_xn[0]),
        num(p.profile.xn_min),
        num(p.profile.xn_max),
        sp.stable_before.to_string(),
        sp.stable_after.to_string(),
    ];
    v.extend(units(params, parameter, p.lambda));
    v
}

/// special_points.csv: one row per special point (a collapse is the period doubling of the
/// branch of half the period, listed there).
pub fn special_points_csv(params: &Params, parameter: &Parameter, d: &Diagram) -> String {
    let mut t = CsvTable::new(special_header(parameter));
    for (b, sp) in d.special_points() {
        t.row(special_row(params, parameter, b, sp));
    }
    t.text()
}
