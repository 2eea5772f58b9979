//! The figures of one trajectory: the phase portrait (with Poincaré section points) and xn
//! over time.

use super::style::*;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

pub(super) fn draw_phase<DB: DrawingBackend>(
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

pub(super) fn draw_time<DB: DrawingBackend>(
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
