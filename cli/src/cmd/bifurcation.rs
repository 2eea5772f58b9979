//! `wormgear bifurcation --omega MIN:MAX:POINTS` (or `--worm-rpm`, `--mesh-hz`): a sweep over
//! the mesh frequency, one continuation per branch, streamed to its files as points finish.

use crate::args::BifurcationArgs;
use crate::common::{Common, MAX_GRID_POINTS, RunEnd, STOP, SpeedUnit, interrupted, progress, start_record};
use crate::error::{CliError, usage};
use crate::params_cli;
use crate::sweeps::{self, Streamed, SweepFiles, TableOf, counting};
use std::time::Instant;
use wormgear::params::Params;
use wormgear_study::bifurcation::{self, Branch, SEED_BIFURCATIONS, SweepPoint};
use wormgear_study::files::resume::SweepResume;
use wormgear_study::files::run_record::{Job, OmegaSweepJob, RunRecord};
use wormgear_study::files::sweep_csv::{self, Abscissa};
use wormgear_study::plot;

/// The branches of a sweep: up, and down too when asked.
pub fn branches(both: bool) -> &'static [Branch] {
    if both {
        &[Branch::Up, Branch::Down]
    } else {
        &[Branch::Up]
    }
}

pub fn run(a: &BifurcationArgs, unit: SpeedUnit, range: &str) -> Result<RunEnd, CliError> {
    let c = Common::new(&a.params, Some(&a.run));
    let marks = match &a.markers {
        Some(file) => sweeps::read_markers(file)?,
        None => Vec::new(),
    };
    let (lo, hi, points) = params_cli::parse_range(unit.flag(), range, true)?;
    if points > MAX_GRID_POINTS {
        return Err(usage(format!(
            "{} `{range}`: {points} points is beyond {MAX_GRID_POINTS} per sweep (each point runs hundreds of forcing periods); split the range",
            unit.flag()
        )));
    }
    let p = c.load_params_with(a.xi_p)?;
    let (min, max) = (unit.to_omega(&p, lo), unit.to_omega(&p, hi));
    // The sweep in all three units: an omega range is a range of real speeds.
    let (ua, ub) = (p.engineering_units(min), p.engineering_units(max));
    eprintln!(
        "sweep: omega {min:.6}..{max:.6} (worm speed {:.1}..{:.1} rpm, mesh frequency {:.1}..{:.1} Hz)",
        ua.0, ub.0, ua.1, ub.1
    );
    let opts = c.sweep_options(&a.settle, a.chunks)?;
    let seed = a.compare_seed || c.preset.as_deref() == Some("seed");
    let given = |u: SpeedUnit| (u == unit).then(|| range.to_string());
    let job = Job::OmegaSweep(OmegaSweepJob {
        omega: given(SpeedUnit::Omega),
        worm_rpm: given(SpeedUnit::WormRpm),
        mesh_hz: given(SpeedUnit::MeshHz),
        omega_range: format!("{min:?}:{max:?}:{points}"),
        both_directions: a.both_directions,
        chunks: a.chunks,
        compare_seed: seed,
        markers: a.markers.as_ref().map(|m| m.display().to_string()),
        settings: c.ran_settings(&a.settle, &opts),
        resumed: false,
    });
    let mut record = start_record(&c.out, &p, job)?;
    let grid = bifurcation::omega_grid(min, max, points)?;
    let branches = branches(a.both_directions);
    let pb = progress((points * branches.len()) as u64, "omega points");
    let started = Instant::now();
    let stream = Streamed::open(&c.out, &p, Abscissa::Omega, false)?;
    let count = counting(&pb);
    let on_point = |pt: &SweepPoint| {
        count(pt);
        stream.push(pt);
    };
    let pts = bifurcation::sweep(&p, &grid, branches, &opts, &on_point, &STOP)?;
    drop(stream);
    pb.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    if interrupted() && a.chunks == 1 {
        let lanes = branches
            .iter()
            .map(|&b| (b.name().to_string(), sweeps::lane_of(&pts, b)));
        sweeps::write_resume(&c.out, &SweepResume(lanes.collect()))?;
    }
    let sweep = OmegaSweep {
        range: (min, max),
        seed,
        marks,
        total: branches.len() * points,
    };
    finish(&c, &p, &pts, &sweep, &mut record, elapsed)
}

/// What an ω sweep's files need besides its points.
pub struct OmegaSweep {
    pub range: (f64, f64),
    /// The seed's values are compared and marked.
    pub seed: bool,
    pub marks: Vec<(String, f64)>,
    /// Points of a complete sweep.
    pub total: usize,
}

/// The files of an ω sweep from its points (a fresh run's or a resumed one's).
pub fn finish(
    c: &Common,
    p: &Params,
    pts: &[SweepPoint],
    sweep: &OmegaSweep,
    record: &mut RunRecord,
    elapsed: f64,
) -> Result<RunEnd, CliError> {
    crate::common::out_dir(&c.out)?;
    let (min, max) = sweep.range;
    let b = p.groups()?.b;
    let title = format!(
        "Bifurcation diagram, {}, omega in [{min}, {max}]",
        wormgear::params::changed_parameters(p)
    );
    let mut reference = if sweep.seed {
        plot::seed_markers(SEED_BIFURCATIONS)
    } else {
        Vec::new()
    };
    reference.extend(sweep.marks.iter().cloned());
    let table = sweeps::bifurcation_table(
        pts,
        &TableOf {
            b,
            range: (min, max),
            compare_seed: sweep.seed,
            xi_p: p.mesh_damping_ratio,
            along: "omega",
        },
    );
    let failures = [
        record.info.failed_points.clone(),
        sweep_csv::failure_lines(pts, Abscissa::Omega),
    ]
    .concat();
    let files = SweepFiles {
        x: Abscissa::Omega,
        diagram: plot::Diagram {
            title: &title,
            markers: &reference,
            b,
            x_desc: plot::OMEGA_AXIS,
        },
        table,
        total: sweep.total,
        failures: dedup(failures),
        done: format!("{} omega points in {elapsed:.4} s", pts.len()),
    };
    sweeps::write_sweep(c, p, pts, files, record)
}

/// The failure lines once each, in their order.
pub fn dedup(lines: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for l in lines {
        if !out.contains(&l) {
            out.push(l);
        }
    }
    out
}
