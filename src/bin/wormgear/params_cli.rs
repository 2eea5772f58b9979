//! Parameters from the command line: `--params FILE` (TOML) then `--set name=value`.

use crate::error::{CliError, io, usage};
use std::path::Path;
use wormgear::params::{Formulation, PARAMETERS, Params};

fn valid_names() -> String {
    let mut v: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
    v.push("formulation");
    v.join(", ")
}

fn set_one(p: &mut Params, name: &str, value: &str, origin: &str) -> Result<(), CliError> {
    if name == "formulation" {
        p.formulation = Formulation::from_name(value)
            .or_else(|| value.parse::<i32>().ok().and_then(Formulation::from_code))
            .ok_or_else(|| {
                usage(format!(
                    "{origin}: formulation `{value}` must be newton-consistent (1) or seed-literal (2)"
                ))
            })?;
        return Ok(());
    }
    if !PARAMETERS.iter().any(|s| s.name == name) {
        return Err(usage(format!(
            "{origin}: unknown parameter `{name}`; valid names are: {}",
            valid_names()
        )));
    }
    let v: f64 = value
        .trim()
        .parse()
        .map_err(|_| usage(format!("{origin}: `{name}` = `{value}` is not a number")))?;
    p.set(name, v).map_err(|e| usage(format!("{origin}: {e}")))
}

/// Applies a TOML file of `name = value` pairs; returns the names it set.
pub fn apply_file(p: &mut Params, path: &Path) -> Result<Vec<String>, CliError> {
    let text = std::fs::read_to_string(path).map_err(io("read", path))?;
    apply_toml(p, &text, &path.display().to_string())
}

/// Applies TOML text of `name = value` pairs (`origin` names it in errors); returns the
/// names it set.
pub fn apply_toml(p: &mut Params, text: &str, origin: &str) -> Result<Vec<String>, CliError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e| usage(format!("{origin}: invalid TOML: {e}")))?;
    let mut names = Vec::new();
    for (k, v) in &table {
        let value = match v {
            toml::Value::Float(f) => f.to_string(),
            toml::Value::Integer(i) => i.to_string(),
            toml::Value::String(s) => s.clone(),
            other => {
                return Err(usage(format!(
                    "{origin}: `{k}` has a {} value; numbers expected",
                    other.type_str()
                )));
            }
        };
        set_one(p, k, &value, origin)?;
        names.push(k.clone());
    }
    Ok(names)
}

/// Applies `name=value` assignments; returns the names they set.
pub fn apply_sets(p: &mut Params, sets: &[String]) -> Result<Vec<String>, CliError> {
    let mut names = Vec::new();
    for s in sets {
        let (k, v) = s
            .split_once('=')
            .ok_or_else(|| usage(format!("--set `{s}`: expected name=value")))?;
        set_one(p, k.trim(), v.trim(), "--set")?;
        names.push(k.trim().to_string());
    }
    Ok(names)
}

/// The presets shipped with the binary: (name, TOML text).
pub const PRESETS: &[(&str, &str)] = &[("seed", include_str!("../../../presets/seed.toml"))];

/// The TOML text of a preset.
pub fn preset(name: &str) -> Result<&'static str, CliError> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
            usage(format!("unknown preset `{name}`; presets: {}", names.join(", ")))
        })
}

/// Parses `MIN:MAX:POINTS`.
pub fn parse_range(s: &str) -> Result<(f64, f64, usize), CliError> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad = || {
        usage(format!(
            "--omega `{s}`: expected MIN:MAX:POINTS, e.g. 0.1:2.5:1000, with 0 < MIN < MAX and POINTS >= 2"
        ))
    };
    if parts.len() != 3 {
        return Err(bad());
    }
    let min: f64 = parts[0].parse().map_err(|_| bad())?;
    let max: f64 = parts[1].parse().map_err(|_| bad())?;
    let n: usize = parts[2].parse().map_err(|_| bad())?;
    if !(min.is_finite() && max.is_finite() && min > 0.0 && max > min && n >= 2) {
        return Err(bad());
    }
    Ok((min, max, n))
}
