//! Figures with plotters, each written twice: PNG (bitmap backend, pure-Rust text) and SVG
//! (vector, for papers) from one generic drawing function. Text is set in DejaVu Sans,
//! embedded in the binary (the `dejavu` crate), so the plots need no system font;
//! `WORMGEAR_FONT` (a .ttf file) replaces it.

use crate::bifurcation::{Branch, Kind, SweepPoint};
use crate::regime::{Regime, RegimeMap};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use wormgear::analysis::Motion;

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

/// The SVG sibling of a PNG path.
pub fn svg_path(png: &Path) -> PathBuf {
    png.with_extension("svg")
}

/// Draws a figure as `path` (PNG) and its SVG sibling: `$body` runs once per backend with
/// `$root` bound to the drawing area.
macro_rules! png_and_svg {
    ($path:expr, $size:expr, |$root:ident| $body:expr) => {{
        let draw = || -> Result<(), String> {
            init_font()?;
            {
                let $root = BitMapBackend::new($path, $size).into_drawing_area();
                $root.fill(&WHITE).map_err(err)?;
                $body?;
                $root.present().map_err(err)?;
            }
            {
                let svg = svg_path($path);
                let $root = SVGBackend::new(&svg, $size).into_drawing_area();
                $root.fill(&WHITE).map_err(err)?;
                $body?;
                $root.present().map_err(err)?;
            }
            Ok(())
        };
        draw().map_err(|reason| PlotError {
            path: $path.to_path_buf(),
            reason,
        })
    }};
}

/// A figure that could not be drawn or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot draw {}: {reason}", path.display())]
pub struct PlotError {
    /// The PNG's path (its SVG sibling beside it).
    pub path: PathBuf,
    pub reason: String,
}

/// The contact line xn = +b across the x range, with its legend entry.
fn draw_contact_line<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    (x0, x1): (f64, f64),
    b: f64,
) -> Result<(), String> {
    let gray = RGBColor(90, 90, 90);
    chart
        .draw_series(LineSeries::new([(x0, b), (x1, b)], gray.stroke_width(1)))
        .map_err(err)?
        .label("xn = +b (contact)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], gray));
    Ok(())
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

/// A tick label: as few digits as the axis needs, and never "-0".
fn tick(v: &f64) -> String {
    // A tick the axis placed at zero but computed as ±1e-17 is zero.
    if v.abs() < 1e-13 {
        return "0".into();
    }
    let s = if v.abs() >= 1e4 || v.abs() < 1e-3 {
        format!("{v:.2e}")
    } else {
        let t = format!("{v:.3}");
        let t = t.trim_end_matches('0').trim_end_matches('.').to_string();
        if t.is_empty() { "0".into() } else { t }
    };
    if s == "-0" || s.chars().all(|c| c == '-' || c == '0' || c == '.') && s.starts_with('-') {
        "0".into()
    } else {
        s
    }
}

/// A caption size that fits `title` in `width` pixels (at most `max`, at least 11).
fn caption_size(title: &str, width: u32, max: u32) -> u32 {
    // DejaVu Sans averages about 0.55 em per character.
    let fit = (f64::from(width) * 0.95 / (0.55 * title.chars().count().max(1) as f64)) as u32;
    fit.clamp(11, max)
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A line chart with a caption, axis labels and a light mesh, on the whole of `root`.
fn line_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (x_desc, y_desc): (&str, &str),
) -> Result<Chart<'a, DB>, String> {
    let size = caption_size(title, root.dim_in_pixel().0, 22);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", size))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// The legend box, at `position` (the figures leave that corner free of data).
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    font: u32,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", font))
        .draw()
        .map_err(err)
}

/// A y range with a free band at the top for the legend, so it covers no data.
fn with_legend_band((y0, y1): (f64, f64), share: f64) -> (f64, f64) {
    (y0, y1 + (y1 - y0) * share)
}

fn draw_phase<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    orbit: &[(f64, f64)],
    section: Option<&[(f64, f64)]>,
    title: &str,
) -> Result<(), String> {
    let all = || orbit.iter().chain(section.unwrap_or(&[]));
    let xr = bounds(all().map(|p| p.0));
    let yr = with_legend_band(bounds(all().map(|p| p.1)), 0.22);
    let mut chart = line_chart(root, title, xr, yr, ("xn (mesh deflection / b_c)", "dxn/dtau"))?;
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
    legend(&mut chart, 16, SeriesLabelPosition::UpperRight)
}

/// The phase portrait (xn, xn'), with optional Poincaré section points on top.
pub fn phase(path: &Path, orbit: &[(f64, f64)], section: Option<&[(f64, f64)]>, title: &str) -> Result<(), PlotError> {
    png_and_svg!(path, (1000, 760), |root| draw_phase(&root, orbit, section, title))
}

fn draw_time<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[(f64, f64)],
    b: f64,
    title: &str,
) -> Result<(), String> {
    let (x0, x1) = bounds(series.iter().map(|p| p.0));
    let yr = with_legend_band(bounds(series.iter().map(|p| p.1).chain([b * 1.1, -b * 1.1])), 0.25);
    let mut chart = line_chart(root, title, (x0, x1), yr, ("tau = omega_n t", "xn"))?;
    for (level, label, color) in [
        (b, "+b (drive-side contact)", RED),
        (-b, "-b (back-side contact)", RGBColor(200, 120, 0)),
    ] {
        chart
            .draw_series(LineSeries::new([(x0, level), (x1, level)], color.stroke_width(2)))
            .map_err(err)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    chart
        .draw_series(LineSeries::new(series.iter().copied(), BLUE.stroke_width(2)))
        .map_err(err)?
        .label("xn")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    legend(&mut chart, 16, SeriesLabelPosition::UpperRight)
}

/// xn over time with the backlash limits ±b.
pub fn time(path: &Path, series: &[(f64, f64)], b: f64, title: &str) -> Result<(), PlotError> {
    png_and_svg!(path, (1200, 600), |root| draw_time(&root, series, b, title))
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
        Motion::Periodic(1) => "period-1",
        Motion::Periodic(2) => "period-2",
        Motion::Periodic(_) => "period-n > 2",
        Motion::QuasiPeriodic => "quasi-periodic",
        Motion::Chaotic => "chaotic",
        Motion::Undetermined => "unsettled or failed",
    }
}

const UP: RGBColor = RGBColor(20, 60, 200);
const DOWN: RGBColor = RGBColor(220, 60, 20);

/// The branch drawn as the background's classification: up, or down when alone.
fn base_branch(points: &[SweepPoint]) -> Branch {
    if points.iter().any(|p| p.branch == Branch::Up) {
        Branch::Up
    } else {
        Branch::Down
    }
}

/// The background bands of the classification along the abscissa.
fn draw_regions<'a, DB: DrawingBackend + 'a>(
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

/// The axes of one panel of a bifurcation figure.
struct PanelAxes<'a> {
    caption: Option<&'a str>,
    /// The abscissa's label: on the bottom panel only.
    x_desc: Option<&'a str>,
    y_desc: &'a str,
    y_labels: usize,
    font: u32,
}

/// A panel without a mesh on `(x0, x1)` × `(y0, y1)`.
fn panel<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &PanelAxes,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<Chart<'a, DB>, String> {
    let mut builder = ChartBuilder::on(area);
    if let Some(title) = axes.caption {
        let size = caption_size(title, area.dim_in_pixel().0, 20);
        builder.caption(title, ("sans-serif", size));
    }
    let mut chart = builder
        .margin(12)
        .x_label_area_size(if axes.x_desc.is_some() { 45 } else { 25 })
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(axes.x_desc.unwrap_or(""))
        .y_desc(axes.y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .y_labels(axes.y_labels)
        .label_style(("sans-serif", axes.font))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// A panel on the sweep's abscissa (the points' `omega()`), without a mesh, with the
/// classification's bands of the base branch drawn; returns it and that branch's points.
fn sweep_panel<'a, 'p, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    points: &'p [SweepPoint],
    axes: &PanelAxes,
    (y0, y1): (f64, f64),
) -> Result<(Chart<'a, DB>, Vec<&'p SweepPoint>), String> {
    let mut chart = panel(area, axes, bounds(points.iter().map(|p| p.omega())), (y0, y1))?;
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
fn bifurcation_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[SweepPoint],
    d: &Diagram,
    (y0, y1): (f64, f64),
    with_x_desc: bool,
) -> Result<(), String> {
    let (x0, x1) = bounds(points.iter().map(|p| p.omega()));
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
fn draw_branch<DB: DrawingBackend>(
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
fn draw_markers<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    markers: &[(String, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<(), String> {
    let visible: Vec<&(String, f64)> = markers.iter().filter(|(_, w)| (x0..=x1).contains(w)).collect();
    for (label, w) in &visible {
        let dash = (0..40).map(|i| {
            let a = y0 + (y1 - y0) * i as f64 / 40.0;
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
fn value_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[SweepPoint],
    y_desc: &str,
    value: impl Fn(&SweepPoint) -> Option<f64>,
    x_desc: Option<&str>,
    zero_line: bool,
    when_empty: &str,
) -> Result<(), String> {
    let (x0, x1) = bounds(points.iter().map(|p| p.omega()));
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
fn section_range(points: &[SweepPoint], b: f64) -> (f64, f64) {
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

fn draw_bifurcation<DB: DrawingBackend>(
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

fn draw_stacked<DB: DrawingBackend>(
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

fn regime_color(r: Regime) -> RGBColor {
    match r {
        Regime::Period1 => RGBColor(198, 219, 239),
        Regime::Period1Impacting => RGBColor(66, 146, 198),
        Regime::Period2 => RGBColor(116, 196, 118),
        Regime::PeriodN => RGBColor(254, 196, 79),
        Regime::QuasiPeriodic => RGBColor(158, 154, 200),
        Regime::Chaotic => RGBColor(215, 48, 39),
        Regime::Unsettled => RGBColor(189, 189, 189),
        Regime::Failed => RGBColor(37, 37, 37),
    }
}

/// The edges of the cells centred on `v` (ascending): midpoints, and half a step outside.
fn cell_edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        let h = (v[0].abs() * 0.05).max(1e-12);
        return vec![v[0] - h, v[0] + h];
    }
    let mut e = Vec::with_capacity(v.len() + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(v[v.len() - 1] + 0.5 * (v[v.len() - 1] - v[v.len() - 2]));
    e
}

/// A regime map's figure: what it shows and how it is labelled.
pub struct MapFigure<'a> {
    pub title: &'a str,
    /// The second parameter's axis label (name and unit).
    pub y_desc: &'a str,
}

/// Where a map's cells go: the ω and the rows (the values themselves when they are evenly
/// spaced; else one row per value, since a geometric or hand-picked list would squash its
/// small values), and the cells' edges.
struct MapGrid {
    values: Vec<f64>,
    omegas: Vec<f64>,
    even: bool,
    rows: Vec<f64>,
    xe: Vec<f64>,
    ye: Vec<f64>,
}

impl MapGrid {
    fn of(map: &RegimeMap) -> Result<Self, String> {
        let values: Vec<f64> = map.columns.iter().map(|c| c.value).collect();
        let omegas: Vec<f64> = map
            .columns
            .first()
            .map(|c| {
                c.cells
                    .iter()
                    .filter(|x| x.branch == Branch::Up)
                    .map(|x| x.omega)
                    .collect()
            })
            .unwrap_or_default();
        if values.is_empty() || omegas.is_empty() {
            return Err("plot: the map has no columns".into());
        }
        let span = values[values.len() - 1] - values[0];
        let even = values.len() < 3
            || values
                .windows(2)
                .all(|w| ((w[1] - w[0]) - span / (values.len() - 1) as f64).abs() <= 1e-9 * span.abs());
        let rows: Vec<f64> = if even {
            values.clone()
        } else {
            (0..values.len()).map(|j| j as f64).collect()
        };
        let ye = if rows.len() == 1 {
            let h = if rows[0] == 0.0 { 0.5 } else { rows[0].abs() * 0.05 };
            vec![rows[0] - h, rows[0] + h]
        } else {
            cell_edges(&rows)
        };
        let xe = cell_edges(&omegas);
        Ok(Self {
            values,
            omegas,
            even,
            rows,
            xe,
            ye,
        })
    }

    /// The value a row stands for.
    fn value_at(&self, y: f64) -> f64 {
        if self.even {
            return y;
        }
        let k = (y.round().clamp(0.0, (self.values.len() - 1) as f64)) as usize;
        self.values[k]
    }
}

fn draw_regime_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &RegimeMap,
    f: &MapFigure,
) -> Result<(), String> {
    let size = caption_size(f.title, root.dim_in_pixel().0, 22);
    let root = root.titled(f.title, ("sans-serif", size)).map_err(err)?;
    let (plots, key) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(300));
    let grid = MapGrid::of(map)?;
    let hysteresis = map.hysteresis_at();
    let mut present = std::collections::BTreeSet::new();
    let panels = plots.split_evenly((2, 1));
    for (k, (area, branch)) in panels.iter().zip([Branch::Up, Branch::Down]).enumerate() {
        draw_map_panel(area, k == 1, branch, map, &grid, f, &hysteresis, &mut present)?;
    }
    draw_map_key(&key, &present, !hysteresis.is_empty())
}

/// One branch's panel of the map: every cell coloured by its regime, the hysteresis
/// region (cells whose two branches settle to different regimes) crossed.
#[allow(clippy::too_many_arguments)]
fn draw_map_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    bottom: bool,
    branch: Branch,
    map: &RegimeMap,
    grid: &MapGrid,
    f: &MapFigure,
    hysteresis: &[(usize, usize)],
    present: &mut std::collections::BTreeSet<usize>,
) -> Result<(), String> {
    let caption = format!(
        "{} branch (omega swept {})",
        branch.name(),
        if branch == Branch::Up { "upwards" } else { "downwards" }
    );
    let (xe, ye) = (&grid.xe, &grid.ye);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(if bottom { 45 } else { 30 })
        .y_label_area_size(90)
        .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
        .map_err(err)?;
    let y_label = |y: &f64| tick(&grid.value_at(*y));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(if bottom { OMEGA_AXIS } else { "" })
        .y_desc(f.y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&y_label)
        .y_labels(if grid.even { 10 } else { grid.values.len().min(12) })
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    let mut rects = Vec::new();
    for (j, col) in map.columns.iter().enumerate() {
        for (i, cell) in col.cells.iter().filter(|c| c.branch == branch).enumerate() {
            let r = cell.regime();
            present.insert(Regime::ALL.iter().position(|x| *x == r).unwrap_or(0));
            rects.push(Rectangle::new(
                [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                regime_color(r).filled(),
            ));
        }
    }
    chart.draw_series(rects).map_err(err)?;
    chart
        .draw_series(
            hysteresis
                .iter()
                .map(|&(j, i)| Cross::new((grid.omegas[i], grid.rows[j]), 4, BLACK.stroke_width(1))),
        )
        .map_err(err)?;
    Ok(())
}

/// The key: every class drawn, then the hysteresis mark.
fn draw_map_key<DB: DrawingBackend>(
    key: &DrawingArea<DB, Shift>,
    present: &std::collections::BTreeSet<usize>,
    hysteresis: bool,
) -> Result<(), String> {
    let font = ("sans-serif", 15).into_font();
    let mut y = 60;
    for &i in present {
        let r = Regime::ALL[i];
        key.draw(&Rectangle::new([(10, y), (32, y + 16)], regime_color(r).filled()))
            .map_err(err)?;
        key.draw(&Rectangle::new([(10, y), (32, y + 16)], BLACK.stroke_width(1)))
            .map_err(err)?;
        key.draw(&Text::new(r.label(), (40, y), font.clone())).map_err(err)?;
        y += 26;
    }
    if hysteresis {
        key.draw(&Cross::new((21, y + 8), 4, BLACK.stroke_width(1)))
            .map_err(err)?;
        key.draw(&Text::new("up and down differ", (40, y), font.clone()))
            .map_err(err)?;
        key.draw(&Text::new("(hysteresis)", (40, y + 17), font.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// The regime map's figure: one panel per branch, cells coloured by regime, the hysteresis
/// region crossed (PNG and SVG).
pub fn regime_map(path: &Path, map: &RegimeMap, f: &MapFigure) -> Result<(), PlotError> {
    png_and_svg!(path, (1400, 1000), |root| draw_regime_map(&root, map, f))
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn long_captions_shrink_to_fit() {
        assert_eq!(super::caption_size("short", 1000, 22), 22);
        let long = "x".repeat(120);
        let size = super::caption_size(&long, 1000, 22);
        assert!(size < 22 && f64::from(size) * 0.55 * 120.0 <= 1000.0, "{size}");
    }

    #[test]
    fn ticks_have_no_negative_zero_and_few_digits() {
        assert_eq!(tick(&-5.55e-17), "0");
        assert_eq!(tick(&-0.0), "0");
        assert_eq!(tick(&0.25), "0.25");
        assert_eq!(tick(&-0.1), "-0.1");
        assert_eq!(tick(&1.0), "1");
        assert_eq!(tick(&2e-4), "2.00e-4");
        assert_eq!(tick(&-0.0004), "-4.00e-4");
    }
}

// After the macros it uses.
pub mod continuation;
