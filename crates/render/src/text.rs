//! Text rasterised on the CPU with the embedded DejaVu Sans, so no system font is needed.

use std::sync::LazyLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use image::RgbaImage;

use crate::palette;

static FONT: LazyLock<FontRef<'static>> = LazyLock::new(|| {
    FontRef::try_from_slice(dejavu::sans::regular()).expect("the embedded DejaVu Sans parses")
});

/// Advance width in pixels of `text` at line height `size`.
pub(crate) fn width(text: &str, size: f32) -> f32 {
    let font = FONT.as_scaled(PxScale::from(size));
    let mut caret = 0.0;
    let mut previous = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = previous {
            caret += font.kern(p, id);
        }
        caret += font.h_advance(id);
        previous = Some(id);
    }
    caret
}

/// Draws one line of `text` with its top-left corner at `(x, y)` pixels, line height `size`
/// pixels, in a linear RGBA colour blended over the image.
pub(crate) fn draw(img: &mut RgbaImage, text: &str, x: f32, y: f32, size: f32, color: [f32; 4]) {
    let scale = PxScale::from(size);
    let font = FONT.as_scaled(scale);
    let ink = palette::to_srgb8(color);
    let baseline = y + font.ascent();
    let mut caret = x;
    let mut previous = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = previous {
            caret += font.kern(p, id);
        }
        previous = Some(id);
        let glyph = id.with_scale_and_position(scale, point(caret, baseline));
        caret += font.h_advance(id);
        let Some(outline) = FONT.outline_glyph(glyph) else {
            continue; // blanks have no outline
        };
        let bounds = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let px = bounds.min.x as i64 + i64::from(gx);
            let py = bounds.min.y as i64 + i64::from(gy);
            blend(img, px, py, ink, coverage);
        });
    }
}

/// Blends an sRGB colour with coverage `coverage` over pixel `(x, y)`, if it is inside.
pub(crate) fn blend(img: &mut RgbaImage, x: i64, y: i64, ink: image::Rgba<u8>, coverage: f32) {
    let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) else {
        return;
    };
    let Some(dst) = img.get_pixel_mut_checked(x, y) else {
        return;
    };
    let a = coverage.clamp(0.0, 1.0) * f32::from(ink[3]) / 255.0;
    for k in 0..3 {
        dst[k] = (f32::from(dst[k]) * (1.0 - a) + f32::from(ink[k]) * a).round() as u8;
    }
    dst[3] = (f32::from(dst[3]) * (1.0 - a) + 255.0 * a).round() as u8;
}
