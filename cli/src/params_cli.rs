//! Parameters from the command line: `--params FILE` (TOML) then `--set name=value`.

use crate::error::{CliError, io, usage};
use std::path::Path;
use wormgear::params::{PARAMETERS, Params};

/// The parameter name closest to a misspelled one, if any is close (Jaro-Winkler >= 0.8, or
/// the misspelling is a part of exactly one name).
pub fn did_you_mean(name: &str) -> Option<&'static str> {
    let names = PARAMETERS.iter().map(|p| p.name).chain(["formulation"]);
    let containing: Vec<&str> = names.clone().filter(|n| n.contains(name)).collect();
    if containing.len() == 1 && name.len() >= 3 {
        return Some(containing[0]);
    }
    names
        .map(|n| (strsim::jaro_winkler(name, n), n))
        .filter(|(score, _)| *score >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, n)| n)
}

/// The parameter table with the values in force (`wormgear params`).
pub fn print_params(p: &Params) {
    println!(
        "{:<30} {:>6} {:>20} {:>20}  description",
        "name", "unit", "default", "value"
    );
    for spec in PARAMETERS {
        let v = (spec.get)(p);
        println!(
            "{:<30} {:>6} {:>20} {:>20}  {}",
            spec.name, spec.unit, spec.default, v, spec.description
        );
    }
    let desc = "Equations: newton-consistent or seed-literal (docs/model.md section 3)";
    println!(
        "{:<30} {:>6} {:>20} {:>20}  {desc}",
        "formulation",
        "-",
        "newton-consistent",
        p.formulation.name()
    );
}

fn valid_names() -> String {
    let mut v: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
    v.push("formulation");
    v.join(", ")
}

fn set_one(p: &mut Params, name: &str, value: &str, origin: &str) -> Result<(), CliError> {
    if name != "formulation" && !PARAMETERS.iter().any(|s| s.name == name) {
        return Err(unknown(name, origin));
    }
    p.set_by_name(name, value)
        .map_err(|e| usage(format!("{origin}: {}", plain(&e))))
}

/// An unknown name, with the closest valid one.
fn unknown(name: &str, origin: &str) -> CliError {
    let hint = did_you_mean(name)
        .map(|n| format!(" (did you mean `{n}`?)"))
        .unwrap_or_default();
    usage(format!(
        "{origin}: unknown parameter `{name}`{hint}; valid names are: {}",
        valid_names()
    ))
}

/// The message of a library error without the "invalid argument: " prefix.
fn plain(e: &wormgear::Error) -> String {
    match e {
        wormgear::Error::InvalidArgument(m) => m.clone(),
        e => e.to_string(),
    }
}

/// Applies a TOML file of `name = value` pairs; returns the names it set.
pub fn apply_file(p: &mut Params, path: &Path) -> Result<Vec<String>, CliError> {
    let text = std::fs::read_to_string(path).map_err(io("read", path))?;
    apply_toml(p, &text, &path.display().to_string())
}

/// Applies TOML text of `name = value` pairs (`origin` names it in errors); returns the
/// names it set.
pub fn apply_toml(p: &mut Params, text: &str, origin: &str) -> Result<Vec<String>, CliError> {
    wormgear_study::params_file::apply_toml(p, text).map_err(|e| match e {
        wormgear::Error::UnknownParameter { name, .. } => unknown(&name, origin),
        e => usage(format!("{origin}: {}", plain(&e))),
    })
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

/// The TOML text of a preset.
pub fn preset(name: &str) -> Result<&'static str, CliError> {
    wormgear_study::params_file::preset_text(name).map_err(|e| usage(plain(&e)))
}

/// Parses `MIN:MAX:POINTS` (the option's name `flag` for messages; `positive`: MIN > 0 is
/// required). A MATLAB-style `MIN:STEP:MAX` is refused with the equivalent `MIN:MAX:POINTS`.
pub fn parse_range(flag: &str, s: &str, positive: bool) -> Result<(f64, f64, usize), CliError> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad = |why: &str| {
        usage(format!(
            "{flag} `{s}`: {why}; expected MIN:MAX:POINTS, e.g. 0.1:2.5:1000, with MIN < MAX and an integer POINTS >= 3"
        ))
    };
    if parts.len() != 3 {
        return Err(bad("three numbers separated by `:` are needed"));
    }
    let num = |t: &str| t.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let (Some(a), Some(b), Some(c)) = (num(parts[0]), num(parts[1]), num(parts[2])) else {
        return Err(bad("not three finite numbers"));
    };
    // MIN:STEP:MAX: the "points" is not a count of at least 3, or the "max" is below the min
    // while the last field is above it.
    let looks_like_step = c.fract() != 0.0 || c < 3.0 || (b < a && c > a);
    if looks_like_step {
        let hint = if b > 0.0 && c > a {
            let n = ((c - a) / b + 1e-9).floor() as usize + 1;
            format!(
                " (if you meant MIN:STEP:MAX, that is {a}:{}:{n})",
                a + (n - 1) as f64 * b
            )
        } else {
            String::new()
        };
        return Err(usage(format!(
            "{flag} `{s}` is not MIN:MAX:POINTS: POINTS must be an integer >= 3 and MAX > MIN{hint}"
        )));
    }
    if b <= a {
        return Err(bad("MAX must be larger than MIN"));
    }
    if positive && a <= 0.0 {
        return Err(bad("MIN must be > 0"));
    }
    Ok((a, b, c as usize))
}

/// `NAME=MIN:MAX:POINTS` of a parameter (`flag` names it in errors); the parameter must be
/// a model parameter other than the speed.
pub fn parameter_range(flag: &str, spec: &str) -> Result<(String, f64, f64, usize), CliError> {
    let (name, range) = spec
        .split_once('=')
        .ok_or_else(|| usage(format!("{flag} `{spec}`: expected NAME=MIN:MAX:POINTS")))?;
    let name = name.trim();
    Params::spec(name).map_err(|_| {
        let hint = did_you_mean(name)
            .map(|n| format!(" (did you mean `{n}`?)"))
            .unwrap_or_default();
        usage(format!("{flag}: unknown parameter `{name}`{hint}"))
    })?;
    if name == "worm_speed" {
        return Err(usage(format!(
            "{flag} worm_speed: sweep the speed with --omega MIN:MAX:POINTS instead"
        )));
    }
    let (lo, hi, points) = parse_range(flag, range, false)?;
    Ok((name.to_string(), lo, hi, points))
}
