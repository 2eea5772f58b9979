//! Regime maps: the mesh frequency ω against one more parameter (load torque, damping,
//! backlash, support stiffness, ...). Each column of the map is one value of the parameter
//! and a two-way continuation along ω (up and down, as [`bifurcation::sweep`] runs them), so
//! that coexisting attractors and hysteresis show.
//!
//! A column is the unit of work: it runs in one call ([`column`]), its result travels as
//! bytes ([`MapColumn::to_bytes`], exact to the bit, NaN included) and the map is assembled
//! from columns in any order ([`RegimeMap::from_columns`]). On one machine [`map_until`] runs
//! the columns on rayon; a Dask cluster runs them as tasks (the Python package). Every column
//! depends only on its own inputs, so the map is the same bytes whatever ran it.

use crate::bifurcation::{self, Branch, Start, SweepPoint};
use crate::settings::{SweepOptions, SweepSettings};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use wormgear::analysis::Motion;
use wormgear::codec::{Reader, Writer, invalid};
use wormgear::error::ErrorKind;
use wormgear::error::{Error, Result};
use wormgear::params::Params;
use wormgear::settle::{Failure, Status};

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

    fn check(&self) -> Result<()> {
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
const SPEC_FORMAT: i64 = 1;

/// The `[map]` table of a spec.
#[derive(Serialize, Deserialize)]
struct MapSection {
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
struct SpecTable {
    map: MapSection,
}

/// One point of the map on one branch: the summary of a swept point (no section).
#[derive(Clone, Debug, PartialEq)]
pub struct MapCell {
    pub omega: f64,
    pub branch: Branch,
    pub start: Start,
    /// `ok`, `unsettled` or failed, with the failure's kind and message.
    pub status: Status,
    pub motion: Motion,
    pub period: u32,
    /// Entries into flank contact per forcing period (> 0: the flanks separate and impact).
    pub impacts_per_period: f64,
    /// Largest Lyapunov exponent and its half width (NaN where none was computed).
    pub lyapunov: f64,
    pub lyapunov_err: f64,
    pub xn_min: f64,
    pub xn_max: f64,
    pub transient_periods: u32,
    pub record_periods: u32,
}

impl MapCell {
    fn of(p: &SweepPoint) -> Self {
        let r = &p.result;
        let (lyapunov, lyapunov_err) = r.lyapunov.map_or((f64::NAN, f64::NAN), |l| (l.mean, l.half_width));
        Self {
            omega: r.omega,
            branch: p.branch,
            start: p.start,
            status: r.status.clone(),
            motion: r.motion,
            period: r.period,
            impacts_per_period: r.impacts_per_period,
            lyapunov,
            lyapunov_err,
            xn_min: r.xn_min,
            xn_max: r.xn_max,
            transient_periods: r.transient_periods,
            record_periods: r.record_periods,
        }
    }

    pub fn failed(&self) -> bool {
        self.status.failed()
    }

    /// The regime a chart colours: the motion, and whether the flanks separate.
    pub fn regime(&self) -> Regime {
        if self.failed() {
            return Regime::Failed;
        }
        let separated = self.impacts_per_period > 0.0;
        match self.motion {
            Motion::Periodic(1) if separated => Regime::Period1Impacting,
            Motion::Periodic(1) => Regime::Period1,
            Motion::Periodic(2) => Regime::Period2,
            Motion::Periodic(_) => Regime::PeriodN,
            Motion::QuasiPeriodic => Regime::QuasiPeriodic,
            Motion::Chaotic => Regime::Chaotic,
            Motion::Undetermined => Regime::Unsettled,
        }
    }
}

/// The classes of a regime chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Regime {
    /// Period-1 in permanent contact (no separation).
    Period1,
    /// Period-1 with flank separation and impacts.
    Period1Impacting,
    Period2,
    PeriodN,
    QuasiPeriodic,
    Chaotic,
    Unsettled,
    Failed,
}

impl Regime {
    pub const ALL: [Regime; 8] = [
        Regime::Period1,
        Regime::Period1Impacting,
        Regime::Period2,
        Regime::PeriodN,
        Regime::QuasiPeriodic,
        Regime::Chaotic,
        Regime::Unsettled,
        Regime::Failed,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Regime::Period1 => "period-1, in contact",
            Regime::Period1Impacting => "period-1, separating (impacts)",
            Regime::Period2 => "period-2",
            Regime::PeriodN => "period-n > 2",
            Regime::QuasiPeriodic => "quasi-periodic",
            Regime::Chaotic => "chaotic",
            Regime::Unsettled => "unsettled",
            Regime::Failed => "failed (diverged, ...)",
        }
    }
}

/// One finished column: the parameter's value and its cells, the up branch then the down
/// branch, each in ascending ω.
#[derive(Clone, Debug, PartialEq)]
pub struct MapColumn {
    pub index: usize,
    pub value: f64,
    pub cells: Vec<MapCell>,
}

const MAGIC: &[u8; 4] = b"WGMC";
const VERSION: u16 = 1;

fn write_str(w: &mut Writer, s: &str) {
    w.u64(s.len() as u64);
    w.bytes(s.as_bytes());
}

fn read_str(r: &mut Reader) -> Result<String> {
    let n = usize::try_from(r.u64()?).map_err(|_| invalid("string length"))?;
    String::from_utf8(r.take(n)?.to_vec()).map_err(|_| invalid("a map column's text is not UTF-8"))
}

impl MapColumn {
    /// A column whose task could not run at all (a lost worker, a panic): every cell failed
    /// with `reason`, so that the map stays complete and says what happened.
    pub fn failed(spec: &MapSpec, index: usize, reason: &str) -> Self {
        let mut cells = Vec::with_capacity(2 * spec.omegas.len());
        for branch in [Branch::Up, Branch::Down] {
            for &omega in &spec.omegas {
                cells.push(MapCell {
                    omega,
                    branch,
                    start: Start::Equilibrium,
                    status: Status::Failed(Failure {
                        kind: ErrorKind::Internal,
                        message: reason.to_string(),
                    }),
                    motion: Motion::Undetermined,
                    period: 0,
                    impacts_per_period: f64::NAN,
                    lyapunov: f64::NAN,
                    lyapunov_err: f64::NAN,
                    xn_min: f64::NAN,
                    xn_max: f64::NAN,
                    transient_periods: 0,
                    record_periods: 0,
                });
            }
        }
        Self {
            index,
            value: spec.values.get(index).copied().unwrap_or(f64::NAN),
            cells,
        }
    }

    /// The bytes a task returns: every number by its bits.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.bytes(MAGIC);
        w.u16(VERSION);
        w.u64(self.index as u64);
        w.u64(self.value.to_bits());
        w.u64(self.cells.len() as u64);
        for c in &self.cells {
            w.u64(c.omega.to_bits());
            w.bool(c.branch == Branch::Down);
            w.bool(c.start == Start::Continued);
            write_str(&mut w, &c.status.label());
            write_str(&mut w, &c.status.detail());
            let (tag, n) = match c.motion {
                Motion::Periodic(n) => (0, n),
                Motion::QuasiPeriodic => (1, 0),
                Motion::Chaotic => (2, 0),
                Motion::Undetermined => (3, 0),
            };
            w.u32(tag);
            w.u32(n);
            w.u32(c.period);
            for v in [c.impacts_per_period, c.lyapunov, c.lyapunov_err, c.xn_min, c.xn_max] {
                w.u64(v.to_bits());
            }
            w.u32(c.transient_periods);
            w.u32(c.record_periods);
        }
        w.0
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let mut r = Reader::new(bytes);
        if r.take(4)? != MAGIC {
            return Err(invalid("not a wormgear map column"));
        }
        let version = r.u16()?;
        if version != VERSION {
            return Err(invalid(format!(
                "a map column of format {version}; this build reads {VERSION} (mixed versions on the cluster?)"
            )));
        }
        let index = usize::try_from(r.u64()?).map_err(|_| invalid("column index"))?;
        let value = f64::from_bits(r.u64()?);
        let n = usize::try_from(r.u64()?).map_err(|_| invalid("cell count"))?;
        let mut cells = Vec::with_capacity(n.min(1 << 20));
        for _ in 0..n {
            let omega = f64::from_bits(r.u64()?);
            let branch = if r.bool()? { Branch::Down } else { Branch::Up };
            let start = if r.bool()? {
                Start::Continued
            } else {
                Start::Equilibrium
            };
            let (label, detail) = (read_str(&mut r)?, read_str(&mut r)?);
            let status = Status::from_label(&label, &detail)
                .ok_or_else(|| invalid(format!("a map cell's status `{label}` is none this build knows")))?;
            let (tag, k) = (r.u32()?, r.u32()?);
            let motion = match tag {
                0 => Motion::Periodic(k),
                1 => Motion::QuasiPeriodic,
                2 => Motion::Chaotic,
                3 => Motion::Undetermined,
                t => return Err(invalid(format!("motion tag {t}"))),
            };
            let period = r.u32()?;
            let mut f = [0.0; 5];
            for v in &mut f {
                *v = f64::from_bits(r.u64()?);
            }
            cells.push(MapCell {
                omega,
                branch,
                start,
                status,
                motion,
                period,
                impacts_per_period: f[0],
                lyapunov: f[1],
                lyapunov_err: f[2],
                xn_min: f[3],
                xn_max: f[4],
                transient_periods: r.u32()?,
                record_periods: r.u32()?,
            });
        }
        if !r.at_end() {
            return Err(invalid("trailing bytes after a map column"));
        }
        Ok(Self { index, value, cells })
    }
}

/// Runs column `j`: both branches along ω at the column's value. Failed points are in the
/// cells (their branch continues from the static equilibrium); only a bad `j` is an error.
pub fn column(spec: &MapSpec, j: usize) -> Result<MapColumn> {
    column_until(spec, j, &AtomicBool::new(false))
}

/// [`column`] that stops between points once `stop` is set (the column is then partial, and
/// [`map_until`] leaves it out).
/// A panic inside the column (a bug) becomes a column whose cells say `failed: internal
/// error`, so that the map stays complete and the failure visible, in the CLI, in Python and
/// on Dask alike.
pub fn column_until(spec: &MapSpec, j: usize, stop: &AtomicBool) -> Result<MapColumn> {
    let p = spec.column_params(j)?;
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        bifurcation::sweep_until(
            &p,
            &spec.omegas,
            &[Branch::Up, Branch::Down],
            &spec.options,
            &|_| {},
            stop,
        )
    }));
    match run {
        Ok(points) => Ok(MapColumn {
            index: j,
            value: spec.values[j],
            cells: points?.iter().map(MapCell::of).collect(),
        }),
        Err(_) => Ok(MapColumn::failed(spec, j, "internal error (a panic; please report it)")),
    }
}

/// Runs every column on rayon; `on_column` sees each as it finishes. Once `stop` is set the
/// columns in flight finish their current points and are left out, as are those not started:
/// the result holds the complete columns, in column order.
pub fn map_until(spec: &MapSpec, on_column: &(dyn Fn(&MapColumn) + Sync), stop: &AtomicBool) -> Result<Vec<MapColumn>> {
    let all: Vec<usize> = (0..spec.columns()).collect();
    map_columns_until(spec, &all, on_column, stop)
}

/// [`map_until`] for the columns `indices` only (the rest of an interrupted map).
pub fn map_columns_until(
    spec: &MapSpec,
    indices: &[usize],
    on_column: &(dyn Fn(&MapColumn) + Sync),
    stop: &AtomicBool,
) -> Result<Vec<MapColumn>> {
    spec.check()?;
    let columns: Vec<Option<MapColumn>> = indices
        .par_iter()
        .map(|&j| {
            if stop.load(Ordering::Relaxed) {
                return Ok(None);
            }
            let c = column_until(spec, j, stop)?;
            if stop.load(Ordering::Relaxed) && c.cells.len() < 2 * spec.omegas.len() {
                return Ok(None);
            }
            on_column(&c);
            Ok(Some(c))
        })
        .collect::<Result<_>>()?;
    Ok(columns.into_iter().flatten().collect())
}

/// A map assembled from its columns, in column order.
#[derive(Clone, Debug, PartialEq)]
pub struct RegimeMap {
    pub parameter: String,
    pub columns: Vec<MapColumn>,
}

impl RegimeMap {
    /// Sorts the columns and checks that each belongs to `spec` (index, value, cells).
    pub fn from_columns(spec: &MapSpec, mut columns: Vec<MapColumn>) -> Result<Self> {
        columns.sort_by_key(|c| c.index);
        for c in &columns {
            let expected = spec.values.get(c.index).copied();
            if expected.map(f64::to_bits) != Some(c.value.to_bits()) || c.cells.len() != 2 * spec.omegas.len() {
                return Err(Error::InvalidArgument(format!(
                    "column {} (value {}, {} cells) does not belong to this map",
                    c.index,
                    c.value,
                    c.cells.len()
                )));
            }
        }
        if columns.windows(2).any(|w| w[0].index == w[1].index) {
            return Err(Error::InvalidArgument("a column appears twice".into()));
        }
        Ok(Self {
            parameter: spec.parameter.clone(),
            columns,
        })
    }

    /// True when every column of `spec` is here.
    pub fn is_complete(&self, spec: &MapSpec) -> bool {
        self.columns.len() == spec.columns()
    }

    pub fn cells(&self) -> impl Iterator<Item = (f64, &MapCell)> {
        self.columns
            .iter()
            .flat_map(|c| c.cells.iter().map(move |cell| (c.value, cell)))
    }

    /// Cells whose up and down branches settle to different regimes: the hysteresis
    /// region, as (value, ω).
    pub fn hysteresis(&self) -> Vec<(f64, f64)> {
        self.hysteresis_at()
            .into_iter()
            .map(|(j, i)| (self.columns[j].value, self.columns[j].cells[i].omega))
            .collect()
    }

    /// [`RegimeMap::hysteresis`] as (column position, ω index).
    pub fn hysteresis_at(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for (j, c) in self.columns.iter().enumerate() {
            let n = c.cells.len() / 2;
            let (up, down) = c.cells.split_at(n);
            for (i, (u, d)) in up.iter().zip(down).enumerate() {
                let (ru, rd) = (u.regime(), d.regime());
                let settled = |r: Regime| !matches!(r, Regime::Failed | Regime::Unsettled);
                if ru != rd && settled(ru) && settled(rd) {
                    out.push((j, i));
                }
            }
        }
        out
    }

    /// map.csv: one row per cell, columns by value, the up branch then the down branch, in
    /// ascending ω. Numbers are Rust's shortest round-trip form (read back to the same bits);
    /// an empty field is "none" (no record, or no exponent computed).
    pub fn csv(&self, params: &Params) -> String {
        let mut out = format!(
            "omega,{},branch,start,status,motion,period,impacts_per_period,lyapunov,lyapunov_err,xn_min,xn_max,transient_periods,record_periods,worm_rpm,mesh_hz\n",
            self.parameter
        );
        let num = |v: f64| if v.is_finite() { v.to_string() } else { String::new() };
        for (value, c) in self.cells() {
            let units = self.engineering_units(params, value, c.omega);
            let status = c.status.label();
            out.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                c.omega,
                value,
                c.branch.name(),
                c.start.name(),
                status,
                c.motion.label(),
                c.period,
                num(c.impacts_per_period),
                num(c.lyapunov),
                num(c.lyapunov_err),
                num(c.xn_min),
                num(c.xn_max),
                c.transient_periods,
                c.record_periods,
                num(units.0),
                num(units.1),
            ));
        }
        out
    }

    /// A cell's ω as (worm speed [rpm], mesh frequency [Hz]). A parameter that scales ω_n (a
    /// stiffness, an inertia) changes the real speed of a given ω: these are the units of the
    /// column's own parameters.
    pub fn engineering_units(&self, params: &Params, value: f64, omega: f64) -> (f64, f64) {
        let mut p = params.clone();
        p.set(&self.parameter, value)
            .map_or((f64::NAN, f64::NAN), |_| p.engineering_units(omega))
    }

    /// Counts of (ok, unsettled, failed) cells.
    pub fn tally(&self) -> (usize, usize, usize) {
        let mut t = (0, 0, 0);
        for (_, c) in self.cells() {
            match c.status {
                Status::Ok => t.0 += 1,
                Status::Unsettled => t.1 += 1,
                Status::Failed(_) => t.2 += 1,
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wormgear::ode::Method;
    use wormgear::settle::{LyapunovMode, Settling};

    fn spec() -> MapSpec {
        let o = SweepSettings {
            settling: Settling::Fixed,
            transient: 20,
            record: 8,
            ..SweepSettings::default()
        };
        MapSpec::new(
            Params::default(),
            "mesh_damping_ratio",
            vec![0.05, 0.1],
            bifurcation::omega_grid(0.8, 1.2, 3).unwrap(),
            o,
        )
        .unwrap()
    }

    #[test]
    fn a_column_travels_as_bytes_bit_for_bit() {
        let s = spec();
        let c = column(&s, 1).unwrap();
        assert_eq!(c.cells.len(), 6);
        let back = MapColumn::from_bytes(&c.to_bytes()).unwrap();
        // NaN fields compare by bits through the bytes again.
        assert_eq!(back.to_bytes(), c.to_bytes());
        assert_eq!(back.value, 0.1);
        let failed = MapColumn::failed(&s, 0, "worker lost");
        assert_eq!(
            MapColumn::from_bytes(&failed.to_bytes()).unwrap().to_bytes(),
            failed.to_bytes()
        );
        let mut bytes = c.to_bytes();
        bytes.push(0);
        assert!(MapColumn::from_bytes(&bytes).is_err());
        assert!(MapColumn::from_bytes(&bytes[..bytes.len() - 9]).is_err());
    }

    #[test]
    fn a_spec_round_trips_through_toml_to_the_bit() {
        let mut p = Params::default();
        p.set("load_torque", 0.1 + 0.2).unwrap();
        let s = MapSpec::new(
            p,
            "mesh_damping_ratio",
            vec![0.05, 1.0 / 3.0],
            bifurcation::omega_grid(0.8, 1.2, 7).unwrap(),
            SweepSettings {
                rtol: Some(1e-8),
                lyapunov: LyapunovMode::Always,
                method: Some(Method::Dop853),
                ..SweepSettings::default()
            },
        )
        .unwrap();
        let back = MapSpec::from_toml(&s.to_toml()).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.values[1].to_bits(), (1.0f64 / 3.0).to_bits());
        assert!(MapSpec::from_toml(&s.to_toml().replace("format = 1", "format = 2")).is_err());
    }

    #[test]
    fn a_torque_map_keeps_the_pair_balanced() {
        let s = spec();
        let t = MapSpec::new(
            s.params.clone(),
            "load_torque",
            vec![500.0, 1000.0],
            s.omegas.clone(),
            s.settings.clone(),
        )
        .unwrap();
        for (j, v) in [500.0, 1000.0].into_iter().enumerate() {
            let p = t.column_params(j).unwrap();
            assert_eq!(p.load_torque, v);
            approx::assert_relative_eq!(p.balanced_load_torque().unwrap(), v, max_relative = 1e-15);
        }
        let u = MapSpec::new(
            s.params.clone(),
            "input_torque",
            vec![10.0],
            s.omegas.clone(),
            s.settings.clone(),
        )
        .unwrap();
        let p = u.column_params(0).unwrap();
        assert_eq!(p.load_torque, 10.0 * p.wheel_teeth / p.worm_threads);
        // The speed is the other axis.
        assert!(
            MapSpec::new(
                s.params.clone(),
                "worm_speed",
                vec![1.0],
                s.omegas.clone(),
                s.settings.clone()
            )
            .is_err()
        );
    }

    #[test]
    fn bad_specs_are_refused_before_any_work() {
        let s = spec();
        let bad = |name: &str, values: Vec<f64>| {
            MapSpec::new(s.params.clone(), name, values, s.omegas.clone(), s.settings.clone()).unwrap_err()
        };
        assert!(matches!(bad("no_such", vec![1.0]), Error::UnknownParameter { .. }));
        assert!(matches!(
            bad("mesh_damping_ratio", vec![-1.0]),
            Error::InvalidParameter {
                field: "mesh_damping_ratio",
                ..
            }
        ));
        assert!(matches!(
            bad("mesh_damping_ratio", vec![0.2, 0.1]),
            Error::InvalidArgument(_)
        ));
        assert!(matches!(bad("mesh_damping_ratio", vec![]), Error::InvalidArgument(_)));
    }

    #[test]
    fn columns_assemble_in_any_order_and_foreign_ones_are_refused() {
        let s = spec();
        let a = column(&s, 0).unwrap();
        let b = column(&s, 1).unwrap();
        let m1 = RegimeMap::from_columns(&s, vec![a.clone(), b.clone()]).unwrap();
        let m2 = RegimeMap::from_columns(&s, vec![b.clone(), a.clone()]).unwrap();
        assert_eq!(m1.csv(&s.params), m2.csv(&s.params));
        assert!(m1.is_complete(&s));
        let mut wrong = b.clone();
        wrong.index = 0;
        assert!(RegimeMap::from_columns(&s, vec![wrong]).is_err());
        assert!(RegimeMap::from_columns(&s, vec![a.clone(), a]).is_err());
        // 2 columns x 3 omegas x 2 branches, plus the header.
        assert_eq!(m1.csv(&s.params).lines().count(), 13);
    }
}
