//! The files of `wormgear margins` (and Python's `wormgear.margins(out=...)`):
//!
//! - `margins.csv`, one row per answer: `kind` (impact onset, jump, period doubling,
//!   torus), `along` (`omega`, the parameter's name, or `range` for what keeps the speed
//!   range free), `side` (`below`, `above`, or `free above`), `value` (where the boundary
//!   is; for `range`, the parameter value above which the range is free, empty when there is
//!   none), `distance` (from the operating point, in `unit`; for `range`, value − p0: ≤ 0
//!   when the operating point is already free), `unit`, `worm_rpm` and `distance_rpm` (ω's
//!   rows in engineers' units), `period` (of the branch it lies on), `surface` (a grazing's)
//!   and `detail` (the answer in words);
//! - the curves' files of the box ([`super::curves_files`]: curves.csv, codim2_points.csv,
//!   curve_endings.csv, curves.png/.svg, without a map).

use super::{CsvTable, FileError, curves_files, num, write};
use crate::curves::margins::{Free, Margins};
use crate::curves::plane::{Plane, Side};
use std::path::{Path, PathBuf};
use wormgear::params::Params;

/// Worm speed [rpm] at ω with the parameter at p.
fn rpm(params: &Params, plane: &Plane, omega: f64, p: f64) -> f64 {
    plane
        .apply(params, omega, p)
        .map_or(f64::NAN, |(q, w)| q.engineering_units(w).0)
}

/// margins.csv.
pub fn margins_csv(params: &Params, plane: &Plane, m: &Margins) -> String {
    let header = [
        "kind",
        "along",
        "side",
        "value",
        "distance",
        "unit",
        "worm_rpm",
        "distance_rpm",
        "period",
        "surface",
        "detail",
    ];
    let mut t = CsvTable::new(header.map(String::from).to_vec());
    let (w0, p0) = m.at;
    let (name, unit) = (plane.y.name(), plane.y.unit());
    for n in &m.nearest {
        let side = if n.above { "above" } else { "below" };
        let (along, u, at_rpm, d_rpm) = match n.along {
            Side::X => {
                let r = rpm(params, plane, n.value, p0);
                (
                    plane.x.name(),
                    plane.x.unit(),
                    r,
                    (r - rpm(params, plane, w0, p0)).abs(),
                )
            }
            Side::Y => (name, unit, rpm(params, plane, w0, n.value), f64::NAN),
        };
        t.row(vec![
            n.boundary.label().into(),
            along.into(),
            side.into(),
            n.value.to_string(),
            n.distance.to_string(),
            u.into(),
            num(at_rpm),
            num(d_rpm),
            n.period.to_string(),
            n.surface.clone(),
            format!(
                "the nearest {} {side} the operating point along {along}",
                n.boundary.label()
            ),
        ]);
    }
    for (b, free) in &m.free {
        let (value, period) = match free {
            Free::Above { value, period } => (*value, period.to_string()),
            _ => (f64::NAN, String::new()),
        };
        t.row(vec![
            b.label().into(),
            "range".into(),
            "free above".into(),
            num(value),
            num(value - p0),
            unit.into(),
            String::new(),
            String::new(),
            period,
            String::new(),
            format!(
                "{} keeps {} {}:{} free of {}",
                free.describe(name),
                plane.x.name(),
                plane.x_range.0,
                plane.x_range.1,
                b.label()
            ),
        ]);
    }
    t.text()
}

/// A unit after a number (none for a dimensionless one).
fn unit_suffix(unit: &str) -> String {
    if unit == "1" { String::new() } else { format!(" {unit}") }
}

/// The margins as the CLI prints them.
pub fn margins_table(params: &Params, plane: &Plane, m: &Margins) -> String {
    let (w0, p0) = m.at;
    let (name, unit) = (plane.y.name(), unit_suffix(plane.y.unit()));
    let rpm0 = rpm(params, plane, w0, p0);
    let mut s = format!("operating point: omega = {w0:.6} ({rpm0:.1} rpm), {name} = {p0}{unit}\n");
    for n in &m.nearest {
        let side = if n.above { "above" } else { "below" };
        let distance = match n.along {
            Side::X => format!(
                "{:.6} ({:.1} rpm)",
                n.distance,
                (rpm(params, plane, n.value, p0) - rpm0).abs()
            ),
            Side::Y => format!("{:.6}{unit}", n.distance),
        };
        s.push_str(&format!(
            "  {:<16} {side:<5} along {:<20} at {:<12.8} distance {distance}, period {}{}\n",
            n.boundary.label(),
            plane.axis(n.along).name(),
            n.value,
            n.period,
            if n.surface.is_empty() {
                String::new()
            } else {
                format!(", {}", n.surface)
            }
        ));
    }
    for (b, free) in &m.free {
        s.push_str(&format!(
            "  {} {}:{} free of {}: {}\n",
            plane.x.name(),
            plane.x_range.0,
            plane.x_range.1,
            b.label(),
            free.describe(name)
        ));
    }
    s
}

/// Writes margins.csv and the curves' files into `dir` (which must exist); `csv` is
/// [`margins_csv`]'s text. Returns the paths written.
pub fn write_files(
    dir: &Path,
    params: &Params,
    plane: &Plane,
    (m, csv, curves): (&Margins, &str, &curves_files::Tables),
) -> Result<Vec<PathBuf>, FileError> {
    let mut written = vec![write(dir.join("margins.csv"), csv)?];
    written.extend(curves_files::write_files(
        dir,
        params,
        plane,
        (&m.curves, None, curves),
    )?);
    Ok(written)
}
