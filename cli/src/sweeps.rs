//! What the sweep commands (an ω sweep, a parameter sweep, a damping study, and resuming
//! any of them) share: streaming finished points to their files, the table of detected
//! bifurcations, the files of a finished sweep, and the end of the run.

use crate::common::{Common, RunEnd, Written, interrupted, write_record};
use crate::error::{CliError, io, usage};
use indicatif::ProgressBar;
use std::fmt::Write as _;
use std::path::Path;
use wormgear::params::Params;
use wormgear::settle::Status;
use wormgear_study::bifurcation::{self, Branch, Kind, SweepPoint};
use wormgear_study::files::resume::{Lane, SweepResume};
use wormgear_study::files::run_record::{RunRecord, RunStatus};
use wormgear_study::files::sweep_csv::{self, Abscissa};
use wormgear_study::plot;

/// Appends each finished point's rows to points.csv and summary.csv while a sweep runs, in
/// the order points finish, so that a crash loses nothing finished (run.toml's `status`
/// says the files are partial); the complete files are rewritten sorted at the end.
pub struct Streamed {
    params: Params,
    /// A parameter sweep's parameter and fixed ω (None: an ω sweep).
    along: Option<(String, f64)>,
    files: std::sync::Mutex<Option<(std::fs::File, std::fs::File)>>,
}

impl Streamed {
    /// Starts both files with their headers, or (`append`) continues existing ones.
    pub fn open(out: &Path, params: &Params, x: Abscissa, append: bool) -> Result<Streamed, CliError> {
        crate::common::out_dir(out)?;
        let open = |name: &str| -> Result<std::fs::File, CliError> {
            let path = out.join(name);
            std::fs::OpenOptions::new()
                .create(true)
                .append(append)
                .write(true)
                .truncate(!append)
                .open(&path)
                .map_err(io("open", &path))
        };
        let (mut pts, mut sum) = (open("points.csv")?, open("summary.csv")?);
        if !append {
            use std::io::Write;
            let (ph, sh) = sweep_csv::write(params, &[], x);
            pts.write_all(ph.as_bytes())
                .map_err(io("write", &out.join("points.csv")))?;
            sum.write_all(sh.as_bytes())
                .map_err(io("write", &out.join("summary.csv")))?;
        }
        let along = match x {
            Abscissa::Omega => None,
            Abscissa::Parameter { name, omega } => Some((name.to_string(), omega)),
        };
        Ok(Streamed {
            params: params.clone(),
            along,
            files: std::sync::Mutex::new(Some((pts, sum))),
        })
    }

    /// Appends a point: an ω sweep's as it is, a parameter sweep's with the parameter's
    /// value in the place of ω (as [`along_values`] lays it out).
    pub fn push(&self, pt: &SweepPoint) {
        use std::io::Write;
        let x = match &self.along {
            None => Abscissa::Omega,
            Some((name, omega)) => Abscissa::Parameter { name, omega: *omega },
        };
        let (p, s) = sweep_csv::write(&self.params, std::slice::from_ref(pt), x);
        let body = |t: &str| t.split_once('\n').map(|(_, rest)| rest.to_string()).unwrap_or_default();
        let mut guard = self.files.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some((pf, sf)) = guard.as_mut()
            && (pf.write_all(body(&p).as_bytes()).is_err() || sf.write_all(body(&s).as_bytes()).is_err())
        {
            eprintln!("warning: cannot stream the finished points (the files are written at the end)");
            *guard = None;
        }
    }

    /// A parameter sweep's callback for one continuation along `values` (in its order):
    /// streams each finished point with its value as the abscissa.
    pub fn along<'a>(
        &'a self,
        values: &'a [f64],
        then: impl Fn(&SweepPoint) + Sync + 'a,
    ) -> impl Fn(&SweepPoint) + Sync + 'a {
        let next = std::sync::atomic::AtomicUsize::new(0);
        move |pt: &SweepPoint| {
            then(pt);
            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if let Some(v) = values.get(i) {
                self.push(&along_values(std::slice::from_ref(pt), &[*v])[0]);
            }
        }
    }
}

/// The points with the swept parameter's values as their abscissa (in the place of ω): the
/// form the tables, the detection and the plots lay points out along.
pub fn along_values(points: &[SweepPoint], values: &[f64]) -> Vec<SweepPoint> {
    points
        .iter()
        .zip(values)
        .map(|(q, v)| {
            let mut q = q.clone();
            q.result.omega = *v;
            q
        })
        .collect()
}

/// The callback of a sweep: reports a failed point and advances the progress bar.
pub fn counting(pb: &ProgressBar) -> impl Fn(&SweepPoint) + Sync + '_ {
    move |pt| {
        report_failure(pt, pb);
        pb.inc(1);
    }
}

/// Every failed point, with where its branch continues (printed to stderr as they happen).
fn report_failure(p: &SweepPoint, pb: &ProgressBar) {
    if p.result.status.failed() {
        pb.suspend(|| {
            eprintln!(
                "warning: omega = {} ({} branch) {}: {}; the branch continues from the static equilibrium",
                p.omega(),
                p.branch.name(),
                p.result.status.label(),
                p.result.status.detail()
            );
        });
    }
}

/// Reference markers from a CSV file of `label,omega` lines.
pub fn read_markers(path: &Path) -> Result<Vec<(String, f64)>, CliError> {
    let text = std::fs::read_to_string(path).map_err(io("read", path))?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some((label, value)) = line.rsplit_once(',') else {
            return Err(usage(format!("{}:{}: expected `label,omega`", path.display(), k + 1)));
        };
        match value.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => out.push((label.trim().to_string(), v)),
            _ if k == 0 => {} // a header line
            _ => {
                return Err(usage(format!(
                    "{}:{}: `{}` is not a number",
                    path.display(),
                    k + 1,
                    value.trim()
                )));
            }
        }
    }
    Ok(out)
}

/// Counts of ok / unsettled / failed points, as the final message gives them.
pub fn tally(points: &[SweepPoint]) -> (usize, usize, usize) {
    let failed = points.iter().filter(|p| p.result.status.failed()).count();
    let unsettled = points.iter().filter(|p| p.result.status == Status::Unsettled).count();
    (points.len() - failed - unsettled, unsettled, failed)
}

/// The exit status of a sweep: 0, or 3 when some points failed (their results are written).
pub fn sweep_exit(points: &[SweepPoint]) -> RunEnd {
    let (_, _, failed) = tally(points);
    if failed > 0 {
        RunEnd::PointsFailed(failed)
    } else {
        RunEnd::Done
    }
}

/// What the table of a sweep is about.
pub struct TableOf<'a> {
    pub b: f64,
    pub range: (f64, f64),
    pub compare_seed: bool,
    pub xi_p: f64,
    /// The abscissa's name ("omega", or the swept parameter's).
    pub along: &'a str,
}

/// bifurcations.txt: the detected bifurcations with their uncertainties, the seed's values
/// where asked, the chaotic intervals and the count of points.
pub fn bifurcation_table(points: &[SweepPoint], t: &TableOf) -> String {
    let mut found = bifurcation::detect(points, t.b, 0.05 * t.b.max(1e-3));
    // Along a parameter that sets the backlash b itself, grazing (xn_min reaching b) would
    // be judged against one b: it is left out, and said so.
    let b_swept = ["backlash", "characteristic_length"].contains(&t.along);
    if b_swept {
        found.retain(|f| f.kind != Kind::Grazing);
    }
    let mut text = detections(&found, t.along);
    if b_swept {
        text.push_str("  (grazing is not detected along a parameter that changes the backlash b)\n");
    }
    if found.is_empty() {
        text.push_str("  (none)\n");
    }
    if t.compare_seed {
        text.push_str(&seed_comparison(&found, t));
    }
    for branch in [Branch::Up, Branch::Down] {
        if points.iter().any(|p| p.branch == branch) {
            let list: Vec<String> = bifurcation::chaotic_intervals(points, branch)
                .iter()
                .map(|(a, b)| format!("[{a:.4}, {b:.4}]"))
                .collect();
            let list = if list.is_empty() {
                "none".into()
            } else {
                list.join(", ")
            };
            let _ = writeln!(text, "Chaos on the {} branch: {list}", branch.name());
        }
    }
    let (ok, unsettled, failed) = tally(points);
    let _ = writeln!(text, "Points: {ok} ok, {unsettled} unsettled, {failed} failed");
    text
}

/// ω reads well to 4 decimals; a parameter in SI units may be 1e-4 or 1e9.
fn value_text(along: &str, v: f64) -> String {
    if along == "omega" {
        format!("{v:.4}")
    } else {
        format!("{v:.4e}")
    }
}

fn coarse_mark(f: &bifurcation::Bifurcation) -> &'static str {
    if f.coarse { " (coarse)" } else { "" }
}

fn detections(found: &[bifurcation::Bifurcation], along: &str) -> String {
    let mut t = String::from("Detected bifurcations (location ± the spacing of the classified points around it):\n");
    let (wx, wr) = if along == "omega" { (9, 8) } else { (10, 10) };
    let _ = writeln!(
        t,
        "  {:<24} {:>wx$} {:>wr$} {:>6}  detail",
        "kind", along, "±", "branch"
    );
    for f in found {
        let _ = writeln!(
            t,
            "  {:<24} {:>wx$} {:>wr$} {:>6}  {}{}",
            f.kind.name(),
            value_text(along, f.omega),
            value_text(along, f.resolution),
            f.branch.name(),
            f.detail,
            coarse_mark(f)
        );
    }
    t
}

fn seed_comparison(found: &[bifurcation::Bifurcation], t: &TableOf) -> String {
    let mut text = String::new();
    let _ = writeln!(
        text,
        "The seed's values (xi_p = 0.08; this run: xi_p = {}), matched within this sweep's range [{}, {}]:",
        t.xi_p, t.range.0, t.range.1
    );
    for m in bifurcation::compare_with_seed(found, t.range.0, t.range.1) {
        let here = match (&m.found, m.in_range) {
            (_, false) => "outside the sweep's range".to_string(),
            (None, true) => "not found".to_string(),
            (Some(f), true) => format!(
                "{:.4} ± {:.4} ({}, {:+.4} from the seed){}",
                f.omega,
                f.resolution,
                f.branch.name(),
                f.omega - m.seed,
                coarse_mark(f)
            ),
        };
        let _ = writeln!(text, "  {:<24} seed {:>7.4}   here {here}", m.kind.name(), m.seed);
    }
    text
}

/// The state the next point of a branch starts from: the end state of the point that ran
/// last (each branch is a prefix of its sweep order), none after a failed point or none.
pub fn next_state(mine: &[&SweepPoint], b: Branch) -> Option<wormgear::State> {
    let last = match b {
        Branch::Up => mine.iter().max_by(|x, y| x.omega().total_cmp(&y.omega())),
        Branch::Down => mine.iter().min_by(|x, y| x.omega().total_cmp(&y.omega())),
    };
    last.filter(|p| !p.result.status.failed()).map(|p| p.result.end_state)
}

/// The lane of a continuation that ran `points` (of `branch`): what resume.toml keeps.
pub fn lane_of(points: &[SweepPoint], branch: Branch) -> Lane {
    let mine: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == branch).collect();
    Lane {
        done: mine.len(),
        next_state: next_state(&mine, branch),
    }
}

/// Writes resume.toml into `out`.
pub fn write_resume(out: &Path, resume: &SweepResume) -> Result<(), CliError> {
    resume.write(out).map_err(io("write", &out.join("resume.toml")))
}

/// Ends a sweep's run once its files are written: marks run.toml complete (dropping the
/// resume state) and lists the files; after SIGINT, marks it interrupted instead and says
/// how to continue (`command --resume`, where resume.toml was written).
pub fn end_sweep(
    c: &Common,
    w: &mut Written,
    record: &mut RunRecord,
    failures: Vec<String>,
    (done, total): (usize, usize),
    command: &str,
) -> Result<(), CliError> {
    record.info.failed_points = failures;
    let resume_state = c.out.join("resume.toml");
    if interrupted() {
        write_record(record, RunStatus::Interrupted)?;
        w.report();
        let resume = if resume_state.exists() {
            format!("; continue it with `wormgear {command} --resume {}`", c.out.display())
        } else {
            String::new()
        };
        return Err(CliError::Interrupted {
            dir: c.out.clone(),
            done: format!("{done} of {total} points{resume}"),
        });
    }
    let _ = std::fs::remove_file(&resume_state);
    write_record(record, RunStatus::Complete)?;
    w.0.push(record.path().to_path_buf());
    w.report();
    Ok(())
}

/// What a finished one-dimensional sweep writes.
pub struct SweepFiles<'a> {
    pub x: Abscissa<'a>,
    pub diagram: plot::Diagram<'a>,
    pub table: String,
    pub total: usize,
    pub failures: Vec<String>,
    /// The last line printed ("N omega points in S s").
    pub done: String,
}

/// The files of a one-dimensional sweep from its points: points.csv, summary.csv, the
/// diagram and bifurcations.txt, then the end of its run.toml; prints the table and `done`.
pub fn write_sweep(
    c: &Common,
    p: &Params,
    pts: &[SweepPoint],
    files: SweepFiles,
    record: &mut RunRecord,
) -> Result<RunEnd, CliError> {
    let mut w = Written::default();
    let (points_csv, summary_csv) = sweep_csv::write(p, pts, files.x);
    w.file(c.out.join("points.csv"), &points_csv)?;
    w.file(c.out.join("summary.csv"), &summary_csv)?;
    w.plot(c.out.join("bifurcation.png"), |path| {
        plot::bifurcation(path, pts, &files.diagram)
    })?;
    w.file(c.out.join("bifurcations.txt"), &files.table)?;
    end_sweep(
        c,
        &mut w,
        record,
        files.failures,
        (pts.len(), files.total),
        "bifurcation",
    )?;
    print!("{}", files.table);
    println!("{}", files.done);
    Ok(sweep_exit(pts))
}
