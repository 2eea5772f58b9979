//! `wormgear`: simulate the worm-gear pair, sweep bifurcation diagrams, run the seed's
//! damping study. Every command writes into `--out DIR` and prints what it wrote.

mod error;
mod map_cmd;
mod params_cli;
mod record;

use error::{CliError, io, usage};
use record::{RunRecord, changed_parameters, opt, opt_str};
use wormgear_study::plot;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use wormgear::analysis::{Motion, detect_period, features};
use wormgear::model::{COORDINATES, Contact, DOF};
use wormgear::ode::Method;
use wormgear::params::{PARAMETERS, Params};
use wormgear::settle::{FEATURES, LyapunovMode, PointOptions, Settling, Status};
use wormgear::sim::{SimOptions, Simulation};
use wormgear_study::bifurcation::{self, Branch, SEED_BIFURCATIONS, SweepOptions, SweepPoint, SweepSettings};

/// Where the parameters come from (every command).
#[derive(Args, Debug, Clone, Default)]
struct ParamArgs {
    /// Set a parameter by its SI name (repeatable), e.g. --set mesh_damping_ratio=1.0.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// A shipped parameter set, applied first: `seed` (presets/seed.toml, the calibrated set
    /// that reproduces the seed's bifurcation sequence).
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// A TOML file of `name = value` parameter pairs (applied after --preset, before --set);
    /// a run's run.toml or `wormgear params --toml` output loads as it is.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
}

/// Where results go and how the solver runs (the commands that integrate).
#[derive(Args, Debug, Clone)]
struct RunArgs {
    /// Output directory (created, and checked writable, before any work starts).
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Relative tolerance of the solver (default: 1e-8 for simulate, 1e-7 for sweeps).
    #[arg(long)]
    rtol: Option<f64>,
    /// Absolute tolerance (units of b_c; default: rtol / 100).
    #[arg(long)]
    atol: Option<f64>,
    /// The Runge-Kutta pair: auto, dopri5 or dop853 (the help text states the switch point
    /// from the constant itself).
    #[arg(long, default_value = "auto", value_parser = ["auto", "dopri5", "dop853"],
          help = format!("The Runge-Kutta pair: auto (DOP853 below rtol {:e}, where it is cheaper; else Dormand-Prince 5(4)), dopri5 or dop853", wormgear::sim::DOP853_BELOW_RTOL))]
    method: String,
}

/// The parameters and run settings of one command.
#[derive(Debug, Clone)]
struct Common {
    set: Vec<String>,
    preset: Option<String>,
    params: Option<PathBuf>,
    out: PathBuf,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: String,
}

impl Common {
    fn new(p: &ParamArgs, r: Option<&RunArgs>) -> Common {
        Common {
            set: p.set.clone(),
            preset: p.preset.clone(),
            params: p.params.clone(),
            out: r.map_or_else(|| PathBuf::from("out"), |r| r.out.clone()),
            rtol: r.and_then(|r| r.rtol),
            atol: r.and_then(|r| r.atol),
            method: r.map_or_else(|| "auto".into(), |r| r.method.clone()),
        }
    }

    fn method(&self) -> Option<Method> {
        // clap's value_parser admits only the names Method::choice reads.
        Method::choice(&self.method).ok().flatten()
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print every parameter with its unit, default and value (with --toml: a parameter file
    /// that --params loads).
    Params {
        #[command(flatten)]
        params: ParamArgs,
        /// Print `name = value` TOML instead of the table.
        #[arg(long)]
        toml: bool,
    },
    /// Simulate one operating point: time series, events, phase portrait, Poincaré map.
    #[command(allow_negative_numbers = true, group(clap::ArgGroup::new("speed").multiple(false)))]
    Simulate {
        #[command(flatten)]
        params: ParamArgs,
        #[command(flatten)]
        run: RunArgs,
        /// Dimensionless mesh frequency omega = z1 * speed / omega_n (or give --worm-rpm or
        /// --mesh-hz; none: the parameters' worm_speed).
        #[arg(long, group = "speed")]
        omega: Option<f64>,
        /// The operating point as the worm's speed [rpm].
        #[arg(long, group = "speed")]
        worm_rpm: Option<f64>,
        /// The operating point as the mesh frequency z1 * speed [Hz].
        #[arg(long, group = "speed")]
        mesh_hz: Option<f64>,
        /// Mesh damping ratio (shorthand for --set mesh_damping_ratio=V).
        #[arg(long)]
        xi_p: Option<f64>,
        /// Forcing periods recorded after the transient.
        #[arg(long, default_value_t = 100)]
        periods: u32,
        /// Forcing periods discarded first.
        #[arg(long, default_value_t = 300)]
        transient: u32,
        /// Samples per forcing period in timeseries.csv.
        #[arg(long, default_value_t = 64)]
        samples: u32,
        /// Record only the Poincaré section: section.csv, one row per forcing period, instead
        /// of timeseries.csv (memory and disk stay bounded for any --periods); no events.csv.
        #[arg(long)]
        section_only: bool,
    },
    /// Bifurcation diagram over omega (Poincaré section at the meshing period).
    #[command(allow_negative_numbers = true, group(clap::ArgGroup::new("speed").multiple(false)))]
    Bifurcation {
        #[command(flatten)]
        params: ParamArgs,
        #[command(flatten)]
        run: RunArgs,
        /// The sweep in the dimensionless mesh frequency: MIN:MAX:POINTS, e.g. 0.1:2.5:1000.
        #[arg(long, allow_hyphen_values = true, group = "speed")]
        omega: Option<String>,
        /// The sweep in worm speed [rpm]: MIN:MAX:POINTS, e.g. 500:20000:1000.
        #[arg(long, allow_hyphen_values = true, group = "speed")]
        worm_rpm: Option<String>,
        /// The sweep in mesh frequency z1 * speed [Hz]: MIN:MAX:POINTS.
        #[arg(long, allow_hyphen_values = true, group = "speed")]
        mesh_hz: Option<String>,
        /// Sweep a parameter instead, at a fixed operating point: NAME=MIN:MAX:POINTS, e.g.
        /// backlash=5e-5:2e-4:200. Then --omega, --worm-rpm or --mesh-hz is one value (none:
        /// the parameters' worm_speed).
        #[arg(long, value_name = "NAME=MIN:MAX:POINTS", allow_hyphen_values = true)]
        sweep: Option<String>,
        /// Mesh damping ratio (shorthand for --set mesh_damping_ratio=V).
        #[arg(long)]
        xi_p: Option<f64>,
        #[command(flatten)]
        settle: SettleArgs,
        /// Sweep down as well as up (shows jumps and hysteresis).
        #[arg(long)]
        both_directions: bool,
        /// Contiguous chunks per branch, run in parallel. 1 (the default) is one seamless
        /// continuation per branch, independent of the machine; more restart from the static
        /// equilibrium at each seam, so results change at the seams and with this number.
        #[arg(long, default_value_t = 1)]
        chunks: usize,
        /// Print the seed's values next to the detected bifurcations (always on with
        /// --preset seed).
        #[arg(long)]
        compare_seed: bool,
        /// Reference values to mark on the diagram: a CSV file of `label,omega` lines (a
        /// header line is allowed), drawn as dashed lines with their labels.
        #[arg(long, value_name = "FILE")]
        markers: Option<PathBuf>,
        /// Continue the interrupted omega sweep in DIR (its run.toml holds everything else):
        /// the final files are those of an uninterrupted run.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["omega", "worm_rpm", "mesh_hz", "sweep"])]
        resume: Option<PathBuf>,
    },
    /// The damping study: one two-way diagram per mesh damping ratio (the seed's: xi_p in
    /// {0.08, 1.0, 1.2} over omega in [0.1, 2.5]).
    #[command(allow_negative_numbers = true)]
    DampingStudy {
        #[command(flatten)]
        params: ParamArgs,
        #[command(flatten)]
        run: RunArgs,
        /// Omega points per diagram.
        #[arg(long, default_value_t = 600)]
        points: usize,
        /// The mesh damping ratios, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "0.08,1.0,1.2")]
        values: Vec<f64>,
        /// The omega range MIN:MAX of every diagram.
        #[arg(long, default_value = "0.1:2.5")]
        omega: String,
        /// Continue the interrupted damping study in DIR (its run.toml holds everything
        /// else): the final files are those of an uninterrupted run.
        #[arg(long, value_name = "DIR")]
        resume: Option<PathBuf>,
        #[command(flatten)]
        settle: SettleArgs,
    },
    /// A regime map: omega against one more parameter, each column a two-way continuation
    /// along omega; writes map.csv, map.png/.svg (the regime chart, one panel per branch,
    /// hysteresis marked), map.toml and run.toml. Locally on rayon, or on a Dask cluster.
    #[command(allow_negative_numbers = true)]
    Map {
        #[command(flatten)]
        params: ParamArgs,
        #[command(flatten)]
        run: RunArgs,
        /// The omega grid of every column: MIN:MAX:POINTS, e.g. 0.5:1.8:200.
        #[arg(long, allow_hyphen_values = true, required_unless_present = "resume")]
        omega: Option<String>,
        /// The other parameter, by its SI name: NAME=MIN:MAX:POINTS, e.g.
        /// backlash=5e-5:3e-4:50, or a list NAME=V1,V2,... (one column per value). A torque
        /// keeps the pair balanced: the other torque follows (Te = Tg z2/z1).
        #[arg(
            long,
            value_name = "NAME=MIN:MAX:POINTS",
            allow_hyphen_values = true,
            required_unless_present = "resume"
        )]
        param: Option<String>,
        /// Continue the interrupted map in DIR (its map.toml holds the spec, its resume.toml
        /// the finished columns): the final files are those of an uninterrupted run.
        #[arg(long, value_name = "DIR", conflicts_with_all = [
            "omega", "param", "set", "preset", "params", "out", "rtol", "atol", "method",
            "transient", "transient_converging", "record", "settling", "lyapunov",
        ])]
        resume: Option<PathBuf>,
        #[command(flatten)]
        settle: SettleArgs,
        /// Threads for the local run (default: one per core); the map does not depend on it.
        #[arg(long, conflicts_with = "scheduler")]
        threads: Option<usize>,
        /// Run the columns as tasks on this Dask scheduler (e.g. tcp://host:8786), through
        /// the Python package (`pip install ./python` where this runs and on every worker).
        #[arg(long, value_name = "ADDRESS")]
        scheduler: Option<String>,
        /// The Python interpreter with the wormgear package, for --scheduler (default:
        /// $WORMGEAR_PYTHON, else python3).
        #[arg(long, value_name = "PATH")]
        python: Option<String>,
    },
    /// Print a shell completion script: wormgear completions bash > /etc/bash_completion.d/wormgear.
    Completions {
        /// bash, zsh, fish, elvish or powershell.
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff): wormgear man > wormgear.1.
    Man,
}

/// How each swept point ends its transient and its record.
#[derive(Args, Debug, Clone)]
struct SettleArgs {
    /// Most forcing periods of transient per point (adaptive: it ends when the Poincaré
    /// section has settled, or here unless it is visibly converging; a transient far from
    /// any recurrence is recorded after a third of this; fixed: exactly this many).
    /// Doubled for a start from equilibrium.
    #[arg(long, default_value_t = 300)]
    transient: u32,
    /// Most forcing periods of transient for a point whose section is visibly converging
    /// (a slow spiral towards an orbit near a bifurcation); adaptive settling only.
    #[arg(long, default_value_t = 1500)]
    transient_converging: u32,
    /// Most forcing periods recorded per point (adaptive: until the period is confirmed or
    /// chaos is established; fixed: exactly this many).
    #[arg(long, default_value_t = 400)]
    record: u32,
    /// adaptive (the default) or fixed (exactly --transient then --record periods).
    #[arg(long, default_value = "adaptive", value_parser = ["adaptive", "fixed"])]
    settling: String,
    /// When the Lyapunov twin runs: auto (only where no period settled, where it decides
    /// chaos), always, or never.
    #[arg(long, default_value = "auto", value_parser = ["auto", "always", "never"])]
    lyapunov: String,
}

impl SettleArgs {
    /// The library's settings of these flags with the tolerances and method of `c`.
    fn settings(&self, c: &Common) -> SweepSettings {
        SweepSettings {
            rtol: c.rtol,
            atol: c.atol,
            method: c.method(),
            // clap's value_parsers admit only the names these read.
            settling: Settling::from_name(&self.settling).unwrap_or_default(),
            transient: self.transient,
            transient_converging: self.transient_converging,
            record: self.record,
            lyapunov: LyapunovMode::from_name(&self.lyapunov).unwrap_or_default(),
        }
    }
}

/// An invalid option named by its flag.
fn flag_error(e: wormgear::Error) -> CliError {
    match e {
        wormgear::Error::InvalidOption { field, reason } => usage(format!("--{} {reason}", field.replace('_', "-"))),
        e => e.into(),
    }
}

/// Defaults, then the preset, the parameter file and the --set assignments. When the input
/// torque is given but the load torque is not, the load torque is set to the static balance
/// Tg z2/z1 (a note says so): an unbalanced pair drifts and changes the mean mesh force.
fn load_params(c: &Common) -> Result<Params, CliError> {
    let mut p = Params::default();
    let mut given = Vec::new();
    if let Some(name) = &c.preset {
        given.extend(params_cli::apply_toml(
            &mut p,
            params_cli::preset(name)?,
            &format!("preset {name}"),
        )?);
    }
    if let Some(file) = &c.params {
        given.extend(params_cli::apply_file(&mut p, file)?);
    }
    given.extend(params_cli::apply_sets(&mut p, &c.set)?);
    p.validate()?;
    let has = |n: &str| given.iter().any(|g| g == n);
    if has("input_torque") && !has("load_torque") {
        p.load_torque = p.balanced_load_torque()?;
        eprintln!(
            "note: load_torque = {:.6} N.m, the static balance of input_torque = {} N.m (Tg z2/z1); set load_torque to override",
            p.load_torque, p.input_torque
        );
    }
    Ok(p)
}

fn tolerances(c: &Common, default_rtol: f64) -> Result<(f64, f64), CliError> {
    wormgear::sim::tolerances(c.rtol, c.atol, default_rtol).map_err(flag_error)
}

struct Written(Vec<PathBuf>);

impl Written {
    fn file(&mut self, path: PathBuf, contents: &str) -> Result<(), CliError> {
        std::fs::write(&path, contents).map_err(io("write", &path))?;
        self.0.push(path);
        Ok(())
    }
    /// A figure: `draw` writes `path` (PNG) and its SVG sibling.
    fn plot(&mut self, path: PathBuf, draw: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), CliError> {
        draw(&path).map_err(|reason| CliError::Plot {
            path: path.clone(),
            reason,
        })?;
        self.0.push(plot::svg_path(&path));
        self.0.push(path);
        Ok(())
    }
    fn report(&self) {
        for p in &self.0 {
            println!("wrote {}", p.display());
        }
    }
}

/// A CSV table in memory (the `csv` crate: quoting where a field needs it).
struct Table(csv::Writer<Vec<u8>>);

impl Table {
    fn new<S: AsRef<str>>(header: impl IntoIterator<Item = S>) -> Table {
        let mut t = Table(csv::Writer::from_writer(Vec::new()));
        t.row(header.into_iter().map(|h| h.as_ref().to_string()));
        t
    }
    fn row(&mut self, fields: impl IntoIterator<Item = String>) {
        self.0.write_record(fields).expect("writing to memory");
    }
    fn text(self) -> String {
        let bytes = self.0.into_inner().expect("writing to memory");
        String::from_utf8(bytes).expect("fields are UTF-8")
    }
}

fn out_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(io("create", dir))
}

fn print_params(p: &Params) {
    println!(
        "{:<30} {:>6} {:>20} {:>20}  description",
        "name", "unit", "default", "value"
    );
    for spec in PARAMETERS {
        let v = (spec.get)(p);
        println!(
            "{:<30} {:>6} {:>20} {:>20}  {}",
            spec.name, spec.unit, spec.default, v, spec.description
        );
    }
    let desc = "Equations: newton-consistent or seed-literal (docs/model.md section 3)";
    println!(
        "{:<30} {:>6} {:>20} {:>20}  {desc}",
        "formulation",
        "-",
        "newton-consistent",
        p.formulation.name()
    );
}

fn contact_label(c: Contact) -> &'static str {
    match c {
        Contact::DriveSide => "drive",
        Contact::Separated => "separated",
        Contact::BackSide => "back",
    }
}

/// Most samples of one `simulate` (16 bytes each for the plots: 320 MB).
const MAX_SAMPLES: u64 = 20_000_000;
/// Most points of one sweep grid.
const MAX_GRID_POINTS: usize = 1_000_000;

/// Set by SIGINT: the commands stop between points (or blocks of periods), write what is
/// complete, mark run.toml `interrupted` and exit with status 130.
static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn interrupted() -> bool {
    STOP.load(std::sync::atomic::Ordering::Relaxed)
}

/// The first SIGINT asks to stop; a second one quits at once.
fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, std::sync::atomic::Ordering::Relaxed) {
            eprintln!("\nwormgear: interrupted again: quitting without writing");
            std::process::exit(130);
        }
        eprintln!(
            "\nwormgear: interrupt: finishing the points in flight, then writing what is complete (Ctrl-C again to quit at once)"
        );
    });
}

/// The units an operating point or a sweep can be given in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SpeedUnit {
    /// The dimensionless mesh frequency ω = z1 n / ω_n.
    Omega,
    /// The worm's speed n [rpm].
    WormRpm,
    /// The mesh frequency z1 n [Hz].
    MeshHz,
}

impl SpeedUnit {
    fn flag(self) -> &'static str {
        match self {
            SpeedUnit::Omega => "--omega",
            SpeedUnit::WormRpm => "--worm-rpm",
            SpeedUnit::MeshHz => "--mesh-hz",
        }
    }
    fn to_omega(self, p: &Params, v: f64) -> f64 {
        use std::f64::consts::TAU;
        match self {
            SpeedUnit::Omega => v,
            SpeedUnit::WormRpm => p.worm_threads * v * TAU / 60.0 / p.omega_n(),
            SpeedUnit::MeshHz => TAU * v / p.omega_n(),
        }
    }
}

/// The worm speed [rpm] and mesh frequency [Hz] of ω under `p`.
fn engineering_units(p: &Params, omega: f64) -> (f64, f64) {
    p.engineering_units(omega)
}

/// What `simulate` records.
struct Record {
    periods: u32,
    transient: u32,
    samples: u32,
    section_only: bool,
}

/// The last `cap` items pushed (what the plots show of a long run).
struct Tail<T> {
    items: std::collections::VecDeque<T>,
    cap: usize,
}

impl<T> Tail<T> {
    fn new(cap: usize) -> Self {
        Tail {
            items: std::collections::VecDeque::new(),
            cap,
        }
    }
    fn push(&mut self, v: T) {
        if self.items.len() == self.cap {
            self.items.pop_front();
        }
        self.items.push_back(v);
    }
}

/// Periods of the record the plots and the period test keep (the steady state's tail).
const PLOT_PERIODS: usize = 1000;
/// Section points the Poincaré map keeps.
const PLOT_SECTION: usize = 100_000;
/// Contact events kept for events.csv (the impact counters count every one).
const MAX_EVENTS: usize = 2_000_000;

fn simulate(c: &Common, speed: Option<(SpeedUnit, f64)>, xi_p: Option<f64>, shape: Record) -> Result<(), CliError> {
    let Record {
        periods,
        transient,
        samples,
        section_only,
    } = shape;
    // One sample per period at the section when only the section is recorded.
    let samples = if section_only { 1 } else { samples };
    if let Some((unit, v)) = speed
        && !(v.is_finite() && v > 0.0)
    {
        return Err(usage(format!("{} {v} must be > 0", unit.flag())));
    }
    if periods == 0 || samples == 0 {
        return Err(usage("--periods and --samples must be >= 1"));
    }
    let total = u64::from(periods) * u64::from(samples) + 1;
    if !section_only && total > MAX_SAMPLES {
        return Err(usage(format!(
            "--periods {periods} x --samples {samples} = {total} samples: beyond {MAX_SAMPLES} rows of timeseries.csv (some 6 GB); lower --samples or --periods, or record the section only (--section-only)"
        )));
    }
    let mut p = load_params(c)?;
    if let Some(x) = xi_p {
        p.set("mesh_damping_ratio", x)?;
    }
    // No operating point given: the parameters' own worm_speed (--set or --params).
    let omega = match speed {
        Some((unit, v)) => unit.to_omega(&p, v),
        None => p.groups()?.omega,
    };
    if omega.is_nan() || omega <= 0.0 {
        return Err(usage(format!("the worm speed {} rad/s must be > 0", p.worm_speed)));
    }
    p.set_omega(omega)?;
    let (worm_rpm, mesh_hz) = engineering_units(&p, omega);
    eprintln!("operating point: omega = {omega:.6}, worm speed {worm_rpm:.1} rpm, mesh frequency {mesh_hz:.1} Hz");
    let (rtol, atol) = tolerances(c, 1e-8)?;
    let record = RunRecord::start(
        &c.out,
        &p,
        vec![
            opt_str("run_command", "simulate"),
            opt("omega", omega),
            opt("worm_rpm", worm_rpm),
            opt("mesh_hz", mesh_hz),
            opt("periods", periods),
            opt("transient", transient),
            opt("samples", samples),
            opt("section_only", section_only),
            opt("rtol", rtol),
            opt("atol", atol),
            opt_str("method", &c.method),
        ],
    )?;
    let opts = SimOptions {
        rtol,
        atol,
        method: c.method(),
        record_events: !section_only,
        max_logged_events: MAX_EVENTS,
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&p, &opts)?;
    let model = sim.model().clone();
    let g = model.groups().clone();
    let started = Instant::now();
    let n = periods as usize;
    let m = samples as usize;
    // Progress in forcing periods, transient and record; SIGINT stops between blocks.
    let pb = progress(u64::from(transient) + n as u64, "forcing periods");
    let header = std::iter::once("tau".to_string())
        .chain(COORDINATES.iter().map(|n| n.to_string()))
        .chain(COORDINATES.iter().map(|n| format!("{n}_dot")))
        .chain(["xn", "xn_dot", "P", "contact"].map(String::from))
        .chain(["t_s", "mesh_force_N", "dynamic_factor"].map(String::from))
        .chain(COORDINATES[..6].iter().map(|n| format!("support_force_{n}_N")));
    // The series streams to its file: memory holds only what the plots need.
    let ts_path = c.out.join(if section_only { "section.csv" } else { "timeseries.csv" });
    let mut ts = csv::Writer::from_path(&ts_path).map_err(|e| usage(format!("{}: {e}", ts_path.display())))?;
    ts.write_record(header)
        .map_err(|e| usage(format!("{}: {e}", ts_path.display())))?;
    let mut write_error: Option<csv::Error> = None;
    let mut orbit: Tail<(f64, f64, f64)> = Tail::new(PLOT_PERIODS * m + 1);
    let mut section: Tail<(f64, f64)> = Tail::new(PLOT_SECTION);
    let mut feats: Tail<[f64; FEATURES]> = Tail::new(PLOT_PERIODS + 1);
    let mut f_lo = [f64::INFINITY; FEATURES];
    let mut f_hi = [f64::NEG_INFINITY; FEATURES];
    let mut i = 0usize;
    let static_force = g.mean_mesh_force() * g.force_scale;
    let mut on_sample = |tau: f64, y: &wormgear::State| {
        let o = model.outputs(tau, y);
        let outputs = [
            o.xn.to_string(),
            o.xn_dot.to_string(),
            o.p.to_string(),
            o.contact.code().to_string(),
            (tau / g.omega_n).to_string(),
            o.mesh_force.to_string(),
            (o.mesh_force / static_force).to_string(),
        ];
        let row = std::iter::once(tau.to_string())
            .chain((0..2 * DOF).map(|k| y[k].to_string()))
            .chain(outputs)
            .chain(o.support_forces.iter().map(|f| f.to_string()));
        if let Err(e) = ts.write_record(row)
            && write_error.is_none()
        {
            write_error = Some(e);
        }
        if !section_only {
            orbit.push((tau, o.xn, o.xn_dot));
        }
        let f = features(&model, tau, y);
        for j in 0..FEATURES {
            f_lo[j] = f_lo[j].min(f[j]);
            f_hi[j] = f_hi[j].max(f[j]);
        }
        if i.is_multiple_of(m) {
            section.push((o.xn, o.xn_dot));
            feats.push(f);
        }
        i += 1;
    };
    let end = sim.run_record(
        (transient, periods, samples),
        &interrupted,
        &mut |k| pb.inc(k),
        &mut on_sample,
    )?;
    let (done, recorded, transient_impacts) = (u64::from(end.transient), end.recorded, end.transient_impacts);
    pb.finish_and_clear();
    if let Some(e) = write_error {
        return Err(usage(format!("{}: {e}", ts_path.display())));
    }
    ts.flush().map_err(io("write", &ts_path))?;
    drop(ts);
    if interrupted() {
        record.write("interrupted")?;
        return Err(CliError::Interrupted {
            dir: c.out.clone(),
            done: format!(
                "{} of {} transient and {recorded} of {n} recorded periods",
                done.min(u64::from(transient)),
                transient
            ),
        });
    }
    let elapsed = started.elapsed().as_secs_f64();
    let mut ev = Table::new(["tau", "surface", "direction", "kind"]);
    let (events, dropped) = sim.take_events();
    if dropped > 0 {
        eprintln!(
            "note: events.csv lists the first {MAX_EVENTS} contact events; {dropped} more were counted, not listed"
        );
    }
    for e in &events {
        ev.row([
            e.tau.to_string(),
            e.surface.label(),
            e.direction_name().to_string(),
            e.kind().to_string(),
        ]);
    }
    out_dir(&c.out)?;
    let mut w = Written(Vec::new());
    w.0.push(ts_path.clone());
    if !section_only {
        w.file(c.out.join("events.csv"), &ev.text())?;
    }
    // The recurrence test of the sweeps (the same features and tolerance).
    let ranges: [f64; FEATURES] = std::array::from_fn(|j| f_hi[j] - f_lo[j]);
    let po = PointOptions::default();
    // The period test over the record's tail (at most PLOT_PERIODS periods), skipping the
    // record's first point (the transient's end) when the record is that short.
    let feats: Vec<[f64; FEATURES]> = feats.items.into_iter().collect();
    let skip = usize::from(n < PLOT_PERIODS + 1);
    let per = detect_period(&feats[skip..], po.max_period, po.period_tolerance, Some(&ranges));
    let imp = sim.impacts();
    let label = if per > 0 {
        format!("period-{per}")
    } else {
        format!("no period up to {} over {n} periods", po.max_period)
    };
    let title = format!("omega = {omega}, {}: {label}", changed_parameters(&p));
    let orbit: Vec<(f64, f64, f64)> = orbit.items.into_iter().collect();
    let phase_orbit: Vec<(f64, f64)> = orbit.iter().map(|o| (o.1, o.2)).collect();
    let section: Vec<(f64, f64)> = section.items.into_iter().collect();
    let section_points = &section[usize::from(n < PLOT_SECTION)..];
    if !section_only {
        w.plot(c.out.join("phase.png"), |path| {
            plot::phase(path, &phase_orbit, None, &format!("Phase portrait, {title}"))
        })?;
    }
    w.plot(c.out.join("poincare.png"), |path| {
        plot::phase(
            path,
            &phase_orbit,
            Some(section_points),
            &format!("Poincare map, {title}"),
        )
    })?;
    if !section_only {
        let last = (n.min(10) * m).min(orbit.len());
        let tail: Vec<(f64, f64)> = orbit[orbit.len() - last..].iter().map(|o| (o.0, o.1)).collect();
        w.plot(c.out.join("time.png"), |path| {
            plot::time(
                path,
                &tail,
                g.b,
                &format!("xn over the last {} periods, {title}", n.min(10)),
            )
        })?;
    }
    record.write("complete")?;
    w.0.push(record.path().to_path_buf());
    w.report();
    let last_contact = sim.outputs().contact;
    println!(
        "omega = {omega}: {label}; {:.3} drive-side and {:.3} back-side impacts per period ({} during the transient); contact at the end: {}; {:.2} s",
        imp.drive_side as f64 / n as f64,
        imp.back_side as f64 / n as f64,
        transient_impacts.total(),
        contact_label(last_contact),
        elapsed
    );
    Ok(())
}

fn progress(total: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(total);
    if std::io::stderr().is_terminal() {
        pb.set_draw_target(ProgressDrawTarget::stderr());
        pb.set_style(
            ProgressStyle::with_template(&format!(
                "{{spinner}} {{elapsed_precise}} {{bar:30}} {{pos}}/{{len}} {what}, {{eta}} left"
            ))
            .expect("valid template"),
        );
    } else {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    pb
}

fn sweep_options(c: &Common, settle: &SettleArgs, chunks: usize) -> Result<SweepOptions, CliError> {
    let mut opts = settle.settings(c).options().map_err(flag_error)?;
    opts.chunks = chunks;
    Ok(opts)
}

/// Appends each finished point's rows to points.csv and summary.csv while a sweep runs, in
/// the order points finish, so that a crash loses nothing finished (run.toml's `status`
/// says the files are partial); the complete files are rewritten sorted at the end.
struct Streamed {
    params: Params,
    /// A parameter sweep's parameter and fixed ω (None: an ω sweep).
    along: Option<(String, f64)>,
    files: std::sync::Mutex<Option<(std::fs::File, std::fs::File)>>,
}

impl Streamed {
    /// Starts both files with their headers, or (`append`) continues existing ones.
    fn open(out: &Path, params: &Params, x: Abscissa, append: bool) -> Result<Streamed, CliError> {
        out_dir(out)?;
        let open = |name: &str| -> Result<std::fs::File, CliError> {
            let path = out.join(name);
            std::fs::OpenOptions::new()
                .create(true)
                .append(append)
                .write(true)
                .truncate(!append)
                .open(&path)
                .map_err(io("open", &path))
        };
        let (mut pts, mut sum) = (open("points.csv")?, open("summary.csv")?);
        if !append {
            use std::io::Write;
            let (ph, sh) = sweep_csvs(params, &[], x);
            pts.write_all(ph.as_bytes())
                .map_err(io("write", &out.join("points.csv")))?;
            sum.write_all(sh.as_bytes())
                .map_err(io("write", &out.join("summary.csv")))?;
        }
        let along = match x {
            Abscissa::Omega => None,
            Abscissa::Parameter { name, omega } => Some((name.to_string(), omega)),
        };
        Ok(Streamed {
            params: params.clone(),
            along,
            files: std::sync::Mutex::new(Some((pts, sum))),
        })
    }

    /// Appends a point: an ω sweep's as it is, a parameter sweep's with the parameter's
    /// value in the place of ω (as [`along_values`] lays it out).
    fn push(&self, pt: &SweepPoint) {
        use std::io::Write;
        let x = match &self.along {
            None => Abscissa::Omega,
            Some((name, omega)) => Abscissa::Parameter { name, omega: *omega },
        };
        let (p, s) = sweep_csvs(&self.params, std::slice::from_ref(pt), x);
        let body = |t: &str| t.split_once('\n').map(|(_, rest)| rest.to_string()).unwrap_or_default();
        let mut guard = self.files.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((pf, sf)) = guard.as_mut()
            && (pf.write_all(body(&p).as_bytes()).is_err() || sf.write_all(body(&s).as_bytes()).is_err())
        {
            eprintln!("warning: cannot stream the finished points (the files are written at the end)");
            *guard = None;
        }
    }

    /// A parameter sweep's callback for one continuation along `values` (in its order):
    /// streams each finished point with its value as the abscissa.
    fn along<'a>(
        &'a self,
        values: &'a [f64],
        then: impl Fn(&SweepPoint) + Sync + 'a,
    ) -> impl Fn(&SweepPoint) + Sync + 'a {
        let next = std::sync::atomic::AtomicUsize::new(0);
        move |pt: &SweepPoint| {
            then(pt);
            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if let Some(v) = values.get(i) {
                self.push(&along_values(std::slice::from_ref(pt), &[*v])[0]);
            }
        }
    }
}

/// The callback of a sweep: reports a failed point and advances the progress bar.
fn counting(pb: &ProgressBar) -> impl Fn(&SweepPoint) + Sync + '_ {
    move |pt| {
        report_failure(pt, pb);
        pb.inc(1);
    }
}

/// Every failed point, with where its branch continues (printed to stderr as they happen).
fn report_failure(p: &SweepPoint, pb: &ProgressBar) {
    if let Status::Failed(_) = p.result.status {
        pb.suspend(|| {
            eprintln!(
                "warning: omega = {} ({} branch) {}: {}; the branch continues from the static equilibrium",
                p.omega(),
                p.branch.name(),
                p.result.status.label(),
                p.result.status.detail()
            )
        });
    }
}

/// Reference markers from a CSV file of `label,omega` lines.
fn read_markers(path: &Path) -> Result<Vec<(String, f64)>, CliError> {
    let text = std::fs::read_to_string(path).map_err(io("read", path))?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some((label, value)) = line.rsplit_once(',') else {
            return Err(usage(format!("{}:{}: expected `label,omega`", path.display(), k + 1)));
        };
        match value.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => out.push((label.trim().to_string(), v)),
            _ if k == 0 => {} // a header line
            _ => {
                return Err(usage(format!(
                    "{}:{}: `{}` is not a number",
                    path.display(),
                    k + 1,
                    value.trim()
                )));
            }
        }
    }
    Ok(out)
}

/// What a sweep's points are laid out along.
#[derive(Clone, Copy)]
enum Abscissa<'a> {
    Omega,
    /// A parameter at the fixed ω: the points' `omega()` holds the parameter's value (the
    /// projection `parameter_sweep_cmd` makes for the tables, detection and plots).
    Parameter {
        name: &'a str,
        omega: f64,
    },
}

impl Abscissa<'_> {
    fn name(&self) -> &str {
        match self {
            Abscissa::Omega => "omega",
            Abscissa::Parameter { name, .. } => name,
        }
    }
}

/// points.csv and summary.csv. Columns without a unit suffix are dimensionless (ω, and xn in
/// units of b_c); `worm_rpm` and `mesh_hz` give ω in engineers' units. A parameter sweep has
/// the parameter (SI, by name) first and the fixed ω as an `omega` column before them.
fn sweep_csvs(p: &Params, points: &[SweepPoint], x: Abscissa) -> (String, String) {
    let fixed = |mut cols: Vec<&'static str>| {
        if let Abscissa::Parameter { .. } = x {
            cols.insert(cols.len() - 2, "omega");
        }
        cols
    };
    let mut pts = Table::new(
        std::iter::once(x.name().to_string()).chain(
            fixed(vec!["branch", "xn", "xn_dot", "worm_rpm", "mesh_hz"])
                .into_iter()
                .map(String::from),
        ),
    );
    let mut sum = Table::new(
        std::iter::once(x.name().to_string()).chain(
            fixed(vec![
                "branch",
                "start",
                "status",
                "motion",
                "period",
                "impacts_per_period",
                "xn_min",
                "xn_max",
                "lyapunov",
                "lyapunov_err",
                "transient_periods",
                "record_periods",
                "worm_rpm",
                "mesh_hz",
            ])
            .into_iter()
            .map(String::from),
        ),
    );
    let num = |v: f64| if v.is_finite() { v.to_string() } else { String::new() };
    for q in points {
        let omega = match x {
            Abscissa::Omega => q.omega(),
            Abscissa::Parameter { omega, .. } => omega,
        };
        let (rpm, hz) = engineering_units(p, omega);
        let units = |mut v: Vec<String>| {
            if let Abscissa::Parameter { .. } = x {
                v.push(omega.to_string());
            }
            v.push(rpm.to_string());
            v.push(hz.to_string());
            v
        };
        for s in &q.result.section {
            pts.row(units(vec![
                q.omega().to_string(),
                q.branch.name().to_string(),
                s[0].to_string(),
                s[1].to_string(),
            ]));
        }
        let p = q;
        let r = &p.result;
        let (lyap, lyap_err) = r.lyapunov.map(|l| (num(l.mean), num(l.half_width))).unwrap_or_default();
        sum.row(units(vec![
            r.omega.to_string(),
            p.branch.name().to_string(),
            p.start.name().to_string(),
            r.status.label(),
            r.motion.label(),
            r.period.to_string(),
            num(r.impacts_per_period()),
            num(r.xn_min),
            num(r.xn_max),
            lyap,
            lyap_err,
            r.transient_periods.to_string(),
            r.record_periods.to_string(),
        ]));
    }
    (pts.text(), sum.text())
}

/// The sweep's solver and settling options, for run.toml.
fn run_options(opts: &SweepOptions, s: &SweepSettings) -> Vec<(String, String)> {
    vec![
        opt("rtol", opts.point.sim.rtol),
        opt("atol", opts.point.sim.atol),
        opt_str("method", Method::choice_name(s.method)),
        opt_str("settling", s.settling.name()),
        opt("transient", s.transient),
        opt("transient_converging", s.transient_converging),
        opt("record", s.record),
        opt_str("lyapunov", s.lyapunov.name()),
    ]
}

/// One line per failed point, for run.toml.
fn failures(points: &[SweepPoint]) -> Vec<String> {
    points
        .iter()
        .filter(|p| matches!(p.result.status, Status::Failed(_)))
        .map(|p| {
            format!(
                "omega {} ({}): {}",
                p.omega(),
                p.branch.name(),
                p.result.status.detail()
            )
        })
        .collect()
}

/// Counts of ok / unsettled / failed points, as the final message gives them.
fn tally(points: &[SweepPoint]) -> (usize, usize, usize) {
    let failed = points
        .iter()
        .filter(|p| matches!(p.result.status, Status::Failed(_)))
        .count();
    let unsettled = points.iter().filter(|p| p.result.status == Status::Unsettled).count();
    (points.len() - failed - unsettled, unsettled, failed)
}

fn bifurcation_table(points: &[SweepPoint], b: f64, range: (f64, f64), compare_seed: bool, xi_p: f64) -> String {
    bifurcation_table_along(points, b, range, compare_seed, xi_p, "omega")
}

/// The table along any abscissa (`along` names it; the points' `omega()` holds it).
fn bifurcation_table_along(
    points: &[SweepPoint],
    b: f64,
    range: (f64, f64),
    compare_seed: bool,
    xi_p: f64,
    along: &str,
) -> String {
    let mut found = bifurcation::detect(points, b, 0.05 * b.max(1e-3));
    // Along a parameter that sets the backlash b itself, grazing (xn_min reaching b) would
    // be judged against one b: it is left out, and said so.
    let b_swept = ["backlash", "characteristic_length"].contains(&along);
    if b_swept {
        found.retain(|f| f.kind != bifurcation::Kind::Grazing);
    }
    // ω reads well to 4 decimals; a parameter in SI units may be 1e-4 or 1e9.
    let fmt = |v: f64| {
        if along == "omega" {
            format!("{v:.4}")
        } else {
            format!("{v:.4e}")
        }
    };
    let mark = |f: &bifurcation::Bifurcation| if f.coarse { " (coarse)" } else { "" };
    let mut t = String::from("Detected bifurcations (location ± the spacing of the classified points around it):\n");
    let (wx, wr) = if along == "omega" { (9, 8) } else { (10, 10) };
    let _ = writeln!(
        t,
        "  {:<24} {:>wx$} {:>wr$} {:>6}  detail",
        "kind", along, "±", "branch"
    );
    for f in &found {
        let _ = writeln!(
            t,
            "  {:<24} {:>wx$} {:>wr$} {:>6}  {}{}",
            f.kind.name(),
            fmt(f.omega),
            fmt(f.resolution),
            f.branch.name(),
            f.detail,
            mark(f)
        );
    }
    if b_swept {
        t.push_str("  (grazing is not detected along a parameter that changes the backlash b)\n");
    }
    if found.is_empty() {
        t.push_str("  (none)\n");
    }
    if compare_seed {
        let _ = writeln!(
            t,
            "The seed's values (xi_p = 0.08; this run: xi_p = {xi_p}), matched within this sweep's range [{}, {}]:",
            range.0, range.1
        );
        for m in bifurcation::compare_with_seed(&found, range.0, range.1) {
            let here = match (&m.found, m.in_range) {
                (_, false) => "outside the sweep's range".to_string(),
                (None, true) => "not found".to_string(),
                (Some(f), true) => format!(
                    "{:.4} ± {:.4} ({}, {:+.4} from the seed){}",
                    f.omega,
                    f.resolution,
                    f.branch.name(),
                    f.omega - m.seed,
                    mark(f)
                ),
            };
            let _ = writeln!(t, "  {:<24} seed {:>7.4}   here {here}", m.kind.name(), m.seed);
        }
    }
    for branch in [Branch::Up, Branch::Down] {
        let chaos = bifurcation::chaotic_intervals(points, branch);
        if points.iter().any(|p| p.branch == branch) {
            let list: Vec<String> = chaos.iter().map(|(a, b)| format!("[{a:.4}, {b:.4}]")).collect();
            let _ = writeln!(
                t,
                "Chaos on the {} branch: {}",
                branch.name(),
                if list.is_empty() {
                    "none".into()
                } else {
                    list.join(", ")
                }
            );
        }
    }
    let (ok, unsettled, failed) = tally(points);
    let _ = writeln!(t, "Points: {ok} ok, {unsettled} unsettled, {failed} failed");
    t
}

/// The exit status of a sweep: 0, or 3 when some points failed (their results are written).
fn sweep_exit(points: &[SweepPoint]) -> RunEnd {
    let (_, _, failed) = tally(points);
    if failed > 0 {
        RunEnd::PointsFailed(failed)
    } else {
        RunEnd::Done
    }
}

#[allow(clippy::too_many_arguments)]
fn bifurcation_cmd(
    c: &Common,
    (unit, range): (SpeedUnit, String),
    xi_p: Option<f64>,
    settle: &SettleArgs,
    both: bool,
    chunks: usize,
    compare_seed: bool,
    markers: Option<PathBuf>,
) -> Result<RunEnd, CliError> {
    let marks = match &markers {
        Some(file) => read_markers(file)?,
        None => Vec::new(),
    };
    let (lo, hi, points) = params_cli::parse_range(unit.flag(), &range, true)?;
    if points > MAX_GRID_POINTS {
        return Err(usage(format!(
            "{} `{range}`: {points} points is beyond {MAX_GRID_POINTS} per sweep (each point runs hundreds of forcing periods); split the range",
            unit.flag()
        )));
    }
    let mut p = load_params(c)?;
    if let Some(x) = xi_p {
        p.set("mesh_damping_ratio", x)?;
    }
    let (min, max) = (unit.to_omega(&p, lo), unit.to_omega(&p, hi));
    // The sweep in all three units: an omega range is a range of real speeds.
    let (a, b) = (engineering_units(&p, min), engineering_units(&p, max));
    eprintln!(
        "sweep: omega {min:.6}..{max:.6} (worm speed {:.1}..{:.1} rpm, mesh frequency {:.1}..{:.1} Hz)",
        a.0, b.0, a.1, b.1
    );
    let opts = sweep_options(c, settle, chunks)?;
    let seed = compare_seed || c.preset.as_deref() == Some("seed");
    let mut record = RunRecord::start(&c.out, &p, {
        let mut o = vec![
            opt_str("run_command", "bifurcation"),
            opt_str(&unit.flag()[2..].replace('-', "_"), &range),
            opt_str("omega_range", &format!("{min:?}:{max:?}:{points}")),
            opt("both_directions", both),
            opt("chunks", chunks),
            opt("compare_seed", seed),
        ];
        if let Some(m) = &markers {
            o.push(opt_str("markers", &m.display().to_string()));
        }
        o.extend(run_options(&opts, &settle.settings(c)));
        o
    })?;
    let grid = bifurcation::omega_grid(min, max, points)?;
    let branches: &[Branch] = if both {
        &[Branch::Up, Branch::Down]
    } else {
        &[Branch::Up]
    };
    let pb = progress((points * branches.len()) as u64, "omega points");
    let started = Instant::now();
    let stream = Streamed::open(&c.out, &p, Abscissa::Omega, false)?;
    let count = counting(&pb);
    let on_point = |pt: &SweepPoint| {
        count(pt);
        stream.push(pt);
    };
    let pts = bifurcation::sweep_until(&p, &grid, branches, &opts, &on_point, &STOP)?;
    drop(stream);
    pb.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    if interrupted() && chunks == 1 {
        let states: Vec<(String, usize, Option<wormgear::State>)> = branches
            .iter()
            .map(|&b| {
                let mine: Vec<&SweepPoint> = pts.iter().filter(|p| p.branch == b).collect();
                (b.name().to_string(), mine.len(), next_state(&mine, b))
            })
            .collect();
        write_resume(&c.out, &states)?;
    }
    let failure_list = failures(&pts);
    finish_sweep(
        c,
        &p,
        &pts,
        (min, max),
        seed,
        marks,
        branches.len() * points,
        &mut record,
        elapsed,
        failure_list,
    )
}

/// The state the next point of a branch starts from: the end state of the point that ran
/// last (each branch is a prefix of its sweep order), none after a failed point or none.
fn next_state(mine: &[&SweepPoint], b: Branch) -> Option<wormgear::State> {
    let last = match b {
        Branch::Up => mine.iter().max_by(|x, y| x.omega().total_cmp(&y.omega())),
        Branch::Down => mine.iter().min_by(|x, y| x.omega().total_cmp(&y.omega())),
    };
    last.filter(|p| !matches!(p.result.status, Status::Failed(_)))
        .map(|p| p.result.end_state)
}

/// Where each branch of an interrupted sweep stopped: how many points it completed and the
/// state its next point starts from, bit for bit (hexadecimal IEEE bits), so that
/// `--resume` continues exactly as the uninterrupted run would.
fn write_resume(out: &Path, lanes: &[(String, usize, Option<wormgear::State>)]) -> Result<(), CliError> {
    let mut s = String::from("# Where the interrupted run stopped: `wormgear <command> --resume DIR` continues it.\n");
    for (lane, done, state) in lanes {
        let _ = writeln!(s, "\n[\"{lane}\"]\ndone = {done}");
        if let Some(y) = state {
            let bits: Vec<String> = y.iter().map(|v| format!("\"{:016x}\"", v.to_bits())).collect();
            let _ = writeln!(s, "next_state = [{}]", bits.join(", "));
        }
    }
    let path = out.join("resume.toml");
    std::fs::write(&path, s).map_err(io("write", &path))
}

fn bad_resume(dir: &Path, why: impl std::fmt::Display) -> CliError {
    usage(format!("--resume {}: {why}", dir.display()))
}

/// A summary.csv row and its points.csv rows back as the point they were written from (for
/// the files, the table and the plots; the end state is not in them and is not needed).
fn point_from_csv(dir: &Path, row: &csv::StringRecord, section: Vec<[f64; 2]>) -> Result<SweepPoint, CliError> {
    use wormgear::settle::{LyapunovEstimate, PointResult};
    let field = |k: usize| row.get(k).unwrap_or("");
    let num = |k: usize| -> f64 { field(k).parse().unwrap_or(f64::NAN) };
    let int = |k: usize| -> Result<u32, CliError> {
        field(k)
            .parse()
            .map_err(|_| bad_resume(dir, format!("summary.csv: `{}` is not a count", field(k))))
    };
    let branch = match field(1) {
        "up" => Branch::Up,
        "down" => Branch::Down,
        other => return Err(bad_resume(dir, format!("summary.csv: unknown branch `{other}`"))),
    };
    let start = match field(2) {
        "continued" => bifurcation::Start::Continued,
        _ => bifurcation::Start::Equilibrium,
    };
    let failed = |reason: &str| -> wormgear::Error {
        use wormgear::Error;
        match reason {
            "diverged" => Error::Diverged {
                t: 0.0,
                reason: String::new(),
            },
            "step size underflow" => Error::StepSizeUnderflow {
                t: 0.0,
                h: 0.0,
                h_min: 0.0,
            },
            "step budget" => Error::StepBudgetExhausted {
                t: 0.0,
                target: 0.0,
                budget: 0,
            },
            "invalid parameter" => Error::InvalidCombination {
                quantity: "",
                value: 0.0,
                reason: String::new(),
            },
            "invalid option" => Error::InvalidOption {
                field: "",
                reason: String::new(),
            },
            "invalid snapshot" => Error::InvalidSnapshot(String::new()),
            _ => Error::InvalidArgument(String::new()),
        }
    };
    let status = match field(3) {
        "ok" => Status::Ok,
        "unsettled" => Status::Unsettled,
        other => Status::Failed(failed(other.strip_prefix("failed: ").unwrap_or(other))),
    };
    let motion = match field(4) {
        "quasi-periodic" => Motion::QuasiPeriodic,
        "chaotic" => Motion::Chaotic,
        "undetermined" => Motion::Undetermined,
        m => Motion::Periodic(
            m.strip_prefix("period-")
                .and_then(|n| n.parse().ok())
                .ok_or_else(|| bad_resume(dir, format!("summary.csv: unknown motion `{m}`")))?,
        ),
    };
    let lyapunov = (!field(9).is_empty()).then(|| LyapunovEstimate {
        mean: num(9),
        half_width: if field(10).is_empty() { f64::INFINITY } else { num(10) },
    });
    Ok(SweepPoint {
        branch,
        start,
        result: PointResult {
            omega: field(0)
                .parse()
                .map_err(|_| bad_resume(dir, "summary.csv: an omega is not a number"))?,
            status,
            motion,
            section,
            period: int(5)?,
            lyapunov,
            impacts_drive_per_period: num(6),
            impacts_back_per_period: 0.0,
            xn_min: num(7),
            xn_max: num(8),
            transient_periods: int(11)?,
            record_periods: int(12)?,
            end_state: wormgear::State::zeros(),
            end_tau: 0.0,
        },
    })
}

/// Reads a directory's points.csv and summary.csv back as the points they were written from.
fn read_points(dir: &Path, data: &Path) -> Result<Vec<SweepPoint>, CliError> {
    let mut sums = csv::Reader::from_path(data.join("summary.csv")).map_err(|e| bad_resume(dir, e))?;
    let mut pts_rd = csv::Reader::from_path(data.join("points.csv")).map_err(|e| bad_resume(dir, e))?;
    let mut sections: Vec<csv::StringRecord> = pts_rd
        .records()
        .collect::<Result<_, _>>()
        .map_err(|e| bad_resume(dir, e))?;
    sections.reverse();
    let mut old = Vec::new();
    for row in sums.records() {
        let row = row.map_err(|e| bad_resume(dir, e))?;
        let mut section = Vec::new();
        while sections
            .last()
            .is_some_and(|s| s.get(0) == row.get(0) && s.get(1) == row.get(1))
        {
            let s = sections.pop().expect("checked");
            let v = |k: usize| s.get(k).and_then(|t| t.parse::<f64>().ok()).unwrap_or(f64::NAN);
            section.push([v(2), v(3)]);
        }
        old.push(point_from_csv(dir, &row, section)?);
    }
    Ok(old)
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

/// `--resume DIR`: continues an interrupted omega sweep, parameter sweep or damping study
/// from its run.toml, resume.toml and the complete points' CSVs; the final files are those
/// of an uninterrupted run.
fn resume_cmd(dir: &Path) -> Result<RunEnd, CliError> {
    let run_path = dir.join("run.toml");
    let text = std::fs::read_to_string(&run_path).map_err(io("read", &run_path))?;
    let table: toml::Table = text.parse().map_err(|e| bad_resume(dir, format!("run.toml: {e}")))?;
    let run = table
        .get("run")
        .and_then(|r| r.as_table())
        .ok_or_else(|| bad_resume(dir, "run.toml has no [run] table"))?;
    let get = |k: &str| {
        run.get(k)
            .ok_or_else(|| bad_resume(dir, format!("run.toml has no `{k}`")))
    };
    let string = |k: &str| -> Result<String, CliError> {
        get(k)?
            .as_str()
            .map(String::from)
            .ok_or_else(|| bad_resume(dir, format!("`{k}` is not a string")))
    };
    let float = |k: &str| -> Result<f64, CliError> {
        let v = get(k)?;
        v.as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .ok_or_else(|| bad_resume(dir, format!("`{k}` is not a number")))
    };
    let int = |k: &str| -> Result<u32, CliError> {
        get(k)?
            .as_integer()
            .and_then(|i| u32::try_from(i).ok())
            .ok_or_else(|| bad_resume(dir, format!("`{k}` is not a count")))
    };
    if string("status")? != "interrupted" {
        return Err(bad_resume(
            dir,
            "its run.toml says the run is not interrupted: nothing to resume",
        ));
    }
    /// What was interrupted.
    enum Kind {
        Omega,
        Parameter(&'static wormgear::params::ParamSpec, f64, (f64, f64)),
        Damping(Vec<f64>),
    }
    let command = string("run_command")?;
    let kind = match command.as_str() {
        "bifurcation" if int("chunks")? == 1 => Kind::Omega,
        "bifurcation --sweep" => {
            let spec = string("sweep")?;
            let (name, range) = spec
                .split_once('=')
                .ok_or_else(|| bad_resume(dir, format!("sweep `{spec}` is not NAME=MIN:MAX:POINTS")))?;
            let (lo, hi, _) = params_cli::parse_range("--sweep", range, false)?;
            Kind::Parameter(Params::spec(name.trim())?, float("omega")?, (lo, hi))
        }
        "damping-study" => Kind::Damping(
            get("xi_p_values")?
                .as_array()
                .map(|a| a.iter().filter_map(|v| v.as_float()).collect())
                .unwrap_or_default(),
        ),
        _ => {
            return Err(bad_resume(
                dir,
                "only an omega sweep in one chunk per branch, a parameter sweep or a damping study can be resumed",
            ));
        }
    };
    let mut p = Params::default();
    params_cli::apply_file(&mut p, &run_path)?;
    p.validate()?;
    let settle = SettleArgs {
        transient: int("transient")?,
        transient_converging: int("transient_converging")?,
        record: int("record")?,
        settling: string("settling")?,
        lyapunov: string("lyapunov")?,
    };
    let c = Common {
        set: Vec::new(),
        preset: None,
        params: None,
        out: dir.to_path_buf(),
        rtol: Some(float("rtol")?),
        atol: Some(float("atol")?),
        method: string("method")?,
    };
    let opts = sweep_options(&c, &settle, 1)?;
    // The abscissa in sweep order (ascending; the down branch reverses it).
    let (grid, min, max) = match &kind {
        Kind::Omega => {
            let range = string("omega_range")?;
            let parts: Vec<f64> = range.split(':').filter_map(|t| t.parse().ok()).collect();
            let [min, max, n] = parts[..] else {
                return Err(bad_resume(dir, format!("omega_range `{range}` is not MIN:MAX:POINTS")));
            };
            (bifurcation::omega_grid(min, max, n as usize)?, min, max)
        }
        Kind::Parameter(_, _, (lo, hi)) => {
            let n = string("sweep")?
                .rsplit(':')
                .next()
                .and_then(|t| t.parse::<usize>().ok())
                .unwrap_or(0);
            let values = bifurcation::linear_grid(*lo, *hi, n);
            (values, *lo, *hi)
        }
        Kind::Damping(_) => {
            let range = string("omega")?;
            let (a, b) = range
                .split_once(':')
                .and_then(|(a, b)| Some((a.parse::<f64>().ok()?, b.parse::<f64>().ok()?)))
                .ok_or_else(|| bad_resume(dir, format!("omega `{range}` is not MIN:MAX")))?;
            (bifurcation::omega_grid(a, b, int("points")? as usize)?, a, b)
        }
    };
    let both = match &kind {
        Kind::Damping(_) => true,
        _ => get("both_directions")?.as_bool().unwrap_or(false),
    };
    let seed = run.get("compare_seed").and_then(|v| v.as_bool()).unwrap_or(false);
    let marks = match run.get("markers").and_then(|m| m.as_str()) {
        Some(file) => read_markers(Path::new(file))?,
        None => Vec::new(),
    };
    let old_failures: Vec<String> = get("failed_points")?
        .as_array()
        .map(|a| a.iter().filter_map(|v| v.as_str().map(String::from)).collect())
        .unwrap_or_default();
    // Where each continuation stopped.
    let resume_path = dir.join("resume.toml");
    let rtext = std::fs::read_to_string(&resume_path).map_err(io("read", &resume_path))?;
    let rtable: toml::Table = rtext
        .parse()
        .map_err(|e| bad_resume(dir, format!("resume.toml: {e}")))?;
    let branches: Vec<Branch> = if both {
        vec![Branch::Up, Branch::Down]
    } else {
        vec![Branch::Up]
    };
    // The groups of files: one sweep, or one per damping value.
    let groups: Vec<(String, Params)> = match &kind {
        Kind::Damping(values) => values
            .iter()
            .map(|xi| {
                let mut q = p.clone();
                q.set("mesh_damping_ratio", *xi).map(|_| (format!("xi_{xi}"), q))
            })
            .collect::<wormgear::Result<_>>()?,
        _ => vec![(String::new(), p.clone())],
    };
    let mut lanes = Vec::new();
    let mut old_by_group = Vec::new();
    for (g, (prefix, params)) in groups.iter().enumerate() {
        let old = read_points(dir, &dir.join(prefix))?;
        for &b in &branches {
            let label = if prefix.is_empty() {
                b.name().to_string()
            } else {
                format!("{prefix}/{}", b.name())
            };
            let t = rtable
                .get(&label)
                .and_then(|t| t.as_table())
                .ok_or_else(|| bad_resume(dir, format!("resume.toml has no [\"{label}\"]")))?;
            let done = t.get("done").and_then(|d| d.as_integer()).unwrap_or(-1);
            let done = usize::try_from(done).map_err(|_| bad_resume(dir, "resume.toml: a bad `done`"))?;
            let state = match t.get("next_state").and_then(|s| s.as_array()) {
                None => None,
                Some(a) => {
                    let bits: Vec<f64> = a
                        .iter()
                        .filter_map(|v| {
                            v.as_str()
                                .and_then(|h| u64::from_str_radix(h, 16).ok())
                                .map(f64::from_bits)
                        })
                        .collect();
                    if bits.len() != wormgear::model::STATE_DIM || bits.iter().any(|v| !v.is_finite()) {
                        return Err(bad_resume(dir, "resume.toml: a bad next_state"));
                    }
                    Some(wormgear::State::from_column_slice(&bits))
                }
            };
            let mut order = grid.clone();
            if b == Branch::Down {
                order.reverse();
            }
            let mine: Vec<f64> = old.iter().filter(|q| q.branch == b).map(|q| q.omega()).collect();
            let mut expect: Vec<f64> = order.iter().take(done).copied().collect();
            expect.sort_by(f64::total_cmp);
            if done > order.len()
                || mine.len() != done
                || mine.iter().zip(&expect).any(|(a, e)| a.to_bits() != e.to_bits())
            {
                return Err(bad_resume(
                    dir,
                    format!("the points of {label} do not match resume.toml"),
                ));
            }
            lanes.push(Lane {
                label,
                params: params.clone(),
                branch: b,
                group: g,
                order,
                done,
                state,
            });
        }
        old_by_group.push(old);
    }
    let mut record = RunRecord::start(dir, &p, {
        let skip = ["command", "version", "commit", "status", "seconds", "failed_points"];
        let mut o: Vec<(String, String)> = run
            .iter()
            .filter(|(k, _)| !skip.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.to_string()))
            .collect();
        o.push(opt("resumed", true));
        o
    })?;
    let remaining: usize = lanes.iter().map(|l| l.order.len() - l.done).sum();
    let finished: usize = lanes.iter().map(|l| l.done).sum();
    eprintln!("resuming: {finished} points done, {remaining} to go");
    let pb = progress(remaining as u64, "points");
    let started = Instant::now();
    // The new points stream after the complete ones already in each group's files.
    let streams = groups
        .iter()
        .map(|(prefix, params)| {
            let x = match &kind {
                Kind::Parameter(spec, omega, _) => Abscissa::Parameter {
                    name: spec.name,
                    omega: *omega,
                },
                _ => Abscissa::Omega,
            };
            Streamed::open(&dir.join(prefix), params, x, true)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let count = counting(&pb);
    // Each lane's new points: as the files have them (the abscissa in the place of ω for a
    // parameter sweep) and as computed.
    type Ran = (Vec<SweepPoint>, Vec<SweepPoint>);
    let results: Vec<wormgear::Result<Ran>> = lanes
        .par_iter()
        .map(|lane| {
            let xs = &lane.order[lane.done..];
            let stream = &streams[lane.group];
            match &kind {
                Kind::Parameter(spec, omega, _) => {
                    let real = bifurcation::parameter_continuation_resumed(
                        &lane.params,
                        spec.name,
                        *omega,
                        lane.branch,
                        xs,
                        &opts.point,
                        &stream.along(xs, &count),
                        &STOP,
                        lane.state,
                    )?;
                    Ok((along_values(&real, xs), real))
                }
                _ => {
                    let on_point = |pt: &SweepPoint| {
                        count(pt);
                        stream.push(pt);
                    };
                    let pts = bifurcation::continuation_resumed(
                        &lane.params,
                        lane.branch,
                        xs,
                        &opts.point,
                        &on_point,
                        &STOP,
                        lane.state,
                    );
                    Ok((pts.clone(), pts))
                }
            }
        })
        .collect();
    drop(streams);
    pb.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let mut failure_list = old_failures;
    let mut new_by_lane = Vec::new();
    for r in results {
        let (view, real) = r?;
        failure_list.extend(failures(&real));
        new_by_lane.push(view);
    }
    let mut again = Vec::new();
    let mut merged: Vec<Vec<SweepPoint>> = vec![Vec::new(); groups.len()];
    for (lane, fresh) in lanes.iter().zip(&new_by_lane) {
        let refs: Vec<&SweepPoint> = fresh.iter().collect();
        let next = if fresh.is_empty() {
            lane.state
        } else {
            next_state(&refs, lane.branch)
        };
        again.push((lane.label.clone(), lane.done + fresh.len(), next));
        let mut mine: Vec<SweepPoint> = old_by_group[lane.group]
            .iter()
            .filter(|q| q.branch == lane.branch)
            .cloned()
            .collect();
        mine.extend(fresh.iter().cloned());
        mine.sort_by(|x, y| x.omega().total_cmp(&y.omega()));
        merged[lane.group].extend(mine);
    }
    if interrupted() {
        write_resume(dir, &again)?;
    }
    let total: usize = lanes.iter().map(|l| l.order.len()).sum();
    match kind {
        Kind::Omega => finish_sweep(
            &c,
            &p,
            &merged[0],
            (min, max),
            seed,
            marks,
            total,
            &mut record,
            elapsed,
            failure_list,
        ),
        Kind::Parameter(spec, omega, _) => {
            let sweep = ParameterSweep {
                name: spec.name,
                unit: spec.unit,
                symbol: spec.symbol,
                omega,
                range: (min, max),
            };
            finish_parameter_sweep(&c, &p, &sweep, &merged[0], total, &mut record, elapsed, failure_list)
        }
        Kind::Damping(values) => finish_damping(
            &c,
            &p,
            &values,
            (min, max),
            &merged,
            seed,
            total,
            &mut record,
            failure_list,
        ),
    }
}

/// Ends a sweep's run once its files are written: marks run.toml complete (dropping the
/// resume state) and lists the files; after SIGINT, marks it interrupted instead and says
/// how to continue (`command --resume`, where resume.toml was written).
fn end_sweep(
    c: &Common,
    w: &mut Written,
    record: &mut RunRecord,
    failures: Vec<String>,
    (done, total): (usize, usize),
    command: &str,
) -> Result<(), CliError> {
    record.failures = failures;
    let resume_state = c.out.join("resume.toml");
    if interrupted() {
        record.write("interrupted")?;
        w.report();
        let resume = if resume_state.exists() {
            format!("; continue it with `wormgear {command} --resume {}`", c.out.display())
        } else {
            String::new()
        };
        return Err(CliError::Interrupted {
            dir: c.out.clone(),
            done: format!("{done} of {total} points{resume}"),
        });
    }
    let _ = std::fs::remove_file(&resume_state);
    record.write("complete")?;
    w.0.push(record.path().to_path_buf());
    w.report();
    Ok(())
}

/// The files of an omega sweep from its points (a fresh run's or a resumed one's).
#[allow(clippy::too_many_arguments)]
fn finish_sweep(
    c: &Common,
    p: &Params,
    pts: &[SweepPoint],
    (min, max): (f64, f64),
    seed: bool,
    marks: Vec<(String, f64)>,
    total: usize,
    record: &mut RunRecord,
    elapsed: f64,
    failure_list: Vec<String>,
) -> Result<RunEnd, CliError> {
    out_dir(&c.out)?;
    let b = p.groups()?.b;
    let title = format!(
        "Bifurcation diagram, {}, omega in [{min}, {max}]",
        changed_parameters(p)
    );
    let mut reference = if seed {
        plot::seed_markers(SEED_BIFURCATIONS)
    } else {
        Vec::new()
    };
    reference.extend(marks);
    let diagram = plot::Diagram {
        title: &title,
        markers: &reference,
        b,
        x_desc: plot::OMEGA_AXIS,
    };
    let table = bifurcation_table(pts, b, (min, max), seed, p.mesh_damping_ratio);
    let done = format!("{} omega points in {elapsed:.4} s", pts.len());
    write_sweep(
        c,
        p,
        pts,
        Abscissa::Omega,
        &diagram,
        table,
        (total, record, failure_list),
        &done,
    )
}

/// The files of a one-dimensional sweep from its points: points.csv, summary.csv, the
/// diagram and bifurcations.txt, then the end of its run.toml; prints the table and `done`.
#[allow(clippy::too_many_arguments)]
fn write_sweep(
    c: &Common,
    p: &Params,
    pts: &[SweepPoint],
    x: Abscissa,
    diagram: &plot::Diagram,
    table: String,
    (total, record, failure_list): (usize, &mut RunRecord, Vec<String>),
    done: &str,
) -> Result<RunEnd, CliError> {
    let mut w = Written(Vec::new());
    let (points_csv, summary_csv) = sweep_csvs(p, pts, x);
    w.file(c.out.join("points.csv"), &points_csv)?;
    w.file(c.out.join("summary.csv"), &summary_csv)?;
    w.plot(c.out.join("bifurcation.png"), |path| {
        plot::bifurcation(path, pts, diagram)
    })?;
    w.file(c.out.join("bifurcations.txt"), &table)?;
    end_sweep(c, &mut w, record, failure_list, (pts.len(), total), "bifurcation")?;
    print!("{table}");
    println!("{done}");
    Ok(sweep_exit(pts))
}

/// `bifurcation --sweep NAME=MIN:MAX:POINTS`: a parameter swept at a fixed operating point,
/// with the same classification, both directions and the same files as an ω sweep.
fn parameter_sweep_cmd(
    c: &Common,
    spec: &str,
    speed: Option<(SpeedUnit, String)>,
    xi_p: Option<f64>,
    settle: &SettleArgs,
    both: bool,
) -> Result<RunEnd, CliError> {
    let (name, lo, hi, points) = map_cmd::parameter_range("--sweep", spec)?;
    let name = name.as_str();
    let pspec = Params::spec(name)?;
    if points > MAX_GRID_POINTS {
        return Err(usage(format!(
            "--sweep: {points} points is beyond {MAX_GRID_POINTS} per sweep"
        )));
    }
    let mut p = load_params(c)?;
    if let Some(x) = xi_p {
        p.set("mesh_damping_ratio", x)?;
    }
    let omega = match &speed {
        Some((unit, v)) => {
            let v: f64 = v
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite() && *v > 0.0)
                .ok_or_else(|| usage(format!("{} `{v}`: with --sweep it is one value > 0", unit.flag())))?;
            unit.to_omega(&p, v)
        }
        None => p.groups()?.omega,
    };
    // Both ends must make a valid model before anything runs.
    for v in [lo, hi] {
        let mut q = p.clone();
        q.set(name, v).map_err(|e| usage(format!("--sweep {name}: {e}")))?;
        q.validate().map_err(|e| usage(format!("--sweep {name} = {v}: {e}")))?;
    }
    let values = bifurcation::linear_grid(lo, hi, points);
    let opts = sweep_options(c, settle, 1)?;
    let (rpm, hz) = engineering_units(&p, omega);
    eprintln!("operating point: omega = {omega:.6}, worm speed {rpm:.1} rpm, mesh frequency {hz:.1} Hz");
    let mut record = RunRecord::start(&c.out, &p, {
        let mut o = vec![
            opt_str("run_command", "bifurcation --sweep"),
            opt_str("sweep", spec),
            opt("omega", omega),
            opt("both_directions", both),
        ];
        o.extend(run_options(&opts, &settle.settings(c)));
        o
    })?;
    let branches: &[Branch] = if both {
        &[Branch::Up, Branch::Down]
    } else {
        &[Branch::Up]
    };
    let pb = progress((points * branches.len()) as u64, &format!("{name} points"));
    let started = Instant::now();
    let stream = Streamed::open(&c.out, &p, Abscissa::Parameter { name, omega }, false)?;
    let runs: Vec<wormgear::Result<Vec<(f64, SweepPoint)>>> = branches
        .par_iter()
        .map(|&branch| {
            let mut vals = values.clone();
            if branch == Branch::Down {
                vals.reverse();
            }
            let pts = bifurcation::parameter_continuation_until(
                &p,
                name,
                omega,
                branch,
                &vals,
                &opts.point,
                &stream.along(&vals, counting(&pb)),
                &STOP,
            )?;
            Ok(vals.into_iter().zip(pts).collect())
        })
        .collect();
    drop(stream);
    pb.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let mut pairs: Vec<(f64, SweepPoint)> = Vec::new();
    for r in runs {
        let mut branch = r?;
        branch.sort_by(|a, b| a.0.total_cmp(&b.0));
        pairs.extend(branch);
    }
    // The points with the parameter's value as their abscissa (in the place of ω), for the
    // tables, the detection and the plots, which lay points out along it.
    let (values_done, real_done): (Vec<f64>, Vec<SweepPoint>) = pairs.iter().cloned().unzip();
    let view = along_values(&real_done, &values_done);
    if interrupted() {
        let states: Vec<(String, usize, Option<wormgear::State>)> = branches
            .iter()
            .map(|&b| {
                let mine: Vec<&SweepPoint> = view.iter().filter(|p| p.branch == b).collect();
                (b.name().to_string(), mine.len(), next_state(&mine, b))
            })
            .collect();
        write_resume(&c.out, &states)?;
    }
    let real: Vec<SweepPoint> = pairs.into_iter().map(|(_, q)| q).collect();
    let failure_list = failures(&real);
    let sweep = ParameterSweep {
        name,
        unit: pspec.unit,
        symbol: pspec.symbol,
        omega,
        range: (lo, hi),
    };
    finish_parameter_sweep(
        c,
        &p,
        &sweep,
        &view,
        points * branches.len(),
        &mut record,
        elapsed,
        failure_list,
    )
}

/// The points with the swept parameter's values as their abscissa (in the place of ω): the
/// form the tables, the detection and the plots lay points out along.
fn along_values(points: &[SweepPoint], values: &[f64]) -> Vec<SweepPoint> {
    points
        .iter()
        .zip(values)
        .map(|(q, v)| {
            let mut q = q.clone();
            q.result.omega = *v;
            q
        })
        .collect()
}

/// What a parameter sweep runs along, for its files.
struct ParameterSweep<'a> {
    name: &'a str,
    unit: &'a str,
    symbol: &'a str,
    omega: f64,
    range: (f64, f64),
}

/// The files of a parameter sweep from its points (with the value as their abscissa).
#[allow(clippy::too_many_arguments)]
fn finish_parameter_sweep(
    c: &Common,
    p: &Params,
    sweep: &ParameterSweep,
    view: &[SweepPoint],
    total: usize,
    record: &mut RunRecord,
    elapsed: f64,
    failure_list: Vec<String>,
) -> Result<RunEnd, CliError> {
    let ParameterSweep {
        name,
        unit,
        symbol,
        omega,
        range: (lo, hi),
    } = *sweep;
    let b = p.groups()?.b;
    let title = format!(
        "Bifurcation diagram over {name} [{unit}], omega = {omega:.4}, {}",
        changed_parameters(p)
    );
    let x_desc = format!("{name} [{unit}] ({symbol})");
    // Along a parameter that sets b, there is no one contact line to draw.
    let b_line = if ["backlash", "characteristic_length"].contains(&name) {
        f64::NAN
    } else {
        b
    };
    let diagram = plot::Diagram {
        title: &title,
        markers: &[],
        b: b_line,
        x_desc: &x_desc,
    };
    let table = bifurcation_table_along(view, b, (lo, hi), false, p.mesh_damping_ratio, name);
    let done = format!("{} {name} points in {elapsed:.4} s", view.len());
    let x = Abscissa::Parameter { name, omega };
    write_sweep(c, p, view, x, &diagram, table, (total, record, failure_list), &done)
}

fn damping_study(
    c: &Common,
    points: usize,
    study: &[f64],
    omega: &str,
    settle: &SettleArgs,
) -> Result<RunEnd, CliError> {
    let base = load_params(c)?;
    let opts = sweep_options(c, settle, 1)?;
    if !(2..=MAX_GRID_POINTS).contains(&points) {
        return Err(usage(format!("--points {points} must be in [2, {MAX_GRID_POINTS}]")));
    }
    if study.is_empty() || study.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
        return Err(usage("--values must be finite damping ratios >= 0, comma-separated"));
    }
    let (w_min, w_max) = omega
        .split_once(':')
        .and_then(|(a, b)| Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?)))
        .filter(|(a, b)| a.is_finite() && b.is_finite() && *a > 0.0 && b > a)
        .ok_or_else(|| usage(format!("--omega `{omega}`: expected MIN:MAX with 0 < MIN < MAX")))?;
    let mut record = RunRecord::start(&c.out, &base, {
        let mut o = vec![
            opt_str("run_command", "damping-study"),
            opt("points", points),
            opt(
                "xi_p_values",
                format!(
                    "[{}]",
                    study.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", ")
                ),
            ),
            opt_str("omega", omega),
            opt("compare_seed", c.preset.as_deref() == Some("seed")),
        ];
        o.extend(run_options(&opts, &settle.settings(c)));
        o
    })?;
    let grid = bifurcation::omega_grid(w_min, w_max, points)?;
    let pb = progress((points * 2 * study.len()) as u64, "omega points");
    // Six independent continuations (3 damping values x 2 directions) run in parallel.
    let mut sequences = Vec::new();
    for &xi in study {
        let mut p = base.clone();
        p.set("mesh_damping_ratio", xi)?;
        for branch in [Branch::Up, Branch::Down] {
            let mut omegas = grid.clone();
            if branch == Branch::Down {
                omegas.reverse();
            }
            sequences.push((xi, p.clone(), branch, omegas));
        }
    }
    opts.point.validate()?;
    // Each damping value's files stream its finished points as they come.
    let streams = study
        .iter()
        .zip(sequences.iter().step_by(2))
        .map(|(xi, (_, p, _, _))| Streamed::open(&c.out.join(format!("xi_{xi}")), p, Abscissa::Omega, false))
        .collect::<Result<Vec<_>, _>>()?;
    let count = counting(&pb);
    let runs: Vec<Vec<SweepPoint>> = sequences
        .par_iter()
        .enumerate()
        .map(|(i, (_, p, branch, omegas))| {
            let on_point = |pt: &SweepPoint| {
                count(pt);
                streams[i / 2].push(pt);
            };
            let mut pts = bifurcation::continuation_until(p, *branch, omegas, &opts.point, &on_point, &STOP);
            pts.sort_by(|a, b| a.omega().total_cmp(&b.omega()));
            pts
        })
        .collect();
    drop(streams);
    pb.finish_and_clear();
    if interrupted() {
        let lanes: Vec<(String, usize, Option<wormgear::State>)> = sequences
            .iter()
            .zip(&runs)
            .map(|((xi, _, b, _), pts)| {
                let refs: Vec<&SweepPoint> = pts.iter().collect();
                (format!("xi_{xi}/{}", b.name()), pts.len(), next_state(&refs, *b))
            })
            .collect();
        write_resume(&c.out, &lanes)?;
    }
    let per_xi: Vec<Vec<SweepPoint>> = (0..study.len())
        .map(|i| runs[2 * i].iter().chain(&runs[2 * i + 1]).cloned().collect())
        .collect();
    let all: Vec<SweepPoint> = per_xi.iter().flatten().cloned().collect();
    let failure_list = failures(&all);
    let seed = c.preset.as_deref() == Some("seed");
    finish_damping(
        c,
        &base,
        study,
        (w_min, w_max),
        &per_xi,
        seed,
        points * 2 * study.len(),
        &mut record,
        failure_list,
    )
}

/// The files of a damping study from each damping value's points (up and down).
#[allow(clippy::too_many_arguments)]
fn finish_damping(
    c: &Common,
    base: &Params,
    study: &[f64],
    (w_min, w_max): (f64, f64),
    per_xi: &[Vec<SweepPoint>],
    seed: bool,
    total: usize,
    record: &mut RunRecord,
    failure_list: Vec<String>,
) -> Result<RunEnd, CliError> {
    let mut panels = Vec::new();
    let mut w = Written(Vec::new());
    let mut summary = Table::new([
        "xi_p",
        "chaotic_points",
        "chaotic_intervals",
        "grazing_omega",
        "unsettled",
        "failed",
    ]);
    let mut text = String::new();
    out_dir(&c.out)?;
    let mut all = Vec::new();
    for (xi, pts) in study.iter().zip(per_xi) {
        let pts = pts.clone();
        let mut p = base.clone();
        p.set("mesh_damping_ratio", *xi)?;
        let p = &p;
        let dir = c.out.join(format!("xi_{xi}"));
        out_dir(&dir)?;
        let (points_csv, summary_csv) = sweep_csvs(p, &pts, Abscissa::Omega);
        w.file(dir.join("points.csv"), &points_csv)?;
        w.file(dir.join("summary.csv"), &summary_csv)?;
        let b = p.groups()?.b;
        w.file(
            dir.join("bifurcations.txt"),
            &bifurcation_table(&pts, b, (w_min, w_max), seed, *xi),
        )?;
        let mut intervals = bifurcation::chaotic_intervals(&pts, Branch::Up);
        intervals.extend(bifurcation::chaotic_intervals(&pts, Branch::Down));
        let n_chaotic = pts.iter().filter(|q| q.motion() == Motion::Chaotic).count();
        let grazing = bifurcation::detect(&pts, b, 0.05 * b)
            .into_iter()
            .find(|f| f.kind == bifurcation::Kind::Grazing)
            .map(|f| format!("{:.4}", f.omega))
            .unwrap_or_default();
        let (_, unsettled, failed) = tally(&pts);
        let list: Vec<String> = intervals.iter().map(|(a, b)| format!("[{a:.4} {b:.4}]")).collect();
        summary.row([
            xi.to_string(),
            n_chaotic.to_string(),
            list.join(" "),
            grazing.clone(),
            unsettled.to_string(),
            failed.to_string(),
        ]);
        let _ = writeln!(
            text,
            "xi_p = {xi}: {}; first grazing at omega = {}; {unsettled} unsettled and {failed} failed points",
            if list.is_empty() {
                "no chaos found".to_string()
            } else {
                format!("chaos on {}", list.join(", "))
            },
            if grazing.is_empty() { "none".into() } else { grazing }
        );
        panels.push((format!("xi_p = {xi}; {}", changed_parameters(base)), pts.clone()));
        all.extend(pts);
    }
    w.file(c.out.join("damping_summary.csv"), &summary.text())?;
    w.file(c.out.join("damping_summary.txt"), &text)?;
    let b = base.groups()?.b;
    w.plot(c.out.join("damping_study.png"), |path| plot::stacked(path, &panels, b))?;
    end_sweep(c, &mut w, record, failure_list, (all.len(), total), "damping-study")?;
    print!("{text}");
    Ok(sweep_exit(&all))
}

/// How a command ended when it did not fail outright.
enum RunEnd {
    Done,
    /// A sweep finished, but this many points failed (exit status 3).
    PointsFailed(usize),
    /// A map finished, but this many cells failed (exit status 3).
    CellsFailed(usize),
}

fn run(cli: Cli) -> Result<RunEnd, CliError> {
    match cli.command {
        Command::Params { params, toml } => {
            // With --set/--params the effective values are shown next to the defaults.
            let p = load_params(&Common::new(&params, None))?;
            if toml {
                print!("{}", params_cli::params_toml(&p));
            } else {
                print_params(&p);
            }
            Ok(RunEnd::Done)
        }
        Command::Simulate {
            params,
            run,
            omega,
            worm_rpm,
            mesh_hz,
            xi_p,
            periods,
            transient,
            samples,
            section_only,
        } => {
            let speed = [
                (SpeedUnit::Omega, omega),
                (SpeedUnit::WormRpm, worm_rpm),
                (SpeedUnit::MeshHz, mesh_hz),
            ]
            .into_iter()
            .find_map(|(u, v)| v.map(|v| (u, v)));
            let shape = Record {
                periods,
                transient,
                samples,
                section_only,
            };
            simulate(&Common::new(&params, Some(&run)), speed, xi_p, shape).map(|()| RunEnd::Done)
        }
        Command::Bifurcation {
            params,
            run,
            omega,
            worm_rpm,
            mesh_hz,
            sweep,
            xi_p,
            settle,
            both_directions,
            chunks,
            compare_seed,
            markers,
            resume,
        } => {
            if let Some(dir) = resume {
                return resume_cmd(&dir);
            }
            let speed = [
                (SpeedUnit::Omega, omega),
                (SpeedUnit::WormRpm, worm_rpm),
                (SpeedUnit::MeshHz, mesh_hz),
            ]
            .into_iter()
            .find_map(|(u, v)| v.map(|v| (u, v)));
            let c = Common::new(&params, Some(&run));
            if let Some(spec) = sweep {
                return parameter_sweep_cmd(&c, &spec, speed, xi_p, &settle, both_directions);
            }
            let Some(speed) = speed else {
                return Err(usage(
                    "give the sweep: --omega, --worm-rpm or --mesh-hz MIN:MAX:POINTS, or --sweep NAME=MIN:MAX:POINTS",
                ));
            };
            bifurcation_cmd(&c, speed, xi_p, &settle, both_directions, chunks, compare_seed, markers)
        }
        Command::DampingStudy {
            params,
            run,
            points,
            values,
            omega,
            resume,
            settle,
        } => match resume {
            Some(dir) => resume_cmd(&dir),
            None => damping_study(&Common::new(&params, Some(&run)), points, &values, &omega, &settle),
        },
        Command::Map {
            params,
            run,
            omega,
            param,
            resume,
            settle,
            threads,
            scheduler,
            python,
        } => {
            if threads == Some(0) {
                return Err(usage("--threads must be >= 1"));
            }
            let executor = match scheduler {
                Some(scheduler) => map_cmd::Executor::Dask {
                    scheduler,
                    python: python
                        .or_else(|| std::env::var("WORMGEAR_PYTHON").ok())
                        .unwrap_or_else(|| "python3".into()),
                },
                None => map_cmd::Executor::Local(threads),
            };
            match (resume, omega, param) {
                (Some(dir), _, _) => map_cmd::resume_map(&dir, executor),
                (None, Some(omega), Some(param)) => {
                    map_cmd::map_cmd(&Common::new(&params, Some(&run)), &omega, &param, &settle, executor)
                }
                _ => Err(usage(
                    "give --omega MIN:MAX:POINTS and --param NAME=MIN:MAX:POINTS, or --resume DIR",
                )),
            }
        }
        Command::Completions { shell } => {
            use clap::CommandFactory;
            clap_complete::generate(shell, &mut Cli::command(), "wormgear", &mut std::io::stdout());
            Ok(RunEnd::Done)
        }
        Command::Man => {
            use clap::CommandFactory;
            clap_mangen::Man::new(Cli::command())
                .render(&mut std::io::stdout())
                .map_err(io("write the man page to", Path::new("stdout")))?;
            Ok(RunEnd::Done)
        }
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "wormgear",
    version,
    about = "Nonlinear dynamics of a worm-gear pair: simulation, bifurcation diagrams, damping study"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

fn main() -> ExitCode {
    install_interrupt_handler();
    match run(Cli::parse()) {
        Ok(RunEnd::Done) => ExitCode::SUCCESS,
        Ok(RunEnd::PointsFailed(n)) => {
            eprintln!("wormgear: {n} points failed (status `failed` in summary.csv); every other point is complete");
            ExitCode::from(3)
        }
        Ok(RunEnd::CellsFailed(n)) => {
            eprintln!("wormgear: {n} map cells failed (status `failed: ...` in map.csv); every other cell is complete");
            ExitCode::from(3)
        }
        Err(e @ CliError::Interrupted { .. }) => {
            eprintln!("wormgear: {e}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("wormgear: error: {e}");
            ExitCode::FAILURE
        }
    }
}
