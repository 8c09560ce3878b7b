//! Line plots of time series, drawn with plotters and the embedded DejaVu font.

use std::ops::Range;
use std::sync::LazyLock;

use plotters::coord::combinators::{BindKeyPoints, LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use image::RgbaImage;

use crate::RenderError;

/// Family name the embedded font is registered under in plotters.
pub(crate) const FAMILY: &str = "sans-serif";

/// plotters looks fonts up by name; this registers DejaVu Sans once per process.
pub(crate) static FONT: LazyLock<Result<(), String>> = LazyLock::new(|| {
    plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "the embedded DejaVu Sans was refused by plotters".to_string())
});

/// Series colours (Tableau 10), cycled.
const COLORS: [RGBColor; 10] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x7f, 0x7f, 0x7f),
    RGBColor(0xbc, 0xbd, 0x22),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// An axis of a plot: its label and whether its scale is logarithmic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotAxis<'a> {
    /// The label, with the unit.
    pub label: &'a str,
    /// A logarithmic scale: values that are not positive are left out.
    pub log: bool,
}

impl<'a> PlotAxis<'a> {
    /// A linear axis.
    pub fn linear(label: &'a str) -> Self {
        PlotAxis { label, log: false }
    }

    /// A logarithmic axis.
    pub fn log(label: &'a str) -> Self {
        PlotAxis { label, log: true }
    }

    /// Whether `v` can be drawn on this axis.
    fn shows(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    /// The span of `values` with margins: 5 % of it, or of its logarithm on a log axis.
    fn range(&self, values: impl Iterator<Item = f64>) -> Range<f64> {
        if self.log {
            let r = padded(values.map(f64::log10));
            10f64.powf(r.start)..10f64.powf(r.end)
        } else {
            padded(values)
        }
    }
}

/// A chart: a title, two axes and named series of `(x, y)` points.
#[derive(Clone, Copy, Debug)]
pub struct Chart<'a> {
    /// The title above it.
    pub title: &'a str,
    /// The horizontal axis.
    pub x: PlotAxis<'a>,
    /// The vertical axis.
    pub y: PlotAxis<'a>,
    /// The series, each drawn as a line and named in the legend.
    pub series: &'a [(String, Vec<(f64, f64)>)],
    /// Error bars: `errors[i][j]` is the half-height of the bar at point `j` of series `i`;
    /// a series with no entry here, or a bar of 0, has none.
    pub errors: &'a [Vec<f64>],
}

/// Draws the named `series` of `(x, y)` points as lines with a legend into an image of
/// `size` (width, height) pixels. Axes span the points they can show (NaNs, and values not
/// positive on a log axis, are skipped).
pub fn line_plot(
    title: &str,
    x: PlotAxis,
    y: PlotAxis,
    series: &[(String, Vec<(f64, f64)>)],
    size: (u32, u32),
) -> Result<RgbaImage, RenderError> {
    let chart = Chart {
        title,
        x,
        y,
        series,
        errors: &[],
    };
    panels(&[chart], 1, size)
}

/// Draws `charts` as panels of a grid `columns` wide, filled row by row, into one image of
/// `size` pixels.
pub fn panels(
    charts: &[Chart],
    columns: usize,
    size: (u32, u32),
) -> Result<RgbaImage, RenderError> {
    FONT.clone().map_err(RenderError::Plot)?;
    let (w, h) = size;
    if w == 0 || h == 0 || charts.is_empty() || columns == 0 {
        return Err(RenderError::Plot(format!(
            "{} charts in {columns} columns of {w}x{h} pixels: nothing to draw",
            charts.len()
        )));
    }
    let rows = charts.len().div_ceil(columns);
    let font_px = (f64::from(h) / rows as f64 / 30.0).clamp(12.0, 32.0);
    bitmap(size, |root| {
        for (area, chart) in root.split_evenly((rows, columns)).iter().zip(charts) {
            draw_chart(area, chart, font_px)?;
        }
        Ok(())
    })
}

/// An image of `size` pixels, white, on which `draw` draws with plotters.
pub(crate) fn bitmap(
    size: (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), Box<dyn std::error::Error>>,
) -> Result<RgbaImage, RenderError> {
    let (w, h) = size;
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        draw(&root).map_err(plot_error)?;
        root.present().map_err(plot_error)?;
    }
    let rgb = image::RgbImage::from_raw(w, h, rgb).expect("a buffer of the image's size");
    Ok(image::DynamicImage::ImageRgb8(rgb).into_rgba8())
}

fn plot_error(e: impl std::fmt::Display) -> RenderError {
    RenderError::Plot(e.to_string())
}

/// A drawing area of [`bitmap`].
pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draws `chart` into `area`, on the axes' scales.
fn draw_chart(area: &Area, chart: &Chart, font_px: f64) -> Result<(), Box<dyn std::error::Error>> {
    let (x, y) = (chart.x, chart.y);
    let shown: Vec<(&str, Vec<Point>)> = chart
        .series
        .iter()
        .enumerate()
        .map(|(i, (name, points))| {
            let errors = chart.errors.get(i).map_or(&[][..], Vec::as_slice);
            let error = |j: usize| errors.get(j).copied().filter(|e| e.is_finite());
            let points = points.iter().enumerate().map(|(j, &(px, py))| Point {
                x: px,
                y: py,
                error: error(j).unwrap_or(0.0),
            });
            let shown = points.filter(|p| x.shows(p.x) && y.shows(p.y));
            (name.as_str(), shown.collect())
        })
        .collect();
    let points = || shown.iter().flat_map(|(_, p)| p.iter());
    let x_range = x.range(points().map(|p| p.x));
    let bar_ends = points().flat_map(|p| [p.y - p.error, p.y + p.error]);
    let y_range = y.range(bar_ends.filter(|&v| y.shows(v)));
    let labels = Labels {
        title: chart.title,
        x: x.label,
        y: y.label,
        scientific: (needs_scientific(&x_range), needs_scientific(&y_range)),
        log: (x.log, y.log),
        font_px,
    };
    match (x.log, y.log) {
        (false, false) => draw(area, &labels, x_range, y_range, &shown),
        (true, false) => draw(area, &labels, log_axis(x_range), y_range, &shown),
        (false, true) => draw(area, &labels, x_range, log_axis(y_range), &shown),
        (true, true) => draw(area, &labels, log_axis(x_range), log_axis(y_range), &shown),
    }
}

/// A logarithmic axis over `range`, with about [`LOG_TICKS`] labelled ticks: at 1, 2, 3 and 5
/// times the powers of ten over two decades or less (at every digit where fewer than two of
/// those fall inside), at 1 and 3 times them up to four, at the powers of ten (every other,
/// every third, ...) beyond; its light grid lines at every digit up to four decades. plotters'
/// own ticks start at the first power of ten inside the range, so that a span below it has
/// none.
fn log_axis(range: Range<f64>) -> WithKeyPoints<LogCoord<f64>> {
    let (low, high) = (range.start.log10().floor(), range.end.log10().ceil());
    let decades = (range.end / range.start).log10();
    let every = (decades / LOG_TICKS).ceil().max(1.0) as usize;
    let multiples = |digits: &[f64], every: usize| -> Vec<f64> {
        let powers = (low as i32..=high as i32).step_by(every).map(|e| match e {
            // a power of ten up to 1e22 is exact, so m / 10^-e is the decimal m e, rounded once
            0.. => (10f64.powi(e), 1.0),
            _ => (1.0, 10f64.powi(-e)),
        });
        powers
            .flat_map(|(up, down)| digits.iter().map(move |m| m * up / down))
            .filter(|v| range.contains(v))
            .collect()
    };
    let digits = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
    let light = if decades <= 4.0 {
        multiples(&digits, 1)
    } else {
        multiples(&[1.0], 1)
    };
    let labelled = match decades {
        ..=2.0 => match multiples(&[1.0, 2.0, 3.0, 5.0], 1) {
            few if few.len() < 2 => multiples(&digits, 1),
            ticks => ticks,
        },
        ..=4.0 => multiples(&[1.0, 3.0], 1),
        _ => multiples(&[1.0], every),
    };
    range
        .clone()
        .log_scale()
        .with_key_points(labelled)
        .with_light_points(light)
}

/// About as many labelled ticks as a log axis gets over many decades.
const LOG_TICKS: f64 = 8.0;

/// The texts of a chart, whether each axis's ticks need scientific notation and is
/// logarithmic, and the font size.
struct Labels<'a> {
    title: &'a str,
    x: &'a str,
    y: &'a str,
    scientific: (bool, bool),
    log: (bool, bool),
    font_px: f64,
}

/// A tick's text: scientific where asked.
fn tick_text(v: f64, scientific: bool) -> String {
    if scientific {
        format!("{v:.1e}")
    } else {
        format!("{v}")
    }
}

/// A point drawn, with the half-height of its error bar (0: none).
#[derive(Clone, Copy, Debug)]
struct Point {
    x: f64,
    y: f64,
    error: f64,
}

/// A series with at most this many points is drawn with a marker at each.
const MARKED_POINTS: usize = 12;

fn draw<X, Y>(
    area: &Area,
    labels: &Labels,
    x_range: X,
    y_range: Y,
    series: &[(&str, Vec<Point>)],
) -> Result<(), Box<dyn std::error::Error>>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let font_px = labels.font_px;
    // the legend goes right of the data, in a margin as wide as its longest name; a lone
    // series is the chart's title and needs none
    let legend = if series.len() > 1 { series } else { &[] };
    let text_style = TextStyle::from((FAMILY, font_px).into_font());
    let mut longest = 0;
    for (name, _) in legend {
        longest = longest.max(area.estimate_text_size(name, &text_style)?.0);
    }
    let legend_px = if legend.is_empty() {
        0.0
    } else {
        f64::from(longest) + 3.5 * font_px
    };
    let mut chart = ChartBuilder::on(area)
        .caption(labels.title, (FAMILY, 1.3 * font_px))
        .margin(font_px)
        .margin_right(font_px + legend_px)
        .x_label_area_size(3.0 * font_px)
        .y_label_area_size(4.5 * font_px)
        .build_cartesian_2d(x_range, y_range)?;
    let x_text = |v: &f64| tick_text(*v, labels.scientific.0);
    let y_text = |v: &f64| tick_text(*v, labels.scientific.1);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(labels.x)
        .y_desc(labels.y)
        .label_style((FAMILY, font_px))
        .axis_desc_style((FAMILY, font_px));
    // plotters' own tick text rounds tiny or huge values (a kinetic energy of 1e-5 J) to "0.0".
    if labels.scientific.0 || labels.log.0 {
        mesh.x_label_formatter(&x_text);
    }
    if labels.scientific.1 || labels.log.1 {
        mesh.y_label_formatter(&y_text);
    }
    mesh.draw()?;
    for (i, (_, points)) in series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart.draw_series(LineSeries::new(
            points.iter().map(|p| (p.x, p.y)),
            color.stroke_width(2),
        ))?;
        if points.len() <= MARKED_POINTS {
            let marker = |p: &Point| Circle::new((p.x, p.y), 4, color.filled());
            chart.draw_series(points.iter().map(marker))?;
        }
        let bar = |p: &Point| {
            let ends = (p.y - p.error, p.y + p.error);
            ErrorBar::new_vertical(p.x, ends.0, p.y, ends.1, color.stroke_width(2), 10)
        };
        chart.draw_series(points.iter().filter(|p| p.error > 0.0).map(bar))?;
    }
    // plotters clips its own legend to the data's area: drawn here beside it instead
    let (right, top) = {
        let (x_px, y_px) = chart.plotting_area().get_pixel_range();
        (x_px.end, y_px.start)
    };
    let (left, above) = area.get_base_pixel();
    let line_px = (1.5 * font_px) as i32;
    for (i, (name, _)) in legend.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        // the area draws in its own pixels: the plotting area's range is the backend's
        let (x, y) = (
            right - left + font_px as i32,
            top - above + line_px * i as i32 + line_px / 2,
        );
        area.draw(&PathElement::new(
            [(x, y), (x + 2 * font_px as i32, y)],
            color.stroke_width(2),
        ))?;
        let style = text_style.pos(Pos::new(HPos::Left, VPos::Center));
        area.draw_text(name, &style, (x + (2.5 * font_px) as i32, y))?;
    }
    Ok(())
}

/// Whether ticks over `range` need scientific notation: spans below 0.01 or values of 1e5 or
/// more.
fn needs_scientific(range: &Range<f64>) -> bool {
    let largest = range.start.abs().max(range.end.abs());
    range.end - range.start < 1e-2 || largest >= 1e5
}

/// The span of `values` with 5 % margins; `0..1` when empty, widened when flat.
fn padded(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo > hi {
        return 0.0..1.0;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    lo - pad..hi + pad
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ticks of a log axis over `range`, written as `{:e}` writes them.
    fn ticks(range: Range<f64>) -> Vec<String> {
        let axis = log_axis(range);
        axis.bold_points()
            .iter()
            .map(|v| format!("{v:e}"))
            .collect()
    }

    #[test]
    fn a_log_axis_has_its_ticks_below_its_first_power_of_ten_too() {
        // a tolerance study's span, 3.3e-9 to 3e-8 m with its margins
        assert_eq!(
            ticks(2.9e-9..3.4e-8),
            ["3e-9", "5e-9", "1e-8", "2e-8", "3e-8"]
        );
        assert_eq!(
            ticks(0.25..6.0),
            ["3e-1", "5e-1", "1e0", "2e0", "3e0", "5e0"]
        );
        // fewer than two of 1, 2, 3 and 5 inside: every digit
        assert_eq!(ticks(1.5e3..2.5e3), ["2e3"]);
        assert_eq!(ticks(3.5..4.5), ["4e0"]);
        assert_eq!(log_axis(2.9e-9..3.4e-8).light_points().len(), 10);
        // more decades, fewer ticks a decade
        assert_eq!(
            ticks(0.9..900.0),
            ["1e0", "3e0", "1e1", "3e1", "1e2", "3e2"]
        );
        assert_eq!(ticks(5e-13..2e-3).len(), 5);
    }
}
