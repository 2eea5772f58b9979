//! A map's spec: the parameters, the two grids and the sweep settings, as the exact text its
//! tasks carry (TOML, every number to the bit), checked before any work.

use crate::settings::{SweepOptions, SweepSettings};
use serde::{Deserialize, Serialize};
use wormgear::error::{Error, Result};
use wormgear::params::Params;

/// The largest map the CLI and the Python package accept in one call (points of ω × values,
/// each run on both branches).
pub const MAX_MAP_POINTS: usize = 10_000_000;

/// What a map sweeps: every column is `params` with `parameter` = `values[j]`, over `omegas`.
#[derive(Clone, Debug, PartialEq)]
pub struct MapSpec {
    pub params: Params,
    /// The SI name of the second parameter (a row of [`wormgear::params::PARAMETERS`]).
    pub parameter: String,
    /// Its values, one column each, ascending.
    pub values: Vec<f64>,
    /// The ω grid of every column, ascending.
    pub omegas: Vec<f64>,
    /// The solver and settling settings, as the user gave them.
    pub settings: SweepSettings,
    /// The options they make (one seamless continuation per branch).
    pub options: SweepOptions,
}

impl MapSpec {
    /// Checks everything before any work: the parameter's name, every value against its rule
    /// and the whole model at that value, the grids and the options.
    pub fn new(
        params: Params,
        parameter: &str,
        values: Vec<f64>,
        omegas: Vec<f64>,
        settings: SweepSettings,
    ) -> Result<Self> {
        let options = settings.options()?;
        let spec = Self {
            params,
            parameter: parameter.to_string(),
            values,
            omegas,
            settings,
            options,
        };
        spec.check()?;
        Ok(spec)
    }

    pub(super) fn check(&self) -> Result<()> {
        self.check_shape()?;
        for j in 0..self.values.len() {
            self.column_params(j)?;
        }
        Ok(())
    }

    /// Everything but the model at each column's value (which [`MapSpec::check`] adds).
    fn check_shape(&self) -> Result<()> {
        if self.parameter == "worm_speed" {
            return Err(Error::InvalidArgument(
                "worm_speed is the map's other axis (omega); map another parameter".into(),
            ));
        }
        self.params.validate()?;
        self.options.point.validate()?;
        if self.options.chunks != 1 {
            return Err(Error::InvalidOption {
                field: "chunks",
                reason: "a map column is one seamless continuation per branch (chunks = 1)".into(),
            });
        }
        let ascending = |v: &[f64]| v.windows(2).all(|w| w[0] < w[1]);
        if self.omegas.len() < 2 || !ascending(&self.omegas) || self.omegas.iter().any(|w| !(w.is_finite() && *w > 0.0))
        {
            return Err(Error::InvalidArgument(
                "the omega grid needs at least 2 finite values > 0, strictly ascending".into(),
            ));
        }
        if self.values.is_empty() || !ascending(&self.values) || self.values.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidArgument(format!(
                "the values of `{}` must be finite and strictly ascending (at least one)",
                self.parameter
            )));
        }
        let points = self.omegas.len().saturating_mul(self.values.len());
        if points > MAX_MAP_POINTS {
            return Err(Error::InvalidArgument(format!(
                "{} x {} = {points} map points is beyond {MAX_MAP_POINTS}; split the map",
                self.omegas.len(),
                self.values.len()
            )));
        }
        Ok(())
    }

    /// The whole spec as TOML: every model parameter by name, then `[map]` (the
    /// parameter, its values, the ω grid, the settings). Numbers round-trip to the same
    /// bits, so a task given this text runs exactly the column the caller would have run.
    pub fn to_toml(&self) -> String {
        let table = SpecTable {
            map: MapSection {
                format: SPEC_FORMAT,
                wormgear: crate::VERSION.to_string(),
                parameter: self.parameter.clone(),
                values: self.values.clone(),
                omegas: self.omegas.clone(),
                settings: self.settings.clone(),
            },
        };
        // The parameters after the table would make them part of it: a top-level file of
        // parameters first, then the [map] table.
        format!(
            "{}\n{}",
            self.params.to_toml(),
            toml::to_string(&table).expect("a map spec is TOML")
        )
    }

    /// Reads [`MapSpec::to_toml`] back (a map.toml too), with every check of
    /// [`MapSpec::new`].
    pub fn from_toml(text: &str) -> Result<Self> {
        let spec = Self::from_toml_unchecked(text)?;
        spec.check()?;
        Ok(spec)
    }

    /// [`MapSpec::from_toml`] for a task that runs column `j` only: the model is checked at
    /// that column's value alone (the caller checked the others), so that each of n tasks
    /// does O(1) checking, not O(n).
    pub fn from_toml_for_column(text: &str, j: usize) -> Result<Self> {
        let spec = Self::from_toml_unchecked(text)?;
        spec.check_shape()?;
        spec.column_params(j)?;
        Ok(spec)
    }

    fn from_toml_unchecked(text: &str) -> Result<Self> {
        let bad = |what: String| Error::InvalidArgument(format!("map spec: {what}"));
        #[derive(Deserialize)]
        struct Format {
            map: FormatOnly,
        }
        #[derive(Deserialize)]
        struct FormatOnly {
            format: Option<i64>,
        }
        // The format first, so that a spec of another version says so, whatever it holds.
        let format = toml::from_str::<Format>(text)
            .map_err(|e| bad(e.to_string()))?
            .map
            .format;
        if format != Some(SPEC_FORMAT) {
            return Err(bad(format!(
                "format {format:?}; this build reads {SPEC_FORMAT} (mixed versions on the cluster?)"
            )));
        }
        let table: SpecTable = toml::from_str(text).map_err(|e| bad(e.to_string()))?;
        let params = crate::params_file::from_toml(text)?;
        let m = table.map;
        Self::new(params, &m.parameter, m.values, m.omegas, m.settings)
    }

    /// The parameters of column `j`.
    pub fn column_params(&self, j: usize) -> Result<Params> {
        let value = *self
            .values
            .get(j)
            .ok_or_else(|| Error::InvalidArgument(format!("column {j} of {}", self.values.len())))?;
        let mut p = self.params.clone();
        p.set(&self.parameter, value)?;
        // A map over a torque keeps the pair balanced (Te = Tg z2/z1, as the CLI does for a
        // given input torque): the other torque follows, so a column is a load, not an
        // imbalance the torsional dampers take (docs/model.md section 6).
        match self.parameter.as_str() {
            "input_torque" => p.load_torque = p.balanced_load_torque()?,
            "load_torque" => p.set("input_torque", value * p.worm_threads / p.wheel_teeth)?,
            _ => {}
        }
        p.validate()?;
        Ok(p)
    }

    pub fn columns(&self) -> usize {
        self.values.len()
    }

    /// Map points (ω × values); each runs on both branches.
    pub fn points(&self) -> usize {
        self.omegas.len() * self.values.len()
    }
}

/// The version of [`MapSpec::to_toml`]'s layout.
pub(super) const SPEC_FORMAT: i64 = 1;

/// The `[map]` table of a spec.
#[derive(Serialize, Deserialize)]
pub(super) struct MapSection {
    format: i64,
    /// The version of the library that wrote it.
    wormgear: String,
    parameter: String,
    values: Vec<f64>,
    omegas: Vec<f64>,
    #[serde(flatten)]
    settings: SweepSettings,
}

#[derive(Serialize, Deserialize)]
pub(super) struct SpecTable {
    map: MapSection,
}
