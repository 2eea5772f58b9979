//! The continuation figure: the continued branches (stable solid, unstable dashed, one
//! colour per period, each section point of a period-k orbit a curve of its own) over the
//! brute-force two-way diagram, the special points marked and labelled; underneath, the
//! largest multiplier's modulus along each branch, with the unit circle's |μ| = 1.

use super::bifurcation::{base_branch, draw_branch, draw_regions};
use super::style::{
    Chart, PanelAxes, PlotError, bounds, draw_contact_line, err, init_font, legend, panel, svg_path, with_legend_band,
};
use crate::bifurcation::SweepPoint;
use crate::orbits::branch::Branch;
use crate::orbits::corrector::BranchPoint;
use crate::orbits::diagram::Diagram;
use crate::orbits::special::Kind;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Options of the continuation figure.
pub struct ContinuationFigure<'a> {
    pub title: &'a str,
    pub x_desc: &'a str,
    /// The dimensionless backlash: the xn = +b contact line.
    pub b: f64,
    /// Reference values drawn as dashed vertical lines.
    /// The continuation interval.
    pub range: (f64, f64),
}

/// The largest |μ| the lower panel shows; larger ones are drawn at its top.
const MU_CLIP: f64 = 3.0;

fn period_color(k: u32) -> RGBColor {
    match k {
        1 => RGBColor(0, 0, 0),
        2 => RGBColor(0, 130, 60),
        4 => RGBColor(150, 0, 160),
        8 => RGBColor(210, 120, 0),
        _ => RGBColor(100, 100, 100),
    }
}

/// A branch's points in order with its refined special points in their place; a special
/// point is a junction (`None`): where stability changes, it is exactly there.
fn drawing_sequence(b: &Branch) -> Vec<(&BranchPoint, Option<bool>)> {
    let mut seq = Vec::new();
    for (i, p) in b.points.iter().enumerate() {
        seq.push((p, Some(p.stable())));
        for sp in b.special_after(i) {
            seq.push((&sp.point, None));
        }
    }
    seq
}

/// Runs of consecutive points with the same stability, each joined to the next at the
/// junction (or the last point) between them.
fn stability_runs(b: &Branch) -> Vec<(bool, Vec<&BranchPoint>)> {
    let mut runs: Vec<(bool, Vec<&BranchPoint>)> = Vec::new();
    let mut open: Vec<&BranchPoint> = Vec::new();
    for (p, stable) in drawing_sequence(b) {
        match (stable, runs.last_mut()) {
            (None, Some((_, run))) => {
                run.push(p);
                open = vec![p];
            }
            (None, None) => open.push(p),
            (Some(s), Some((rs, run))) if *rs == s && open.is_empty() => run.push(p),
            (Some(s), last) => {
                let mut run = std::mem::take(&mut open);
                if run.is_empty()
                    && let Some((_, prev)) = last
                {
                    run.extend(prev.last().copied());
                }
                run.push(p);
                runs.push((s, run));
            }
        }
    }
    runs
}

/// One curve, solid where `stable`, dashed otherwise.
fn draw_curve<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    pts: Vec<(f64, f64)>,
    stable: bool,
    color: RGBColor,
) -> Result<(), String> {
    if stable {
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))
            .map_err(err)?;
    } else {
        chart
            .draw_series(DashedLineSeries::new(pts, 6, 5, color.stroke_width(1)))
            .map_err(err)?;
    }
    Ok(())
}

/// Every branch's section points (k curves for period k) by stability.
fn draw_branches<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, d: &Diagram) -> Result<(), String> {
    for b in &d.branches {
        let color = period_color(b.period);
        for (stable, run) in stability_runs(b) {
            for j in 0..b.period as usize {
                let pts = run
                    .iter()
                    .filter_map(|p| p.profile.section_xn.get(j).map(|x| (p.lambda, *x)))
                    .collect();
                draw_curve(chart, pts, stable, color)?;
            }
        }
    }
    let mut periods: Vec<u32> = d.branches.iter().map(|b| b.period).collect();
    periods.sort_unstable();
    periods.dedup();
    for k in periods {
        let color = period_color(k);
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(err)?
            .label(format!("period-{k} orbits (stable solid, unstable dashed)"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    Ok(())
}

/// The special points with their labels (a collapse is its parent's period doubling,
/// marked there).
/// The label offsets, as fractions of the y range: above, below, then further out.
const LABEL_LEVELS: [f64; 4] = [0.035, -0.05, 0.075, -0.09];

/// A label's level for each point `(x, y)`, with the plot's ranges as units: in x order,
/// the first level whose label keeps clear of every label placed so far (a label is
/// `width` wide and `height` high), so that neighbours in a cascade stay legible.
fn label_levels(points: &[(f64, f64)], width: f64, height: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    let mut level = vec![0; points.len()];
    let mut placed: Vec<(f64, f64)> = Vec::new();
    for (n, &i) in order.iter().enumerate() {
        let (x, y) = points[i];
        let clear = |l: &usize| {
            let ly = y + LABEL_LEVELS[*l];
            placed
                .iter()
                .all(|&(px, py)| x - px >= width || (ly - py).abs() >= height)
        };
        level[i] = (0..LABEL_LEVELS.len()).find(clear).unwrap_or(n % LABEL_LEVELS.len());
        placed.push((x, y + LABEL_LEVELS[level[i]]));
    }
    level
}

/// The special points: a ring each, filled except for folds, and a label with the kind and
/// the parameter.
fn draw_special<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    d: &Diagram,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<(), String> {
    let font = ("sans-serif", 12).into_font();
    let points: Vec<(f64, f64, Kind)> = d
        .special_points()
        .map(|(_, s)| (s.point.lambda, s.point.profile.section_xn[0], s.kind))
        .collect();
    // In units of the ranges; a label is about a twelfth of the plot wide and 3 % high.
    let scaled: Vec<(f64, f64)> = points
        .iter()
        .map(|p| ((p.0 - x0) / (x1 - x0), (p.1 - y0) / (y1 - y0)))
        .collect();
    let levels = label_levels(&scaled, 1.0 / 12.0, 0.03);
    for (&(x, y, kind), level) in points.iter().zip(levels) {
        if kind != Kind::Fold {
            chart
                .draw_series([Circle::new((x, y), 4, ShapeStyle::from(&RED).filled())])
                .map_err(err)?;
        }
        chart
            .draw_series([Circle::new((x, y), 5, RED.stroke_width(1))])
            .map_err(err)?;
        let dy = LABEL_LEVELS[level] * (y1 - y0);
        chart
            .draw_series([Text::new(
                format!("{} {:.4}", kind.label(), x),
                (x, y + dy),
                font.clone(),
            )])
            .map_err(err)?;
    }
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
        .map_err(err)?
        .label("special points: LP fold (ring), PD period doubling, NS torus, GR grazing")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, RED.filled()));
    Ok(())
}

fn branch_values(d: &Diagram) -> impl Iterator<Item = f64> + '_ {
    d.branches
        .iter()
        .flat_map(|b: &Branch| b.points.iter())
        .flat_map(|p| p.profile.section_xn.iter().copied())
}

fn diagram_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &Diagram,
    sweep: &[SweepPoint],
    f: &ContinuationFigure,
) -> Result<(), String> {
    let sweep_values = sweep.iter().flat_map(|p| p.result.section.iter().map(|s| s[0]));
    let (y0, y1) = with_legend_band(bounds(branch_values(d).chain(sweep_values).chain([f.b])), 0.35);
    let (x0, x1) = f.range;
    let axes = PanelAxes {
        caption: Some(f.title),
        x_desc: None,
        y_desc: "xn at the section",
        y_labels: 10,
        font: 14,
    };
    let mut chart = panel(area, &axes, (x0, x1), (y0, y1))?;
    if !sweep.is_empty() {
        let base = base_branch(sweep);
        let bp: Vec<&SweepPoint> = sweep.iter().filter(|p| p.branch == base).collect();
        draw_regions(&mut chart, &bp, (y0, y1))?;
        // Lighter than the sweep figure's colours: the branches are drawn over them.
        let sweeps = [
            (crate::bifurcation::Branch::Up, RGBColor(120, 150, 230)),
            (crate::bifurcation::Branch::Down, RGBColor(215, 110, 70)),
        ];
        for (branch, color) in sweeps {
            draw_branch(&mut chart, sweep, branch, color)?;
        }
    }
    draw_contact_line(&mut chart, (x0, x1), f.b)?;
    draw_branches(&mut chart, d)?;
    draw_special(&mut chart, d, (x0, x1), (y0, y1))?;
    legend(&mut chart, 13, SeriesLabelPosition::UpperRight)
}

fn multiplier_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &Diagram,
    f: &ContinuationFigure,
) -> Result<(), String> {
    let largest = |p: &BranchPoint| p.multipliers.first().map_or(f64::NAN, |m| m.norm()).min(MU_CLIP);
    let values = d.branches.iter().flat_map(|b| b.points.iter().map(largest));
    let (y0, y1) = bounds(values.chain([1.0]));
    let (x0, x1) = f.range;
    let y_desc = format!("largest |multiplier| (at most {MU_CLIP})");
    let axes = PanelAxes {
        caption: None,
        x_desc: Some(f.x_desc),
        y_desc: &y_desc,
        y_labels: 6,
        font: 14,
    };
    let mut chart = panel(area, &axes, (x0, x1), (y0, y1))?;
    chart
        .draw_series(LineSeries::new([(x0, 1.0), (x1, 1.0)], BLACK.mix(0.5)))
        .map_err(err)?;
    for b in &d.branches {
        for (stable, run) in stability_runs(b) {
            let pts = run.iter().map(|p| (p.lambda, largest(p))).collect();
            draw_curve(&mut chart, pts, stable, period_color(b.period))?;
        }
    }
    Ok(())
}

fn draw_continuation<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &Diagram,
    sweep: &[SweepPoint],
    f: &ContinuationFigure,
) -> Result<(), String> {
    let (top, bottom) = root.split_vertically(740);
    diagram_panel(&top, d, sweep, f)?;
    multiplier_panel(&bottom, d, f)
}

/// The continuation figure (PNG and SVG): `d`'s branches over the two-way sweep `sweep`
/// (which may be empty).
pub fn continuation(path: &Path, d: &Diagram, sweep: &[SweepPoint], f: &ContinuationFigure) -> Result<(), PlotError> {
    png_and_svg!(path, (1400, 1040), |root| draw_continuation(&root, d, sweep, f))
}
