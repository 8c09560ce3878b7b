//! Figures composed of rendered panels.

use image::{Rgba, RgbaImage};

use crate::text;

/// Space in pixels around and between panels.
pub const GAP: u32 = 8;

/// Height in pixels of the label band above each panel of cell height `cell_height`.
pub fn label_height(cell_height: u32) -> u32 {
    (cell_height / 12).clamp(16, 48)
}

/// Columns of an evolution figure of `count` panels of `panel` (width, height) pixels: one
/// for panels at least twice as wide as high (a 2D pile far wider than high reads best
/// stacked, as in the paper's figure 3); otherwise three, but two for four panels (two rows
/// of two rather than three and one).
pub fn evolution_columns(panel: (u32, u32), count: usize) -> u32 {
    match (panel.0 >= 2 * panel.1, count) {
        (true, _) => 1,
        (false, 4) => 2,
        (false, _) => 3,
    }
}

/// Pixel size of [`evolution`]'s figure for `count` panels of at most `panel` (width, height)
/// laid out in `columns` columns: `columns` is clamped to `1..=count`, and each cell is a
/// label band of [`label_height`] above a panel, with [`GAP`] around every cell.
pub fn evolution_size(panel: (u32, u32), count: usize, columns: u32) -> (u32, u32) {
    let count = u32::try_from(count).unwrap_or(u32::MAX);
    let columns = columns.clamp(1, count.max(1));
    let rows = count.div_ceil(columns);
    let (w, h) = panel;
    (
        columns * w + (columns + 1) * GAP,
        rows * (h + label_height(h)) + (rows + 1) * GAP,
    )
}

/// Composes `panels` (label, image), row by row in `columns` columns, on a white figure; each
/// label (e.g. `"(a) t = 0.00 s"`) is written above its panel, and the `caption`, when given,
/// in a band of its own below them all. Panels of different sizes sit top-left in cells of
/// the largest size; the figure's size is [`evolution_size`], and a label band more with a
/// caption.
pub fn evolution(panels: &[(String, RgbaImage)], columns: u32, caption: Option<&str>) -> RgbaImage {
    let cell_w = panels.iter().map(|(_, p)| p.width()).max().unwrap_or(0);
    let cell_h = panels.iter().map(|(_, p)| p.height()).max().unwrap_or(0);
    let columns = columns.clamp(1, (panels.len() as u32).max(1));
    let (w, mut h) = evolution_size((cell_w, cell_h), panels.len(), columns);
    let band = label_height(cell_h);
    let size = 0.75 * band as f32;
    if caption.is_some() {
        h += band + GAP;
    }
    let mut figure = RgbaImage::from_pixel(w, h, Rgba([255, 255, 255, 255]));
    if let Some(caption) = caption {
        let y = h - GAP - band;
        let grey = [0.1, 0.1, 0.1, 1.0];
        text::draw(
            &mut figure,
            caption,
            GAP as f32,
            y as f32 + 0.5 * (band as f32 - size),
            size,
            grey,
        );
    }
    for (i, (label, panel)) in (0u32..).zip(panels) {
        let x = GAP + (i % columns) * (cell_w + GAP);
        let y = GAP + (i / columns) * (cell_h + band + GAP);
        text::draw(
            &mut figure,
            label,
            x as f32,
            y as f32 + 0.5 * (band as f32 - size),
            size,
            [0.0, 0.0, 0.0, 1.0],
        );
        image::imageops::overlay(&mut figure, panel, i64::from(x), i64::from(y + band));
    }
    figure
}
