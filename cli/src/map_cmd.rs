//! `wormgear map`: a regime map of ω against one more parameter, each column a two-way
//! continuation along ω. Locally the columns run on rayon; with `--scheduler` they run as
//! tasks on a Dask cluster through the Python package (`python -m wormgear.dask_columns`),
//! which streams each finished column back here as bytes; this process writes the files
//! either way, so a map is the same bytes whatever ran it.

use crate::error::{CliError, io, usage};
use crate::record::{RunRecord, opt_str};
use crate::{Common, STOP, SettleArgs, interrupted, load_params, params_cli, progress};
use std::io::{BufRead, BufReader, Write as _};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;
use wormgear_study::bifurcation::{linear_grid, omega_grid};
use wormgear_study::regime::{self, MapColumn, MapSpec, RegimeMap};

/// Where the columns run.
pub enum Executor {
    /// rayon, on this many threads (None: one per core).
    Local(Option<usize>),
    /// A Dask scheduler's address, through this Python interpreter.
    Dask { scheduler: String, python: String },
}

/// `NAME=MIN:MAX:POINTS` of a parameter (`flag` names it in errors); the parameter must be
/// a model parameter other than the speed.
pub fn parameter_range(flag: &str, spec: &str) -> Result<(String, f64, f64, usize), CliError> {
    let (name, range) = spec
        .split_once('=')
        .ok_or_else(|| usage(format!("{flag} `{spec}`: expected NAME=MIN:MAX:POINTS")))?;
    let name = name.trim();
    wormgear::Params::spec(name).map_err(|_| {
        let hint = params_cli::did_you_mean(name)
            .map(|n| format!(" (did you mean `{n}`?)"))
            .unwrap_or_default();
        usage(format!("{flag}: unknown parameter `{name}`{hint}"))
    })?;
    if name == "worm_speed" {
        return Err(usage(format!(
            "{flag} worm_speed: sweep the speed with --omega MIN:MAX:POINTS instead"
        )));
    }
    let (lo, hi, points) = params_cli::parse_range(flag, range, false)?;
    Ok((name.to_string(), lo, hi, points))
}

/// `--param NAME=MIN:MAX:POINTS`, or `NAME=V1,V2,...` (any values, ascending; one or two
/// columns too): the name and the values.
fn parameter_values(spec: &str) -> Result<(String, Vec<f64>), CliError> {
    let (name, list) = spec.split_once('=').unwrap_or((spec, ""));
    if list.contains(':') {
        let (name, lo, hi, n) = parameter_range("--param", spec)?;
        if n > crate::MAX_GRID_POINTS {
            return Err(usage(format!(
                "--param: {n} values is beyond {} columns",
                crate::MAX_GRID_POINTS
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

pub fn map_cmd(
    c: &Common,
    omega: &str,
    param: &str,
    settle: &SettleArgs,
    executor: Executor,
) -> Result<crate::RunEnd, CliError> {
    let (name, values) = parameter_values(param)?;
    let (wmin, wmax, wn) = params_cli::parse_range("--omega", omega, true)?;
    if wn.saturating_mul(values.len()) > regime::MAX_MAP_POINTS {
        return Err(usage(format!(
            "--omega {wn} points x --param {} values is beyond {} map points; split the map",
            values.len(),
            regime::MAX_MAP_POINTS
        )));
    }
    let p = load_params(c)?;
    let spec = MapSpec::new(
        p.clone(),
        &name,
        values,
        omega_grid(wmin, wmax, wn)?,
        settle.settings(c),
    )
    .map_err(|e| match e {
        wormgear::Error::InvalidOption { .. } => crate::flag_error(e),
        wormgear::Error::InvalidParameter { .. } | wormgear::Error::InvalidCombination { .. } => {
            usage(format!("--param {name}: {e}"))
        }
        e => e.into(),
    })?;
    let options = vec![
        opt_str("run_command", "map"),
        opt_str("omega", omega),
        opt_str("param", param),
    ];
    run_map(&c.out, &spec, options, executor, Vec::new())
}

/// `wormgear map --resume DIR`: the map of DIR/map.toml, with the columns DIR/resume.toml
/// holds; the final files are those of an uninterrupted run.
pub fn resume_map(dir: &Path, executor: Executor) -> Result<crate::RunEnd, CliError> {
    let bad = |why: String| usage(format!("cannot resume the map in {}: {why}", dir.display()));
    let spec_path = dir.join("map.toml");
    let text = std::fs::read_to_string(&spec_path).map_err(io("read", &spec_path))?;
    let spec = MapSpec::from_toml(&text).map_err(|e| bad(format!("map.toml: {e}")))?;
    let table: toml::Table = text.parse().map_err(|e| bad(format!("map.toml: {e}")))?;
    if table
        .get("run")
        .and_then(|r| r.get("complete"))
        .and_then(|v| v.as_bool())
        == Some(true)
    {
        return Err(bad("the map is complete".into()));
    }
    let log = dir.join(RESUME);
    let done = read_columns(&spec, &log).map_err(|e| bad(format!("{RESUME}: {e}")))?;
    // The command's own options, from the interrupted run's record.
    let run: toml::Table = std::fs::read_to_string(dir.join("run.toml"))
        .map_err(io("read", &dir.join("run.toml")))?
        .parse()
        .map_err(|e| bad(format!("run.toml: {e}")))?;
    let original = |k: &str| {
        run.get("run")
            .and_then(|r| r.get(k))
            .and_then(|v| v.as_str())
            .unwrap_or("")
            .to_string()
    };
    let options = vec![
        opt_str("run_command", "map"),
        opt_str("omega", &original("omega")),
        opt_str("param", &original("param")),
        opt_str("resumed_from", &format!("{} of {} columns", done.len(), spec.columns())),
    ];
    eprintln!("resuming: {} of {} columns are done", done.len(), spec.columns());
    run_map(dir, &spec, options, executor, done)
}

/// Where a running map keeps its finished columns (one `cINDEX = "HEX"` line each, appended
/// as it finishes), so that an interrupted or crashed map loses nothing finished.
const RESUME: &str = "resume.toml";

/// The complete lines of a column log (a line cut short by a crash is left out).
fn read_columns(spec: &MapSpec, path: &Path) -> Result<Vec<MapColumn>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e.to_string()),
    };
    let mut columns: Vec<MapColumn> = Vec::new();
    for line in text.lines().filter(|l| l.starts_with('c')) {
        let Some((_, hex)) = line.split_once(" = \"") else {
            continue;
        };
        let Some(bytes) = hex.strip_suffix('"').and_then(decode_hex) else {
            continue;
        };
        let column = MapColumn::from_bytes(&bytes).map_err(|e| e.to_string())?;
        if spec.values.get(column.index).map(|v| v.to_bits()) != Some(column.value.to_bits()) {
            return Err(format!("column {} is not of this map", column.index));
        }
        if !columns.iter().any(|c| c.index == column.index) {
            columns.push(column);
        }
    }
    Ok(columns)
}

/// The column log, appended to as columns finish.
struct ColumnLog(std::sync::Mutex<Option<std::fs::File>>);

impl ColumnLog {
    fn open(dir: &Path, append: bool) -> Result<ColumnLog, CliError> {
        let path = dir.join(RESUME);
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(append)
            .write(true)
            .truncate(!append)
            .open(&path)
            .map_err(io("open", &path))?;
        if append {
            // A line cut short by a crash must not swallow the next column's.
            let ends_clean = std::fs::read(&path).map_or(true, |b| b.last().is_none_or(|c| *c == b'\n'));
            if !ends_clean {
                f.write_all(b"\n").map_err(io("write", &path))?;
            }
        } else {
            f.write_all(
                b"# The finished columns of the map in this directory (wormgear map --resume DIR continues it).\n[columns]\n",
            )
            .map_err(io("write", &path))?;
        }
        Ok(ColumnLog(std::sync::Mutex::new(Some(f))))
    }

    fn push(&self, c: &MapColumn) {
        let hex: String = c.to_bytes().iter().map(|b| format!("{b:02x}")).collect();
        let mut guard = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(f) = guard.as_mut()
            && writeln!(f, "c{} = \"{hex}\"", c.index).is_err()
        {
            eprintln!("warning: cannot keep the finished columns in {RESUME} (the map is written at the end)");
            *guard = None;
        }
    }
}

/// Runs the columns of `spec` not in `done` and writes the map's files into `out`.
fn run_map(
    out: &Path,
    spec: &MapSpec,
    options: Vec<(String, String)>,
    executor: Executor,
    done: Vec<MapColumn>,
) -> Result<crate::RunEnd, CliError> {
    let executor_label = match &executor {
        Executor::Local(Some(t)) => format!("local, {t} threads"),
        Executor::Local(None) => format!("local, {} threads", rayon::current_num_threads()),
        Executor::Dask { scheduler, .. } => format!("dask {scheduler}"),
    };
    let mut record = RunRecord::start(out, &spec.params, {
        let mut o = options;
        o.push(opt_str("executor", &executor_label));
        o.extend(crate::run_options(&spec.options, &spec.settings));
        o
    })?;
    // The spec first, so that an interrupted map can be resumed from its directory.
    let empty = RegimeMap::from_columns(spec, Vec::new())?;
    regime::write_spec(out, spec, &empty, "wormgear map", &executor_label).map_err(usage)?;
    let log = ColumnLog::open(out, !done.is_empty())?;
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
        log.push(c);
        pb.inc(1);
    };
    let mut columns = match executor {
        Executor::Local(threads) => {
            let run = || regime::map_columns_until(spec, &todo, &seen, &STOP);
            match threads {
                Some(t) => rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .map_err(|e| usage(format!("--threads {t}: {e}")))?
                    .install(run)?,
                None => run()?,
            }
        }
        Executor::Dask { scheduler, python } => on_dask(out, spec, &todo, &scheduler, &python, &seen)?,
    };
    pb.finish_and_clear();
    drop(log);
    columns.extend(done);
    let name = &spec.parameter;
    let map = RegimeMap::from_columns(spec, columns)?;
    let mut written = crate::Written(
        regime::write_files(out, spec, &map, "wormgear map", &executor_label).map_err(|reason| CliError::Plot {
            path: out.join("map.png"),
            reason,
        })?,
    );
    let (ok, unsettled, failed) = map.tally();
    eprintln!(
        "{} of {} columns in {:.1} s: {ok} cells ok, {unsettled} unsettled, {failed} failed; {} cells where the branches differ",
        map.columns.len(),
        spec.columns(),
        started.elapsed().as_secs_f64(),
        map.hysteresis().len()
    );
    record.failures = map
        .cells()
        .filter(|(_, c)| c.failed())
        .map(|(v, c)| format!("{name} {v}, omega {} ({}): {}", c.omega, c.branch.name(), c.detail))
        .collect();
    let done = (map.columns.len(), spec.columns());
    if interrupted() || !map.is_complete(spec) {
        record.write("interrupted")?;
        written.report();
        return Err(CliError::Interrupted {
            dir: out.to_path_buf(),
            done: format!(
                "{} of {} columns; continue it with `wormgear map --resume {}`",
                done.0,
                done.1,
                out.display()
            ),
        });
    }
    let _ = std::fs::remove_file(out.join(RESUME));
    record.write("complete")?;
    written.0.push(record.path().to_path_buf());
    written.report();
    Ok(if failed > 0 {
        crate::RunEnd::CellsFailed(failed)
    } else {
        crate::RunEnd::Done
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
        let list: Vec<String> = todo.iter().map(|j| j.to_string()).collect();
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
        let Some(rest) = line.strip_prefix(LINE) else {
            continue;
        };
        let column = rest
            .split_once(' ')
            .and_then(|(_, hex)| decode_hex(hex.trim()))
            .map(|bytes| MapColumn::from_bytes(&bytes));
        match column {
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
    let kill = bad.is_some();
    let status = finish(child, kill).map_err(io("wait for", Path::new(python)))?;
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

fn decode_hex(s: &str) -> Option<Vec<u8>> {
    if !s.len().is_multiple_of(2) {
        return None;
    }
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(s.get(i..i + 2)?, 16).ok())
        .collect()
}
