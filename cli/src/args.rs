//! The command line, declared once with clap: the commands, their flags and their help.
//! The sweep settings' names, defaults and help come from the study crate's table
//! (`wormgear_study::settings::SETTINGS`), which the Python package and the files use too.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use wormgear_study::settings::setting;

#[derive(Parser, Debug)]
#[command(
    name = "wormgear",
    version,
    about = "Nonlinear dynamics of a worm-gear pair: simulation, bifurcation diagrams, damping study"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Where the parameters come from (every command).
#[derive(Args, Debug, Clone, Default)]
pub struct ParamArgs {
    /// Set a parameter by its SI name (repeatable), e.g. --set mesh_damping_ratio=1.0.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// A shipped parameter set, applied first: `seed` (presets/seed.toml, the set that
    /// reproduces the seed's bifurcation sequence) or `seed-table` (presets/seed-table.toml,
    /// the seed's table kept, the rest fitted as closely as real worm gears allow).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// A TOML file of `name = value` parameter pairs (applied after --preset, before --set);
    /// a run's run.toml or `wormgear params --toml` output loads as it is.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
}

/// Where results go and how the solver runs (the commands that integrate).
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Output directory (created, and checked writable, before any work starts).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    #[arg(long, help = format!("{} (default: 1e-8 for simulate, {} for sweeps)", setting("rtol").help, setting("rtol").default))]
    pub rtol: Option<f64>,
    #[arg(long, help = format!("{} (default: {})", setting("atol").help, setting("atol").default))]
    pub atol: Option<f64>,
    #[arg(long, default_value = setting("method").default, value_parser = setting("method").choices.to_vec(), help = setting("method").help)]
    pub method: String,
}

/// How each swept point ends its transient and its record.
#[derive(Args, Debug, Clone)]
pub struct SettleArgs {
    #[arg(long, default_value = setting("transient").default, help = setting("transient").help)]
    pub transient: u32,
    #[arg(long, default_value = setting("transient_converging").default, help = setting("transient_converging").help)]
    pub transient_converging: u32,
    #[arg(long, default_value = setting("record").default, help = setting("record").help)]
    pub record: u32,
    #[arg(long, default_value = setting("settling").default, value_parser = setting("settling").choices.to_vec(), help = setting("settling").help)]
    pub settling: String,
    #[arg(long, default_value = setting("lyapunov").default, value_parser = setting("lyapunov").choices.to_vec(), help = setting("lyapunov").help)]
    pub lyapunov: String,
}

/// An operating point, or a sweep of it, in one of three units.
#[derive(Args, Debug, Clone)]
#[group(multiple = false)]
pub struct Speed<T: Clone + Send + Sync + std::str::FromStr + 'static>
where
    <T as std::str::FromStr>::Err: std::error::Error + Send + Sync + 'static,
{
    /// Dimensionless mesh frequency omega = z1 * speed / omega_n (a sweep: MIN:MAX:POINTS,
    /// e.g. 0.1:2.5:1000).
    #[arg(long, allow_hyphen_values = true)]
    pub omega: Option<T>,
    /// The worm's speed \[rpm\] (a sweep: MIN:MAX:POINTS, e.g. 500:20000:1000).
    #[arg(long, allow_hyphen_values = true)]
    pub worm_rpm: Option<T>,
    /// The mesh frequency z1 * speed \[Hz\] (a sweep: MIN:MAX:POINTS).
    #[arg(long, allow_hyphen_values = true)]
    pub mesh_hz: Option<T>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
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
    #[command(allow_negative_numbers = true)]
    Simulate(SimulateArgs),
    /// Bifurcation diagram over omega (Poincaré section at the meshing period).
    #[command(allow_negative_numbers = true)]
    Bifurcation(BifurcationArgs),
    /// The damping study: one two-way diagram per mesh damping ratio (the seed's: xi_p in
    /// {0.08, 1.0, 1.2} over omega in [0.1, 2.5]).
    #[command(allow_negative_numbers = true)]
    DampingStudy(DampingArgs),
    /// A regime map: omega against one more parameter, each column a two-way continuation
    /// along omega; writes map.csv, map.png/.svg (the regime chart, one panel per branch,
    /// hysteresis marked), map.toml and run.toml. Locally on rayon, or on a Dask cluster.
    #[command(allow_negative_numbers = true)]
    Map(MapArgs),
    /// Continue periodic orbits over an interval (not a grid) by shooting and
    /// pseudo-arclength continuation: their Floquet multipliers and stability, the folds,
    /// period doublings (followed onto the doubled branch), torus bifurcations and grazings
    /// refined; writes branch.csv, special_points.csv, continuation.png/.svg over a two-way
    /// brute-force sweep, and run.toml.
    #[command(name = "continue", allow_negative_numbers = true)]
    Continue(ContinueArgs),
    /// Design margins of the operating point (worm_speed and the parameter's value): the
    /// nearest impact onset, jump, period doubling and torus along omega and along the
    /// parameter, and the parameter values that keep the speed range free of each; writes
    /// margins.csv, the curves of the box and run.toml.
    #[command(allow_negative_numbers = true)]
    Margins(MarginsArgs),
    /// Fit free parameters so that the refined special points of the period-1 branches land
    /// on targets (Levenberg-Marquardt); writes calibrated.toml, targets.csv,
    /// free_parameters.csv, sensitivity.csv, iterations.csv and run.toml.
    #[command(allow_negative_numbers = true)]
    Calibrate(CalibrateArgs),
    /// Print a shell completion script: wormgear completions bash > /etc/bash_completion.d/wormgear.
    Completions {
        /// bash, zsh, fish, elvish or powershell.
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff): wormgear man > wormgear.1.
    Man,
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// The operating point (none: the parameters' worm_speed).
    #[command(flatten)]
    pub speed: Speed<f64>,
    /// Mesh damping ratio (shorthand for --set mesh_damping_ratio=V).
    #[arg(long)]
    pub xi_p: Option<f64>,
    /// Forcing periods recorded after the transient.
    #[arg(long, default_value_t = 100)]
    pub periods: u32,
    /// Forcing periods discarded first.
    #[arg(long, default_value_t = 300)]
    pub transient: u32,
    /// Samples per forcing period in timeseries.csv.
    #[arg(long, default_value_t = 64)]
    pub samples: u32,
    /// Record only the Poincaré section: section.csv, one row per forcing period, instead
    /// of timeseries.csv (memory and disk stay bounded for any --periods); no events.csv.
    #[arg(long)]
    pub section_only: bool,
}

#[derive(Args, Debug)]
pub struct BifurcationArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// The sweep (with --sweep: the fixed operating point, one value; none: the parameters'
    /// worm_speed).
    #[command(flatten)]
    pub speed: Speed<String>,
    /// Sweep a parameter instead, at a fixed operating point: NAME=MIN:MAX:POINTS, e.g.
    /// backlash=5e-5:2e-4:200. Then --omega, --worm-rpm or --mesh-hz is one value (none:
    /// the parameters' worm_speed).
    #[arg(long, value_name = "NAME=MIN:MAX:POINTS", allow_hyphen_values = true)]
    pub sweep: Option<String>,
    /// Mesh damping ratio (shorthand for --set mesh_damping_ratio=V).
    #[arg(long)]
    pub xi_p: Option<f64>,
    #[command(flatten)]
    pub settle: SettleArgs,
    /// Sweep down as well as up (shows jumps and hysteresis).
    #[arg(long)]
    pub both_directions: bool,
    /// Contiguous chunks per branch, run in parallel. 1 (the default) is one seamless
    /// continuation per branch, independent of the machine; more restart from the static
    /// equilibrium at each seam, so results change at the seams and with this number.
    #[arg(long, default_value_t = 1)]
    pub chunks: usize,
    /// Print the seed's values next to the detected bifurcations (always on with
    /// --preset seed).
    #[arg(long)]
    pub compare_seed: bool,
    /// Reference values to mark on the diagram: a CSV file of `label,omega` lines (a
    /// header line is allowed), drawn as dashed lines with their labels.
    #[arg(long, value_name = "FILE")]
    pub markers: Option<PathBuf>,
    /// Continue the interrupted omega or parameter sweep in DIR (its run.toml holds
    /// everything else): the final files are those of an uninterrupted run.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["omega", "worm_rpm", "mesh_hz", "sweep"])]
    pub resume: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct DampingArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// Omega points per diagram.
    #[arg(long, default_value_t = 600)]
    pub points: usize,
    /// The mesh damping ratios, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.08,1.0,1.2")]
    pub values: Vec<f64>,
    /// The omega range MIN:MAX of every diagram.
    #[arg(long, default_value = "0.1:2.5")]
    pub omega: String,
    /// Continue the interrupted damping study in DIR (its run.toml holds everything
    /// else): the final files are those of an uninterrupted run.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    #[command(flatten)]
    pub settle: SettleArgs,
}

#[derive(Args, Debug)]
pub struct MapArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// The omega grid of every column: MIN:MAX:POINTS, e.g. 0.5:1.8:200.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "resume")]
    pub omega: Option<String>,
    /// The other parameter, by its SI name: NAME=MIN:MAX:POINTS, e.g.
    /// backlash=5e-5:3e-4:50, or a list NAME=V1,V2,... (one column per value). A torque
    /// keeps the pair balanced: the other torque follows (Te = Tg z2/z1).
    #[arg(
        long,
        value_name = "NAME=MIN:MAX:POINTS",
        allow_hyphen_values = true,
        required_unless_present = "resume"
    )]
    pub param: Option<String>,
    /// Continue the interrupted map in DIR (its map.toml holds the spec, its resume.toml
    /// the finished columns): the final files are those of an uninterrupted run.
    #[arg(long, value_name = "DIR", conflicts_with_all = [
        "omega", "param", "set", "preset", "params", "out", "rtol", "atol", "method",
        "transient", "transient_converging", "record", "settling", "lyapunov",
    ])]
    pub resume: Option<PathBuf>,
    #[command(flatten)]
    pub settle: SettleArgs,
    /// Threads for the local run (default: one per core); the map does not depend on it.
    #[arg(long, conflicts_with = "scheduler")]
    pub threads: Option<usize>,
    /// Run the columns as tasks on this Dask scheduler (e.g. tcp://host:8786), through
    /// the Python package (`pip install ./python` where this runs and on every worker).
    #[arg(long, value_name = "ADDRESS")]
    pub scheduler: Option<String>,
    /// The Python interpreter with the wormgear package, for --scheduler (default:
    /// $WORMGEAR_PYTHON, else python3).
    #[arg(long, value_name = "PATH")]
    pub python: Option<String>,
}

/// The defaults of the continuation settings, as flag defaults (from the one table).
fn continuation_default(name: &str) -> String {
    wormgear_study::orbits::settings::ContinuationSettings::default()
        .value(name)
        .expect("a continuation setting")
}

#[derive(Args, Debug)]
pub struct ContinueArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// The output directory; --rtol, --atol and --method are those of the starting
    /// simulation and of the two-way sweep drawn under the branches.
    #[command(flatten)]
    pub run: RunArgs,
    /// The continuation interval of omega, MIN:MAX (e.g. 0.3:1.2); with --param, the fixed
    /// omega of the parameter's continuation.
    #[arg(long, allow_hyphen_values = true)]
    pub omega: String,
    /// Continue an SI parameter instead, at the fixed --omega: NAME=MIN:MAX, e.g.
    /// mesh_damping_ratio=0.05:0.5.
    #[arg(long, value_name = "NAME=MIN:MAX", allow_hyphen_values = true)]
    pub param: Option<String>,
    /// Where the first branch starts, from a settled simulation (default: the interval's
    /// start); followed both ways from an interior start.
    #[arg(long)]
    pub start: Option<f64>,
    /// Period doublings are followed onto the doubled branch up to this period.
    #[arg(long, default_value_t = continuation_default("max_period").parse().unwrap())]
    pub max_period: u32,
    /// Relative tolerance of the orbits' flow and monodromy (DOP853).
    #[arg(long, default_value_t = continuation_default("orbit_rtol").parse().unwrap())]
    pub orbit_rtol: f64,
    /// Absolute tolerance of the orbits' flow and monodromy.
    #[arg(long, default_value_t = continuation_default("orbit_atol").parse().unwrap())]
    pub orbit_atol: f64,
    /// Newton's tolerance on the periodicity residual (relative to the state's size).
    #[arg(long, default_value_t = continuation_default("newton_tolerance").parse().unwrap())]
    pub newton_tolerance: f64,
    /// First arclength step (scaled: the state, and the parameter over the interval).
    #[arg(long, default_value_t = continuation_default("step").parse().unwrap())]
    pub step: f64,
    /// Smallest arclength step: below it a branch is given up.
    #[arg(long, default_value_t = continuation_default("min_step").parse().unwrap())]
    pub min_step: f64,
    /// Largest arclength step.
    #[arg(long, default_value_t = continuation_default("max_step").parse().unwrap())]
    pub max_step: f64,
    /// Points per branch at the most.
    #[arg(long, default_value_t = continuation_default("max_points").parse().unwrap())]
    pub max_points: usize,
    /// Special points are refined until the parameter is bracketed to this fraction of
    /// the interval.
    #[arg(long, default_value_t = continuation_default("refine_tolerance").parse().unwrap())]
    pub refine_tolerance: f64,
    /// Points of the two-way brute-force sweep drawn under the branches (0: none).
    #[arg(long, default_value_t = 241)]
    pub sweep_points: usize,
    /// Follow the curves of the special points in a plane instead: --omega MIN:MAX and
    /// --param NAME=MIN:MAX (or --along NAME=MIN:MAX, --param NAME=MIN:MAX and a fixed
    /// --omega); from the branches at the low end of --param. Writes curves.csv,
    /// codim2_points.csv, curve_endings.csv, curves.png/.svg over a regime map, map.csv,
    /// run.toml.
    #[arg(long)]
    pub curves: bool,
    /// With --curves and a fixed --omega: the plane's first axis, NAME=MIN:MAX.
    #[arg(long, value_name = "NAME=MIN:MAX", requires = "curves", allow_hyphen_values = true)]
    pub along: Option<String>,
    /// With --curves: points per curve, each way from its start, at the most.
    #[arg(long, default_value_t = 2000, requires = "curves")]
    pub curve_points: usize,
    /// With --curves: the regime map drawn under the curves, NXxNY points (omega by the
    /// parameter, each swept both ways), or `none`.
    #[arg(long, default_value = "120x30", requires = "curves")]
    pub map: String,
    /// How the sweep's points and the starting simulation settle.
    #[command(flatten)]
    pub settle: SettleArgs,
}

#[derive(Args, Debug)]
pub struct MarginsArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// The parameter whose margins are asked, NAME or NAME=MIN:MAX (default range: a
    /// quarter to four times its value).
    #[arg(long, value_name = "NAME[=MIN:MAX]", allow_hyphen_values = true)]
    pub param: String,
    /// The speed range, as omega MIN:MAX.
    #[arg(long, default_value = "0.1:2.5", allow_hyphen_values = true)]
    pub omega: String,
    /// Period doublings are followed onto the doubled branch up to this period.
    #[arg(long, default_value_t = 2)]
    pub max_period: u32,
    /// Points per curve, each way from its start, at the most.
    #[arg(long, default_value_t = 2000)]
    pub curve_points: usize,
    /// How the starting simulations settle.
    #[command(flatten)]
    pub settle: SettleArgs,
}

#[derive(Args, Debug)]
pub struct CalibrateArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub run: RunArgs,
    /// A target, KIND[#N]=OMEGA: the N-th (default: the next of that kind given) grazing,
    /// fold, pd or torus of the period-1 branches by ascending omega; repeat for each.
    #[arg(long = "target", value_name = "KIND[#N]=OMEGA", required = true)]
    pub targets: Vec<String>,
    /// A free parameter, NAME:MIN:MAX (or NAME: a quarter to four times its value); repeat.
    #[arg(long = "free", value_name = "NAME[:MIN:MAX]", required = true)]
    pub free: Vec<String>,
    /// A parameter set first and kept, NAME=VALUE; repeat.
    #[arg(long = "hold", value_name = "NAME=VALUE")]
    pub hold: Vec<String>,
    /// The omega interval of the continuation, MIN:MAX.
    #[arg(long, default_value = "0.1:2.5", allow_hyphen_values = true)]
    pub omega: String,
    /// Levenberg-Marquardt iterations at the most.
    #[arg(long, default_value_t = 30)]
    pub max_iterations: usize,
    /// Converged when every relative residual is below this.
    #[arg(long, default_value_t = 1e-9)]
    pub tolerance: f64,
    /// How the starting simulations settle.
    #[command(flatten)]
    pub settle: SettleArgs,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;
    use wormgear_study::settings::SETTINGS;

    #[test]
    fn every_sweep_command_takes_every_sweep_setting_with_the_tables_default_and_help() {
        let cli = Cli::command();
        for name in ["bifurcation", "damping-study", "map"] {
            let cmd = cli.find_subcommand(name).unwrap();
            for s in SETTINGS {
                let flag = s.name.replace('_', "-");
                let arg = cmd
                    .get_arguments()
                    .find(|a| a.get_long() == Some(flag.as_str()))
                    .unwrap_or_else(|| panic!("{name} has no --{flag}"));
                let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
                assert!(help.starts_with(s.help), "{name} --{flag}: {help}");
                let defaults: Vec<String> = arg
                    .get_default_values()
                    .iter()
                    .map(|d| d.to_string_lossy().into_owned())
                    .collect();
                if !["rtol", "atol"].contains(&s.name) {
                    assert_eq!(defaults, [s.default], "{name} --{flag}");
                }
                let choices: Vec<String> = arg
                    .get_possible_values()
                    .iter()
                    .map(|v| v.get_name().to_string())
                    .collect();
                assert_eq!(choices, s.choices, "{name} --{flag}");
            }
        }
    }
}
