//! `wormgear continue --curves --omega MIN:MAX --param NAME=MIN:MAX` (or `--along
//! NAME=MIN:MAX --param NAME=MIN:MAX --omega W`): the curves of the folds, period doublings
//! and grazings of the one-parameter continuation at the low end of `--param`, followed in
//! the plane, with their codimension-two points, drawn over a brute-force regime map of the
//! same box.

use super::continuation::{fixed_omega, interval, settings, spinner};
use crate::args::ContinueArgs;
use crate::common::{Common, RunEnd, STOP, Written, flag_error, interrupted, start_record, write_record};
use crate::error::{CliError, usage};
use std::time::Instant;
use wormgear::params::Params;
use wormgear_study::curves::plane::{Axis, Plane};
use wormgear_study::curves::run::{Curves, CurvesSpec, Progress, run_with_map};
use wormgear_study::files::curves_files;
use wormgear_study::files::run_record::{CurvesJob, Job, RunStatus};
use wormgear_study::regime::MAX_MAP_POINTS;

/// `NAME=MIN:MAX` of `flag`.
fn named_interval(flag: &str, s: &str) -> Result<(String, (f64, f64)), CliError> {
    let (name, range) = s
        .split_once('=')
        .ok_or_else(|| usage(format!("{flag} `{s}`: expected NAME=MIN:MAX")))?;
    Ok((name.trim().to_string(), interval(flag, range)?))
}

/// The plane from --omega, --param and --along.
fn plane(a: &ContinueArgs) -> Result<Plane, CliError> {
    let Some(param) = &a.param else {
        return Err(usage(
            "--curves needs --param NAME=MIN:MAX: the curves' second axis (e.g. mesh_damping_ratio=0.02:1.5)",
        ));
    };
    let (y, y_range) = named_interval("--param", param)?;
    let y_axis = Axis::named(&y).map_err(|e| usage(format!("--param: {e}")))?;
    let built = match &a.along {
        None => {
            let omega = interval("--omega", &a.omega)?;
            Plane::new(Axis::Omega, y_axis, (omega, y_range), None)
        }
        Some(along) => {
            let omega = fixed_omega(&a.omega, "with --along it is the plane's fixed omega")?;
            let (x, x_range) = named_interval("--along", along)?;
            let x_axis = Axis::named(&x).map_err(|e| usage(format!("--along: {e}")))?;
            Plane::new(x_axis, y_axis, (x_range, y_range), Some(omega))
        }
    };
    built.map_err(|e| usage(format!("--curves: {e}")))
}

/// `--map NXxNY` or `none`.
fn map_size(s: &str) -> Result<Option<(usize, usize)>, CliError> {
    if s.trim() == "none" {
        return Ok(None);
    }
    let bad = || usage(format!("--map `{s}`: expected NXxNY (e.g. 120x30, each >= 2) or none"));
    let (nx, ny) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (Ok(nx), Ok(ny)) = (nx.trim().parse::<usize>(), ny.trim().parse::<usize>()) else {
        return Err(bad());
    };
    if nx < 2 || ny < 2 {
        return Err(bad());
    }
    if nx.saturating_mul(ny) > MAX_MAP_POINTS {
        return Err(usage(format!("--map {nx}x{ny}: beyond {MAX_MAP_POINTS} points")));
    }
    Ok(Some((nx, ny)))
}

/// One line per curve: its kind, period, start, length and ends; then its codimension-two
/// points.
fn report(c: &Curves, plane: &Plane) {
    for curve in &c.curves {
        eprintln!(
            "curve {} ({}, period {}) from {} = {:.8}: {} points; {} / {}",
            curve.id,
            wormgear_study::plot::curves::curve_label(curve),
            curve.period(),
            plane.x.name(),
            curve.seed_x,
            curve.points.len(),
            curve.endings.0.describe(plane),
            curve.endings.1.describe(plane)
        );
    }
    for note in &c.notes {
        eprintln!("note: {note}");
    }
}

/// The codimension-two points as a table (printed at the end).
fn codim2_table(c: &Curves, plane: &Plane) -> String {
    let (x, y) = (plane.x.name(), plane.y.name());
    let mut s = format!("{:<5} {:>6} {:>14} {:>14}  {}\n", "kind", "curve", x, y, "detail");
    for (curve, cp) in c.codim2_points() {
        s.push_str(&format!(
            "{:<5} {:>6} {:>14.8} {:>14.8}  {} on {}\n",
            cp.kind.label(curve.kind()),
            curve.id,
            cp.point.x,
            cp.point.y,
            cp.kind.detail(curve.kind(), plane),
            wormgear_study::plot::curves::curve_label(curve)
        ));
    }
    s
}

/// What will run, on stderr.
fn announce(plane: &Plane, map: Option<&wormgear_study::regime::MapSpec>) {
    eprintln!(
        "curves in ({}, {}) over [{}, {}] x [{}, {}], from the branches at {} = {}",
        plane.x.name(),
        plane.y.name(),
        plane.x_range.0,
        plane.x_range.1,
        plane.y_range.0,
        plane.y_range.1,
        plane.y.name(),
        plane.y_range.0
    );
    if let Some(ms) = map {
        eprintln!(
            "then the regime map under the curves: {} x {} points, each swept both ways",
            ms.omegas.len(),
            ms.values.len()
        );
    }
}

pub fn run_cmd(a: &ContinueArgs) -> Result<RunEnd, CliError> {
    let c = Common::new(&a.params, Some(&a.run));
    let p: Params = c.load_params()?;
    let plane = plane(a)?;
    let map = map_size(&a.map)?;
    let cs = settings(a);
    let sweep_opts = c.sweep_options(&a.settle, 1)?;
    let spec =
        CurvesSpec::from_settings(plane.clone(), &cs, a.curve_points, sweep_opts.point.clone()).map_err(flag_error)?;
    spec.validate_for(&p).map_err(flag_error)?;
    let map_spec = match map {
        Some(n) => spec.map_spec(&p, n, c.settings(&a.settle)).map_err(flag_error)?,
        None => None,
    };
    let mut job = CurvesJob::new(&plane, cs, a.curve_points, map, c.ran_settings(&a.settle, &sweep_opts));
    let mut record = start_record(&c.out, &p, Job::Curves(job.clone()))?;
    announce(&plane, map_spec.as_ref());
    let started = Instant::now();
    let pb = spinner();
    let (curves, regime_map) = run_with_map(
        &p,
        &spec,
        map_spec.as_ref(),
        &Progress {
            seed: &|b, k, x| {
                pb.set_message(format!("seed branch {b} (period {k}): {} = {x:.6}", plane.x.name()));
                pb.tick();
            },
            curve: &|id, kind, k, pt| {
                pb.set_message(format!(
                    "curve {id} ({} P{k}): {} = {:.6}, {} = {:.6}",
                    kind.label(),
                    plane.x.name(),
                    pt.x,
                    plane.y.name(),
                    pt.y
                ));
                pb.tick();
            },
            stop: &STOP,
        },
    )?;
    pb.finish_and_clear();
    report(&curves, &plane);
    let seconds = started.elapsed().as_secs_f64();
    job.found(&curves);
    record.info.job = Job::Curves(job);
    let tables = curves_files::Tables::of(&p, &plane, &curves, regime_map.as_ref());
    let mut w = Written(curves_files::write_files(
        &c.out,
        &p,
        &plane,
        (&curves, regime_map.as_ref(), &tables),
    )?);
    if interrupted() || curves.interrupted() {
        write_record(&record, RunStatus::Interrupted)?;
        w.report();
        return Err(CliError::Interrupted {
            dir: c.out.clone(),
            done: format!("{} curves, {} points", curves.curves.len(), curves.point_count()),
        });
    }
    write_record(&record, RunStatus::Complete)?;
    w.0.push(record.path().to_path_buf());
    w.report();
    print!("{}", codim2_table(&curves, &plane));
    let n = curves.curves.len();
    println!(
        "{n} curve{}, {} points, {} codimension-two points, in {seconds:.2} s",
        if n == 1 { "" } else { "s" },
        curves.point_count(),
        curves.codim2_points().count()
    );
    Ok(RunEnd::Done)
}
