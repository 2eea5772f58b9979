//! PNG figures with plotters (bitmap backend, pure-Rust text rendering). Text is set in
//! DejaVu Sans, embedded in the binary (the `dejavu` crate), so the plots need no system
//! font; `WORMGEAR_FONT` (a .ttf file) replaces it.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;
use wormgear::analysis::Motion;
use wormgear::bifurcation::{Branch, Kind, SweepPoint};

/// Registers the font once; the error says what was wrong with `WORMGEAR_FONT`.
pub fn init_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let bytes: &'static [u8] = match std::env::var("WORMGEAR_FONT") {
            Ok(path) => {
                let bytes = std::fs::read(&path).map_err(|e| format!("WORMGEAR_FONT={path}: {e}"))?;
                // The font lives for the whole process (plotters keeps a &'static).
                Box::leak(bytes.into_boxed_slice())
            }
            Err(_) => dejavu::sans::regular(),
        };
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| "the plot font is not a TrueType font WORMGEAR_FONT can use".to_string())
    })
    .clone()
}

fn err<E: std::fmt::Display>(e: E) -> String {
    format!("plot: {e}")
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A line chart with a caption, axis labels and a light mesh, on the whole of `root`.
fn line_chart<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    title: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (x_desc, y_desc): (&str, &str),
) -> Result<Chart<'a, 'b>, String> {
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// The legend box of every figure.
fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, font: u32) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", font))
        .draw()
        .map_err(err)
}

/// The phase portrait (xn, xn'), with optional Poincaré section points on top.
pub fn phase(path: &Path, orbit: &[(f64, f64)], section: Option<&[(f64, f64)]>, title: &str) -> Result<(), String> {
    init_font()?;
    let root = BitMapBackend::new(path, (1000, 760)).into_drawing_area();
    let xr = bounds(orbit.iter().map(|p| p.0));
    let yr = bounds(orbit.iter().map(|p| p.1));
    let mut chart = line_chart(&root, title, xr, yr, ("xn (mesh deflection / b_c)", "dxn/dtau"))?;
    let line_color = if section.is_some() {
        RGBColor(170, 190, 230)
    } else {
        BLUE
    };
    chart
        .draw_series(LineSeries::new(orbit.iter().copied(), line_color.stroke_width(1)))
        .map_err(err)?
        .label("phase portrait")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], line_color));
    if let Some(pts) = section {
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 4, RED.filled())))
            .map_err(err)?
            .label(format!("Poincare section ({} points)", pts.len()))
            .legend(|(x, y)| Circle::new((x + 10, y), 4, RED.filled()));
    }
    legend(&mut chart, 16)?;
    root.present().map_err(err)
}

/// xn over time with the backlash limits ±b.
pub fn time(path: &Path, series: &[(f64, f64)], b: f64, title: &str) -> Result<(), String> {
    init_font()?;
    let root = BitMapBackend::new(path, (1200, 600)).into_drawing_area();
    let (x0, x1) = bounds(series.iter().map(|p| p.0));
    let yr = bounds(series.iter().map(|p| p.1).chain([b * 1.1, -b * 1.1]));
    let mut chart = line_chart(&root, title, (x0, x1), yr, ("tau = omega_n t", "xn"))?;
    for (level, label) in [(b, "+b (drive-side contact)"), (-b, "-b (back-side contact)")] {
        chart
            .draw_series(LineSeries::new([(x0, level), (x1, level)], RED.stroke_width(2)))
            .map_err(err)?
            .label(label)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    }
    chart
        .draw_series(LineSeries::new(series.iter().copied(), BLUE.stroke_width(2)))
        .map_err(err)?
        .label("xn")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    legend(&mut chart, 16)?;
    root.present().map_err(err)
}

fn region_color(m: Motion) -> Option<RGBColor> {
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
fn region_label(m: Motion) -> &'static str {
    match m {
        Motion::Periodic(2) => "period-2",
        Motion::Periodic(_) => "period-n > 2",
        Motion::QuasiPeriodic => "quasi-periodic",
        Motion::Chaotic => "chaotic",
        Motion::Undetermined => "unsettled or failed",
    }
}

/// One bifurcation diagram in `area`: section xn against ω, up and down branches in two
/// colours, background coloured by the classification of the up branch (down if alone).
fn bifurcation_panel(
    area: &DrawingArea<BitMapBackend, Shift>,
    points: &[SweepPoint],
    title: &str,
    markers: &[(Kind, f64)],
    (y0, y1): (f64, f64),
    x_desc: &str,
) -> Result<(), String> {
    let (x0, x1) = bounds(points.iter().map(|p| p.omega()));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_desc)
        .y_desc("xn at the section")
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    let base = if points.iter().any(|p| p.branch == Branch::Up) {
        Branch::Up
    } else {
        Branch::Down
    };
    let bp: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == base).collect();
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
    for (branch, color) in [
        (Branch::Up, RGBColor(20, 60, 200)),
        (Branch::Down, RGBColor(220, 60, 20)),
    ] {
        let pts: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.branch == branch)
            .flat_map(|p| p.result.section.iter().map(move |s| (p.omega(), s[0])))
            .collect();
        if pts.is_empty() {
            continue;
        }
        // Up: rings, down: dots, so that coinciding branches both stay visible.
        let style = if branch == Branch::Up {
            color.stroke_width(1)
        } else {
            color.filled()
        };
        let radius = if branch == Branch::Up { 3 } else { 1 };
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, radius, style)))
            .map_err(err)?
            .label(format!("{} sweep", branch.name()))
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
    }
    // Reference values (the seed's), as dashed vertical lines labelled at the top.
    for (kind, w) in markers.iter().filter(|(_, w)| (x0..=x1).contains(w)) {
        let dash = (0..40).map(|i| {
            let a = y0 + (y1 - y0) * i as f64 / 40.0;
            PathElement::new(vec![(*w, a), (*w, a + 0.5 * (y1 - y0) / 40.0)], BLACK.mix(0.7))
        });
        chart.draw_series(dash).map_err(err)?;
        chart
            .draw_series([Text::new(
                format!("{} {w}", kind.name()),
                (*w + 0.004 * (x1 - x0), y1 - 0.02 * (y1 - y0)),
                ("sans-serif", 13).into_font().transform(FontTransform::Rotate90),
            )])
            .map_err(err)?;
    }
    if !markers.is_empty() {
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(err)?
            .label("seed's values")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.7)));
    }
    // Only the regimes drawn get a legend entry.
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
    legend(&mut chart, 14)
}

/// The range of the section's xn over `points`, padded.
fn section_range(points: &[SweepPoint]) -> (f64, f64) {
    bounds(points.iter().flat_map(|p| p.result.section.iter().map(|s| s[0])))
}

const OMEGA_AXIS: &str = "omega (mesh frequency / omega_n)";

pub fn bifurcation(path: &Path, points: &[SweepPoint], title: &str, markers: &[(Kind, f64)]) -> Result<(), String> {
    bifurcation_along(path, points, title, markers, OMEGA_AXIS)
}

/// A bifurcation diagram along any abscissa (the points' `omega()`), labelled `x_desc`.
pub fn bifurcation_along(
    path: &Path,
    points: &[SweepPoint],
    title: &str,
    markers: &[(Kind, f64)],
    x_desc: &str,
) -> Result<(), String> {
    init_font()?;
    let root = BitMapBackend::new(path, (1400, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    bifurcation_panel(&root, points, title, markers, section_range(points), x_desc)?;
    root.present().map_err(err)
}

/// Several diagrams stacked in one figure.
pub fn stacked(path: &Path, panels: &[(String, Vec<SweepPoint>)]) -> Result<(), String> {
    init_font()?;
    let root = BitMapBackend::new(path, (1400, 600 * panels.len() as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    // One y range for every panel, so that the damping levels compare at a glance.
    let all: Vec<SweepPoint> = panels.iter().flat_map(|(_, p)| p.iter().cloned()).collect();
    let range = section_range(&all);
    for (area, (title, pts)) in root.split_evenly((panels.len(), 1)).iter().zip(panels) {
        bifurcation_panel(area, pts, title, &[], range, OMEGA_AXIS)?;
    }
    root.present().map_err(err)
}
