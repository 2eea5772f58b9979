//! Bifurcation diagrams: section xn against the sweep's abscissa, up branch as rings and down
//! as dots, their envelopes, the classification as background bands, reference markers, the
//! small panels under the diagram; one diagram, or several stacked.

use super::style::*;
use crate::bifurcation::{Branch, Kind, SweepPoint};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use wormgear::analysis::Motion;

pub(super) fn region_color(m: Motion) -> Option<RGBColor> {
    match m {
        Motion::Periodic(1) => None,
        Motion::Periodic(2) => Some(RGBColor(214, 240, 214)),
        Motion::Periodic(_) => Some(RGBColor(250, 240, 200)),
        Motion::QuasiPeriodic => Some(RGBColor(228, 220, 245)),
        Motion::Chaotic => Some(RGBColor(250, 215, 215)),
        Motion::Undetermined => Some(RGBColor(215, 215, 215)),
    }
}

/// The legend label of a region colour.
pub(super) fn region_label(m: Motion) -> &'static str {
    match m {
        Motion::Periodic(1) => "period-1",
        Motion::Periodic(2) => "period-2",
        Motion::Periodic(_) => "period-n > 2",
        Motion::QuasiPeriodic => "quasi-periodic",
        Motion::Chaotic => "chaotic",
        Motion::Undetermined => "unsettled or failed",
    }
}

/// The branch drawn as the background's classification: up, or down when alone.
pub(super) fn base_branch(points: &[SweepPoint]) -> Branch {
    if points.iter().any(|p| p.branch == Branch::Up) {
        Branch::Up
    } else {
        Branch::Down
    }
}

/// The background bands of the classification along the abscissa.
pub(super) fn draw_regions<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    bp: &[&SweepPoint],
    (y0, y1): (f64, f64),
) -> Result<(), String> {
    for (i, p) in bp.iter().enumerate() {
        if let Some(c) = region_color(p.motion()) {
            let lo = if i > 0 {
                0.5 * (bp[i - 1].omega() + p.omega())
            } else {
                p.omega()
            };
            let hi = if i + 1 < bp.len() {
                0.5 * (p.omega() + bp[i + 1].omega())
            } else {
                p.omega()
            };
            chart
                .draw_series([Rectangle::new([(lo, y0), (hi, y1)], c.filled())])
                .map_err(err)?;
        }
    }
    Ok(())
}

/// A panel on the sweep's abscissa (the points' `omega()`), without a mesh, with the
/// classification's bands of the base branch drawn; returns it and that branch's points.
pub(super) fn sweep_panel<'a, 'p, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    points: &'p [SweepPoint],
    axes: &PanelAxes,
    (y0, y1): (f64, f64),
) -> Result<(Chart<'a, DB>, Vec<&'p SweepPoint>), String> {
    let mut chart = panel(area, axes, bounds(points.iter().map(SweepPoint::omega)), (y0, y1))?;
    let base = base_branch(points);
    let bp: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == base).collect();
    draw_regions(&mut chart, &bp, (y0, y1))?;
    Ok((chart, bp))
}

/// Options of a bifurcation diagram.
pub struct Diagram<'a> {
    pub title: &'a str,
    /// Reference values drawn as dashed vertical lines (the seed's, or a file's).
    pub markers: &'a [(String, f64)],
    /// The dimensionless backlash: the xn = +b contact line.
    pub b: f64,
    pub x_desc: &'a str,
}

pub const OMEGA_AXIS: &str = "omega (mesh frequency / omega_n)";

/// One bifurcation diagram in `area`: section xn against the abscissa, up branch as rings and
/// down as dots, the xn min/max envelope of each, the contact line xn = +b, the background
/// coloured by the classification, and a legend of exactly what is drawn.
pub(super) fn bifurcation_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[SweepPoint],
    d: &Diagram,
    (y0, y1): (f64, f64),
    with_x_desc: bool,
) -> Result<(), String> {
    let (x0, x1) = bounds(points.iter().map(SweepPoint::omega));
    let axes = PanelAxes {
        caption: Some(d.title),
        x_desc: with_x_desc.then_some(d.x_desc),
        y_desc: "xn at the section",
        y_labels: 10,
        font: 15,
    };
    let (mut chart, bp) = sweep_panel(area, points, &axes, (y0, y1))?;
    if (y0..=y1).contains(&d.b) {
        draw_contact_line(&mut chart, (x0, x1), d.b)?;
    }
    for (branch, color) in [(Branch::Up, UP), (Branch::Down, DOWN)] {
        draw_branch(&mut chart, points, branch, color)?;
    }
    draw_markers(&mut chart, d.markers, (x0, x1), (y0, y1))?;
    // Only the regimes drawn get a legend entry (period-1 is the white background).
    let mut shown: Vec<&'static str> = Vec::new();
    for p in &bp {
        let m = p.motion();
        if let Some(c) = region_color(m)
            && !shown.contains(&region_label(m))
        {
            shown.push(region_label(m));
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(err)?
                .label(region_label(m))
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], c.filled()));
        }
    }
    legend(&mut chart, 13, SeriesLabelPosition::UpperRight)
}

/// One branch's section points (up: rings, down: dots, so that coinciding branches both
/// stay visible; the legend shows the marker that is drawn) and its xn min/max envelope.
pub(super) fn draw_branch<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: &[SweepPoint],
    branch: Branch,
    color: RGBColor,
) -> Result<(), String> {
    let mine: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == branch).collect();
    let pts: Vec<(f64, f64)> = mine
        .iter()
        .flat_map(|p| p.result.section.iter().map(move |s| (p.omega(), s[0])))
        .collect();
    if pts.is_empty() {
        return Ok(());
    }
    let name = format!("{} sweep", branch.name());
    if branch == Branch::Up {
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.stroke_width(1))))
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.stroke_width(1)));
    } else {
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 1, color.filled())))
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| Circle::new((x + 10, y), 2, color.filled()));
    }
    // The envelope: min and max of xn over each point's record.
    let ok: Vec<&&SweepPoint> = mine.iter().filter(|p| p.result.xn_min.is_finite()).collect();
    let light = color.mix(0.45);
    for (k, pick) in [(0, true), (1, false)] {
        let line: Vec<(f64, f64)> = ok
            .iter()
            .map(|p| (p.omega(), if pick { p.result.xn_min } else { p.result.xn_max }))
            .collect();
        let s = chart
            .draw_series(LineSeries::new(line, light.stroke_width(1)))
            .map_err(err)?;
        if k == 0 {
            s.label(format!("{} xn min/max", branch.name()))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], light));
        }
    }
    Ok(())
}

/// Reference values inside the x range as dashed vertical lines with their labels.
pub(super) fn draw_markers<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    markers: &[(String, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<(), String> {
    let visible: Vec<&(String, f64)> = markers.iter().filter(|(_, w)| (x0..=x1).contains(w)).collect();
    for (label, w) in &visible {
        let dash = (0..40).map(|i| {
            let a = y0 + (y1 - y0) * f64::from(i) / 40.0;
            PathElement::new(vec![(*w, a), (*w, a + 0.5 * (y1 - y0) / 40.0)], BLACK.mix(0.7))
        });
        chart.draw_series(dash).map_err(err)?;
        chart
            .draw_series([Text::new(
                format!("{label} {w}"),
                (*w + 0.014 * (x1 - x0), y1 - 0.02 * (y1 - y0)),
                ("sans-serif", 13).into_font().transform(FontTransform::Rotate90),
            )])
            .map_err(err)?;
    }
    if !visible.is_empty() {
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(err)?
            .label("reference values")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.7)));
    }
    Ok(())
}

/// A small panel under the diagram: one quantity per point of each branch.
pub(super) fn value_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[SweepPoint],
    y_desc: &str,
    value: impl Fn(&SweepPoint) -> Option<f64>,
    x_desc: Option<&str>,
    zero_line: bool,
    when_empty: &str,
) -> Result<(), String> {
    let (x0, x1) = bounds(points.iter().map(SweepPoint::omega));
    let vals: Vec<f64> = points.iter().filter_map(&value).collect();
    let (y0, y1) = if vals.is_empty() {
        (-1.0, 1.0)
    } else {
        bounds(vals.iter().copied().chain(if zero_line { Some(0.0) } else { None }))
    };
    let axes = PanelAxes {
        caption: None,
        x_desc,
        y_desc,
        y_labels: 4,
        font: 14,
    };
    let (mut chart, _) = sweep_panel(area, points, &axes, (y0, y1))?;
    if vals.is_empty() {
        // Say why the panel is empty rather than leave a blank axis.
        chart
            .draw_series([Text::new(
                when_empty.to_string(),
                (x0 + 0.02 * (x1 - x0), y0 + 0.6 * (y1 - y0)),
                ("sans-serif", 14).into_font(),
            )])
            .map_err(err)?;
    }
    if zero_line && y0 < 0.0 && y1 > 0.0 {
        chart
            .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.5)))
            .map_err(err)?;
    }
    for (branch, color) in [(Branch::Up, UP), (Branch::Down, DOWN)] {
        let pts: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.branch == branch)
            .filter_map(|p| value(p).map(|v| (p.omega(), v)))
            .collect();
        if branch == Branch::Up {
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.stroke_width(1))))
                .map_err(err)?;
        } else {
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 2, color.filled())))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// The range of the section's xn over `points`, with the contact line +b and a band at the
/// top for the legend.
pub(super) fn section_range(points: &[SweepPoint], b: f64) -> (f64, f64) {
    let (y0, y1) = bounds(
        points
            .iter()
            .flat_map(|p| {
                p.result
                    .section
                    .iter()
                    .map(|s| s[0])
                    .chain([p.result.xn_min, p.result.xn_max])
            })
            .chain([b]),
    );
    with_legend_band((y0, y1), 0.35)
}

pub(super) fn draw_bifurcation<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    points: &[SweepPoint],
    d: &Diagram,
) -> Result<(), String> {
    // The diagram on top; the largest Lyapunov exponent and the impacts per forcing period
    // underneath on the same abscissa.
    let (top, rest) = root.split_vertically(620);
    let (lyap, impacts) = rest.split_vertically(190);
    bifurcation_panel(&top, points, d, section_range(points, d.b), false)?;
    value_panel(
        &lyap,
        points,
        "largest Lyapunov exp.",
        |p| p.result.lyapunov.map(|l| l.mean),
        None,
        true,
        "no exponent computed: every point settled to a period (--lyapunov always computes them everywhere)",
    )?;
    value_panel(
        &impacts,
        points,
        "impacts / period",
        |p| Some(p.result.impacts_per_period).filter(|v| v.is_finite()),
        Some(d.x_desc),
        false,
        "no point has a record",
    )
}

/// The bifurcation figure (PNG and SVG).
pub fn bifurcation(path: &Path, points: &[SweepPoint], d: &Diagram) -> Result<(), PlotError> {
    png_and_svg!(path, (1400, 1050), |root| draw_bifurcation(&root, points, d))
}

pub(super) fn draw_stacked<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[(String, Vec<SweepPoint>)],
    b: f64,
) -> Result<(), String> {
    // One y range for every panel, so that the damping levels compare at a glance.
    let all: Vec<SweepPoint> = panels.iter().flat_map(|(_, p)| p.iter().cloned()).collect();
    let range = section_range(&all, b);
    let n = panels.len();
    for (k, (area, (title, pts))) in root.split_evenly((n, 1)).iter().zip(panels).enumerate() {
        let d = Diagram {
            title,
            markers: &[],
            b,
            x_desc: OMEGA_AXIS,
        };
        bifurcation_panel(area, pts, &d, range, k + 1 == n)?;
    }
    Ok(())
}

/// Several diagrams stacked in one figure on one y range (PNG and SVG).
pub fn stacked(path: &Path, panels: &[(String, Vec<SweepPoint>)], b: f64) -> Result<(), PlotError> {
    png_and_svg!(path, (1400, 560 * panels.len() as u32), |root| draw_stacked(
        &root, panels, b
    ))
}

/// The seed's bifurcations as reference markers.
pub fn seed_markers(seed: &[(Kind, f64)]) -> Vec<(String, f64)> {
    seed.iter().map(|(k, w)| (k.name().to_string(), *w)).collect()
}
