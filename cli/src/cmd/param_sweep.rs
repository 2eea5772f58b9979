//! `wormgear bifurcation --sweep NAME=MIN:MAX:POINTS`: a parameter swept at a fixed
//! operating point, with the same classification, both directions and the same files as an
//! ω sweep (the parameter is their abscissa).

use crate::args::BifurcationArgs;
use crate::cmd::bifurcation::{branches, dedup};
use crate::common::{Common, MAX_GRID_POINTS, RunEnd, STOP, interrupted, progress, start_record};
use crate::error::{CliError, usage};
use crate::params_cli::parameter_range;
use crate::sweeps::{self, Streamed, SweepFiles, TableOf, along_values, counting};
use rayon::prelude::*;
use std::time::Instant;
use wormgear::params::Params;
use wormgear_study::bifurcation::{self, Branch, Run, SweepPoint};
use wormgear_study::files::resume::SweepResume;
use wormgear_study::files::run_record::{Job, ParameterSweepJob, RunRecord};
use wormgear_study::files::sweep_csv::{self, Abscissa};
use wormgear_study::plot;

/// The fixed operating point of a parameter sweep: one value in its unit, or the
/// parameters' worm_speed.
fn operating_point(a: &BifurcationArgs, p: &Params) -> Result<f64, CliError> {
    Ok(match a.speed.given() {
        Some((unit, v)) => {
            let v: f64 = v
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite() && *v > 0.0)
                .ok_or_else(|| usage(format!("{} `{v}`: with --sweep it is one value > 0", unit.flag())))?;
            unit.to_omega(p, v)
        }
        None => p.groups()?.omega,
    })
}

pub fn run(a: &BifurcationArgs, spec: &str) -> Result<RunEnd, CliError> {
    let c = Common::new(&a.params, Some(&a.run));
    let (name, lo, hi, points) = parameter_range("--sweep", spec)?;
    let name = name.as_str();
    if points > MAX_GRID_POINTS {
        return Err(usage(format!(
            "--sweep: {points} points is beyond {MAX_GRID_POINTS} per sweep"
        )));
    }
    let p = c.load_params_with(a.xi_p)?;
    let omega = operating_point(a, &p)?;
    // Both ends must make a valid model before anything runs.
    for v in [lo, hi] {
        let mut q = p.clone();
        q.set(name, v).map_err(|e| usage(format!("--sweep {name}: {e}")))?;
        q.validate().map_err(|e| usage(format!("--sweep {name} = {v}: {e}")))?;
    }
    let values = bifurcation::linear_grid(lo, hi, points);
    let opts = c.sweep_options(&a.settle, 1)?;
    let (rpm, hz) = p.engineering_units(omega);
    eprintln!("operating point: omega = {omega:.6}, worm speed {rpm:.1} rpm, mesh frequency {hz:.1} Hz");
    let job = Job::ParameterSweep(ParameterSweepJob {
        sweep: spec.to_string(),
        omega,
        both_directions: a.both_directions,
        settings: c.ran_settings(&a.settle, &opts),
        resumed: false,
    });
    let mut record = start_record(&c.out, &p, job)?;
    let branches = branches(a.both_directions);
    let pb = progress((points * branches.len()) as u64, &format!("{name} points"));
    let started = Instant::now();
    let x = Abscissa::Parameter { name, omega };
    let stream = Streamed::open(&c.out, &p, x, false)?;
    let runs: Vec<wormgear::Result<Vec<SweepPoint>>> = branches
        .par_iter()
        .map(|&branch| {
            let mut vals = values.clone();
            if branch == Branch::Down {
                vals.reverse();
            }
            let on_point = stream.along(&vals, counting(&pb));
            let pts = Run::new(&opts.point).progress(&on_point).stop(&STOP).along_parameter(
                &p,
                (name, omega),
                branch,
                &vals,
            )?;
            // The points with the parameter's value as their abscissa (in the place of ω),
            // for the tables, the detection and the plots, which lay points out along it.
            let mut view = along_values(&pts, &vals);
            view.sort_by(|a, b| a.omega().total_cmp(&b.omega()));
            Ok(view)
        })
        .collect();
    drop(stream);
    pb.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let mut view = Vec::new();
    for r in runs {
        view.extend(r?);
    }
    if interrupted() {
        let lanes = branches
            .iter()
            .map(|&b| (b.name().to_string(), sweeps::lane_of(&view, b)));
        sweeps::write_resume(&c.out, &SweepResume(lanes.collect()))?;
    }
    let sweep = ParameterSweep {
        name,
        omega,
        range: (lo, hi),
        total: points * branches.len(),
    };
    finish(&c, &p, &sweep, &view, &mut record, elapsed)
}

/// What a parameter sweep runs along, for its files.
pub struct ParameterSweep<'a> {
    pub name: &'a str,
    pub omega: f64,
    pub range: (f64, f64),
    /// Points of a complete sweep.
    pub total: usize,
}

/// The files of a parameter sweep from its points (with the value as their abscissa).
pub fn finish(
    c: &Common,
    p: &Params,
    sweep: &ParameterSweep,
    view: &[SweepPoint],
    record: &mut RunRecord,
    elapsed: f64,
) -> Result<RunEnd, CliError> {
    let &ParameterSweep {
        name,
        omega,
        range: (lo, hi),
        total,
    } = sweep;
    let spec = Params::spec(name)?;
    let b = p.groups()?.b;
    let title = format!(
        "Bifurcation diagram over {name} [{}], omega = {omega:.4}, {}",
        spec.unit,
        wormgear::params::changed_parameters(p)
    );
    let x_desc = format!("{name} [{}] ({})", spec.unit, spec.symbol);
    // Along a parameter that sets b, there is no one contact line to draw.
    let b_line = if ["backlash", "characteristic_length"].contains(&name) {
        f64::NAN
    } else {
        b
    };
    let table = sweeps::bifurcation_table(
        view,
        &TableOf {
            b,
            range: (lo, hi),
            compare_seed: false,
            xi_p: p.mesh_damping_ratio,
            along: name,
        },
    );
    let x = Abscissa::Parameter { name, omega };
    let failures = [record.info.failed_points.clone(), sweep_csv::failure_lines(view, x)].concat();
    let files = SweepFiles {
        x,
        diagram: plot::Diagram {
            title: &title,
            markers: &[],
            b: b_line,
            x_desc: &x_desc,
        },
        table,
        total,
        failures: dedup(failures),
        done: format!("{} {name} points in {elapsed:.4} s", view.len()),
    };
    sweeps::write_sweep(c, p, view, files, record)
}
