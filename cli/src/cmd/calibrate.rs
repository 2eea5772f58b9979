//! `wormgear calibrate --target KIND[#N]=OMEGA ... --free NAME[:MIN:MAX] ... [--hold
//! NAME=VALUE ...]`: free parameters fitted so that refined special points land on targets.

use super::continuation::interval;
use crate::args::CalibrateArgs;
use crate::common::{Common, RunEnd, STOP, Written, flag_error, interrupted, start_record, write_record};
use crate::error::{CliError, usage};
use wormgear::params::Params;
use wormgear_study::calibrate::{CalibrationSpec, FreeParameter, Target, TargetKind, calibrate, start_params};
use wormgear_study::curves::margins::default_range;
use wormgear_study::files::calibration_files;
use wormgear_study::files::run_record::{CalibrateJob, Job, RunStatus};
use wormgear_study::orbits::settings::ContinuationSettings;

/// `KIND[#N]=OMEGA`s: an order not given is the next of that kind.
fn targets(list: &[String]) -> Result<Vec<Target>, CliError> {
    let mut out: Vec<Target> = Vec::new();
    for t in list {
        let bad = |why: String| {
            usage(format!(
                "--target `{t}`: {why}; expected KIND[#N]=OMEGA, e.g. pd=0.8736 or fold#2=0.62"
            ))
        };
        let (head, value) = t.split_once('=').ok_or_else(|| bad("no `=`".into()))?;
        let value: f64 = value.trim().parse().map_err(|_| bad("not a number".into()))?;
        let (kind, order) = match head.split_once('#') {
            Some((k, n)) => (
                k,
                Some(n.trim().parse::<usize>().map_err(|_| bad("N is not a count".into()))?),
            ),
            None => (head, None),
        };
        let kind = TargetKind::parse(kind).map_err(|e| bad(e.to_string()))?;
        let order = order.unwrap_or_else(|| out.iter().filter(|o| o.kind == kind).count() + 1);
        if out.iter().any(|o| o.kind == kind && o.order == order) {
            return Err(bad(format!("{}#{order} is targeted twice", kind.label())));
        }
        out.push(Target { kind, order, value });
    }
    Ok(out)
}

/// `NAME[:MIN:MAX]`s.
fn free(list: &[String], p: &Params) -> Result<Vec<FreeParameter>, CliError> {
    list.iter()
        .map(|f| {
            let (name, range) = match f.split_once(':') {
                Some((n, r)) => (n.trim(), Some(r)),
                None => (f.trim(), None),
            };
            let spec = Params::spec(name).map_err(|e| usage(format!("--free `{f}`: {e}")))?;
            let (lo, hi) = match range {
                Some(r) => interval("--free", r)?,
                None => default_range(p, name).map_err(|e| usage(format!("--free: {e}")))?,
            };
            Ok(FreeParameter {
                name: spec.name,
                lo,
                hi,
            })
        })
        .collect()
}

/// `NAME=VALUE`s.
fn hold(list: &[String]) -> Result<Vec<(String, f64)>, CliError> {
    list.iter()
        .map(|h| {
            let (n, v) = h
                .split_once('=')
                .ok_or_else(|| usage(format!("--hold `{h}`: expected NAME=VALUE")))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| usage(format!("--hold `{h}`: not a number")))?;
            Ok((n.trim().to_string(), v))
        })
        .collect()
}

pub fn run_cmd(a: &CalibrateArgs) -> Result<RunEnd, CliError> {
    let c = Common::new(&a.params, Some(&a.run));
    let p = c.load_params()?;
    let cs = ContinuationSettings {
        max_period: 1,
        refine_tolerance: 1e-11,
        ..ContinuationSettings::default()
    };
    let (flow, options) = cs.options().map_err(flag_error)?;
    let sweep_opts = c.sweep_options(&a.settle, 1)?;
    let spec = CalibrationSpec {
        targets: targets(&a.targets)?,
        free: free(&a.free, &p)?,
        hold: hold(&a.hold)?,
        omega: interval("--omega", &a.omega)?,
        flow,
        options,
        settle: sweep_opts.point.clone(),
        max_iterations: a.max_iterations,
        tolerance: a.tolerance,
    };
    start_params(&p, &spec).map_err(flag_error)?;
    let mut job = CalibrateJob::new(&spec, cs, c.ran_settings(&a.settle, &sweep_opts));
    let mut record = start_record(&c.out, &p, Job::Calibrate(job.clone()))?;
    eprintln!(
        "calibrating {} to {} targets on omega {}:{}",
        spec.free.iter().map(|f| f.name).collect::<Vec<_>>().join(", "),
        spec.targets.len(),
        spec.omega.0,
        spec.omega.1
    );
    let fit = calibrate(
        &p,
        &spec,
        &mut |it| {
            let v: Vec<String> = it.values.iter().map(|v| format!("{v:.9}")).collect();
            eprintln!("  [{}] largest residual {:.3e}", v.join(", "), it.max_residual);
        },
        &STOP,
    )?;
    job.found(&fit);
    record.info.job = Job::Calibrate(job);
    let mut w = Written(calibration_files::write_files(&c.out, &spec, &fit)?);
    if interrupted() {
        write_record(&record, RunStatus::Interrupted)?;
        w.report();
        return Err(CliError::Interrupted {
            dir: c.out.clone(),
            done: format!("{} iterations", fit.iterations.len()),
        });
    }
    write_record(&record, RunStatus::Complete)?;
    w.0.push(record.path().to_path_buf());
    w.report();
    println!(
        "{} ({})",
        if fit.converged { "converged" } else { "not converged" },
        fit.reason
    );
    for (f, (v, act)) in spec.free.iter().zip(fit.values.iter().zip(&fit.active)) {
        let bound = match act {
            (true, _) => " (at its lower bound)",
            (_, true) => " (at its upper bound)",
            _ => "",
        };
        println!("  {} = {v}{bound}", f.name);
    }
    for ((t, got), r) in spec.targets.iter().zip(&fit.achieved).zip(&fit.residuals) {
        println!(
            "  {}#{}: target {}, achieved {got:.8} ({:+.3e})",
            t.kind.label(),
            t.order,
            t.value,
            r
        );
    }
    println!("  condition of the sensitivities: {:.3e}", fit.condition);
    Ok(RunEnd::Done)
}
