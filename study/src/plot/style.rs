//! What every figure shares: the embedded font, PNG and SVG from one drawing function
//! (`png_and_svg!`), the error of a figure that could not be drawn, axes, ticks, captions,
//! legends and panels.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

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

pub(super) fn err<E: std::fmt::Display>(e: E) -> String {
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
pub(super) fn draw_contact_line<DB: DrawingBackend>(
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

pub(super) fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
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
pub(super) fn tick(v: &f64) -> String {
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
pub(super) fn caption_size(title: &str, width: u32, max: u32) -> u32 {
    // DejaVu Sans averages about 0.55 em per character.
    let fit = (f64::from(width) * 0.95 / (0.55 * title.chars().count().max(1) as f64)) as u32;
    fit.clamp(11, max)
}

pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A line chart with a caption, axis labels and a light mesh, on the whole of `root`.
pub(super) fn line_chart<'a, DB: DrawingBackend>(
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
pub(super) fn legend<'a, DB: DrawingBackend + 'a>(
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
pub(super) fn with_legend_band((y0, y1): (f64, f64), share: f64) -> (f64, f64) {
    (y0, y1 + (y1 - y0) * share)
}

pub(super) const UP: RGBColor = RGBColor(20, 60, 200);
pub(super) const DOWN: RGBColor = RGBColor(220, 60, 20);

/// The axes of one panel of a bifurcation figure.
pub(super) struct PanelAxes<'a> {
    pub(super) caption: Option<&'a str>,
    /// The abscissa's label: on the bottom panel only.
    pub(super) x_desc: Option<&'a str>,
    pub(super) y_desc: &'a str,
    pub(super) y_labels: usize,
    pub(super) font: u32,
}

/// A panel without a mesh on `(x0, x1)` × `(y0, y1)`.
pub(super) fn panel<'a, DB: DrawingBackend + 'a>(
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
