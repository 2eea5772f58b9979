//! `wormgear map`: a regime map of ω against one more parameter, each column a two-way
//! continuation along ω. Locally the columns run on rayon; with `--scheduler` they run as
//! tasks on a Dask cluster through the Python package (`python -m wormgear.dask_columns`),
//! which streams each finished column back here as bytes; this process writes the files
//! either way, so a map is the same bytes whatever ran it.

use crate::args::MapArgs;
use crate::common::{
    Common, MAX_GRID_POINTS, RunEnd, STOP, flag_error, interrupted, progress, start_record, write_record,
};
use crate::error::{CliError, io, usage};
use crate::params_cli::{self, parameter_range};
use std::io::{BufRead, BufReader, Write as _};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;
use wormgear_study::bifurcation::{linear_grid, omega_grid};
use wormgear_study::files::map_files;
use wormgear_study::files::resume::{self, ColumnLog};
use wormgear_study::files::run_record::{Job, MapJob, RunStatus};
use wormgear_study::regime::{self, MapColumn, MapSpec, RegimeMap};

/// Where the columns run.
pub enum Executor {
    /// rayon, on this many threads (None: one per core).
    Local(Option<usize>),
    /// A Dask scheduler's address, through this Python interpreter.
    Dask { scheduler: String, python: String },
}

impl Executor {
    fn label(&self) -> String {
        match self {
            Executor::Local(Some(t)) => format!("local, {t} threads"),
            Executor::Local(None) => format!("local, {} threads", rayon::current_num_threads()),
            Executor::Dask { scheduler, .. } => format!("dask {scheduler}"),
        }
    }
}

/// `--param NAME=MIN:MAX:POINTS`, or `NAME=V1,V2,...` (any values, ascending; one or two
/// columns too): the name and the values.
fn parameter_values(spec: &str) -> Result<(String, Vec<f64>), CliError> {
    let (name, list) = spec.split_once('=').unwrap_or((spec, ""));
    if list.contains(':') {
        let (name, lo, hi, n) = parameter_range("--param", spec)?;
        if n > MAX_GRID_POINTS {
            return Err(usage(format!(
                "--param: {n} values is beyond {MAX_GRID_POINTS} columns"
            )));
        }
        return Ok((name, linear_grid(lo, hi, n)));
    }
    // The list form: the name is checked as in the range form.
    let (name, ..) = parameter_range("--param", &format!("{name}=0:1:3"))?;
    let values = list
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| usage(format!("--param {name}: `{}` is not a number", v.trim())))
        })
        .collect::<Result<Vec<f64>, CliError>>()?;
    if values.windows(2).any(|w| w[0] >= w[1]) {
        return Err(usage(format!("--param {name}: the values must be strictly ascending")));
    }
    Ok((name, values))
}

pub fn run(a: &MapArgs) -> Result<RunEnd, CliError> {
    if a.threads == Some(0) {
        return Err(usage("--threads must be >= 1"));
    }
    let executor = match &a.scheduler {
        Some(scheduler) => Executor::Dask {
            scheduler: scheduler.clone(),
            python: a
                .python
                .clone()
                .or_else(|| std::env::var("WORMGEAR_PYTHON").ok())
                .unwrap_or_else(|| "python3".into()),
        },
        None => Executor::Local(a.threads),
    };
    match (&a.resume, &a.omega, &a.param) {
        (Some(dir), _, _) => resume_map(dir, executor),
        (None, Some(omega), Some(param)) => new_map(a, omega, param, executor),
        _ => Err(usage(
            "give --omega MIN:MAX:POINTS and --param NAME=MIN:MAX:POINTS, or --resume DIR",
        )),
    }
}

fn new_map(a: &MapArgs, omega: &str, param: &str, executor: Executor) -> Result<RunEnd, CliError> {
    let c = Common::new(&a.params, Some(&a.run));
    let (name, values) = parameter_values(param)?;
    let (wmin, wmax, wn) = params_cli::parse_range("--omega", omega, true)?;
    if wn.saturating_mul(values.len()) > regime::MAX_MAP_POINTS {
        return Err(usage(format!(
            "--omega {wn} points x --param {} values is beyond {} map points; split the map",
            values.len(),
            regime::MAX_MAP_POINTS
        )));
    }
    let p = c.load_params()?;
    let spec =
        MapSpec::new(p, &name, values, omega_grid(wmin, wmax, wn)?, c.settings(&a.settle)).map_err(|e| match e {
            wormgear::Error::InvalidOption { .. } => flag_error(e),
            wormgear::Error::InvalidParameter { .. } | wormgear::Error::InvalidCombination { .. } => {
                usage(format!("--param {name}: {e}"))
            }
            e => e.into(),
        })?;
    let job = MapJob {
        omega: omega.to_string(),
        param: param.to_string(),
        resumed_from: None,
        executor: executor.label(),
        settings: ran_settings(&spec),
    };
    run_map(&c.out, &spec, job, executor, Vec::new())
}

/// The settings as the map runs them, for run.toml: the tolerances resolved.
fn ran_settings(spec: &MapSpec) -> wormgear_study::settings::SweepSettings {
    wormgear_study::settings::SweepSettings {
        rtol: Some(spec.options.point.sim.rtol),
        atol: Some(spec.options.point.sim.atol),
        ..spec.settings.clone()
    }
}

/// `wormgear map --resume DIR`: the map of DIR/map.toml, with the columns DIR/resume.toml
/// holds; the final files are those of an uninterrupted run.
fn resume_map(dir: &Path, executor: Executor) -> Result<RunEnd, CliError> {
    let bad = |why: String| usage(format!("cannot resume the map in {}: {why}", dir.display()));
    let (spec, run) = map_files::read_spec(dir).map_err(|e| bad(e.to_string()))?;
    if run.complete {
        return Err(bad("the map is complete".into()));
    }
    let mut done = Vec::new();
    for (index, bytes) in ColumnLog::read(dir).map_err(|e| bad(e.to_string()))? {
        let column = MapColumn::from_bytes(&bytes).map_err(|e| bad(format!("{}: {e}", resume::FILE)))?;
        if column.index != index || spec.values.get(index).map(|v| v.to_bits()) != Some(column.value.to_bits()) {
            return Err(bad(format!("{}: column {index} is not of this map", resume::FILE)));
        }
        done.push(column);
    }
    // The command's own options, from the interrupted run's record.
    let (_, info) = wormgear_study::files::run_record::read(&dir.join("run.toml")).map_err(|e| bad(e.to_string()))?;
    let Job::Map(original) = info.job else {
        return Err(bad("its run.toml is not a map's".into()));
    };
    eprintln!("resuming: {} of {} columns are done", done.len(), spec.columns());
    let job = MapJob {
        resumed_from: Some(format!("{} of {} columns", done.len(), spec.columns())),
        executor: executor.label(),
        settings: ran_settings(&spec),
        ..original
    };
    run_map(dir, &spec, job, executor, done)
}

/// Runs the columns of `spec` not in `done` and writes the map's files into `out`.
fn run_map(
    out: &Path,
    spec: &MapSpec,
    job: MapJob,
    executor: Executor,
    done: Vec<MapColumn>,
) -> Result<RunEnd, CliError> {
    let executor_label = job.executor.clone();
    let mut record = start_record(out, &spec.params, Job::Map(job))?;
    // The spec first, so that an interrupted map can be resumed from its directory.
    let empty = RegimeMap::from_columns(spec, Vec::new())?;
    map_files::write_spec(
        out,
        spec,
        &map_files::MapRun::of(spec, &empty, "wormgear map", &executor_label),
    )?;
    let log = ColumnLog::open(out, !done.is_empty()).map_err(io("open", &out.join(resume::FILE)))?;
    let todo: Vec<usize> = (0..spec.columns())
        .filter(|j| !done.iter().any(|c| c.index == *j))
        .collect();
    eprintln!(
        "map: {} columns of {} x {} omega points, both directions ({} points), {executor_label}",
        spec.columns(),
        spec.parameter,
        spec.omegas.len(),
        2 * spec.points()
    );
    let started = Instant::now();
    let pb = progress(spec.columns() as u64, "columns");
    pb.inc(done.len() as u64);
    let seen = |c: &MapColumn| {
        if !log.push(c.index, &c.to_bytes()) {
            eprintln!(
                "warning: cannot keep the finished columns in {} (the map is written at the end)",
                resume::FILE
            );
        }
        pb.inc(1);
    };
    let mut columns = match executor {
        Executor::Local(threads) => local(spec, &todo, threads, &seen)?,
        Executor::Dask { scheduler, python } => on_dask(out, spec, &todo, &scheduler, &python, &seen)?,
    };
    pb.finish_and_clear();
    drop(log);
    columns.extend(done);
    let map = RegimeMap::from_columns(spec, columns)?;
    let written = map_files::write_files(out, spec, &map, "wormgear map", &executor_label)?;
    finish_map(out, spec, &map, &mut record, written, started)
}

/// The columns `todo` on rayon (on `threads` threads, or one per core).
fn local(
    spec: &MapSpec,
    todo: &[usize],
    threads: Option<usize>,
    seen: &(dyn Fn(&MapColumn) + Sync),
) -> Result<Vec<MapColumn>, CliError> {
    let run = || regime::map_columns_until(spec, todo, seen, &STOP);
    Ok(match threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| usage(format!("--threads {t}: {e}")))?
            .install(run)?,
        None => run()?,
    })
}

/// The end of a map's run: its record, and the message.
fn finish_map(
    out: &Path,
    spec: &MapSpec,
    map: &RegimeMap,
    record: &mut wormgear_study::files::run_record::RunRecord,
    written: Vec<std::path::PathBuf>,
    started: Instant,
) -> Result<RunEnd, CliError> {
    let mut written = crate::common::Written(written);
    let (ok, unsettled, failed) = map.tally();
    eprintln!(
        "{} of {} columns in {:.1} s: {ok} cells ok, {unsettled} unsettled, {failed} failed; {} cells where the branches differ",
        map.columns.len(),
        spec.columns(),
        started.elapsed().as_secs_f64(),
        map.hysteresis().len()
    );
    let name = &spec.parameter;
    record.info.failed_points = map
        .cells()
        .filter(|(_, c)| c.failed())
        .map(|(v, c)| {
            format!(
                "{name} {v}, omega {} ({}): {}",
                c.omega,
                c.branch.name(),
                c.status.detail()
            )
        })
        .collect();
    if interrupted() || !map.is_complete(spec) {
        write_record(record, RunStatus::Interrupted)?;
        written.report();
        return Err(CliError::Interrupted {
            dir: out.to_path_buf(),
            done: format!(
                "{} of {} columns; continue it with `wormgear map --resume {}`",
                map.columns.len(),
                spec.columns(),
                out.display()
            ),
        });
    }
    let _ = std::fs::remove_file(out.join(resume::FILE));
    write_record(record, RunStatus::Complete)?;
    written.0.push(record.path().to_path_buf());
    written.report();
    Ok(if failed > 0 {
        RunEnd::CellsFailed(failed)
    } else {
        RunEnd::Done
    })
}

/// Runs the columns on a Dask cluster through the Python package, which prints one
/// `INDEX HEX` line per finished column (stdout) and its progress and errors (stderr).
fn on_dask(
    out: &Path,
    spec: &MapSpec,
    todo: &[usize],
    scheduler: &str,
    python: &str,
    seen: &dyn Fn(&MapColumn),
) -> Result<Vec<MapColumn>, CliError> {
    let spec_path = out.join("map-spec.toml");
    std::fs::write(&spec_path, spec.to_toml()).map_err(io("write", &spec_path))?;
    // The columns to run go on stdin (a resumed map's list can be long); all: none given.
    let mut command = Command::new(python);
    command
        .args(["-m", "wormgear.dask_columns", "--scheduler", scheduler, "--spec"])
        .arg(&spec_path);
    if todo.len() < spec.columns() {
        command.args(["--columns", "-"]);
    }
    let child = command
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| {
            let _ = std::fs::remove_file(&spec_path);
            usage(format!(
                "--scheduler needs Python with the wormgear package and dask.distributed (`pip install ./python`); cannot run `{python}`: {e} (set --python or WORMGEAR_PYTHON)"
            ))
        })?;
    let result = collect_columns(child, todo, spec, python, seen);
    let _ = std::fs::remove_file(&spec_path);
    let columns = result?;
    if columns.len() < todo.len() {
        STOP.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    Ok(columns)
}

/// The protocol lines' marker: anything else the driver's process prints is passed over.
const LINE: &str = "WGCOL ";

/// One protocol line's column, if the line is whole.
fn column_of(line: &str) -> Option<wormgear::Result<MapColumn>> {
    let rest = line.strip_prefix(LINE)?;
    let (_, hex) = rest.split_once(' ')?;
    resume::decode_hex(hex.trim()).map(|bytes| MapColumn::from_bytes(&bytes))
}

/// Reads the driver's `WGCOL INDEX HEX` lines as they come; on any error the child is killed
/// and reaped. A line cut short by an interruption is left out.
fn collect_columns(
    mut child: std::process::Child,
    todo: &[usize],
    spec: &MapSpec,
    python: &str,
    seen: &dyn Fn(&MapColumn),
) -> Result<Vec<MapColumn>, CliError> {
    let mut stdin = child.stdin.take().expect("stdin is piped");
    let stdout = child.stdout.take().expect("stdout is piped");
    let finish = |mut child: std::process::Child, kill: bool| {
        if kill {
            let _ = child.kill();
        }
        child.wait()
    };
    if todo.len() < spec.columns() {
        let list: Vec<String> = todo.iter().map(ToString::to_string).collect();
        if let Err(e) = writeln!(stdin, "{}", list.join(",")) {
            let _ = finish(child, true);
            return Err(usage(format!("cannot pass the columns to the Dask driver: {e}")));
        }
    }
    drop(stdin);
    let mut columns = Vec::new();
    let mut bad = None;
    for line in BufReader::new(stdout).lines() {
        let Ok(line) = line else { break };
        if !line.starts_with(LINE) {
            continue;
        }
        match column_of(&line) {
            Some(Ok(c)) if todo.contains(&c.index) => {
                seen(&c);
                columns.push(c);
            }
            Some(Err(e)) => {
                bad = Some(e.to_string());
                break;
            }
            _ => {
                bad = Some(format!("a bad line ({} characters)", line.len()));
                break;
            }
        }
    }
    let status = finish(child, bad.is_some()).map_err(io("wait for", Path::new(python)))?;
    let _ = std::io::stderr().flush();
    if let Some(why) = bad
        && !interrupted()
    {
        return Err(usage(format!("the Dask driver sent {why}; the map is not written")));
    }
    if !status.success() && !interrupted() && columns.len() < todo.len() {
        return Err(usage(format!(
            "the Dask driver (`{python} -m wormgear.dask_columns`) ended with {status} after {} of {} columns (its message is above)",
            columns.len(),
            todo.len()
        )));
    }
    Ok(columns)
}
