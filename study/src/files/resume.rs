//! resume.toml: where an interrupted run stopped, so that `--resume DIR` continues it to the
//! files an uninterrupted run writes.
//!
//! - A sweep's ([`SweepResume`]): one table per continuation ("up", or "xi_1.2/down" in a
//!   damping study) with the points it completed and the exact bits of the state its next
//!   point starts from.
//! - A map's ([`ColumnLog`]): a `[columns]` table with one `cINDEX = "HEX"` line per finished
//!   column (its bytes), appended as each column finishes, so that a crash loses nothing
//!   finished; a line cut short by a crash is left out when read back.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use wormgear::dof::State;
use wormgear::error::{Error, Result};

/// The file's name in a run's directory.
pub const FILE: &str = "resume.toml";

/// Where one continuation stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lane {
    /// Points completed, in sweep order.
    pub done: usize,
    /// The state the next point starts from, as hexadecimal IEEE bits (none: from the
    /// static equilibrium, after a failed point or before the first).
    #[serde(default, skip_serializing_if = "Option::is_none", with = "state_bits")]
    pub next_state: Option<State>,
}

/// A sweep's resume.toml: its continuations by label.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SweepResume(pub BTreeMap<String, Lane>);

const SWEEP_HEADER: &str = "# Where the interrupted run stopped: `wormgear <command> --resume DIR` continues it.\n\n";

impl SweepResume {
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let body = toml::to_string(self).expect("a resume state is TOML");
        std::fs::write(dir.join(FILE), format!("{SWEEP_HEADER}{body}"))
    }

    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join(FILE);
        let bad = |why: String| Error::InvalidArgument(format!("{}: {why}", path.display()));
        let text = std::fs::read_to_string(&path).map_err(|e| bad(e.to_string()))?;
        toml::from_str(&text).map_err(|e| bad(e.to_string()))
    }

    /// The lane `label`.
    pub fn lane(&self, label: &str) -> Result<&Lane> {
        self.0
            .get(label)
            .ok_or_else(|| Error::InvalidArgument(format!("{FILE} has no [\"{label}\"]")))
    }
}

/// A state as its bits: exact, NaN and all, in a text file.
mod state_bits {
    use serde::{Deserialize, Deserializer, Serializer};
    use wormgear::dof::{STATE_DIM, State};

    pub fn serialize<S: Serializer>(state: &Option<State>, s: S) -> Result<S::Ok, S::Error> {
        let bits: Vec<String> = state
            .expect("skipped when none")
            .iter()
            .map(|v| format!("{:016x}", v.to_bits()))
            .collect();
        s.collect_seq(bits)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<State>, D::Error> {
        let hex = Vec::<String>::deserialize(d)?;
        let values = hex
            .iter()
            .map(|h| u64::from_str_radix(h, 16).map(f64::from_bits))
            .collect::<Result<Vec<f64>, _>>()
            .map_err(|_| serde::de::Error::custom("next_state holds a value that is not hexadecimal bits"))?;
        if values.len() != STATE_DIM || values.iter().any(|v| !v.is_finite()) {
            return Err(serde::de::Error::custom(format!(
                "next_state must be {STATE_DIM} finite values"
            )));
        }
        Ok(Some(State::from_column_slice(&values)))
    }
}

/// A map's column log: appended to as columns finish.
pub struct ColumnLog(Mutex<Option<std::fs::File>>);

const MAP_HEADER: &str =
    "# The finished columns of the map in this directory (wormgear map --resume DIR continues it).\n[columns]\n";

#[derive(Serialize, Deserialize)]
struct Columns {
    columns: BTreeMap<String, String>,
}

impl ColumnLog {
    /// Starts the log in `dir`, or (`append`) continues the one there.
    pub fn open(dir: &Path, append: bool) -> std::io::Result<ColumnLog> {
        let path = dir.join(FILE);
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(append)
            .write(true)
            .truncate(!append)
            .open(&path)?;
        if append {
            // A line cut short by a crash must not swallow the next column's.
            let ends_clean = std::fs::read(&path).map_or(true, |b| b.last().is_none_or(|c| *c == b'\n'));
            if !ends_clean {
                f.write_all(b"\n")?;
            }
        } else {
            f.write_all(MAP_HEADER.as_bytes())?;
        }
        Ok(ColumnLog(Mutex::new(Some(f))))
    }

    /// Appends a column's bytes; false if the log cannot be written (it is then given up,
    /// and the map is written at the end as usual).
    pub fn push(&self, index: usize, bytes: &[u8]) -> bool {
        let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
        let line = toml::to_string(&BTreeMap::from([(format!("c{index}"), hex)])).expect("a column line is TOML");
        let mut guard = self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let ok = guard.as_mut().is_some_and(|f| f.write_all(line.as_bytes()).is_ok());
        if !ok {
            *guard = None;
        }
        ok
    }

    /// The complete lines of the log in `dir` (none: no log), as (index, bytes); a line cut
    /// short by a crash is left out.
    pub fn read(dir: &Path) -> Result<Vec<(usize, Vec<u8>)>> {
        let path = dir.join(FILE);
        let bad = |why: String| Error::InvalidArgument(format!("{}: {why}", path.display()));
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(e) => return Err(bad(e.to_string())),
        };
        let complete: String = text
            .lines()
            .filter(|l| !l.starts_with('c') || (l.ends_with('"') && l.matches('"').count() == 2))
            .map(|l| format!("{l}\n"))
            .collect();
        let log: Columns = toml::from_str(&complete).map_err(|e| bad(e.to_string()))?;
        let mut out = Vec::new();
        for (key, hex) in log.columns {
            let index = key
                .strip_prefix('c')
                .and_then(|k| k.parse().ok())
                .ok_or_else(|| bad(format!("`{key}` is not a column")))?;
            out.push((
                index,
                decode_hex(&hex).ok_or_else(|| bad(format!("column {index} is not hexadecimal")))?,
            ));
        }
        Ok(out)
    }
}

/// Bytes from their lowercase hexadecimal form.
pub fn decode_hex(s: &str) -> Option<Vec<u8>> {
    if !s.len().is_multiple_of(2) {
        return None;
    }
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(s.get(i..i + 2)?, 16).ok())
        .collect()
}
