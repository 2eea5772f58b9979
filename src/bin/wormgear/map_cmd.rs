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
use wormgear::bifurcation::{linear_grid, omega_grid};
use wormgear::study::regime::{self, MapColumn, MapSpec, RegimeMap};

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

pub fn map_cmd(
    c: &Common,
    omega: &str,
    param: &str,
    settle: &SettleArgs,
    executor: Executor,
) -> Result<crate::RunEnd, CliError> {
    let (name, lo, hi, n) = parameter_range("--param", param)?;
    let (wmin, wmax, wn) = params_cli::parse_range("--omega", omega, true)?;
    let p = load_params(c)?;
    let values = linear_grid(lo, hi, n);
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
    let executor_label = match &executor {
        Executor::Local(Some(t)) => format!("local, {t} threads"),
        Executor::Local(None) => format!("local, {} threads", rayon::current_num_threads()),
        Executor::Dask { scheduler, .. } => format!("dask {scheduler}"),
    };
    let mut record = RunRecord::start(&c.out, &p, {
        let mut o = vec![
            opt_str("run_command", "map"),
            opt_str("omega", omega),
            opt_str("param", param),
            opt_str("executor", &executor_label),
        ];
        o.extend(crate::run_options(&spec.options, &c.method, settle));
        o
    })?;
    eprintln!(
        "map: {} columns of {name} x {} omega points, both directions ({} points), {executor_label}",
        spec.columns(),
        spec.omegas.len(),
        2 * spec.points()
    );
    let started = Instant::now();
    let pb = progress(spec.columns() as u64, "columns");
    let columns = match executor {
        Executor::Local(threads) => {
            let run = || regime::map_until(&spec, &|_| pb.inc(1), &STOP);
            match threads {
                Some(t) => rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .map_err(|e| usage(format!("--threads {t}: {e}")))?
                    .install(run)?,
                None => run()?,
            }
        }
        Executor::Dask { scheduler, python } => on_dask(&c.out, &spec, &scheduler, &python, &|| pb.inc(1))?,
    };
    pb.finish_and_clear();
    let map = RegimeMap::from_columns(&spec, columns)?;
    let mut written = crate::Written(
        regime::write_files(&c.out, &spec, &map, "wormgear map", &executor_label).map_err(|reason| CliError::Plot {
            path: c.out.join("map.png"),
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
    if interrupted() || !map.is_complete(&spec) {
        record.write("interrupted")?;
        written.report();
        return Err(CliError::Interrupted {
            dir: c.out.clone(),
            done: format!("{} of {} columns", done.0, done.1),
        });
    }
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
    scheduler: &str,
    python: &str,
    tick: &dyn Fn(),
) -> Result<Vec<MapColumn>, CliError> {
    let spec_path = out.join("map-spec.toml");
    std::fs::write(&spec_path, spec.to_toml()).map_err(io("write", &spec_path))?;
    let mut child = Command::new(python)
        .args(["-m", "wormgear.dask_columns", "--scheduler", scheduler, "--spec"])
        .arg(&spec_path)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| {
            usage(format!(
                "--scheduler needs Python with the wormgear package and dask.distributed (`pip install ./python`); cannot run `{python}`: {e} (set --python or WORMGEAR_PYTHON)"
            ))
        })?;
    let stdout = child.stdout.take().expect("stdout is piped");
    let mut columns = Vec::new();
    for line in BufReader::new(stdout).lines() {
        let line = line.map_err(io("read the Dask driver's output from", Path::new(python)))?;
        let Some((index, hex)) = line.split_once(' ') else {
            continue;
        };
        let bytes = decode_hex(hex.trim())
            .ok_or_else(|| usage(format!("the Dask driver sent a bad line for column {index}")))?;
        columns.push(MapColumn::from_bytes(&bytes)?);
        tick();
    }
    let status = child.wait().map_err(io("wait for", Path::new(python)))?;
    let _ = std::fs::remove_file(&spec_path);
    let _ = std::io::stderr().flush();
    if !status.success() && !interrupted() && columns.len() < spec.columns() {
        return Err(usage(format!(
            "the Dask driver (`{python} -m wormgear.dask_columns`) ended with {status} after {} of {} columns (its message is above)",
            columns.len(),
            spec.columns()
        )));
    }
    if columns.len() < spec.columns() {
        STOP.store(true, std::sync::atomic::Ordering::Relaxed);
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
