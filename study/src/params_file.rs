//! Parameters as TOML files: `name = value` pairs (what `wormgear params --toml`,
//! [`Params::to_toml`] and every run.toml and map.toml hold), and the shipped presets.

use wormgear::error::{Error, Result};
use wormgear::params::Params;

/// Applies TOML text of `name = value` pairs to `p` (a run's `[run]` table and a map's
/// `[map]` table are skipped); returns the names it set. Nothing is changed unless every
/// pair is valid.
pub fn apply_toml(p: &mut Params, text: &str) -> Result<Vec<String>> {
    let table: toml::Table = text
        .parse()
        .map_err(|e| Error::InvalidArgument(format!("invalid TOML: {e}")))?;
    let mut q = p.clone();
    let mut names = Vec::new();
    for (k, v) in &table {
        // A run record's provenance (run.toml's [run] table) is not a parameter.
        if (k == "run" || k == "map") && v.is_table() {
            continue;
        }
        let value = match v {
            toml::Value::Float(f) => format!("{f:?}"),
            toml::Value::Integer(i) => i.to_string(),
            toml::Value::String(s) => s.clone(),
            other => {
                return Err(Error::InvalidArgument(format!(
                    "`{k}` has a {} value; numbers expected",
                    other.type_str()
                )));
            }
        };
        q.set_by_name(k, &value)?;
        names.push(k.clone());
    }
    *p = q;
    Ok(names)
}

/// The defaults with the pairs of TOML text applied.
pub fn from_toml(text: &str) -> Result<Params> {
    let mut p = Params::default();
    apply_toml(&mut p, text)?;
    Ok(p)
}

/// The shipped parameter sets, by name: `seed` is presets/seed.toml, the calibrated set that
/// reproduces the seed's bifurcation sequence.
pub const PRESETS: &[(&str, &str)] = &[("seed", include_str!("../../presets/seed.toml"))];

/// The TOML text of a shipped set.
pub fn preset_text(name: &str) -> Result<&'static str> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
            Error::InvalidArgument(format!("unknown preset `{name}`; presets: {}", names.join(", ")))
        })
}

/// The parameters of a shipped set: the defaults, then the preset's values.
pub fn preset(name: &str) -> Result<Params> {
    from_toml(preset_text(name)?)
}
