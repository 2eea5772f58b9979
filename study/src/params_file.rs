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

/// The shipped parameter sets, by name: `seed` is presets/seed.toml, the set that reproduces
/// the seed's bifurcation sequence (with 50 N.m where the seed's table says 300);
/// `seed-table` keeps every value of the seed's table and fits the rest as closely as real
/// worm gears allow (presets/seed-table.toml says how far that is).
pub const PRESETS: &[(&str, &str)] = &[
    ("seed", include_str!("../../presets/seed.toml")),
    ("seed-table", include_str!("../../presets/seed-table.toml")),
];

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

#[cfg(test)]
mod tests {
    use super::*;

    /// `seed-table` keeps every value the seed's table gives (the defaults'), whatever else
    /// it fits; `seed` departs from it in the input torque only among those.
    #[test]
    fn the_seed_table_preset_keeps_the_seeds_table() {
        let table = [
            ("input_torque", 300.0),
            ("transmission_error_amplitude", 2e-5),
            ("mesh_stiffness", 2e9),
            ("characteristic_length", 1e-4),
            ("backlash", 1e-4),
            ("support_clearance", 1e-4),
            ("mesh_damping_ratio", 0.08),
        ];
        let kept = preset("seed-table").unwrap();
        let seed = preset("seed").unwrap();
        for (name, v) in table {
            assert_eq!(kept.get(name).unwrap(), v, "seed-table {name}");
            if name != "input_torque" {
                assert_eq!(seed.get(name).unwrap(), v, "seed {name}");
            }
        }
        assert_eq!(seed.input_torque, 50.0);
        // The load balances the input through the ratio in both.
        for p in [&kept, &seed] {
            assert!((p.load_torque - p.input_torque * p.wheel_teeth / p.worm_threads).abs() < 1e-9);
        }
        assert!(preset("no_such").unwrap_err().to_string().contains("seed, seed-table"));
    }
}
