//! `wormgear simulate`: one operating point. The time series streams to timeseries.csv
//! (or one row per period to section.csv), the events to events.csv, and the figures
//! show the record's tail (bounded memory for any length).

use crate::args::SimulateArgs;
use crate::common::{Common, MAX_SAMPLES, RunEnd, Written, interrupted, out_dir, start_record, write_record};
use crate::error::{CliError, io, usage};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::Instant;
use wormgear::analysis::{detect_period, features};
use wormgear::model::{COORDINATES, Contact, DOF, WormGearModel};
use wormgear::params::Params;
use wormgear::settle::{FEATURES, PointOptions};
use wormgear::simulation::{RecordEnd, SimOptions, Simulation};
use wormgear_study::files::run_record::{Job, RunStatus, SimulateJob};
use wormgear_study::plot;

/// Periods of the record the plots and the period test keep (the steady state's tail).
const PLOT_PERIODS: usize = 1000;
/// Section points the Poincaré map keeps.
const PLOT_SECTION: usize = 100_000;
/// Contact events kept for events.csv (the impact counters count every one).
const MAX_EVENTS: usize = 2_000_000;

/// The last `cap` items pushed (what the plots show of a long run).
struct Tail<T> {
    items: VecDeque<T>,
    cap: usize,
}

impl<T> Tail<T> {
    fn new(cap: usize) -> Self {
        Tail {
            items: VecDeque::new(),
            cap,
        }
    }
    fn push(&mut self, v: T) {
        if self.items.len() == self.cap {
            self.items.pop_front();
        }
        self.items.push_back(v);
    }
    fn into_vec(self) -> Vec<T> {
        self.items.into_iter().collect()
    }
}

/// What the record keeps as it streams: the rows go to the file, the tails to the plots.
struct Recorder {
    model: WormGearModel,
    static_force: f64,
    omega_n: f64,
    samples: usize,
    section_only: bool,
    file: csv::Writer<std::fs::File>,
    write_error: Option<csv::Error>,
    orbit: Tail<(f64, f64, f64)>,
    section: Tail<(f64, f64)>,
    feats: Tail<[f64; FEATURES]>,
    lo: [f64; FEATURES],
    hi: [f64; FEATURES],
    i: usize,
}

impl Recorder {
    fn header() -> impl Iterator<Item = String> {
        std::iter::once("tau".to_string())
            .chain(COORDINATES.iter().map(ToString::to_string))
            .chain(COORDINATES.iter().map(|n| format!("{n}_dot")))
            .chain(["xn", "xn_dot", "P", "contact"].map(String::from))
            .chain(["t_s", "mesh_force_N", "dynamic_factor"].map(String::from))
            .chain(COORDINATES[..6].iter().map(|n| format!("support_force_{n}_N")))
    }

    fn sample(&mut self, tau: f64, y: &wormgear::State) {
        let o = self.model.outputs(tau, y);
        let outputs = [
            o.xn.to_string(),
            o.xn_dot.to_string(),
            o.p.to_string(),
            o.contact.code().to_string(),
            (tau / self.omega_n).to_string(),
            o.mesh_force.to_string(),
            (o.mesh_force / self.static_force).to_string(),
        ];
        let row = std::iter::once(tau.to_string())
            .chain((0..2 * DOF).map(|k| y[k].to_string()))
            .chain(outputs)
            .chain(o.support_forces.iter().map(ToString::to_string));
        if let Err(e) = self.file.write_record(row)
            && self.write_error.is_none()
        {
            self.write_error = Some(e);
        }
        if !self.section_only {
            self.orbit.push((tau, o.xn, o.xn_dot));
        }
        let f = features(&self.model, tau, y);
        for ((lo, hi), v) in self.lo.iter_mut().zip(&mut self.hi).zip(f) {
            *lo = lo.min(v);
            *hi = hi.max(v);
        }
        if self.i.is_multiple_of(self.samples) {
            self.section.push((o.xn, o.xn_dot));
            self.feats.push(f);
        }
        self.i += 1;
    }
}

/// The operating point and what is recorded, checked before any work.
struct Plan {
    params: Params,
    omega: f64,
    periods: u32,
    transient: u32,
    samples: u32,
}

fn plan(c: &Common, a: &SimulateArgs) -> Result<Plan, CliError> {
    // One sample per period at the section when only the section is recorded.
    let samples = if a.section_only { 1 } else { a.samples };
    let speed = a.speed.given();
    if let Some((unit, v)) = speed
        && !(v.is_finite() && v > 0.0)
    {
        return Err(usage(format!("{} {v} must be > 0", unit.flag())));
    }
    if a.periods == 0 || samples == 0 {
        return Err(usage("--periods and --samples must be >= 1"));
    }
    let total = u64::from(a.periods) * u64::from(samples) + 1;
    if !a.section_only && total > MAX_SAMPLES {
        return Err(usage(format!(
            "--periods {} x --samples {samples} = {total} samples: beyond {MAX_SAMPLES} rows of timeseries.csv (some 6 GB); lower --samples or --periods, or record the section only (--section-only)",
            a.periods
        )));
    }
    let mut p = c.load_params_with(a.xi_p)?;
    // No operating point given: the parameters' own worm_speed (--set or --params).
    let omega = match speed {
        Some((unit, v)) => unit.to_omega(&p, v),
        None => p.groups()?.omega,
    };
    if omega.is_nan() || omega <= 0.0 {
        return Err(usage(format!("the worm speed {} rad/s must be > 0", p.worm_speed)));
    }
    p.set_omega(omega)?;
    Ok(Plan {
        params: p,
        omega,
        periods: a.periods,
        transient: a.transient,
        samples,
    })
}

pub fn run(a: &SimulateArgs) -> Result<RunEnd, CliError> {
    let c = Common::new(&a.params, Some(&a.run));
    let plan = plan(&c, a)?;
    let (p, omega) = (&plan.params, plan.omega);
    let (worm_rpm, mesh_hz) = p.engineering_units(omega);
    eprintln!("operating point: omega = {omega:.6}, worm speed {worm_rpm:.1} rpm, mesh frequency {mesh_hz:.1} Hz");
    let (rtol, atol) = c.tolerances(1e-8)?;
    let job = Job::Simulate(SimulateJob {
        omega,
        worm_rpm,
        mesh_hz,
        periods: plan.periods,
        transient: plan.transient,
        samples: plan.samples,
        section_only: a.section_only,
        rtol,
        atol,
        method: c.method.clone(),
    });
    let record = start_record(&c.out, p, job)?;
    let opts = SimOptions {
        rtol,
        atol,
        method: c.method(),
        record_events: !a.section_only,
        max_logged_events: MAX_EVENTS,
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(p, &opts)?;
    let started = Instant::now();
    let ts_path = c.out.join(if a.section_only {
        "section.csv"
    } else {
        "timeseries.csv"
    });
    let (end, rec) = record_run(&mut sim, &plan, a.section_only, &ts_path)?;
    if interrupted() {
        write_record(&record, RunStatus::Interrupted)?;
        return Err(CliError::Interrupted {
            dir: c.out.clone(),
            done: format!(
                "{} of {} transient and {} of {} recorded periods",
                end.transient.min(plan.transient),
                plan.transient,
                end.recorded,
                plan.periods
            ),
        });
    }
    let elapsed = started.elapsed().as_secs_f64();
    let mut w = Written(vec![ts_path]);
    out_dir(&c.out)?;
    if !a.section_only {
        w.file(c.out.join("events.csv"), &events_csv(&mut sim))?;
    }
    let label = write_figures(&c, &plan, rec, a.section_only, &mut w)?;
    write_record(&record, RunStatus::Complete)?;
    w.0.push(record.path().to_path_buf());
    w.report();
    let imp = sim.impacts();
    let n = f64::from(plan.periods);
    println!(
        "omega = {omega}: {label}; {:.3} drive-side and {:.3} back-side impacts per period ({} during the transient); contact at the end: {}; {:.2} s",
        imp.drive_side as f64 / n,
        imp.back_side as f64 / n,
        end.transient_impacts.total(),
        contact_label(sim.outputs().contact),
        elapsed
    );
    Ok(RunEnd::Done)
}

/// Runs the transient and the record, streaming the series to `path`; SIGINT stops between
/// blocks of periods.
fn record_run(
    sim: &mut Simulation,
    plan: &Plan,
    section_only: bool,
    path: &PathBuf,
) -> Result<(RecordEnd, Recorder), CliError> {
    let model = sim.model().clone();
    let g = model.groups().clone();
    let m = plan.samples as usize;
    let file = csv::Writer::from_path(path).map_err(|e| usage(format!("{}: {e}", path.display())))?;
    let mut rec = Recorder {
        static_force: g.mean_mesh_force() * g.force_scale,
        omega_n: g.omega_n,
        model,
        samples: m,
        section_only,
        file,
        write_error: None,
        orbit: Tail::new(PLOT_PERIODS * m + 1),
        section: Tail::new(PLOT_SECTION),
        feats: Tail::new(PLOT_PERIODS + 1),
        lo: [f64::INFINITY; FEATURES],
        hi: [f64::NEG_INFINITY; FEATURES],
        i: 0,
    };
    rec.file
        .write_record(Recorder::header())
        .map_err(|e| usage(format!("{}: {e}", path.display())))?;
    // Progress in forcing periods, transient and record.
    let pb = crate::common::progress(u64::from(plan.transient) + u64::from(plan.periods), "forcing periods");
    let end = sim.run_record(
        (plan.transient, plan.periods, plan.samples),
        &interrupted,
        &mut |k| pb.inc(k),
        &mut |tau, y| rec.sample(tau, y),
    )?;
    pb.finish_and_clear();
    if let Some(e) = rec.write_error.take() {
        return Err(usage(format!("{}: {e}", path.display())));
    }
    rec.file.flush().map_err(io("write", path))?;
    Ok((end, rec))
}

/// events.csv: every located crossing (the first MAX_EVENTS of them).
fn events_csv(sim: &mut Simulation) -> String {
    let mut ev = csv::Writer::from_writer(Vec::new());
    let _ = ev.write_record(["tau", "surface", "direction", "kind"]);
    let (events, dropped) = sim.take_events();
    if dropped > 0 {
        eprintln!(
            "note: events.csv lists the first {MAX_EVENTS} contact events; {dropped} more were counted, not listed"
        );
    }
    for e in &events {
        let _ = ev.write_record([
            e.tau.to_string(),
            e.surface.label(),
            e.direction_name().to_string(),
            e.kind().to_string(),
        ]);
    }
    String::from_utf8(ev.into_inner().expect("writing to memory")).expect("fields are UTF-8")
}

/// The period test and the figures (phase portrait, Poincaré map, time series); returns
/// the period's label.
fn write_figures(
    c: &Common,
    plan: &Plan,
    rec: Recorder,
    section_only: bool,
    w: &mut Written,
) -> Result<String, CliError> {
    let n = plan.periods as usize;
    let m = plan.samples as usize;
    // The recurrence test of the sweeps (the same features and tolerance) over the record's
    // tail (at most PLOT_PERIODS periods), skipping the record's first point (the
    // transient's end) when the record is that short.
    let ranges: [f64; FEATURES] = std::array::from_fn(|j| rec.hi[j] - rec.lo[j]);
    let po = PointOptions::default();
    let feats = rec.feats.into_vec();
    let skip = usize::from(n < PLOT_PERIODS + 1);
    let per = detect_period(&feats[skip..], po.max_period, po.period_tolerance, Some(&ranges));
    let label = if per > 0 {
        format!("period-{per}")
    } else {
        format!("no period up to {} over {n} periods", po.max_period)
    };
    let title = format!(
        "omega = {}, {}: {label}",
        plan.omega,
        wormgear::params::changed_parameters(&plan.params)
    );
    let orbit = rec.orbit.into_vec();
    let phase_orbit: Vec<(f64, f64)> = orbit.iter().map(|o| (o.1, o.2)).collect();
    let section = rec.section.into_vec();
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
        let b = rec.model.groups().b;
        w.plot(c.out.join("time.png"), |path| {
            plot::time(
                path,
                &tail,
                b,
                &format!("xn over the last {} periods, {title}", n.min(10)),
            )
        })?;
    }
    Ok(label)
}

fn contact_label(c: Contact) -> &'static str {
    match c {
        Contact::DriveSide => "drive",
        Contact::Separated => "separated",
        Contact::BackSide => "back",
    }
}
