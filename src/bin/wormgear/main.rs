//! `wormgear`: simulate the worm-gear pair, sweep bifurcation diagrams, run the seed's
//! damping study. Every command writes into `--out DIR` and prints what it wrote.

mod params_cli;
mod plot;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use wormgear::analysis::detect_period;
use wormgear::bifurcation::{self, Branch, SEED_BIFURCATIONS, SweepOptions, SweepPoint};
use wormgear::model::{COORDINATES, Contact, DOF};
use wormgear::params::{PARAMETERS, Params};
use wormgear::sim::{SimOptions, Simulation};

#[derive(Args, Debug, Clone)]
struct Common {
    /// Set a parameter by its SI name (repeatable), e.g. --set mesh_damping_ratio=1.0.
    #[arg(long = "set", value_name = "NAME=VALUE", global = true)]
    set: Vec<String>,
    /// A TOML file of `name = value` parameter pairs (applied before --set).
    #[arg(long, value_name = "FILE", global = true)]
    params: Option<PathBuf>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out", global = true)]
    out: PathBuf,
    /// Relative tolerance of the solver (default: 1e-8 for simulate, 1e-7 for sweeps).
    #[arg(long, global = true)]
    rtol: Option<f64>,
    /// Absolute tolerance (units of b_c; default: rtol / 100).
    #[arg(long, global = true)]
    atol: Option<f64>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print every parameter with its unit, default and description.
    Params,
    /// Simulate one operating point: time series, events, phase portrait, Poincaré map.
    Simulate {
        /// Dimensionless mesh frequency omega = z1 * speed / omega_n.
        #[arg(long)]
        omega: f64,
        /// Forcing periods recorded after the transient.
        #[arg(long, default_value_t = 100)]
        periods: u32,
        /// Forcing periods discarded first.
        #[arg(long, default_value_t = 300)]
        transient: u32,
        /// Samples per forcing period in timeseries.csv.
        #[arg(long, default_value_t = 64)]
        samples: u32,
    },
    /// Bifurcation diagram over omega (Poincaré section at the meshing period).
    Bifurcation {
        /// MIN:MAX:POINTS, e.g. 0.1:2.5:1000.
        #[arg(long)]
        omega: String,
        /// Mesh damping ratio (shorthand for --set mesh_damping_ratio=V).
        #[arg(long)]
        xi_p: Option<f64>,
        #[arg(long, default_value_t = 300)]
        transient: u32,
        #[arg(long, default_value_t = 100)]
        record: u32,
        /// Sweep down as well as up (shows jumps and hysteresis).
        #[arg(long)]
        both_directions: bool,
        /// Contiguous chunks per branch for parallelism (0: one per thread; 1: one seamless continuation).
        #[arg(long, default_value_t = 0)]
        chunks: usize,
    },
    /// The seed's study: xi_p in {0.08, 1.0, 1.2} over omega in [0.1, 2.5].
    DampingStudy {
        /// Omega points per diagram.
        #[arg(long, default_value_t = 600)]
        points: usize,
        #[arg(long, default_value_t = 300)]
        transient: u32,
        #[arg(long, default_value_t = 100)]
        record: u32,
    },
}

fn load_params(c: &Common) -> Result<Params, String> {
    let mut p = Params::default();
    if let Some(file) = &c.params {
        params_cli::apply_file(&mut p, file)?;
    }
    params_cli::apply_sets(&mut p, &c.set)?;
    p.validate().map_err(|e| e.to_string())?;
    Ok(p)
}

fn tolerances(c: &Common, default_rtol: f64) -> Result<(f64, f64), String> {
    let rtol = c.rtol.unwrap_or(default_rtol);
    let atol = c.atol.unwrap_or(rtol * 1e-2);
    if !(rtol > 0.0 && rtol < 1.0 && atol > 0.0 && atol.is_finite()) {
        return Err(format!("--rtol {rtol} must be in (0, 1) and --atol {atol} > 0"));
    }
    Ok((rtol, atol))
}

struct Written(Vec<PathBuf>);

impl Written {
    fn file(&mut self, path: PathBuf, contents: &str) -> Result<(), String> {
        std::fs::write(&path, contents).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        self.0.push(path);
        Ok(())
    }
    fn plot(&mut self, path: PathBuf, draw: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), String> {
        draw(&path)?;
        self.0.push(path);
        Ok(())
    }
    fn report(&self) {
        for p in &self.0 {
            println!("wrote {}", p.display());
        }
    }
}

fn out_dir(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))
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
    let desc = "Equations: newton-consistent (MODEL.md section 3) or seed-literal (section 2)";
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

fn simulate(c: &Common, omega: f64, periods: u32, transient: u32, samples: u32) -> Result<(), String> {
    if !(omega.is_finite() && omega > 0.0) {
        return Err(format!("--omega {omega} must be > 0"));
    }
    if periods == 0 || samples == 0 {
        return Err("--periods and --samples must be >= 1".into());
    }
    let mut p = load_params(c)?;
    p.set_omega(omega).map_err(|e| e.to_string())?;
    let (rtol, atol) = tolerances(c, 1e-8)?;
    let opts = SimOptions {
        rtol,
        atol,
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&p, &opts).map_err(|e| e.to_string())?;
    let model = sim.model().clone();
    let g = model.groups().clone();
    let period = sim.forcing_period();
    let t0 = transient as f64 * period;
    let started = Instant::now();
    sim.advance_to(t0).map_err(|e| e.to_string())?;
    let transient_impacts = sim.impacts();
    sim.reset_impacts();
    let m = samples as usize;
    let n = periods as usize;
    let times: Vec<f64> = (0..=n * m).map(|i| t0 + i as f64 * period / m as f64).collect();
    let mut ts = String::from("tau");
    for name in COORDINATES {
        let _ = write!(ts, ",{name}");
    }
    for name in COORDINATES {
        let _ = write!(ts, ",{name}_dot");
    }
    ts.push_str(",xn,xn_dot,P,contact\n");
    let mut orbit = Vec::with_capacity(times.len());
    let mut section = Vec::with_capacity(n + 1);
    let mut feats: Vec<[f64; 2]> = Vec::new();
    let mut i = 0usize;
    let end = *times.last().expect("non-empty");
    sim.sample_with(&times, end, |tau, y| {
        let o = model.outputs(tau, y);
        let _ = write!(ts, "{tau}");
        for k in 0..2 * DOF {
            let _ = write!(ts, ",{}", y[k]);
        }
        let _ = writeln!(ts, ",{},{},{},{}", o.xn, o.xn_dot, o.p, o.contact.code());
        orbit.push((o.xn, o.xn_dot));
        if i.is_multiple_of(m) {
            section.push((o.xn, o.xn_dot));
            feats.push([o.xn, o.xn_dot]);
        }
        i += 1;
    })
    .map_err(|e| e.to_string())?;
    let elapsed = started.elapsed().as_secs_f64();
    let mut ev = String::from("tau,surface,direction,kind\n");
    for e in sim.events() {
        let kind = match e.impact() {
            Some(Contact::DriveSide) => "impact-drive",
            Some(Contact::BackSide) => "impact-back",
            _ if e.surface.index() < 2 => "separation",
            _ => "support",
        };
        let dir = match e.direction {
            wormgear::ode::Direction::Rising => "rising",
            wormgear::ode::Direction::Falling => "falling",
        };
        let _ = writeln!(ev, "{},{},{},{}", e.tau, e.surface.label(), dir, kind);
    }
    out_dir(&c.out)?;
    let mut w = Written(Vec::new());
    w.file(c.out.join("timeseries.csv"), &ts)?;
    w.file(c.out.join("events.csv"), &ev)?;
    let ranges = {
        let (lo0, hi0) = orbit
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.0), h.max(p.0)));
        let (lo1, hi1) = orbit
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.1), h.max(p.1)));
        [hi0 - lo0, hi1 - lo1]
    };
    let per = detect_period(&feats[1..], 16, 1e-3, Some(&ranges));
    let imp = sim.impacts();
    let label = if per > 0 {
        format!("period-{per}")
    } else {
        "no period up to 16".into()
    };
    let title = format!("omega = {omega}, xi_p = {}: {label}", p.mesh_damping_ratio);
    w.plot(c.out.join("phase.png"), |path| {
        plot::phase(path, &orbit, None, &format!("Phase portrait, {title}"))
    })?;
    w.plot(c.out.join("poincare.png"), |path| {
        plot::phase(path, &orbit, Some(&section[1..]), &format!("Poincare map, {title}"))
    })?;
    let last = (n.min(10) * m).min(orbit.len());
    let tail: Vec<(f64, f64)> = times[times.len() - last..]
        .iter()
        .zip(&orbit[orbit.len() - last..])
        .map(|(t, o)| (*t, o.0))
        .collect();
    w.plot(c.out.join("time.png"), |path| {
        plot::time(
            path,
            &tail,
            g.b,
            &format!("xn over the last {} periods, {title}", n.min(10)),
        )
    })?;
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

fn progress(total: u64) -> ProgressBar {
    let pb = ProgressBar::new(total);
    if std::io::stderr().is_terminal() {
        pb.set_draw_target(ProgressDrawTarget::stderr());
        pb.set_style(
            ProgressStyle::with_template("{spinner} {elapsed_precise} {bar:30} {pos}/{len} omega points, {eta} left")
                .expect("valid template"),
        );
    } else {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    pb
}

struct SweepSpec {
    min: f64,
    max: f64,
    points: usize,
    transient: u32,
    record: u32,
    both: bool,
    chunks: usize,
}

fn run_sweep(p: &Params, c: &Common, s: &SweepSpec, pb: &ProgressBar) -> Result<Vec<SweepPoint>, String> {
    let grid = bifurcation::omega_grid(s.min, s.max, s.points).map_err(|e| e.to_string())?;
    let (rtol, atol) = tolerances(c, 1e-7)?;
    let mut opts = SweepOptions::default();
    opts.point.transient_periods = s.transient;
    opts.point.record_periods = s.record;
    opts.point.sim.rtol = rtol;
    opts.point.sim.atol = atol;
    opts.chunks = s.chunks;
    let branches: &[Branch] = if s.both {
        &[Branch::Up, Branch::Down]
    } else {
        &[Branch::Up]
    };
    bifurcation::sweep(p, &grid, branches, &opts, &|| pb.inc(1)).map_err(|e| e.to_string())
}

fn sweep_csvs(points: &[SweepPoint]) -> (String, String) {
    let mut pts = String::from("omega,branch,xn,xn_dot\n");
    let mut sum = String::from("omega,branch,period,impacts_per_period,xn_min,xn_max,lyapunov\n");
    for p in points {
        for s in &p.result.section {
            let _ = writeln!(pts, "{},{},{},{}", p.omega(), p.branch.name(), s[0], s[1]);
        }
        let r = &p.result;
        let lyap = r.lyapunov.map(|l| l.to_string()).unwrap_or_default();
        let _ = writeln!(
            sum,
            "{},{},{},{},{},{},{}",
            r.omega,
            p.branch.name(),
            r.period,
            r.impacts_per_period(),
            r.xn_min,
            r.xn_max,
            lyap
        );
    }
    (pts, sum)
}

fn bifurcation_table(points: &[SweepPoint], b: f64, resolution: f64, xi_p: f64) -> String {
    let found = bifurcation::detect(points, b, 0.05 * b.max(1e-3));
    let mut t = format!("Detected bifurcations (resolution of the sweep: {resolution:.4}):\n");
    let _ = writeln!(t, "  {:<24} {:>9} {:>6}  detail", "kind", "omega", "branch");
    for f in &found {
        let _ = writeln!(
            t,
            "  {:<24} {:>9.4} {:>6}  {}",
            f.kind.name(),
            f.omega,
            f.branch.name(),
            f.detail
        );
    }
    if found.is_empty() {
        t.push_str("  (none)\n");
    }
    let _ = writeln!(t, "Seed's values (xi_p = 0.08; this run: xi_p = {xi_p}):");
    for (kind, omega) in SEED_BIFURCATIONS {
        let nearest = found.iter().filter(|f| f.kind == *kind).min_by(|a, b| {
            (a.omega - omega)
                .abs()
                .partial_cmp(&(b.omega - omega).abs())
                .expect("finite")
        });
        let here = nearest
            .map(|f| format!("{:.4}", f.omega))
            .unwrap_or_else(|| "not found".into());
        let _ = writeln!(t, "  {:<24} seed {:>7.4}   here {here}", kind.name(), omega);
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
    t
}

#[allow(clippy::too_many_arguments)]
fn bifurcation_cmd(
    c: &Common,
    range: &str,
    xi_p: Option<f64>,
    transient: u32,
    record: u32,
    both: bool,
    chunks: usize,
) -> Result<(), String> {
    let (min, max, points) = params_cli::parse_range(range)?;
    let mut p = load_params(c)?;
    if let Some(x) = xi_p {
        p.set("mesh_damping_ratio", x).map_err(|e| e.to_string())?;
    }
    if record < 2 {
        return Err("--record must be >= 2".into());
    }
    let spec = SweepSpec {
        min,
        max,
        points,
        transient,
        record,
        both,
        chunks,
    };
    let pb = progress((points * if both { 2 } else { 1 }) as u64);
    let started = Instant::now();
    let pts = run_sweep(&p, c, &spec, &pb)?;
    pb.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    out_dir(&c.out)?;
    let mut w = Written(Vec::new());
    let (points_csv, summary_csv) = sweep_csvs(&pts);
    w.file(c.out.join("points.csv"), &points_csv)?;
    w.file(c.out.join("summary.csv"), &summary_csv)?;
    let b = p.groups().map_err(|e| e.to_string())?.b;
    let title = format!(
        "Bifurcation diagram, xi_p = {}, omega in [{min}, {max}]",
        p.mesh_damping_ratio
    );
    w.plot(c.out.join("bifurcation.png"), |path| {
        plot::bifurcation(path, &pts, &title)
    })?;
    let table = bifurcation_table(&pts, b, (max - min) / (points - 1) as f64, p.mesh_damping_ratio);
    w.file(c.out.join("bifurcations.txt"), &table)?;
    w.report();
    print!("{table}");
    println!("{} omega points in {elapsed:.4} s", pts.len());
    Ok(())
}

fn damping_study(c: &Common, points: usize, transient: u32, record: u32) -> Result<(), String> {
    let base = load_params(c)?;
    let study = [0.08, 1.0, 1.2];
    let pb = progress((points * 2 * study.len()) as u64);
    let mut panels = Vec::new();
    let mut w = Written(Vec::new());
    let mut summary = String::from("xi_p,chaotic_points,chaotic_intervals,grazing_omega\n");
    let mut text = String::new();
    out_dir(&c.out)?;
    for xi in study {
        let mut p = base.clone();
        p.set("mesh_damping_ratio", xi).map_err(|e| e.to_string())?;
        let spec = SweepSpec {
            min: 0.1,
            max: 2.5,
            points,
            transient,
            record,
            both: true,
            chunks: 0,
        };
        let pts = run_sweep(&p, c, &spec, &pb)?;
        let dir = c.out.join(format!("xi_{xi}"));
        out_dir(&dir)?;
        let (points_csv, summary_csv) = sweep_csvs(&pts);
        w.file(dir.join("points.csv"), &points_csv)?;
        w.file(dir.join("summary.csv"), &summary_csv)?;
        let b = p.groups().map_err(|e| e.to_string())?.b;
        let mut intervals = bifurcation::chaotic_intervals(&pts, Branch::Up);
        intervals.extend(bifurcation::chaotic_intervals(&pts, Branch::Down));
        let n_chaotic = pts
            .iter()
            .filter(|q| q.motion() == wormgear::analysis::Motion::Chaotic)
            .count();
        let grazing = bifurcation::detect(&pts, b, 0.05 * b)
            .into_iter()
            .find(|f| f.kind == bifurcation::Kind::Grazing)
            .map(|f| format!("{:.4}", f.omega))
            .unwrap_or_default();
        let list: Vec<String> = intervals.iter().map(|(a, b)| format!("[{a:.4} {b:.4}]")).collect();
        let _ = writeln!(summary, "{xi},{n_chaotic},{},{grazing}", list.join(" "));
        let _ = writeln!(
            text,
            "xi_p = {xi}: {}; first grazing at omega = {}",
            if list.is_empty() {
                "no chaos found".to_string()
            } else {
                format!("chaos on {}", list.join(", "))
            },
            if grazing.is_empty() { "none".into() } else { grazing }
        );
        panels.push((format!("xi_p = {xi}"), pts));
    }
    pb.finish_and_clear();
    w.file(c.out.join("damping_summary.csv"), &summary)?;
    w.file(c.out.join("damping_summary.txt"), &text)?;
    w.plot(c.out.join("damping_study.png"), |path| plot::stacked(path, &panels))?;
    w.report();
    print!("{text}");
    Ok(())
}

fn run(cli: Cli) -> Result<(), String> {
    let c = &cli.common;
    match cli.command {
        Command::Params => {
            // With --set/--params the effective values are shown next to the defaults.
            print_params(&load_params(c)?);
            Ok(())
        }
        Command::Simulate {
            omega,
            periods,
            transient,
            samples,
        } => simulate(c, omega, periods, transient, samples),
        Command::Bifurcation {
            omega,
            xi_p,
            transient,
            record,
            both_directions,
            chunks,
        } => bifurcation_cmd(c, &omega, xi_p, transient, record, both_directions, chunks),
        Command::DampingStudy {
            points,
            transient,
            record,
        } => damping_study(c, points, transient, record),
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "wormgear",
    version,
    about = "Nonlinear dynamics of a worm-gear pair: simulation, bifurcation diagrams, damping study"
)]
struct Cli {
    #[command(flatten)]
    common: Common,
    #[command(subcommand)]
    command: Command,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wormgear: error: {e}");
            ExitCode::FAILURE
        }
    }
}
