//! `wormgear continue --omega MIN:MAX` (or `--param NAME=MIN:MAX --omega W`): periodic
//! orbits followed over an interval by shooting and pseudo-arclength continuation, with
//! their multipliers and special points, drawn over a two-way brute-force sweep.

use crate::args::ContinueArgs;
use crate::common::{Common, RunEnd, STOP, Written, flag_error, interrupted, start_record, write_record};
use crate::error::{CliError, usage};
use indicatif::ProgressBar;
use std::io::IsTerminal;
use std::time::Instant;
use wormgear::params::Params;
use wormgear_study::files::continuation_files;
use wormgear_study::files::run_record::{ContinueJob, Job, RunStatus};
use wormgear_study::orbits::diagram::{Diagram, Spec, run, two_way_sweep};
use wormgear_study::orbits::problem::Parameter;
use wormgear_study::orbits::settings::ContinuationSettings;

/// `MIN:MAX` of `flag`.
pub(crate) fn interval(flag: &str, s: &str) -> Result<(f64, f64), CliError> {
    let bad = |why: &str| {
        usage(format!(
            "{flag} `{s}`: {why}; expected MIN:MAX, e.g. 0.3:1.2, with MIN < MAX"
        ))
    };
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| bad("two numbers separated by `:` are needed"))?;
    let num = |t: &str| t.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let (Some(a), Some(b)) = (num(a), num(b)) else {
        return Err(bad("not two finite numbers"));
    };
    if b <= a {
        return Err(bad("MAX must be larger than MIN"));
    }
    Ok((a, b))
}

/// `--omega` as one value > 0 (`what`: what it is there).
pub(crate) fn fixed_omega(omega: &str, what: &str) -> Result<f64, CliError> {
    omega
        .trim()
        .parse()
        .ok()
        .filter(|w: &f64| w.is_finite() && *w > 0.0)
        .ok_or_else(|| usage(format!("--omega `{omega}`: {what}, one value > 0")))
}

/// The parameter and its interval from `--omega` and `--param`.
fn parameter(a: &ContinueArgs, p: &Params) -> Result<(Parameter, (f64, f64)), CliError> {
    let Some(spec) = &a.param else {
        let (lo, hi) = interval("--omega", &a.omega)?;
        if lo <= 0.0 {
            return Err(usage(format!("--omega `{}`: MIN must be > 0", a.omega)));
        }
        return Ok((Parameter::Omega, (lo, hi)));
    };
    let omega = fixed_omega(&a.omega, "with --param it is the fixed omega")?;
    let (name, range) = spec
        .split_once('=')
        .ok_or_else(|| usage(format!("--param `{spec}`: expected NAME=MIN:MAX")))?;
    let parameter = Parameter::si(name.trim(), omega).map_err(|e| usage(format!("--param: {e}")))?;
    let (lo, hi) = interval("--param", range)?;
    for v in [lo, hi] {
        parameter
            .apply(p, v)
            .map_err(|e| usage(format!("--param {} = {v}: {e}", parameter.name())))?;
    }
    Ok((parameter, (lo, hi)))
}

pub(crate) fn settings(a: &ContinueArgs) -> ContinuationSettings {
    ContinuationSettings {
        max_period: a.max_period,
        orbit_rtol: a.orbit_rtol,
        orbit_atol: a.orbit_atol,
        newton_tolerance: a.newton_tolerance,
        step: a.step,
        min_step: a.min_step,
        max_step: a.max_step,
        max_points: a.max_points,
        refine_tolerance: a.refine_tolerance,
    }
}

/// A spinner with the branch and parameter being computed, on a terminal only.
pub(crate) fn spinner() -> ProgressBar {
    if std::io::stderr().is_terminal() {
        ProgressBar::new_spinner()
    } else {
        ProgressBar::hidden()
    }
}

/// One line per branch: its period, extent, ending and special points.
fn report_branches(d: &Diagram, name: &str) {
    for b in &d.branches {
        let (first, last) = (b.points.first(), b.points.last());
        let span = match (first, last) {
            (Some(f), Some(l)) => format!("{name} {:.6} to {:.6}", f.lambda, l.lambda),
            _ => String::new(),
        };
        let origin = b.parent.map_or(String::new(), |p| format!(", born on branch {p}"));
        eprintln!(
            "branch {} (period {}{origin}): {} orbits, {span}, {}",
            b.id,
            b.period,
            b.points.len(),
            b.ending.describe()
        );
    }
    for note in &d.notes {
        eprintln!("note: {note}");
    }
}

pub fn run_cmd(a: &ContinueArgs) -> Result<RunEnd, CliError> {
    let c = Common::new(&a.params, Some(&a.run));
    let p = c.load_params()?;
    let (parameter, range) = parameter(a, &p)?;
    let cs = settings(a);
    let (flow, options) = cs.options().map_err(flag_error)?;
    let sweep_opts = c.sweep_options(&a.settle, 1)?;
    let spec = Spec {
        parameter: parameter.clone(),
        range,
        start: a.start,
        flow,
        options,
        settle: sweep_opts.point.clone(),
    };
    spec.validate().map_err(flag_error)?;
    let mut job = ContinueJob::new(&spec, cs, a.sweep_points, c.ran_settings(&a.settle, &sweep_opts));
    let mut record = start_record(&c.out, &p, Job::Continue(job.clone()))?;
    let name = parameter.name();
    eprintln!(
        "continuation: {name} over [{}, {}], period doublings followed up to period {}",
        range.0, range.1, a.max_period
    );
    let started = Instant::now();
    let pb = spinner();
    let diagram = run(&p, &spec, &mut |b, k, pt| {
        pb.set_message(format!("branch {b} (period {k}): {name} = {:.6}", pt.lambda));
        pb.tick();
        !interrupted()
    })?;
    pb.finish_and_clear();
    report_branches(&diagram, name);
    let sweep = if a.sweep_points > 0 && !interrupted() {
        eprintln!("the two-way brute-force sweep: {} points each way", a.sweep_points);
        two_way_sweep(&p, &spec, a.sweep_points, &sweep_opts.point, &|_| {}, &STOP)?
    } else {
        Vec::new()
    };
    let seconds = started.elapsed().as_secs_f64();
    job.found(&diagram);
    record.info.job = Job::Continue(job);
    let tables = continuation_files::Tables::of(&p, &spec.parameter, &diagram, &sweep);
    let mut w = Written(continuation_files::write_files(
        &c.out,
        &p,
        &spec,
        (&diagram, &sweep, &tables),
    )?);
    if interrupted() || diagram.interrupted() {
        write_record(&record, RunStatus::Interrupted)?;
        w.report();
        return Err(CliError::Interrupted {
            dir: c.out.clone(),
            done: format!(
                "{} orbits on {} branches",
                diagram.orbit_count(),
                diagram.branches.len()
            ),
        });
    }
    write_record(&record, RunStatus::Complete)?;
    w.0.push(record.path().to_path_buf());
    w.report();
    print!("{}", continuation_files::special_table(&diagram, name));
    println!(
        "{} orbits on {} branches, {} special points, in {seconds:.2} s",
        diagram.orbit_count(),
        diagram.branches.len(),
        continuation_files::special_count(&diagram)
    );
    Ok(RunEnd::Done)
}
