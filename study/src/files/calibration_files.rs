//! The files of `wormgear calibrate`:
//!
//! - `calibrated.toml`: the fitted parameters, every one of them (load it with `--params`);
//! - `targets.csv`: `kind`, `order`, `target`, `achieved`, `residual` ((achieved − target) /
//!   target);
//! - `free_parameters.csv`: `name`, `unit`, `start`, `fitted`, `lower`, `upper`, `active`
//!   (`lower`, `upper` or empty: the bound the fit ends on);
//! - `sensitivity.csv`: ∂ω/∂p of each target (rows) to each free parameter (columns, ω per
//!   the parameter's unit) at the fit;
//! - `iterations.csv`: each accepted Levenberg–Marquardt iteration's values, cost, largest
//!   residual and damping.
//!
//! The sensitivities' condition number and why the fit stopped are in run.toml.

use super::{CsvTable, FileError, write};
use crate::calibrate::{Calibration, CalibrationSpec};
use std::path::{Path, PathBuf};
use wormgear::params::Params;

fn active(a: (bool, bool)) -> &'static str {
    match a {
        (true, _) => "lower",
        (_, true) => "upper",
        _ => "",
    }
}

/// The tables as text: targets.csv, free_parameters.csv, sensitivity.csv, iterations.csv.
pub fn tables(spec: &CalibrationSpec, c: &Calibration) -> [String; 4] {
    let mut t = CsvTable::new(
        ["kind", "order", "target", "achieved", "residual"]
            .map(String::from)
            .to_vec(),
    );
    for ((tg, a), r) in spec.targets.iter().zip(&c.achieved).zip(&c.residuals) {
        t.row(vec![
            tg.kind.label().into(),
            tg.order.to_string(),
            tg.value.to_string(),
            a.to_string(),
            r.to_string(),
        ]);
    }
    let mut f = CsvTable::new(
        ["name", "unit", "start", "fitted", "lower", "upper", "active"]
            .map(String::from)
            .to_vec(),
    );
    for (i, fp) in spec.free.iter().enumerate() {
        let unit = Params::spec(fp.name).map_or("", |s| s.unit);
        f.row(vec![
            fp.name.into(),
            unit.into(),
            c.start[i].to_string(),
            c.values[i].to_string(),
            fp.lo.to_string(),
            fp.hi.to_string(),
            active(c.active[i]).into(),
        ]);
    }
    let mut h = vec!["kind".to_string(), "order".to_string()];
    h.extend(spec.free.iter().map(|fp| fp.name.to_string()));
    let mut s = CsvTable::new(h);
    for (i, tg) in spec.targets.iter().enumerate() {
        let mut row = vec![tg.kind.label().to_string(), tg.order.to_string()];
        row.extend((0..spec.free.len()).map(|j| c.sensitivity[(i, j)].to_string()));
        s.row(row);
    }
    let mut h = vec!["iteration".to_string()];
    h.extend(spec.free.iter().map(|fp| fp.name.to_string()));
    h.extend(["cost", "max_residual", "damping"].map(String::from));
    let mut it = CsvTable::new(h);
    for (k, i) in c.iterations.iter().enumerate() {
        let mut row = vec![k.to_string()];
        row.extend(i.values.iter().map(ToString::to_string));
        row.extend([i.cost.to_string(), i.max_residual.to_string(), i.damping.to_string()]);
        it.row(row);
    }
    [t.text(), f.text(), s.text(), it.text()]
}

/// calibrated.toml: a header saying what was fitted, then every parameter.
pub fn calibrated_toml(spec: &CalibrationSpec, c: &Calibration) -> String {
    let mut s = String::from("# Fitted by `wormgear calibrate` (wormgear ");
    s.push_str(&format!("{}, {}): ", crate::VERSION, crate::COMMIT));
    s.push_str(if c.converged { "converged" } else { "NOT converged" });
    s.push_str(&format!(" ({}).\n# Free: ", c.reason));
    let free: Vec<String> = spec
        .free
        .iter()
        .zip(&c.values)
        .map(|(f, v)| format!("{} = {v}", f.name))
        .collect();
    s.push_str(&free.join(", "));
    s.push_str("\n# Targets (omega): ");
    let t: Vec<String> = spec
        .targets
        .iter()
        .zip(&c.achieved)
        .map(|(t, a)| format!("{}#{} {} -> {a}", t.kind.label(), t.order, t.value))
        .collect();
    s.push_str(&t.join(", "));
    s.push_str("\n\n");
    s.push_str(&c.params.to_toml());
    s
}

/// Writes the files into `dir` (which must exist). Returns the paths written.
pub fn write_files(dir: &Path, spec: &CalibrationSpec, c: &Calibration) -> Result<Vec<PathBuf>, FileError> {
    let [targets, free, sensitivity, iterations] = tables(spec, c);
    Ok(vec![
        write(dir.join("calibrated.toml"), &calibrated_toml(spec, c))?,
        write(dir.join("targets.csv"), &targets)?,
        write(dir.join("free_parameters.csv"), &free)?,
        write(dir.join("sensitivity.csv"), &sensitivity)?,
        write(dir.join("iterations.csv"), &iterations)?,
    ])
}
