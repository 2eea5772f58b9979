//! A continuation's files, written the same by the CLI's `wormgear continue` and by
//! Python's `wormgear.continuation(out=...)`: branch.csv and special_points.csv, the
//! two-way sweep's points and summary (sweep_points.csv, sweep_summary.csv) and the figure
//! (continuation.png and .svg). run.toml is the caller's ([`super::run_record`]).

use super::sweep_csv::{self, Abscissa};
use super::{FileError, branch_csv, write};
use crate::bifurcation::SweepPoint;
use crate::orbits::diagram::{Diagram, Spec};
use crate::orbits::problem::Parameter;
use crate::plot;
use crate::plot::continuation::{ContinuationFigure, continuation};
use std::path::{Path, PathBuf};
use wormgear::params::Params;

/// A continuation's tables as text: branch.csv, special_points.csv, and the sweep's
/// points.csv and summary.csv (None without a sweep).
pub struct Tables {
    pub branch: String,
    pub special_points: String,
    pub sweep: Option<(String, String)>,
}

impl Tables {
    pub fn of(p: &Params, parameter: &Parameter, d: &Diagram, sweep: &[SweepPoint]) -> Self {
        let x = match parameter {
            Parameter::Omega => Abscissa::Omega,
            Parameter::Si { name, omega, .. } => Abscissa::Parameter { name, omega: *omega },
        };
        Tables {
            branch: branch_csv::branch_csv(p, parameter, d),
            special_points: branch_csv::special_points_csv(p, parameter, d),
            sweep: (!sweep.is_empty()).then(|| sweep_csv::write(p, sweep, x)),
        }
    }
}

/// Writes the files into `dir` (which must exist): the tables `t` of `d` (and of the sweep,
/// when there is one) and the figure. Returns the paths written.
pub fn write_files(
    dir: &Path,
    p: &Params,
    spec: &Spec,
    (d, sweep, t): (&Diagram, &[SweepPoint], &Tables),
) -> Result<Vec<PathBuf>, FileError> {
    let parameter = &spec.parameter;
    let mut written = vec![
        write(dir.join("branch.csv"), &t.branch)?,
        write(dir.join("special_points.csv"), &t.special_points)?,
    ];
    if let Some((points_csv, summary_csv)) = &t.sweep {
        written.push(write(dir.join("sweep_points.csv"), points_csv)?);
        written.push(write(dir.join("sweep_summary.csv"), summary_csv)?);
    }
    let title = format!(
        "Periodic orbits continued in {}, {}",
        parameter.name(),
        wormgear::params::changed_parameters(p)
    );
    let x_desc = match parameter {
        Parameter::Omega => plot::OMEGA_AXIS.to_string(),
        Parameter::Si { name, unit, omega } => format!("{name} [{unit}] at omega = {omega}"),
    };
    let png = dir.join("continuation.png");
    // The backlash draws the contact lines; parameters that ran have it.
    let b = p.groups().map_err(|e| plot::PlotError {
        path: png.clone(),
        reason: e.to_string(),
    })?;
    let figure = ContinuationFigure {
        title: &title,
        x_desc: &x_desc,
        b: b.b,
        range: spec.range,
    };
    continuation(&png, d, sweep, &figure)?;
    written.push(png.clone());
    written.push(plot::svg_path(&png));
    Ok(written)
}

/// The special points listed (a collapse is its parent's period doubling, listed there).
pub fn special_count(d: &Diagram) -> usize {
    d.special_points().count()
}

/// The special points as a text table (the CLI prints it): kind, parameter, branch, period,
/// the multiplier that crossed (modulus, |argument|) and, for a grazing, the surface.
pub fn special_table(d: &Diagram, name: &str) -> String {
    let mut s = format!(
        "{:<4} {:>14} {:>7} {:>7} {:>22} {}\n",
        "kind", name, "branch", "period", "multiplier (|mu|, arg)", "surface"
    );
    for (b, sp) in d.special_points() {
        let mu = sp
            .multiplier
            .map_or(String::new(), |m| format!("{:.6}, {:.4}", m.norm(), m.arg().abs()));
        s.push_str(&format!(
            "{:<4} {:>14.8} {:>7} {:>7} {:>22} {}\n",
            sp.kind.label(),
            sp.point.lambda,
            b.id,
            b.period,
            mu,
            sp.kind.surface_label()
        ));
    }
    s
}
