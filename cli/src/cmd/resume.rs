//! `bifurcation --resume DIR` and `damping-study --resume DIR`: continue an interrupted
//! omega sweep, parameter sweep or damping study from its run.toml, its resume.toml and the
//! complete points' CSVs; the final files are those of an uninterrupted run.

use crate::cmd::bifurcation::{self as omega_sweep, OmegaSweep, branches};
use crate::cmd::damping::{self, DampingStudy, value_dir};
use crate::cmd::param_sweep::{self, ParameterSweep};
use crate::common::{Common, RunEnd, STOP, interrupted, progress, start_record};
use crate::error::{CliError, usage};
use crate::params_cli::parameter_range;
use crate::sweeps::{self, Streamed, along_values, counting};
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;
use wormgear::params::Params;
use wormgear_study::bifurcation::{self, Branch, Run, SweepPoint};
use wormgear_study::files::resume::SweepResume;
use wormgear_study::files::run_record::{self, Job, RunInfo, RunStatus};
use wormgear_study::files::sweep_csv::{self, Abscissa};
use wormgear_study::settings::SweepOptions;

fn bad(dir: &Path, why: impl std::fmt::Display) -> CliError {
    usage(format!("--resume {}: {why}", dir.display()))
}

/// What was interrupted, and the abscissa of its continuations in sweep order (ascending;
/// the down branch reverses it).
enum Kind {
    Omega {
        range: (f64, f64),
        markers: Vec<(String, f64)>,
    },
    Parameter {
        name: String,
        omega: f64,
        range: (f64, f64),
    },
    Damping {
        values: Vec<f64>,
        range: (f64, f64),
    },
}

/// The run's kind, its grid, and whether it ran both directions.
fn kind_of(dir: &Path, job: &Job) -> Result<(Kind, Vec<f64>, bool), CliError> {
    match job {
        Job::OmegaSweep(j) if j.chunks == 1 => {
            let parts: Vec<f64> = j.omega_range.split(':').filter_map(|t| t.parse().ok()).collect();
            let [min, max, n] = parts[..] else {
                return Err(bad(
                    dir,
                    format!("omega_range `{}` is not MIN:MAX:POINTS", j.omega_range),
                ));
            };
            let markers = match &j.markers {
                Some(file) => sweeps::read_markers(Path::new(file))?,
                None => Vec::new(),
            };
            let grid = bifurcation::omega_grid(min, max, n as usize)?;
            Ok((
                Kind::Omega {
                    range: (min, max),
                    markers,
                },
                grid,
                j.both_directions,
            ))
        }
        Job::ParameterSweep(j) => {
            let (name, lo, hi, n) = parameter_range("--sweep", &j.sweep)?;
            let grid = bifurcation::linear_grid(lo, hi, n);
            let kind = Kind::Parameter {
                name,
                omega: j.omega,
                range: (lo, hi),
            };
            Ok((kind, grid, j.both_directions))
        }
        Job::DampingStudy(j) => {
            let range = damping::omega_range(&j.omega)?;
            let grid = bifurcation::omega_grid(range.0, range.1, j.points)?;
            let kind = Kind::Damping {
                values: j.xi_p_values.clone(),
                range,
            };
            Ok((kind, grid, true))
        }
        _ => Err(bad(
            dir,
            "only an omega sweep in one chunk per branch, a parameter sweep or a damping study can be resumed",
        )),
    }
}

/// One continuation of a resumed run.
struct Lane {
    /// Its table in resume.toml ("up", or "xi_1.2/down" in a damping study).
    label: String,
    params: Params,
    branch: Branch,
    /// Which set of files it belongs to (the damping value's index; 0 for a sweep).
    group: usize,
    /// Its abscissa values in sweep order, the complete ones first.
    order: Vec<f64>,
    done: usize,
    state: Option<wormgear::State>,
}

/// The groups of files (one sweep, or one per damping value): their directory's prefix and
/// parameters.
fn groups(kind: &Kind, p: &Params) -> Result<Vec<(String, Params)>, CliError> {
    Ok(match kind {
        Kind::Damping { values, .. } => values
            .iter()
            .map(|xi| {
                let mut q = p.clone();
                q.set("mesh_damping_ratio", *xi).map(|_| (value_dir(*xi), q))
            })
            .collect::<wormgear::Result<_>>()?,
        _ => vec![(String::new(), p.clone())],
    })
}

fn abscissa(kind: &Kind) -> Abscissa<'_> {
    match kind {
        Kind::Parameter { name, omega, .. } => Abscissa::Parameter { name, omega: *omega },
        _ => Abscissa::Omega,
    }
}

/// Every lane, checked against the points already in the files; and those points per group.
fn lanes(
    dir: &Path,
    kind: &Kind,
    p: &Params,
    grid: &[f64],
    both: bool,
    info: &RunInfo,
) -> Result<(Vec<Lane>, Vec<Vec<SweepPoint>>), CliError> {
    let resume = SweepResume::read(dir).map_err(|e| bad(dir, e))?;
    let mut lanes = Vec::new();
    let mut old_by_group = Vec::new();
    for (g, (prefix, params)) in groups(kind, p)?.into_iter().enumerate() {
        let old = sweep_csv::read(&dir.join(&prefix), abscissa(kind), &info.failed_points).map_err(|e| bad(dir, e))?;
        for &b in branches(both) {
            let label = if prefix.is_empty() {
                b.name().to_string()
            } else {
                format!("{prefix}/{}", b.name())
            };
            let lane = resume.lane(&label).map_err(|e| bad(dir, e))?;
            let mut order = grid.to_vec();
            if b == Branch::Down {
                order.reverse();
            }
            let mine: Vec<f64> = old.iter().filter(|q| q.branch == b).map(SweepPoint::omega).collect();
            let mut expect: Vec<f64> = order.iter().take(lane.done).copied().collect();
            expect.sort_by(f64::total_cmp);
            if lane.done > order.len()
                || mine.len() != lane.done
                || mine.iter().zip(&expect).any(|(a, e)| a.to_bits() != e.to_bits())
            {
                return Err(bad(dir, format!("the points of {label} do not match resume.toml")));
            }
            lanes.push(Lane {
                label,
                params: params.clone(),
                branch: b,
                group: g,
                order,
                done: lane.done,
                state: lane.next_state,
            });
        }
        old_by_group.push(old);
    }
    Ok((lanes, old_by_group))
}

pub fn run(dir: &Path) -> Result<RunEnd, CliError> {
    let (p, info) = run_record::read(&dir.join("run.toml")).map_err(|e| bad(dir, e))?;
    if info.status != RunStatus::Interrupted {
        return Err(bad(
            dir,
            "its run.toml says the run is not interrupted: nothing to resume",
        ));
    }
    p.validate()?;
    let (kind, grid, both) = kind_of(dir, &info.job)?;
    let settings = info.job.settings().expect("a sweep has settings");
    let opts = settings.options().map_err(crate::common::flag_error)?;
    let (lanes, old_by_group) = lanes(dir, &kind, &p, &grid, both, &info)?;
    let mut record = start_record(dir, &p, info.job.clone().resumed())?;
    record.info.failed_points = info.failed_points.clone();
    let remaining: usize = lanes.iter().map(|l| l.order.len() - l.done).sum();
    let finished: usize = lanes.iter().map(|l| l.done).sum();
    eprintln!("resuming: {finished} points done, {remaining} to go");
    let started = Instant::now();
    let fresh = continue_lanes(dir, &kind, &lanes, &opts, remaining)?;
    let elapsed = started.elapsed().as_secs_f64();
    let mut again = SweepResume::default();
    let mut merged: Vec<Vec<SweepPoint>> = vec![Vec::new(); old_by_group.len()];
    for (lane, new) in lanes.iter().zip(&fresh) {
        let next = if new.is_empty() {
            lane.state
        } else {
            sweeps::lane_of(new, lane.branch).next_state
        };
        let done = lane.done + new.len();
        again.0.insert(
            lane.label.clone(),
            wormgear_study::files::resume::Lane { done, next_state: next },
        );
        let mut mine: Vec<SweepPoint> = old_by_group[lane.group]
            .iter()
            .filter(|q| q.branch == lane.branch)
            .cloned()
            .chain(new.iter().cloned())
            .collect();
        mine.sort_by(|x, y| x.omega().total_cmp(&y.omega()));
        merged[lane.group].extend(mine);
    }
    if interrupted() {
        sweeps::write_resume(dir, &again)?;
    }
    let c = Common::at(dir);
    let total: usize = lanes.iter().map(|l| l.order.len()).sum();
    finish(&c, &p, kind, &merged, &info, total, &mut record, elapsed)
}

/// Each lane's new points (the abscissa in the place of ω for a parameter sweep), streamed
/// after the complete ones already in each group's files.
fn continue_lanes(
    dir: &Path,
    kind: &Kind,
    lanes: &[Lane],
    opts: &SweepOptions,
    remaining: usize,
) -> Result<Vec<Vec<SweepPoint>>, CliError> {
    let pb = progress(remaining as u64, "points");
    let x = abscissa(kind);
    let mut streams = Vec::new();
    for lane in lanes {
        if lane.group == streams.len() {
            let prefix = lane.label.rsplit_once('/').map_or("", |(p, _)| p);
            streams.push(Streamed::open(&dir.join(prefix), &lane.params, x, true)?);
        }
    }
    let count = counting(&pb);
    let results: Vec<wormgear::Result<Vec<SweepPoint>>> = lanes
        .par_iter()
        .map(|lane| {
            let xs = &lane.order[lane.done..];
            let stream = &streams[lane.group];
            // Where the interrupted run stopped: its last point's end state.
            let run = Run::new(&opts.point).stop(&STOP).from(lane.state.as_ref());
            match kind {
                Kind::Parameter { name, omega, .. } => {
                    let on_point = stream.along(xs, &count);
                    let real =
                        run.progress(&on_point)
                            .along_parameter(&lane.params, (name, *omega), lane.branch, xs)?;
                    Ok(along_values(&real, xs))
                }
                _ => {
                    let on_point = |pt: &SweepPoint| {
                        count(pt);
                        stream.push(pt);
                    };
                    Ok(run.progress(&on_point).along_omega(&lane.params, lane.branch, xs))
                }
            }
        })
        .collect();
    drop(streams);
    pb.finish_and_clear();
    results.into_iter().map(|r| r.map_err(CliError::from)).collect()
}

/// The files of the resumed run, as its kind writes them.
#[allow(clippy::too_many_arguments)]
fn finish(
    c: &Common,
    p: &Params,
    kind: Kind,
    merged: &[Vec<SweepPoint>],
    info: &RunInfo,
    total: usize,
    record: &mut run_record::RunRecord,
    elapsed: f64,
) -> Result<RunEnd, CliError> {
    match kind {
        Kind::Omega { range, markers } => {
            let seed = matches!(&info.job, Job::OmegaSweep(j) if j.compare_seed);
            let sweep = OmegaSweep {
                range,
                seed,
                marks: markers,
                total,
            };
            omega_sweep::finish(c, p, &merged[0], &sweep, record, elapsed)
        }
        Kind::Parameter { name, omega, range } => {
            let sweep = ParameterSweep {
                name: &name,
                omega,
                range,
                total,
            };
            param_sweep::finish(c, p, &sweep, &merged[0], record, elapsed)
        }
        Kind::Damping { values, range } => {
            let seed = matches!(&info.job, Job::DampingStudy(j) if j.compare_seed);
            let study = DampingStudy {
                values: &values,
                range,
                seed,
                total,
            };
            damping::finish(c, p, &study, merged, record)
        }
    }
}
