//! One column of a map, the unit of work: one value of the parameter, a two-way sweep along
//! ω, its cells (each a point's result, classified into a [`Regime`]) and its bytes, exact to
//! the bit (the form a column travels in, from a Dask worker say).

use super::spec::MapSpec;
use crate::bifurcation::{self, Branch, Start, SweepPoint};
use std::sync::atomic::AtomicBool;
use wormgear::analysis::Motion;
use wormgear::codec::{Reader, Writer, invalid};
use wormgear::error::ErrorKind;
use wormgear::error::Result;
use wormgear::settle::{Failure, Status};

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
    pub(super) fn of(p: &SweepPoint) -> Self {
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

pub(super) const MAGIC: &[u8; 4] = b"WGMC";
pub(super) const VERSION: u16 = 1;

pub(super) fn write_str(w: &mut Writer, s: &str) {
    w.u64(s.len() as u64);
    w.bytes(s.as_bytes());
}

pub(super) fn read_str(r: &mut Reader) -> Result<String> {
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

/// [`column`](fn@column) that stops between points once `stop` is set (the column is then partial, and
/// `map_until` leaves it out).
/// A panic inside the column (a bug) becomes a column whose cells say `failed: internal
/// error`, so that the map stays complete and the failure visible, in the CLI, in Python and
/// on Dask alike.
pub fn column_until(spec: &MapSpec, j: usize, stop: &AtomicBool) -> Result<MapColumn> {
    let p = spec.column_params(j)?;
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        bifurcation::sweep(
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
