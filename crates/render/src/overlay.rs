//! What is drawn on the image after read-back: labels, the scale bar and the key.

use image::RgbaImage;

use crate::{Key, Label, ScaleBar, palette, text};

/// Draws every label at its pixel position.
pub(crate) fn draw_labels(img: &mut RgbaImage, labels: &[Label]) {
    for label in labels {
        text::draw(img, &label.text, label.x, label.y, label.size, label.color);
    }
}

/// Draws `bar` in the bottom-left corner, `world_per_px` world units to a pixel, in black or
/// white, whichever stands out against `background`.
pub(crate) fn draw_scale_bar(
    img: &mut RgbaImage,
    bar: &ScaleBar,
    world_per_px: f32,
    background: [f32; 4],
) {
    let (w, h) = (img.width() as f32, img.height() as f32);
    let short = w.min(h);
    let margin = (0.03 * short).max(6.0);
    let thickness = (0.008 * short).max(2.0).round();
    let size = (0.035 * short).max(10.0);
    let length = bar.length / world_per_px;
    let luminance = 0.2126 * background[0] + 0.7152 * background[1] + 0.0722 * background[2];
    let color = if luminance > 0.18 {
        [0.0, 0.0, 0.0, 1.0]
    } else {
        [1.0, 1.0, 1.0, 1.0]
    };
    let ink = palette::to_srgb8(color);
    let (x0, y1) = (margin, h - margin);
    let y0 = y1 - thickness;
    // Pixel columns partly covered by the bar's ends are blended, so sub-pixel lengths show.
    for py in y0 as i64..y1 as i64 {
        for px in x0.floor() as i64..(x0 + length).ceil() as i64 {
            let left = (px as f32).max(x0);
            let right = (px as f32 + 1.0).min(x0 + length);
            text::blend(img, px, py, ink, right - left);
        }
    }
    let label_x = x0 + 0.5 * (length - text::width(&bar.label, size));
    text::draw(
        img,
        &bar.label,
        label_x.max(0.0),
        y0 - 0.3 * thickness - size,
        size,
        color,
    );
}

/// Draws `key` in the top-right corner: its title, then a colour bar with its ends labelled
/// below it, or each line width with its label beside it.
pub(crate) fn draw_key(img: &mut RgbaImage, key: &Key) {
    let (w, h) = (img.width() as f32, img.height() as f32);
    let short = w.min(h);
    let (margin, size) = ((0.03 * short).max(6.0), (0.03 * short).max(10.0));
    let black = [0.0, 0.0, 0.0, 1.0];
    let (length, right) = (0.22 * w, w - margin);
    let left = right - length;
    let title = match key {
        Key::Colors { title, .. } | Key::Widths { title, .. } => title,
    };
    text::draw(img, title, left, margin, size, black);
    let top = margin + 1.4 * size;
    match key {
        Key::Colors { colors, ends, .. } => {
            let thickness = (0.6 * size).round();
            let band = length / colors.len().max(1) as f32;
            for (k, color) in colors.iter().enumerate() {
                let x0 = left + band * k as f32;
                fill(img, [x0, top], [x0 + band, top + thickness], *color);
            }
            let y = top + thickness + 0.2 * size;
            text::draw(img, &ends[0], left, y, 0.8 * size, black);
            let high = right - text::width(&ends[1], 0.8 * size);
            text::draw(img, &ends[1], high, y, 0.8 * size, black);
        }
        Key::Widths { lines, color, .. } => {
            let line_length = 0.3 * length;
            for (k, (width, label)) in lines.iter().enumerate() {
                let y = top + 1.3 * size * k as f32 + 0.5 * size;
                let half = 0.5 * width.max(1.0);
                fill(
                    img,
                    [left, y - half],
                    [left + line_length, y + half],
                    *color,
                );
                let x = left + line_length + 0.5 * size;
                text::draw(img, label, x, y - 0.4 * size, 0.8 * size, black);
            }
        }
    }
}

/// Fills the pixels of the box from `lo` to `hi` (pixels, partly covered ones blended) with
/// `color` (linear RGBA).
fn fill(img: &mut RgbaImage, lo: [f32; 2], hi: [f32; 2], color: [f32; 4]) {
    let ink = palette::to_srgb8(color);
    for py in lo[1].floor() as i64..hi[1].ceil() as i64 {
        let rows = (py as f32 + 1.0).min(hi[1]) - (py as f32).max(lo[1]);
        for px in lo[0].floor() as i64..hi[0].ceil() as i64 {
            let columns = (px as f32 + 1.0).min(hi[0]) - (px as f32).max(lo[0]);
            text::blend(img, px, py, ink, rows * columns);
        }
    }
}
