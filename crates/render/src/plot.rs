//! Line plots of time series, drawn with plotters and the embedded DejaVu font.

use std::path::Path;
use std::sync::LazyLock;

use plotters::prelude::*;

use crate::{RenderError, save_png};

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

/// Draws the named `series` of `(x, y)` points as lines with a legend and writes a PNG of
/// `size` (width, height) pixels to `path`. Axes span the finite points (NaNs are skipped).
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    size: (u32, u32),
) -> Result<(), RenderError> {
    FONT.clone().map_err(RenderError::Plot)?;
    let (w, h) = size;
    if w == 0 || h == 0 {
        return Err(RenderError::Plot(format!("size {w}x{h} is empty")));
    }
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    draw(&mut rgb, title, x_label, y_label, series, size)
        .map_err(|e| RenderError::Plot(e.to_string()))?;
    let rgba = image::DynamicImage::ImageRgb8(
        image::RgbImage::from_raw(w, h, rgb).expect("buffer sized for the plot"),
    )
    .into_rgba8();
    save_png(&rgba, path)
}

fn draw(
    rgb: &mut [u8],
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    size: (u32, u32),
) -> Result<(), Box<dyn std::error::Error>> {
    let finite = || {
        series
            .iter()
            .flat_map(|(_, points)| points.iter().copied())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let x_range = padded(finite().map(|p| p.0));
    let y_range = padded(finite().map(|p| p.1));
    let (x_scientific, y_scientific) = (needs_scientific(&x_range), needs_scientific(&y_range));
    let font_px = (f64::from(size.1) / 30.0).clamp(12.0, 32.0);

    let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 1.3 * font_px))
        .margin(font_px)
        .x_label_area_size(3.0 * font_px)
        .y_label_area_size(4.5 * font_px)
        .build_cartesian_2d(x_range, y_range)?;
    let scientific = |v: &f64| format!("{v:.1e}");
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .label_style((FAMILY, font_px))
        .axis_desc_style((FAMILY, font_px));
    // plotters' own tick text rounds tiny or huge values (a kinetic energy of 1e-5 J) to "0.0".
    if x_scientific {
        mesh.x_label_formatter(&scientific);
    }
    if y_scientific {
        mesh.y_label_formatter(&scientific);
    }
    mesh.draw()?;
    for (i, (name, points)) in series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                points
                    .iter()
                    .copied()
                    .filter(|(x, y)| x.is_finite() && y.is_finite()),
                color.stroke_width(2),
            ))?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, font_px))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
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
