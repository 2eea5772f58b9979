//! What every command shares: its parameters and run settings, the progress bar, the
//! SIGINT flag, the files it wrote, and how it ended.

use crate::args::{ParamArgs, RunArgs, SettleArgs, Speed};
use crate::error::{CliError, io, usage};
use crate::params_cli;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use wormgear::ode::Method;
use wormgear::params::Params;
use wormgear::settle::{LyapunovMode, Settling};
use wormgear_study::files::run_record::{RunRecord, RunStatus};
use wormgear_study::settings::{SweepOptions, SweepSettings};

/// Most samples of one `simulate` (16 bytes each for the plots: 320 MB).
pub const MAX_SAMPLES: u64 = 20_000_000;
/// Most points of one sweep grid.
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// The parameters and run settings of one command.
#[derive(Debug, Clone)]
pub struct Common {
    pub set: Vec<String>,
    pub preset: Option<String>,
    pub params: Option<PathBuf>,
    pub out: PathBuf,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub method: String,
}

impl Common {
    pub fn new(p: &ParamArgs, r: Option<&RunArgs>) -> Common {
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

    /// A command that only writes into `dir` (a resumed run: its settings are in its
    /// files).
    pub fn at(dir: &Path) -> Common {
        Common {
            out: dir.to_path_buf(),
            ..Common::new(&ParamArgs::default(), None)
        }
    }

    pub fn method(&self) -> Option<Method> {
        // clap's value_parser admits only the names Method::choice reads.
        Method::choice(&self.method).ok().flatten()
    }

    pub fn tolerances(&self, default_rtol: f64) -> Result<(f64, f64), CliError> {
        wormgear::simulation::tolerances(self.rtol, self.atol, default_rtol).map_err(flag_error)
    }

    /// The library's settings of the settling flags with the tolerances and method of this
    /// command.
    pub fn settings(&self, settle: &SettleArgs) -> SweepSettings {
        SweepSettings {
            rtol: self.rtol,
            atol: self.atol,
            method: self.method(),
            // clap's value_parsers admit only the names these read.
            settling: Settling::from_name(&settle.settling).unwrap_or_default(),
            transient: settle.transient,
            transient_converging: settle.transient_converging,
            record: settle.record,
            lyapunov: LyapunovMode::from_name(&settle.lyapunov).unwrap_or_default(),
        }
    }

    /// The options those settings make (one chunk per branch unless `chunks` says more).
    pub fn sweep_options(&self, settle: &SettleArgs, chunks: usize) -> Result<SweepOptions, CliError> {
        let mut opts = self.settings(settle).options().map_err(flag_error)?;
        opts.chunks = chunks;
        Ok(opts)
    }

    /// The settings as they ran, for run.toml: the tolerances resolved.
    pub fn ran_settings(&self, settle: &SettleArgs, opts: &SweepOptions) -> SweepSettings {
        SweepSettings {
            rtol: Some(opts.point.sim.rtol),
            atol: Some(opts.point.sim.atol),
            ..self.settings(settle)
        }
    }

    /// Defaults, then the preset, the parameter file and the --set assignments. When the
    /// input torque is given but the load torque is not, the load torque is set to the
    /// static balance Tg z2/z1 (a note says so): an unbalanced pair drifts and changes the
    /// mean mesh force.
    pub fn load_params(&self) -> Result<Params, CliError> {
        let mut p = Params::default();
        let mut given = Vec::new();
        if let Some(name) = &self.preset {
            given.extend(params_cli::apply_toml(
                &mut p,
                params_cli::preset(name)?,
                &format!("preset {name}"),
            )?);
        }
        if let Some(file) = &self.params {
            given.extend(params_cli::apply_file(&mut p, file)?);
        }
        given.extend(params_cli::apply_sets(&mut p, &self.set)?);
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

    /// [`Common::load_params`] with `--xi-p`, if given.
    pub fn load_params_with(&self, xi_p: Option<f64>) -> Result<Params, CliError> {
        let mut p = self.load_params()?;
        if let Some(x) = xi_p {
            p.set("mesh_damping_ratio", x)?;
        }
        Ok(p)
    }
}

/// An invalid option named by its flag.
pub fn flag_error(e: wormgear::Error) -> CliError {
    match e {
        wormgear::Error::InvalidOption { field, reason } => usage(format!("--{} {reason}", field.replace('_', "-"))),
        e => e.into(),
    }
}

/// The units an operating point or a sweep can be given in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpeedUnit {
    /// The dimensionless mesh frequency ω = z1 n / ω_n.
    Omega,
    /// The worm's speed n \[rpm\].
    WormRpm,
    /// The mesh frequency z1 n \[Hz\].
    MeshHz,
}

impl SpeedUnit {
    pub fn flag(self) -> &'static str {
        match self {
            SpeedUnit::Omega => "--omega",
            SpeedUnit::WormRpm => "--worm-rpm",
            SpeedUnit::MeshHz => "--mesh-hz",
        }
    }

    pub fn to_omega(self, p: &Params, v: f64) -> f64 {
        use std::f64::consts::TAU;
        match self {
            SpeedUnit::Omega => v,
            SpeedUnit::WormRpm => p.worm_threads * v * TAU / 60.0 / p.omega_n(),
            SpeedUnit::MeshHz => TAU * v / p.omega_n(),
        }
    }
}

impl<T> Speed<T>
where
    T: Clone + Send + Sync + std::str::FromStr + 'static,
    <T as std::str::FromStr>::Err: std::error::Error + Send + Sync + 'static,
{
    /// The one unit given, with its value.
    pub fn given(&self) -> Option<(SpeedUnit, T)> {
        [
            (SpeedUnit::Omega, &self.omega),
            (SpeedUnit::WormRpm, &self.worm_rpm),
            (SpeedUnit::MeshHz, &self.mesh_hz),
        ]
        .into_iter()
        .find_map(|(u, v)| v.clone().map(|v| (u, v)))
    }
}

/// Set by SIGINT: the commands stop between points (or blocks of periods), write what is
/// complete, mark run.toml `interrupted` and exit with status 130.
pub static STOP: AtomicBool = AtomicBool::new(false);

pub fn interrupted() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// The first SIGINT asks to stop; a second one quits at once.
pub fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            eprintln!("\nwormgear: interrupted again: quitting without writing");
            std::process::exit(130);
        }
        eprintln!(
            "\nwormgear: interrupt: finishing the points in flight, then writing what is complete (Ctrl-C again to quit at once)"
        );
    });
}

/// A progress bar, drawn on a terminal only.
pub fn progress(total: u64, what: &str) -> ProgressBar {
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

pub fn out_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(io("create", dir))
}

/// The files a command wrote, listed at its end.
#[derive(Default)]
pub struct Written(pub Vec<PathBuf>);

impl Written {
    pub fn file(&mut self, path: PathBuf, contents: &str) -> Result<(), CliError> {
        std::fs::write(&path, contents).map_err(io("write", &path))?;
        self.0.push(path);
        Ok(())
    }

    /// A figure: `draw` writes `path` (PNG) and its SVG sibling.
    pub fn plot(
        &mut self,
        path: PathBuf,
        draw: impl FnOnce(&Path) -> Result<(), wormgear_study::plot::PlotError>,
    ) -> Result<(), CliError> {
        draw(&path)?;
        self.0.push(wormgear_study::plot::svg_path(&path));
        self.0.push(path);
        Ok(())
    }

    pub fn report(&self) {
        for p in &self.0 {
            println!("wrote {}", p.display());
        }
    }
}

/// Starts a run's record in `dir` (creating it: a bad `--out` fails before any work).
pub fn start_record(
    dir: &Path,
    params: &Params,
    job: wormgear_study::files::run_record::Job,
) -> Result<RunRecord, CliError> {
    std::fs::create_dir_all(dir).map_err(io("create the output directory", dir))?;
    RunRecord::start(dir, params, job).map_err(io("write the run record in", dir))
}

/// Writes `record` with `status`.
pub fn write_record(record: &RunRecord, status: RunStatus) -> Result<(), CliError> {
    record.write(status).map_err(io("write", record.path()))
}

/// How a command ended when it did not fail outright.
pub enum RunEnd {
    Done,
    /// A sweep finished, but this many points failed (exit status 3).
    PointsFailed(usize),
    /// A map finished, but this many cells failed (exit status 3).
    CellsFailed(usize),
}
