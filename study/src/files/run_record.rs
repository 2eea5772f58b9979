//! run.toml: what produced the results in a directory. Every parameter as `name = value`
//! lines (so that `--params run.toml` repeats the run's parameters), then a `[run]` table
//! ([`RunInfo`]): the command line, version and commit, the status, the seconds taken, the
//! job and its settings, and the failed points. Written when a run starts (`running`) and
//! again when it ends (`complete` or `interrupted`).

use crate::orbits::settings::ContinuationSettings;
use crate::settings::SweepSettings;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;
use wormgear::error::{Error, Result};
use wormgear::params::Params;

/// How far a run got. A directory's files are complete when its run.toml says `complete`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    Running,
    Interrupted,
    Complete,
}

/// The `[run]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// The command line, quoted where a shell would need it.
    pub command: String,
    pub version: String,
    pub commit: String,
    pub status: RunStatus,
    pub seconds: f64,
    #[serde(flatten)]
    pub job: Job,
    /// One line per failed point.
    #[serde(default)]
    pub failed_points: Vec<String>,
}

/// What ran, by the `run_command` that ran it, with its options.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "run_command")]
pub enum Job {
    #[serde(rename = "simulate")]
    Simulate(SimulateJob),
    #[serde(rename = "bifurcation")]
    OmegaSweep(OmegaSweepJob),
    #[serde(rename = "bifurcation --sweep")]
    ParameterSweep(ParameterSweepJob),
    #[serde(rename = "damping-study")]
    DampingStudy(DampingJob),
    #[serde(rename = "map")]
    Map(MapJob),
    #[serde(rename = "continue")]
    Continue(ContinueJob),
    #[serde(rename = "curves")]
    Curves(CurvesJob),
    #[serde(rename = "margins")]
    Margins(MarginsJob),
    #[serde(rename = "calibrate")]
    Calibrate(CalibrateJob),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulateJob {
    pub omega: f64,
    pub worm_rpm: f64,
    pub mesh_hz: f64,
    pub periods: u32,
    pub transient: u32,
    pub samples: u32,
    pub section_only: bool,
    pub rtol: f64,
    pub atol: f64,
    pub method: String,
}

/// A sweep over ω, in the unit it was given in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OmegaSweepJob {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worm_rpm: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh_hz: Option<String>,
    /// The ω grid as `MIN:MAX:POINTS`, the ends to the bit.
    pub omega_range: String,
    pub both_directions: bool,
    pub chunks: usize,
    pub compare_seed: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub markers: Option<String>,
    #[serde(flatten)]
    pub settings: SweepSettings,
    /// Finished by `--resume`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub resumed: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterSweepJob {
    /// `NAME=MIN:MAX:POINTS`.
    pub sweep: String,
    pub omega: f64,
    pub both_directions: bool,
    #[serde(flatten)]
    pub settings: SweepSettings,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub resumed: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DampingJob {
    pub points: usize,
    pub xi_p_values: Vec<f64>,
    /// `MIN:MAX`.
    pub omega: String,
    pub compare_seed: bool,
    #[serde(flatten)]
    pub settings: SweepSettings,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub resumed: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapJob {
    /// `MIN:MAX:POINTS`, as given.
    pub omega: String,
    /// `NAME=MIN:MAX:POINTS` or `NAME=V1,V2,...`, as given.
    pub param: String,
    /// "K of N columns", where a resumed map took over K finished columns.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resumed_from: Option<String>,
    pub executor: String,
    #[serde(flatten)]
    pub settings: SweepSettings,
}

/// A continuation of periodic orbits, with the two-way sweep drawn under it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContinueJob {
    /// What was continued (`omega`, or an SI parameter's name) over `MIN:MAX`.
    pub parameter: String,
    pub interval: String,
    /// The fixed ω of an SI parameter's continuation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// Where the first branch started from a settled simulation.
    pub start: f64,
    #[serde(flatten)]
    pub continuation: ContinuationSettings,
    /// Points of the two-way brute-force sweep (0: none). Its settings (and the settling of
    /// the starting simulation) are the sweep settings, under `[run.sweep]`.
    pub sweep_points: usize,
    pub sweep: SweepSettings,
    /// What was found.
    pub branches: usize,
    pub orbits: usize,
    pub special_points: usize,
    /// What could not be done (a branch switch that failed).
    #[serde(default)]
    pub notes: Vec<String>,
}

impl ContinueJob {
    /// The record of `spec`'s continuation before it runs (what it finds is filled in by
    /// [`ContinueJob::found`]).
    pub fn new(
        spec: &crate::orbits::diagram::Spec,
        continuation: ContinuationSettings,
        sweep_points: usize,
        sweep: SweepSettings,
    ) -> Self {
        let (lo, hi) = spec.range;
        ContinueJob {
            parameter: spec.parameter.name().to_string(),
            interval: format!("{lo:?}:{hi:?}"),
            omega: match spec.parameter {
                crate::orbits::problem::Parameter::Si { omega, .. } => Some(omega),
                crate::orbits::problem::Parameter::Omega => None,
            },
            start: spec.start.unwrap_or(lo),
            continuation,
            sweep_points,
            sweep,
            branches: 0,
            orbits: 0,
            special_points: 0,
            notes: Vec::new(),
        }
    }

    /// Records what the continuation found.
    pub fn found(&mut self, d: &crate::orbits::diagram::Diagram) {
        self.branches = d.branches.len();
        self.orbits = d.orbit_count();
        self.special_points = super::continuation_files::special_count(d);
        self.notes = d.notes.clone();
    }
}

/// Curves of special points in a plane, drawn over a regime map of the same box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvesJob {
    /// The plane's axes (`omega`, or SI parameters' names) over `MIN:MAX` each.
    pub x: String,
    pub x_interval: String,
    pub y: String,
    pub y_interval: String,
    /// The fixed ω of a plane of two SI parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// The one-parameter continuation along x at the lower y edge that the curves start
    /// from.
    #[serde(flatten)]
    pub continuation: ContinuationSettings,
    /// Points per curve, each way from its start, at the most.
    pub curve_points: usize,
    /// The regime map under the curves, `NXxNY` (`none`: no map), and its sweep settings
    /// (which also settle the seed's starting simulation).
    pub map: String,
    pub sweep: SweepSettings,
    /// What was found.
    pub seed_special_points: usize,
    pub curves: usize,
    pub points: usize,
    pub codim2_points: usize,
    /// What started no curve, and why.
    #[serde(default)]
    pub notes: Vec<String>,
}

impl CurvesJob {
    /// The record of a run of curves before it runs (what it finds is filled in by
    /// [`CurvesJob::found`]).
    pub fn new(
        plane: &crate::curves::plane::Plane,
        continuation: ContinuationSettings,
        curve_points: usize,
        map: Option<(usize, usize)>,
        sweep: SweepSettings,
    ) -> Self {
        let interval = |(lo, hi): (f64, f64)| format!("{lo:?}:{hi:?}");
        CurvesJob {
            x: plane.x.name().into(),
            x_interval: interval(plane.x_range),
            y: plane.y.name().into(),
            y_interval: interval(plane.y_range),
            omega: plane.omega,
            continuation,
            curve_points,
            map: map.map_or("none".into(), |(nx, ny)| format!("{nx}x{ny}")),
            sweep,
            seed_special_points: 0,
            curves: 0,
            points: 0,
            codim2_points: 0,
            notes: Vec::new(),
        }
    }

    /// Records what the run found.
    pub fn found(&mut self, c: &crate::curves::run::Curves) {
        self.seed_special_points = c.seed_special_points();
        self.curves = c.curves.len();
        self.points = c.point_count();
        self.codim2_points = c.codim2_points().count();
        self.notes = c.notes.clone();
    }
}

/// An operating point's design margins in a box (ω over the speed range, the parameter over
/// its range).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarginsJob {
    pub parameter: String,
    /// `MIN:MAX` of ω and of the parameter.
    pub omega_range: String,
    pub parameter_range: String,
    /// The operating point (ω from worm_speed, and the parameter's value).
    pub omega: f64,
    pub value: f64,
    #[serde(flatten)]
    pub continuation: ContinuationSettings,
    pub curve_points: usize,
    pub sweep: SweepSettings,
    /// What was found.
    pub boundaries: usize,
    pub curves: usize,
    #[serde(default)]
    pub notes: Vec<String>,
}

/// A calibration: targets, free and held parameters, and what the fit reached.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrateJob {
    /// `KIND#ORDER=VALUE` each.
    pub targets: Vec<String>,
    /// `NAME:MIN:MAX` each.
    pub free: Vec<String>,
    /// `NAME=VALUE` each.
    pub hold: Vec<String>,
    pub omega_range: String,
    #[serde(flatten)]
    pub continuation: ContinuationSettings,
    pub max_iterations: usize,
    pub tolerance: f64,
    pub sweep: SweepSettings,
    /// What the fit reached.
    pub converged: bool,
    pub reason: String,
    pub iterations: usize,
    pub max_residual: f64,
    /// The condition number of the sensitivities scaled by the bounds and the targets.
    pub condition: f64,
}

impl CalibrateJob {
    pub fn new(
        spec: &crate::calibrate::CalibrationSpec,
        continuation: ContinuationSettings,
        sweep: SweepSettings,
    ) -> Self {
        CalibrateJob {
            targets: spec
                .targets
                .iter()
                .map(|t| format!("{}#{}={:?}", t.kind.label(), t.order, t.value))
                .collect(),
            free: spec
                .free
                .iter()
                .map(|f| format!("{}:{:?}:{:?}", f.name, f.lo, f.hi))
                .collect(),
            hold: spec.hold.iter().map(|(n, v)| format!("{n}={v:?}")).collect(),
            omega_range: format!("{:?}:{:?}", spec.omega.0, spec.omega.1),
            continuation,
            max_iterations: spec.max_iterations,
            tolerance: spec.tolerance,
            sweep,
            converged: false,
            reason: String::new(),
            iterations: 0,
            max_residual: f64::NAN,
            condition: f64::NAN,
        }
    }

    /// Records what the fit reached.
    pub fn found(&mut self, c: &crate::calibrate::Calibration) {
        self.converged = c.converged;
        self.reason.clone_from(&c.reason);
        self.iterations = c.iterations.len();
        self.max_residual = c.residuals.iter().fold(0.0, |m, r| m.max(r.abs()));
        self.condition = c.condition;
    }
}

impl MarginsJob {
    /// The record of the margins of `at` in `plane` before they are computed.
    pub fn new(
        plane: &crate::curves::plane::Plane,
        at: (f64, f64),
        continuation: ContinuationSettings,
        curve_points: usize,
        sweep: SweepSettings,
    ) -> Self {
        let interval = |(lo, hi): (f64, f64)| format!("{lo:?}:{hi:?}");
        MarginsJob {
            parameter: plane.y.name().into(),
            omega_range: interval(plane.x_range),
            parameter_range: interval(plane.y_range),
            omega: at.0,
            value: at.1,
            continuation,
            curve_points,
            sweep,
            boundaries: 0,
            curves: 0,
            notes: Vec::new(),
        }
    }

    /// Records what was found.
    pub fn found(&mut self, m: &crate::curves::margins::Margins) {
        self.boundaries = m.nearest.len();
        self.curves = m.curves.curves.len();
        self.notes.clone_from(&m.curves.notes);
    }
}

impl Job {
    /// The settings of a sweep (none for `simulate`).
    pub fn settings(&self) -> Option<&SweepSettings> {
        match self {
            Job::Simulate(_) => None,
            Job::OmegaSweep(j) => Some(&j.settings),
            Job::ParameterSweep(j) => Some(&j.settings),
            Job::DampingStudy(j) => Some(&j.settings),
            Job::Map(j) => Some(&j.settings),
            Job::Continue(j) => Some(&j.sweep),
            Job::Curves(j) => Some(&j.sweep),
            Job::Margins(j) => Some(&j.sweep),
            Job::Calibrate(j) => Some(&j.sweep),
        }
    }

    /// Marks the job as finished by `--resume`.
    pub fn resumed(mut self) -> Self {
        match &mut self {
            Job::OmegaSweep(j) => j.resumed = true,
            Job::ParameterSweep(j) => j.resumed = true,
            Job::DampingStudy(j) => j.resumed = true,
            Job::Simulate(_)
            | Job::Map(_)
            | Job::Continue(_)
            | Job::Curves(_)
            | Job::Margins(_)
            | Job::Calibrate(_) => {}
        }
        self
    }
}

#[derive(Serialize, Deserialize)]
struct RunTable<T> {
    run: T,
}

const HEADER: &str = "# What produced the results in this directory. Load the parameters back with\n# `wormgear <command> --params run.toml` (the [run] table is skipped there).\n";

/// The command line, quoted where a shell would need it.
pub fn command_line() -> String {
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

/// A run's record: written when it starts, and again when it ends.
pub struct RunRecord {
    path: PathBuf,
    params: Params,
    pub info: RunInfo,
    started: Instant,
}

impl RunRecord {
    /// Creates `dir` (so that a bad output directory fails before any work) and writes the
    /// record of `job` with status `running`.
    pub fn start(dir: &Path, params: &Params, job: Job) -> std::io::Result<RunRecord> {
        std::fs::create_dir_all(dir)?;
        let record = RunRecord {
            path: dir.join("run.toml"),
            params: params.clone(),
            info: RunInfo {
                command: command_line(),
                version: crate::VERSION.into(),
                commit: crate::COMMIT.into(),
                status: RunStatus::Running,
                seconds: 0.0,
                job,
                failed_points: Vec::new(),
            },
            started: Instant::now(),
        };
        record.write(RunStatus::Running)?;
        Ok(record)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes the record with `status` and the seconds since the start (to the millisecond).
    pub fn write(&self, status: RunStatus) -> std::io::Result<()> {
        let info = RunInfo {
            status,
            seconds: (self.started.elapsed().as_secs_f64() * 1e3).round() / 1e3,
            ..self.info.clone()
        };
        std::fs::write(&self.path, text(&self.params, &info))
    }
}

/// The text of a run.toml.
pub fn text(params: &Params, info: &RunInfo) -> String {
    let table = toml::to_string(&RunTable { run: info }).expect("a run record is TOML");
    format!("{HEADER}{}\n{table}", params.to_toml())
}

/// Reads a run.toml back: its parameters and its `[run]` table. A file this build cannot
/// read (not a run record, or one of a format it does not know) is an error that says why.
pub fn read(path: &Path) -> Result<(Params, RunInfo)> {
    let bad = |why: String| Error::InvalidArgument(format!("{}: {why}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
    let table: RunTable<RunInfo> =
        toml::from_str(&text).map_err(|e| bad(format!("not a run record this build reads: {e}")))?;
    let params = crate::params_file::from_toml(&text).map_err(|e| bad(e.to_string()))?;
    Ok((params, table.run))
}
