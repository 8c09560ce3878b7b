//! What is drawn on the image after read-back: labels and the scale bar.

use image::RgbaImage;

use crate::{Label, ScaleBar, palette, text};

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
