//! A sweep's points.csv (one row per recorded section point) and summary.csv (one row per
//! point), written from the points and read back by column name.
//!
//! Columns without a unit suffix are dimensionless (ω, and xn in units of b_c); `worm_rpm`
//! and `mesh_hz` give ω in engineers' units. A parameter sweep has the parameter (SI, by
//! name) first and the fixed ω as an `omega` column before the engineers' units.

use super::{CsvTable, num};
use crate::bifurcation::{Branch, Start, SweepPoint};
use std::collections::HashMap;
use std::path::Path;
use wormgear::analysis::Motion;
use wormgear::dof::State;
use wormgear::error::{Error, Result};
use wormgear::params::Params;
use wormgear::settle::{LyapunovEstimate, PointResult, Status};

/// What a sweep's points are laid out along.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Abscissa<'a> {
    Omega,
    /// A parameter at the fixed ω: the points' `omega()` holds the parameter's value (the
    /// projection a parameter sweep makes for the tables, detection and plots).
    Parameter {
        name: &'a str,
        omega: f64,
    },
}

impl Abscissa<'_> {
    pub fn name(&self) -> &str {
        match self {
            Abscissa::Omega => "omega",
            Abscissa::Parameter { name, .. } => name,
        }
    }
}

/// points.csv's columns after the abscissa.
const POINTS: &[&str] = &["branch", "xn", "xn_dot"];
/// summary.csv's columns after the abscissa.
const SUMMARY: &[&str] = &[
    "branch",
    "start",
    "status",
    "motion",
    "period",
    "impacts_per_period",
    "xn_min",
    "xn_max",
    "lyapunov",
    "lyapunov_err",
    "transient_periods",
    "record_periods",
];

/// A table's header: the abscissa, `columns`, the fixed ω of a parameter sweep, the
/// engineers' units.
fn header(x: Abscissa, columns: &[&str]) -> Vec<String> {
    let mut h = vec![x.name().to_string()];
    h.extend(columns.iter().map(ToString::to_string));
    if let Abscissa::Parameter { .. } = x {
        h.push("omega".into());
    }
    h.extend(["worm_rpm".into(), "mesh_hz".into()]);
    h
}

/// points.csv and summary.csv of `points` (in the order given).
pub fn write(p: &Params, points: &[SweepPoint], x: Abscissa) -> (String, String) {
    let mut pts = CsvTable::new(header(x, POINTS));
    let mut sum = CsvTable::new(header(x, SUMMARY));
    for q in points {
        let omega = match x {
            Abscissa::Omega => q.omega(),
            Abscissa::Parameter { omega, .. } => omega,
        };
        let (rpm, hz) = p.engineering_units(omega);
        let units = |mut v: Vec<String>| {
            if let Abscissa::Parameter { .. } = x {
                v.push(omega.to_string());
            }
            v.push(rpm.to_string());
            v.push(hz.to_string());
            v
        };
        for s in &q.result.section {
            pts.row(units(vec![
                q.omega().to_string(),
                q.branch.name().to_string(),
                s[0].to_string(),
                s[1].to_string(),
            ]));
        }
        sum.row(units(summary_fields(q)));
    }
    (pts.text(), sum.text())
}

fn summary_fields(q: &SweepPoint) -> Vec<String> {
    let r = &q.result;
    let (lyap, lyap_err) = r.lyapunov.map(|l| (num(l.mean), num(l.half_width))).unwrap_or_default();
    vec![
        r.omega.to_string(),
        q.branch.name().to_string(),
        q.start.name().to_string(),
        r.status.label(),
        r.motion.label(),
        r.period.to_string(),
        num(r.impacts_per_period),
        num(r.xn_min),
        num(r.xn_max),
        lyap,
        lyap_err,
        r.transient_periods.to_string(),
        r.record_periods.to_string(),
    ]
}

/// run.toml's line for a failed point: "omega W (branch): message", or along a parameter
/// "NAME V (branch): message" (the abscissa's value names the point).
pub fn failure_line(x: Abscissa, value: f64, branch: Branch, message: &str) -> String {
    format!("{} {value} ({}): {message}", x.name(), branch.name())
}

/// run.toml's lines for the failed points of `points` (laid out along `x`).
pub fn failure_lines(points: &[SweepPoint], x: Abscissa) -> Vec<String> {
    points
        .iter()
        .filter(|p| p.result.status.failed())
        .map(|p| failure_line(x, p.omega(), p.branch, &p.result.status.detail()))
        .collect()
}

/// A CSV file's rows with its columns by name.
struct Columns {
    index: HashMap<String, usize>,
    rows: Vec<csv::StringRecord>,
}

impl Columns {
    fn read(path: &Path, needed: &[&str]) -> Result<Self> {
        let bad = |why: String| Error::InvalidArgument(format!("{}: {why}", path.display()));
        let mut rd = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
        let header = rd.headers().map_err(|e| bad(e.to_string()))?.clone();
        let index: HashMap<String, usize> = header.iter().enumerate().map(|(k, h)| (h.to_string(), k)).collect();
        if let Some(missing) = needed.iter().find(|c| !index.contains_key(**c)) {
            return Err(bad(format!("no `{missing}` column")));
        }
        let rows = rd
            .records()
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| bad(e.to_string()))?;
        Ok(Self { index, rows })
    }

    fn get<'r>(&self, row: &'r csv::StringRecord, column: &str) -> &'r str {
        row.get(self.index[column]).unwrap_or("")
    }
}

/// A directory's points.csv and summary.csv read back, by column name, as the points they
/// were written from, in the files' order. Along a parameter (`x`), each point's `omega()`
/// holds the parameter's value, as they were written. `failures` are run.toml's
/// `failed_points` lines, whose messages the failed points get back (summary.csv holds
/// only the kind). What the files do not hold is said so in the type: the impacts are
/// the total without a split by flank (`impacts_by_side` is none), and the end state is
/// unknown (NaN: a resumed continuation starts from resume.toml's state instead).
pub fn read(dir: &Path, x: Abscissa, failures: &[String]) -> Result<Vec<SweepPoint>> {
    let abscissa = x.name();
    let sums = Columns::read(&dir.join("summary.csv"), &[&[abscissa][..], SUMMARY].concat())?;
    let pts = Columns::read(&dir.join("points.csv"), &[&[abscissa][..], POINTS].concat())?;
    let mut sections = pts.rows.iter().peekable();
    let mut out = Vec::with_capacity(sums.rows.len());
    for row in &sums.rows {
        let key = (sums.get(row, abscissa), sums.get(row, "branch"));
        let mut section = Vec::new();
        while let Some(s) = sections.next_if(|s| (pts.get(s, abscissa), pts.get(s, "branch")) == key) {
            let v = |c: &str| pts.get(s, c).parse::<f64>().unwrap_or(f64::NAN);
            section.push([v("xn"), v("xn_dot")]);
        }
        out.push(
            point(&sums, row, x, section, failures)
                .map_err(|why| Error::InvalidArgument(format!("{}: {why}", dir.join("summary.csv").display())))?,
        );
    }
    Ok(out)
}

/// One summary.csv row back as its point.
fn point(
    t: &Columns,
    row: &csv::StringRecord,
    x: Abscissa,
    section: Vec<[f64; 2]>,
    failures: &[String],
) -> std::result::Result<SweepPoint, String> {
    let field = |c: &str| t.get(row, c);
    let num = |c: &str| field(c).parse::<f64>().unwrap_or(f64::NAN);
    let count = |c: &str| {
        field(c)
            .parse::<u32>()
            .map_err(|_| format!("`{}` is not a count ({c})", field(c)))
    };
    let value = field(x.name());
    let omega: f64 = value.parse().map_err(|_| format!("`{value}` is not a number"))?;
    let branch = Branch::from_name(field("branch")).ok_or_else(|| format!("unknown branch `{}`", field("branch")))?;
    let start = Start::from_name(field("start")).ok_or_else(|| format!("unknown start `{}`", field("start")))?;
    let prefix = failure_line(x, omega, branch, "");
    let message = failures.iter().find_map(|f| f.strip_prefix(&prefix)).unwrap_or("");
    let status =
        Status::from_label(field("status"), message).ok_or_else(|| format!("unknown status `{}`", field("status")))?;
    let motion = Motion::from_label(field("motion")).ok_or_else(|| format!("unknown motion `{}`", field("motion")))?;
    let lyapunov = (!field("lyapunov").is_empty()).then(|| LyapunovEstimate {
        mean: num("lyapunov"),
        half_width: if field("lyapunov_err").is_empty() {
            f64::INFINITY
        } else {
            num("lyapunov_err")
        },
    });
    Ok(SweepPoint {
        branch,
        start,
        result: PointResult {
            omega,
            status,
            motion,
            section,
            period: count("period")?,
            lyapunov,
            impacts_per_period: num("impacts_per_period"),
            impacts_by_side: None,
            xn_min: num("xn_min"),
            xn_max: num("xn_max"),
            transient_periods: count("transient_periods")?,
            record_periods: count("record_periods")?,
            end_state: State::from_element(f64::NAN),
            end_tau: f64::NAN,
        },
    })
}
