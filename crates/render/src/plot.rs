//! Line plots of time series, drawn with plotters and the embedded DejaVu font.

use std::sync::LazyLock;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use image::RgbaImage;

use crate::RenderError;

/// Family name the embedded font is registered under in plotters.
const FAMILY: &str = "sans-serif";

/// plotters looks fonts up by name; this registers DejaVu Sans once per process.
static FONT: LazyLock<Result<(), String>> = LazyLock::new(|| {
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
    fn range(&self, values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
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
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let font_px = (f64::from(h) / rows as f64 / 30.0).clamp(12.0, 32.0);
        for (area, chart) in root.split_evenly((rows, columns)).iter().zip(charts) {
            draw_chart(area, chart, font_px).map_err(plot_error)?;
        }
        root.present().map_err(plot_error)?;
    }
    let rgb = image::RgbImage::from_raw(w, h, rgb).expect("buffer sized for the plot");
    Ok(image::DynamicImage::ImageRgb8(rgb).into_rgba8())
}

fn plot_error(e: impl std::fmt::Display) -> RenderError {
    RenderError::Plot(e.to_string())
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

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
        (true, false) => draw(area, &labels, x_range.log_scale(), y_range, &shown),
        (false, true) => draw(area, &labels, x_range, y_range.log_scale(), &shown),
        (true, true) => draw(
            area,
            &labels,
            x_range.log_scale(),
            y_range.log_scale(),
            &shown,
        ),
    }
}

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

/// A tick's text: scientific where asked; on a log axis, only at 1, 2, 3 and 5 times a power of
/// ten (plotters puts a tick at every digit, whose texts run into each other).
fn tick_text(v: f64, scientific: bool, log: bool) -> String {
    let mantissa = v / 10f64.powf(v.log10().floor());
    if log
        && ![1.0, 2.0, 3.0, 5.0, 10.0]
            .iter()
            .any(|m| (mantissa - m).abs() < 1e-6 * m)
    {
        String::new()
    } else if scientific {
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
    let x_text = |v: &f64| tick_text(*v, labels.scientific.0, labels.log.0);
    let y_text = |v: &f64| tick_text(*v, labels.scientific.1, labels.log.1);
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
fn needs_scientific(range: &std::ops::Range<f64>) -> bool {
    let largest = range.start.abs().max(range.end.abs());
    range.end - range.start < 1e-2 || largest >= 1e5
}

/// The span of `values` with 5 % margins; `0..1` when empty, widened when flat.
fn padded(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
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
