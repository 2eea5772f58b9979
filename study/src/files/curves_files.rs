//! The files of a run of curves, written the same by the CLI's `wormgear continue --curves`
//! and by Python's `wormgear.curves(out=...)`:
//!
//! - `curves.csv`, one row per point of every curve, along each curve from one end to the
//!   other: `kind` (LP, PD, GR), `curve` (its number), `period`, the two axes by their names
//!   (ω dimensionless, an SI parameter in its unit), `worm_rpm` and `mesh_hz` (ω in
//!   engineers' units at that point), `surface` (a grazing's), `test_residual` (|ψ|, the
//!   special point's test function, zero on the curve) and `residual` (|G|∞, the orbit's
//!   periodicity), `unstable_multipliers` (those beyond the unit circle, the critical one
//!   not counted: 0 on a branch the physical system can settle on), `newton_iterations`;
//! - `codim2_points.csv`: `kind` (CP, TP, LPPD, PDGR, ..., EP), `curve`, `curve_kind`,
//!   `period`, the two axes, `worm_rpm`, `mesh_hz`, `detail` (which extreme a turn is,
//!   which surfaces meet, which edge is left) and `refined_to` (the last bracket, relative
//!   to the box);
//! - `curve_endings.csv`: each curve's kind, period and surface, the seed diagram (0 from
//!   the box's lower x end, 1 from its upper end) and branch it started from and where, its
//!   points, its two ends and why each ended; then the notes of what started no curve;
//! - `curves.png` and `.svg`, the curves over the regime map of the same box
//!   ([`crate::plot::curves`]), and the map's cells as `map.csv` (the map command's columns).
//!
//! run.toml is the caller's ([`super::run_record`]).

use super::{CsvTable, FileError, num, write};
use crate::curves::plane::{Axis, Plane};
use crate::curves::point::CurvePoint;
use crate::curves::run::{Curve, Curves};
use crate::orbits::special::Kind;
use crate::plot;
use crate::plot::curves::{CurvesFigure, curves as draw};
use crate::regime::RegimeMap;
use std::path::{Path, PathBuf};
use wormgear::params::Params;

/// A multiplier this far beyond the unit circle counts as unstable; the critical one lies
/// on the circle to about the corrector's tolerance.
const UNSTABLE: f64 = 1e-6;

/// ω at a point of `plane`, and its engineers' units there (NaN where the parameters are
/// refused: never on a converged point).
fn units(params: &Params, plane: &Plane, p: &CurvePoint) -> (f64, f64, f64) {
    match plane.apply(params, p.x, p.y) {
        Ok((q, omega)) => {
            let (rpm, hz) = q.engineering_units(omega);
            (omega, rpm, hz)
        }
        Err(_) => (f64::NAN, f64::NAN, f64::NAN),
    }
}

fn axes_header(plane: &Plane) -> Vec<String> {
    let mut h = vec![plane.x.name().to_string(), plane.y.name().to_string()];
    if plane.x != Axis::Omega {
        h.push("omega".into());
    }
    h.extend(["worm_rpm".into(), "mesh_hz".into()]);
    h
}

fn axes_row(params: &Params, plane: &Plane, p: &CurvePoint) -> Vec<String> {
    let (omega, rpm, hz) = units(params, plane, p);
    let mut r = vec![p.x.to_string(), p.y.to_string()];
    if plane.x != Axis::Omega {
        r.push(num(omega));
    }
    r.extend([num(rpm), num(hz)]);
    r
}

fn surface(k: Kind) -> String {
    match k {
        Kind::Grazing { .. } => k.surface_label(),
        _ => String::new(),
    }
}

/// The multipliers beyond the unit circle, the critical one (the closest to it) left out.
fn unstable_multipliers(p: &CurvePoint) -> usize {
    let critical = p
        .multipliers
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1.norm() - 1.0).abs().total_cmp(&(b.1.norm() - 1.0).abs()))
        .map(|(i, _)| i);
    p.multipliers
        .iter()
        .enumerate()
        .filter(|(i, m)| Some(*i) != critical && m.norm() > 1.0 + UNSTABLE)
        .count()
}

/// curves.csv.
pub fn curves_csv(params: &Params, c: &Curves) -> String {
    let Some(plane) = c.curves.first().map(|c| &c.system.plane) else {
        return CsvTable::new(vec!["kind".into(), "curve".into(), "period".into()]).text();
    };
    let mut h: Vec<String> = ["kind", "curve", "period"].map(String::from).to_vec();
    h.extend(axes_header(plane));
    h.extend(
        [
            "surface",
            "test_residual",
            "residual",
            "unstable_multipliers",
            "newton_iterations",
        ]
        .map(String::from),
    );
    let mut t = CsvTable::new(h);
    for curve in &c.curves {
        for p in &curve.points {
            t.row(point_row(params, curve, p));
        }
    }
    t.text()
}

fn point_row(params: &Params, curve: &Curve, p: &CurvePoint) -> Vec<String> {
    let mut r = vec![
        curve.kind().label().to_string(),
        curve.id.to_string(),
        curve.period().to_string(),
    ];
    r.extend(axes_row(params, &curve.system.plane, p));
    r.extend([
        surface(curve.kind()),
        p.test_residual.to_string(),
        p.residual.to_string(),
        unstable_multipliers(p).to_string(),
        p.newton_iterations.to_string(),
    ]);
    r
}

/// codim2_points.csv.
pub fn codim2_csv(params: &Params, plane: &Plane, c: &Curves) -> String {
    let mut h: Vec<String> = ["kind", "curve", "curve_kind", "period"].map(String::from).to_vec();
    h.extend(axes_header(plane));
    h.extend(["detail", "refined_to"].map(String::from));
    let mut t = CsvTable::new(h);
    for (curve, cp) in c.codim2_points() {
        let mut r = vec![
            cp.kind.label(curve.kind()),
            curve.id.to_string(),
            curve.kind().label().to_string(),
            curve.period().to_string(),
        ];
        r.extend(axes_row(params, plane, &cp.point));
        r.extend([cp.kind.detail(curve.kind(), plane), cp.refined_to.to_string()]);
        t.row(r);
    }
    t.text()
}

/// curve_endings.csv: each curve's start on the lower edge, its two ends and why; then the
/// notes (one row each, `curve` empty).
pub fn endings_csv(plane: &Plane, c: &Curves) -> String {
    let h = [
        "curve",
        "kind",
        "period",
        "surface",
        "seed",
        "seed_branch",
        "seed_x",
        "points",
        "first_end",
        "last_end",
    ]
    .map(String::from)
    .to_vec();
    let mut t = CsvTable::new(h);
    for curve in &c.curves {
        t.row(vec![
            curve.id.to_string(),
            curve.kind().label().to_string(),
            curve.period().to_string(),
            surface(curve.kind()),
            curve.seed.to_string(),
            curve.seed_branch.to_string(),
            curve.seed_x.to_string(),
            curve.points.len().to_string(),
            curve.endings.0.describe(plane),
            curve.endings.1.describe(plane),
        ]);
    }
    for note in &c.notes {
        let mut r = vec![String::new(); 8];
        r.extend([note.clone(), String::new()]);
        t.row(r);
    }
    t.text()
}

/// The curves' tables as text.
pub struct Tables {
    pub curves: String,
    pub codim2: String,
    pub endings: String,
    /// The map's map.csv (None without a map).
    pub map: Option<String>,
}

impl Tables {
    pub fn of(params: &Params, plane: &Plane, c: &Curves, map: Option<&RegimeMap>) -> Self {
        Tables {
            curves: curves_csv(params, c),
            codim2: codim2_csv(params, plane, c),
            endings: endings_csv(plane, c),
            map: map.map(|m| m.csv(params)),
        }
    }
}

/// An axis's label: its name, and its unit when it has one.
pub fn axis_desc(axis: &Axis) -> String {
    match axis {
        Axis::Omega => plot::OMEGA_AXIS.to_string(),
        Axis::Si { name, unit } if *unit == "1" => (*name).to_string(),
        Axis::Si { name, unit } => format!("{name} [{unit}]"),
    }
}

/// Writes the tables `t` and the figure into `dir` (which must exist). Returns the paths
/// written.
pub fn write_files(
    dir: &Path,
    params: &Params,
    plane: &Plane,
    (c, map, t): (&Curves, Option<&RegimeMap>, &Tables),
) -> Result<Vec<PathBuf>, FileError> {
    let mut written = vec![
        write(dir.join("curves.csv"), &t.curves)?,
        write(dir.join("codim2_points.csv"), &t.codim2)?,
        write(dir.join("curve_endings.csv"), &t.endings)?,
    ];
    if let Some(m) = &t.map {
        written.push(write(dir.join("map.csv"), m)?);
    }
    let at = plane.omega.map_or(String::new(), |w| format!(" at omega = {w}"));
    let title = format!(
        "Curves of special points in ({}, {}){at}, {}",
        plane.x.name(),
        plane.y.name(),
        wormgear::params::changed_parameters(params)
    );
    let (x_desc, y_desc) = (axis_desc(&plane.x), axis_desc(&plane.y));
    let figure = CurvesFigure {
        title: &title,
        plane,
        x_desc: &x_desc,
        y_desc: &y_desc,
    };
    let png = dir.join("curves.png");
    draw(&png, c, map, &figure)?;
    written.push(png.clone());
    written.push(plot::svg_path(&png));
    Ok(written)
}
