//! `wormgear damping-study`: one two-way diagram per mesh damping ratio over one ω range,
//! every continuation in parallel; each value's files stream their finished points.

use crate::args::DampingArgs;
use crate::cmd::bifurcation::dedup;
use crate::common::{Common, MAX_GRID_POINTS, RunEnd, STOP, Written, interrupted, out_dir, progress, start_record};
use crate::error::{CliError, usage};
use crate::sweeps::{self, Streamed, TableOf, counting, tally};
use rayon::prelude::*;
use std::fmt::Write as _;
use wormgear::analysis::Motion;
use wormgear::params::Params;
use wormgear::settle::PointOptions;
use wormgear_study::bifurcation::{self, Branch, Run, SweepPoint};
use wormgear_study::files::resume::SweepResume;
use wormgear_study::files::run_record::{DampingJob, Job, RunRecord};
use wormgear_study::files::sweep_csv::{self, Abscissa};
use wormgear_study::plot;

/// `MIN:MAX` of the ω range, both finite and 0 < MIN < MAX.
pub fn omega_range(omega: &str) -> Result<(f64, f64), CliError> {
    omega
        .split_once(':')
        .and_then(|(a, b)| Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?)))
        .filter(|(a, b)| a.is_finite() && b.is_finite() && *a > 0.0 && b > a)
        .ok_or_else(|| usage(format!("--omega `{omega}`: expected MIN:MAX with 0 < MIN < MAX")))
}

/// The directory of one damping value's files.
pub fn value_dir(xi: f64) -> String {
    format!("xi_{xi}")
}

pub fn run(a: &DampingArgs) -> Result<RunEnd, CliError> {
    let c = Common::new(&a.params, Some(&a.run));
    let base = c.load_params()?;
    let opts = c.sweep_options(&a.settle, 1)?;
    if !(2..=MAX_GRID_POINTS).contains(&a.points) {
        return Err(usage(format!(
            "--points {} must be in [2, {MAX_GRID_POINTS}]",
            a.points
        )));
    }
    if a.values.is_empty() || a.values.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
        return Err(usage("--values must be finite damping ratios >= 0, comma-separated"));
    }
    let range = omega_range(&a.omega)?;
    let seed = c.preset.as_deref() == Some("seed");
    let job = Job::DampingStudy(DampingJob {
        points: a.points,
        xi_p_values: a.values.clone(),
        omega: a.omega.clone(),
        compare_seed: seed,
        settings: c.ran_settings(&a.settle, &opts),
        resumed: false,
    });
    let mut record = start_record(&c.out, &base, job)?;
    let grid = bifurcation::omega_grid(range.0, range.1, a.points)?;
    // Each damping value's two continuations, all of them in parallel.
    let mut groups = Vec::new();
    for &xi in &a.values {
        let mut p = base.clone();
        p.set("mesh_damping_ratio", xi)?;
        groups.push((xi, p));
    }
    opts.point.validate()?;
    let lanes: Vec<(usize, Branch)> = (0..groups.len())
        .flat_map(|g| [(g, Branch::Up), (g, Branch::Down)])
        .collect();
    let runs = run_lanes(&c, &groups, &lanes, &grid, &opts.point)?;
    if interrupted() {
        let state = lanes.iter().zip(&runs).map(|(&(g, b), pts)| {
            (
                format!("{}/{}", value_dir(groups[g].0), b.name()),
                sweeps::lane_of(pts, b),
            )
        });
        sweeps::write_resume(&c.out, &SweepResume(state.collect()))?;
    }
    let per_xi: Vec<Vec<SweepPoint>> = (0..groups.len())
        .map(|g| runs[2 * g].iter().chain(&runs[2 * g + 1]).cloned().collect())
        .collect();
    let study = DampingStudy {
        values: &a.values,
        range,
        seed,
        total: a.points * 2 * a.values.len(),
    };
    finish(&c, &base, &study, &per_xi, &mut record)
}

/// Every lane (a damping value's up or down continuation) in parallel, each point streamed
/// into its value's files as it finishes; each lane's points in ascending ω.
fn run_lanes(
    c: &Common,
    groups: &[(f64, Params)],
    lanes: &[(usize, Branch)],
    grid: &[f64],
    point: &PointOptions,
) -> Result<Vec<Vec<SweepPoint>>, CliError> {
    let pb = progress((grid.len() * lanes.len()) as u64, "omega points");
    let streams = groups
        .iter()
        .map(|(xi, p)| Streamed::open(&c.out.join(value_dir(*xi)), p, Abscissa::Omega, false))
        .collect::<Result<Vec<_>, _>>()?;
    let count = counting(&pb);
    let runs: Vec<Vec<SweepPoint>> = lanes
        .par_iter()
        .map(|&(g, branch)| {
            let mut omegas = grid.to_vec();
            if branch == Branch::Down {
                omegas.reverse();
            }
            let on_point = |pt: &SweepPoint| {
                count(pt);
                streams[g].push(pt);
            };
            let mut pts = Run::new(point)
                .progress(&on_point)
                .stop(&STOP)
                .along_omega(&groups[g].1, branch, &omegas);
            pts.sort_by(|a, b| a.omega().total_cmp(&b.omega()));
            pts
        })
        .collect();
    drop(streams);
    pb.finish_and_clear();
    Ok(runs)
}

/// What a damping study's files need besides its points.
pub struct DampingStudy<'a> {
    pub values: &'a [f64],
    pub range: (f64, f64),
    pub seed: bool,
    pub total: usize,
}

/// One damping value's files, and its line of the summary.
fn value_files(
    dir: &std::path::Path,
    p: &Params,
    pts: &[SweepPoint],
    study: &DampingStudy,
    w: &mut Written,
) -> Result<(Vec<String>, String), CliError> {
    let xi = p.mesh_damping_ratio;
    out_dir(dir)?;
    let (points_csv, summary_csv) = sweep_csv::write(p, pts, Abscissa::Omega);
    w.file(dir.join("points.csv"), &points_csv)?;
    w.file(dir.join("summary.csv"), &summary_csv)?;
    let b = p.groups()?.b;
    let table = TableOf {
        b,
        range: study.range,
        compare_seed: study.seed,
        xi_p: xi,
        along: "omega",
    };
    w.file(dir.join("bifurcations.txt"), &sweeps::bifurcation_table(pts, &table))?;
    let mut intervals = bifurcation::chaotic_intervals(pts, Branch::Up);
    intervals.extend(bifurcation::chaotic_intervals(pts, Branch::Down));
    let n_chaotic = pts.iter().filter(|q| q.motion() == Motion::Chaotic).count();
    let grazing = bifurcation::detect(pts, b, 0.05 * b)
        .into_iter()
        .find(|f| f.kind == bifurcation::Kind::Grazing)
        .map(|f| format!("{:.4}", f.omega))
        .unwrap_or_default();
    let (_, unsettled, failed) = tally(pts);
    let list: Vec<String> = intervals.iter().map(|(a, b)| format!("[{a:.4} {b:.4}]")).collect();
    let line = format!(
        "xi_p = {xi}: {}; first grazing at omega = {}; {unsettled} unsettled and {failed} failed points\n",
        if list.is_empty() {
            "no chaos found".to_string()
        } else {
            format!("chaos on {}", list.join(", "))
        },
        if grazing.is_empty() { "none" } else { grazing.as_str() }
    );
    let row = vec![
        xi.to_string(),
        n_chaotic.to_string(),
        list.join(" "),
        grazing,
        unsettled.to_string(),
        failed.to_string(),
    ];
    Ok((row, line))
}

/// The files of a damping study from each damping value's points (up and down).
pub fn finish(
    c: &Common,
    base: &Params,
    study: &DampingStudy,
    per_xi: &[Vec<SweepPoint>],
    record: &mut RunRecord,
) -> Result<RunEnd, CliError> {
    let mut w = Written::default();
    let mut summary = csv::Writer::from_writer(Vec::new());
    let _ = summary.write_record([
        "xi_p",
        "chaotic_points",
        "chaotic_intervals",
        "grazing_omega",
        "unsettled",
        "failed",
    ]);
    let mut text = String::new();
    out_dir(&c.out)?;
    let mut panels = Vec::new();
    let mut all = Vec::new();
    for (xi, pts) in study.values.iter().zip(per_xi) {
        let mut p = base.clone();
        p.set("mesh_damping_ratio", *xi)?;
        let (row, line) = value_files(&c.out.join(value_dir(*xi)), &p, pts, study, &mut w)?;
        let _ = summary.write_record(row);
        let _ = write!(text, "{line}");
        panels.push((
            format!("xi_p = {xi}; {}", wormgear::params::changed_parameters(base)),
            pts.clone(),
        ));
        all.extend(pts.iter().cloned());
    }
    let summary = String::from_utf8(summary.into_inner().expect("writing to memory")).expect("fields are UTF-8");
    w.file(c.out.join("damping_summary.csv"), &summary)?;
    w.file(c.out.join("damping_summary.txt"), &text)?;
    let b = base.groups()?.b;
    w.plot(c.out.join("damping_study.png"), |path| plot::stacked(path, &panels, b))?;
    let failures = [
        record.info.failed_points.clone(),
        sweep_csv::failure_lines(&all, Abscissa::Omega),
    ]
    .concat();
    sweeps::end_sweep(
        c,
        &mut w,
        record,
        dedup(failures),
        (all.len(), study.total),
        "damping-study",
    )?;
    print!("{text}");
    Ok(sweeps::sweep_exit(&all))
}
