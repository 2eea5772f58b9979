//! `wormgear margins --param NAME[=MIN:MAX] [--omega MIN:MAX]`: the design margins of the
//! operating point (the parameters' worm_speed and the parameter's value), from the
//! continuations through it and the curves of the box.

use super::continuation::{interval, spinner};
use crate::args::MarginsArgs;
use crate::common::{Common, RunEnd, STOP, Written, flag_error, interrupted, start_record, write_record};
use crate::error::{CliError, usage};
use wormgear::params::Params;
use wormgear_study::curves::margins::{MarginsSpec, default_range, margins};
use wormgear_study::curves::plane::Plane;
use wormgear_study::curves::run::{CurvesSpec, Progress};
use wormgear_study::files::run_record::{Job, MarginsJob, RunStatus};
use wormgear_study::files::{curves_files, margins_files};
use wormgear_study::orbits::settings::ContinuationSettings;

/// The parameter and its range: NAME=MIN:MAX, or NAME with its default range.
fn parameter(spec: &str, p: &Params) -> Result<(String, (f64, f64)), CliError> {
    if let Some((name, range)) = spec.split_once('=') {
        return Ok((name.trim().to_string(), interval("--param", range)?));
    }
    let name = spec.trim();
    let range = default_range(p, name).map_err(|e| usage(format!("--param: {e}")))?;
    Ok((name.to_string(), range))
}

pub fn run_cmd(a: &MarginsArgs) -> Result<RunEnd, CliError> {
    let c = Common::new(&a.params, Some(&a.run));
    let p = c.load_params()?;
    let (name, range) = parameter(&a.param, &p)?;
    let omega = interval("--omega", &a.omega)?;
    let plane = Plane::omega_and(&name, omega, range).map_err(|e| usage(format!("--param: {e}")))?;
    let cs = ContinuationSettings {
        max_period: a.max_period,
        ..ContinuationSettings::default()
    };
    let sweep_opts = c.sweep_options(&a.settle, 1)?;
    let spec = MarginsSpec {
        curves: CurvesSpec::from_settings(plane.clone(), &cs, a.curve_points, sweep_opts.point.clone())
            .map_err(flag_error)?,
    };
    spec.curves.validate_for(&p).map_err(flag_error)?;
    let at = spec
        .operating_point(&p)
        .map_err(|e| usage(format!("--param/--omega: {e}")))?;
    let mut job = MarginsJob::new(&plane, at, cs, a.curve_points, c.ran_settings(&a.settle, &sweep_opts));
    let mut record = start_record(&c.out, &p, Job::Margins(job.clone()))?;
    eprintln!(
        "margins of omega = {:.6}, {name} = {}: the continuations through it, then the curves of omega {}:{} x {name} {}:{}",
        at.0, at.1, omega.0, omega.1, range.0, range.1
    );
    let pb = spinner();
    let m = margins(
        &p,
        &spec,
        &Progress {
            seed: &|b, k, x| {
                pb.set_message(format!("branch {b} (period {k}) at {x:.6}"));
                pb.tick();
            },
            curve: &|id, kind, k, pt| {
                pb.set_message(format!(
                    "curve {id} ({} P{k}): omega = {:.6}, {name} = {:.6}",
                    kind.label(),
                    pt.x,
                    pt.y
                ));
                pb.tick();
            },
            stop: &STOP,
        },
    )?;
    pb.finish_and_clear();
    job.found(&m);
    record.info.job = Job::Margins(job);
    let csv = margins_files::margins_csv(&p, &plane, &m);
    let tables = curves_files::Tables::of(&p, &plane, &m.curves, None);
    let mut w = Written(margins_files::write_files(&c.out, &p, &plane, (&m, &csv, &tables))?);
    if interrupted() || m.curves.interrupted() || m.along_omega.interrupted() || m.along_parameter.interrupted() {
        write_record(&record, RunStatus::Interrupted)?;
        w.report();
        return Err(CliError::Interrupted {
            dir: c.out.clone(),
            done: format!("{} boundaries, {} curves", m.nearest.len(), m.curves.curves.len()),
        });
    }
    write_record(&record, RunStatus::Complete)?;
    w.0.push(record.path().to_path_buf());
    w.report();
    print!("{}", margins_files::margins_table(&p, &plane, &m));
    Ok(RunEnd::Done)
}
