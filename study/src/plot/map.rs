//! The regime map: each cell of the (ω, parameter) grid coloured by its regime, both branches
//! side by side, with the key.

use super::bifurcation::OMEGA_AXIS;
use super::style::Chart;
use super::style::*;
use crate::bifurcation::Branch;
use crate::regime::{Regime, RegimeMap};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

pub(super) fn regime_color(r: Regime) -> RGBColor {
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
pub(super) fn cell_edges(v: &[f64]) -> Vec<f64> {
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
pub(super) struct MapGrid {
    pub(super) values: Vec<f64>,
    omegas: Vec<f64>,
    pub(super) even: bool,
    rows: Vec<f64>,
    xe: Vec<f64>,
    ye: Vec<f64>,
}

impl MapGrid {
    pub(super) fn of(map: &RegimeMap) -> Result<Self, String> {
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

pub(super) fn draw_regime_map<DB: DrawingBackend>(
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
    draw_map_key(&key, &present, !hysteresis.is_empty()).map(|_| ())
}

/// One branch's panel of the map: every cell coloured by its regime, the hysteresis
/// region (cells whose two branches settle to different regimes) crossed.
/// Returns the panel's chart, in (ω, the parameter's value) when the values are evenly
/// spaced, for what a figure draws over the map.
#[allow(clippy::too_many_arguments)]
pub(super) fn draw_map_panel<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    bottom: bool,
    branch: Branch,
    map: &RegimeMap,
    grid: &MapGrid,
    f: &MapFigure,
    hysteresis: &[(usize, usize)],
    present: &mut std::collections::BTreeSet<usize>,
) -> Result<Chart<'a, DB>, String> {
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
    Ok(chart)
}

/// The key: every class drawn, then the hysteresis mark. Returns the height it filled.
pub(super) fn draw_map_key<DB: DrawingBackend>(
    key: &DrawingArea<DB, Shift>,
    present: &std::collections::BTreeSet<usize>,
    hysteresis: bool,
) -> Result<i32, String> {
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
        y += 44;
    }
    Ok(y)
}

/// The regime map's figure: one panel per branch, cells coloured by regime, the hysteresis
/// region crossed (PNG and SVG).
pub fn regime_map(path: &Path, map: &RegimeMap, f: &MapFigure) -> Result<(), PlotError> {
    png_and_svg!(path, (1400, 1000), |root| draw_regime_map(&root, map, f))
}
