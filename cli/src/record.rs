//! Provenance: every output directory gets `run.toml`, which says what produced the results
//! (every parameter, the solver and study options, the command line, the version and commit,
//! the time taken, the per-point failures) and loads back with `--params` (its `[run]` table
//! is skipped there).

use crate::error::{CliError, io};
use crate::params_cli::params_toml;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use wormgear::params::Params;

/// A run's record, written when the run starts (status "running") and again when it ends.
pub struct RunRecord {
    path: PathBuf,
    params: Params,
    /// (name, value) of the options, in TOML syntax.
    options: Vec<(String, String)>,
    started: Instant,
    /// One line per failed point.
    pub failures: Vec<String>,
}

/// The command line, quoted where a shell would need it.
fn command_line() -> String {
    std::env::args()
        .map(|a| {
            if a.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=:,+".contains(c)) && !a.is_empty() {
                a
            } else {
                format!("'{}'", a.replace('\'', r"'\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

impl RunRecord {
    /// Creates the output directory (so that a bad `--out` fails before any work) and writes
    /// the record with status "running".
    pub fn start(out: &Path, params: &Params, options: Vec<(String, String)>) -> Result<RunRecord, CliError> {
        std::fs::create_dir_all(out).map_err(io("create the output directory", out))?;
        let r = RunRecord {
            path: out.join("run.toml"),
            params: params.clone(),
            options,
            started: Instant::now(),
            failures: Vec::new(),
        };
        r.write("running")?;
        Ok(r)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn write(&self, status: &str) -> Result<(), CliError> {
        let mut s = String::from(
            "# What produced the results in this directory. Load the parameters back with\n# `wormgear <command> --params run.toml` (the [run] table is skipped there).\n",
        );
        s.push_str(&params_toml(&self.params));
        s.push_str("\n[run]\n");
        let _ = writeln!(s, "command = {}", toml_string(&command_line()));
        let _ = writeln!(s, "version = {}", toml_string(env!("CARGO_PKG_VERSION")));
        let _ = writeln!(s, "commit = {}", toml_string(wormgear_study::COMMIT));
        let _ = writeln!(s, "status = {}", toml_string(status));
        let _ = writeln!(s, "seconds = {:.3}", self.started.elapsed().as_secs_f64());
        for (k, v) in &self.options {
            let _ = writeln!(s, "{k} = {v}");
        }
        let list: Vec<String> = self.failures.iter().map(|f| toml_string(f)).collect();
        let _ = writeln!(s, "failed_points = [{}]", list.join(", "));
        std::fs::write(&self.path, s).map_err(io("write", &self.path))
    }
}

pub use wormgear::params::changed_parameters;

/// An option's value as TOML.
pub fn opt(name: &str, value: impl std::fmt::Display) -> (String, String) {
    (name.to_string(), value.to_string())
}

/// A string option as TOML.
pub fn opt_str(name: &str, value: &str) -> (String, String) {
    (name.to_string(), toml_string(value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn titles_name_every_parameter_that_differs_from_the_defaults() {
        let mut p = Params::default();
        assert_eq!(changed_parameters(&p), "defaults");
        p.mesh_stiffness_fluctuation = 0.4;
        p.set_omega(1.3).unwrap();
        // ka, not the damping ratio, and the speed (shown as omega) is not repeated.
        assert_eq!(changed_parameters(&p), "ka = 0.4");
        p.mesh_damping_ratio = 1.0;
        assert_eq!(changed_parameters(&p), "ka = 0.4, xi_p = 1");
        p.load_torque = 1850.0 / 3.0;
        assert!(
            changed_parameters(&p).contains("Te = 616.667"),
            "{}",
            changed_parameters(&p)
        );
    }

    #[test]
    fn short_numbers() {
        use wormgear::params::short;
        assert_eq!(short(616.6666666666666), "616.667");
        assert_eq!(short(5e-5), "5e-5");
        assert_eq!(short(2e9), "2e9");
        assert_eq!(short(0.0029), "0.0029");
        assert_eq!(short(50.0), "50");
        assert_eq!(short(0.0), "0");
    }
}
