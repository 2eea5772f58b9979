//! The curves figure: every curve of special points in the plane, one colour per kind
//! (folds black, period doublings green, grazings blue), solid for period 1 and dashed for
//! longer periods, each labelled by its kind and period at its midpoint; the
//! codimension-two points marked and labelled. Under them, when the plane is (ω, p), the
//! brute-force regime map of the same box, one panel per sweep direction, as the map
//! command draws it: where its cells change colour, a curve should run.

use super::map::{MapFigure, MapGrid, draw_map_key, draw_map_panel};
use super::style::{Chart, PanelAxes, PlotError, err, init_font, panel, svg_path};
use crate::bifurcation::Branch;
use crate::curves::plane::Plane;
use crate::curves::run::{Curve, Curves};
use crate::orbits::special::Kind;
use crate::regime::RegimeMap;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// What the curves figure shows and how it is labelled.
pub struct CurvesFigure<'a> {
    pub title: &'a str,
    pub plane: &'a Plane,
    /// The axes' labels (name and unit).
    pub x_desc: &'a str,
    pub y_desc: &'a str,
}

fn kind_color(k: Kind) -> RGBColor {
    match k {
        Kind::Fold | Kind::Collapse => RGBColor(0, 0, 0),
        Kind::PeriodDoubling => RGBColor(0, 120, 50),
        Kind::NeimarkSacker => RGBColor(130, 0, 150),
        Kind::Grazing { .. } => RGBColor(20, 50, 200),
    }
}

/// A curve's label in the figure: its kind, its period, and a grazing's surface.
pub fn curve_label(c: &Curve) -> String {
    let surface = match c.kind() {
        Kind::Grazing { .. } => format!(" {}", c.kind().surface_label()),
        _ => String::new(),
    };
    format!("{} P{}{surface}", c.kind().label(), c.period())
}

fn draw_curves<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, curves: &Curves, labels: bool) -> Result<(), String> {
    let font = ("sans-serif", 14).into_font();
    for c in &curves.curves {
        let color = kind_color(c.kind());
        let pts: Vec<(f64, f64)> = c.points.iter().map(|p| (p.x, p.y)).collect();
        if c.period() == 1 {
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(err)?;
        } else {
            chart
                .draw_series(DashedLineSeries::new(pts.clone(), 7, 4, color.stroke_width(2)))
                .map_err(err)?;
        }
        if labels && let Some(&(x, y)) = pts.get(pts.len() / 2) {
            chart
                .draw_series(std::iter::once(Text::new(
                    curve_label(c),
                    (x, y),
                    font.clone().color(&color),
                )))
                .map_err(err)?;
        }
    }
    for (c, cp) in curves.codim2_points() {
        let label = cp.kind.label(c.kind());
        if label == "EP" {
            continue;
        }
        let at = (cp.point.x, cp.point.y);
        chart
            .draw_series([EmptyElement::at(at)
                + Circle::new((0, 0), 5, RED.filled())
                + Circle::new((0, 0), 5, BLACK.stroke_width(1))])
            .map_err(err)?;
        if labels {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(at) + Text::new(label, (7, -16), ("sans-serif", 14).into_font().color(&RED)),
                ))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// The key of the curves: one line per kind and period drawn.
fn draw_curve_key<DB: DrawingBackend>(key: &DrawingArea<DB, Shift>, curves: &Curves, top: i32) -> Result<(), String> {
    let font = ("sans-serif", 15).into_font();
    let mut seen: Vec<(String, Kind, u32)> = Vec::new();
    for c in &curves.curves {
        let kind = match c.kind() {
            Kind::Grazing { .. } => "GR",
            k => k.label(),
        };
        if !seen.iter().any(|(l, _, k)| l == kind && *k == c.period()) {
            seen.push((kind.to_string(), c.kind(), c.period()));
        }
    }
    let mut y = top + 10;
    key.draw(&Text::new("curves", (10, y), font.clone())).map_err(err)?;
    y += 24;
    for (label, kind, period) in &seen {
        let style = kind_color(*kind).stroke_width(2);
        if *period == 1 {
            key.draw(&PathElement::new(vec![(10, y + 8), (34, y + 8)], style))
                .map_err(err)?;
        } else {
            for x in [10, 22] {
                key.draw(&PathElement::new(vec![(x, y + 8), (x + 8, y + 8)], style))
                    .map_err(err)?;
            }
        }
        key.draw(&Text::new(format!("{label} period {period}"), (40, y), font.clone()))
            .map_err(err)?;
        y += 24;
    }
    key.draw(&Circle::new((21, y + 8), 5, RED.filled())).map_err(err)?;
    key.draw(&Text::new("codim-2 point", (40, y), font)).map_err(err)?;
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curves: &Curves,
    map: Option<&RegimeMap>,
    f: &CurvesFigure,
) -> Result<(), String> {
    let size = super::style::caption_size(f.title, root.dim_in_pixel().0, 22);
    let root = root.titled(f.title, ("sans-serif", size)).map_err(err)?;
    let (plots, key) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(300));
    let Some(map) = map else {
        let axes = PanelAxes {
            caption: None,
            x_desc: Some(f.x_desc),
            y_desc: f.y_desc,
            y_labels: 10,
            font: 15,
        };
        let mut chart = panel(&plots, &axes, f.plane.x_range, f.plane.y_range)?;
        draw_curves(&mut chart, curves, true)?;
        return draw_curve_key(&key, curves, 40);
    };
    let grid = MapGrid::of(map)?;
    if !grid.even {
        return Err("plot: the map under the curves must have evenly spaced values".into());
    }
    let hysteresis = map.hysteresis_at();
    let mut present = std::collections::BTreeSet::new();
    let figure = MapFigure {
        title: f.title,
        y_desc: f.y_desc,
    };
    let panels = plots.split_evenly((2, 1));
    for (k, (area, branch)) in panels.iter().zip([Branch::Up, Branch::Down]).enumerate() {
        let mut chart = draw_map_panel(area, k == 1, branch, map, &grid, &figure, &hysteresis, &mut present)?;
        draw_curves(&mut chart, curves, true)?;
    }
    let top = draw_map_key(&key, &present, !hysteresis.is_empty())?;
    draw_curve_key(&key, curves, top)
}

/// The curves figure (PNG and SVG), over `map` when there is one.
pub fn curves(path: &Path, curves: &Curves, map: Option<&RegimeMap>, f: &CurvesFigure) -> Result<(), PlotError> {
    png_and_svg!(path, (1400, 1100), |root| draw_figure(&root, curves, map, f))
}
