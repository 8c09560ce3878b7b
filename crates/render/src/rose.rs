//! Rose diagrams: a distribution over orientation as filled sectors, and a second quantity by
//! orientation as a line, on polar axes of a dimensionless radius (1 is the reference circle),
//! drawn with plotters and the embedded DejaVu font.

use std::f64::consts::TAU;

use image::RgbaImage;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::RenderError;
use crate::plot::{Area, FAMILY, FONT, bitmap};

/// What a rose diagram draws. Angles are in radians, counterclockwise from the right of the
/// figure; radii are dimensionless.
#[derive(Clone, Copy, Debug)]
pub struct RoseChart<'a> {
    /// The title above it.
    pub title: &'a str,
    /// The filled sectors: `[from, to]` angles and the radius.
    pub sectors: &'a [([f64; 2], f64)],
    /// The line: `(angle, radius)` points, joined in order of angle round the circle; a
    /// non-finite radius leaves a gap.
    pub line: &'a [(f64, f64)],
    /// Directions drawn as dashed rays from the centre to the rim.
    pub directions: &'a [f64],
    /// The legend's names of the sectors, the line, the directions and the circle of radius 1
    /// (an empty name leaves its entry out; a name may have several lines).
    pub legend: [&'a str; 4],
    /// Texts round the rim, `(angle, text)`, each with a spoke of the grid.
    pub rim: &'a [(f64, String)],
    /// Lines of text below the legend (the values the figure states); the parts after a tab
    /// start at one column.
    pub notes: &'a [String],
    /// Lines of text below the axes.
    pub caption: &'a [String],
}

/// The sectors' fill and edge, the line's and the directions' colours.
const SAND: RGBColor = RGBColor(0xe8, 0xc9, 0x8a);
const SAND_EDGE: RGBColor = RGBColor(0xa8, 0x7a, 0x48);
const LINE: RGBColor = RGBColor(0x1f, 0x77, 0xb4);
const DIRECTION: RGBColor = RGBColor(0xd6, 0x27, 0x28);
const GRID: RGBColor = RGBColor(0xc8, 0xc8, 0xc8);
const INK: RGBColor = RGBColor(0x20, 0x20, 0x20);

/// Draws `chart` into an image of `size` (width, height) pixels: the title on top, the polar
/// axes on the left, the legend and the notes on the right, the caption below. The radial axis
/// reaches the largest radius drawn, and at least 1.
pub fn rose(chart: &RoseChart, size: (u32, u32)) -> Result<RgbaImage, RenderError> {
    FONT.clone().map_err(RenderError::Plot)?;
    let (w, h) = size;
    if w < 200 || h < 200 {
        return Err(RenderError::Plot(format!(
            "a rose of {w}x{h} pixels: too small to draw"
        )));
    }
    bitmap(size, |root| draw(root, chart, size))
}

/// The step of the rings: about four of them out to `r_max`, at 0.25, 0.5, 1, 2... apart.
fn ring_step(r_max: f64) -> f64 {
    let mut step = 0.25;
    while r_max / step > 4.5 {
        step *= 2.0;
    }
    step
}

fn draw(
    area: &Area,
    chart: &RoseChart,
    (w, h): (u32, u32),
) -> Result<(), Box<dyn std::error::Error>> {
    let font = (f64::from(h) / 42.0).clamp(13.0, 30.0);
    let text = |scale: f64| TextStyle::from((FAMILY, scale * font).into_font()).color(&INK);
    let line_px = 1.45 * font;

    area.draw_text(
        chart.title,
        &text(1.25).pos(Pos::new(HPos::Center, VPos::Top)),
        ((w / 2) as i32, (0.8 * font) as i32),
    )?;
    let top = 3.2 * font;
    let bottom = f64::from(h) - (chart.caption.len() as f64 * line_px + 1.2 * font);
    for (k, caption) in chart.caption.iter().enumerate() {
        let y = bottom + 0.6 * font + k as f64 * line_px;
        area.draw_text(caption, &text(0.85), (font as i32, y as i32))?;
    }

    // The axes: a disc in a square left, its rim texts round it.
    let side = (bottom - top).min(0.62 * f64::from(w)).max(10.0 * font);
    let centre = (font + 0.5 * side, top + 0.5 * side);
    let radius_px = 0.5 * side - 2.6 * font;
    let largest = chart
        .sectors
        .iter()
        .map(|s| s.1)
        .chain(chart.line.iter().map(|p| p.1))
        .filter(|r| r.is_finite())
        .fold(1.0, f64::max);
    let step = ring_step(largest);
    let r_max = (largest / step).ceil() * step;
    let at = |angle: f64, r: f64| -> (i32, i32) {
        let rho = radius_px * r / r_max;
        (
            (centre.0 + rho * angle.cos()).round() as i32,
            (centre.1 - rho * angle.sin()).round() as i32,
        )
    };
    let arc = |from: f64, to: f64, r: f64| -> Vec<(i32, i32)> {
        // a point a degree at most apart
        let n = ((to - from).abs() / TAU * 360.0).ceil().max(1.0) as usize;
        (0..=n)
            .map(|k| at(from + (to - from) * k as f64 / n as f64, r))
            .collect()
    };

    for &([from, to], r) in chart.sectors {
        if r.is_finite() && r > 0.0 {
            let mut outline = vec![at(0.0, 0.0)];
            outline.extend(arc(from, to, r));
            area.draw(&Polygon::new(outline.clone(), SAND.filled()))?;
            outline.push(at(0.0, 0.0));
            area.draw(&PathElement::new(outline, SAND_EDGE.stroke_width(1)))?;
        }
    }
    // The grid over the sectors, light, so that their radii can be read against it.
    let mut ring = step;
    while ring <= r_max + 1e-9 {
        let style = if (ring - 1.0).abs() < 1e-9 {
            INK.stroke_width(2)
        } else {
            GRID.stroke_width(1)
        };
        area.draw(&PathElement::new(arc(0.0, TAU, ring), style))?;
        let label = format!("{}", (ring * 100.0).round() / 100.0);
        let angle = -12f64.to_radians();
        let style = text(0.7).color(&RGBColor(0x60, 0x60, 0x60));
        let (x, y) = at(angle, ring);
        // on a white ground, so that it reads over a sector
        let (tw, th) = area.estimate_text_size(&label, &style)?;
        let corner = (x + 3, y + 2);
        area.draw(&Rectangle::new(
            [
                (corner.0 - 2, corner.1 - 1),
                (corner.0 + tw as i32 + 2, corner.1 + th as i32 + 1),
            ],
            WHITE.filled(),
        ))?;
        area.draw_text(&label, &style.pos(Pos::new(HPos::Left, VPos::Top)), corner)?;
        ring += step;
    }
    for (angle, label) in chart.rim {
        area.draw(&PathElement::new(
            [at(0.0, 0.0), at(*angle, r_max)],
            GRID.stroke_width(1),
        ))?;
        let (x, y) = at(*angle, r_max);
        let (dx, dy) = (angle.cos(), -angle.sin());
        let anchor = Pos::new(
            match dx {
                d if d > 0.3 => HPos::Left,
                d if d < -0.3 => HPos::Right,
                _ => HPos::Center,
            },
            match dy {
                d if d > 0.3 => VPos::Top,
                d if d < -0.3 => VPos::Bottom,
                _ => VPos::Center,
            },
        );
        let gap = 0.5 * font;
        let place = (
            (f64::from(x) + gap * dx) as i32,
            (f64::from(y) + gap * dy) as i32,
        );
        area.draw_text(label, &text(0.8).pos(anchor), place)?;
    }
    for &angle in chart.directions {
        area.draw(&DashedPathElement::new(
            [at(0.0, 0.0), at(angle, r_max)],
            (0.6 * font) as u32,
            (0.4 * font) as u32,
            DIRECTION.stroke_width(3),
        ))?;
    }
    // The line, joined round the circle in order of angle, broken where a radius is missing.
    let mut points: Vec<(f64, f64)> = chart
        .line
        .iter()
        .map(|&(a, r)| (a.rem_euclid(TAU), r))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(&first) = points.first() {
        points.push((first.0 + TAU, first.1));
    }
    for pair in points.windows(2) {
        let [(a, ra), (b, rb)] = [pair[0], pair[1]];
        if ra.is_finite() && rb.is_finite() {
            area.draw(&PathElement::new(
                [at(a, ra), at(b, rb)],
                LINE.stroke_width(3),
            ))?;
        }
    }
    for &(a, r) in chart.line.iter().filter(|p| p.1.is_finite()) {
        area.draw(&Circle::new(at(a, r), (0.25 * font) as i32, LINE.filled()))?;
    }

    // The legend and the notes, right of the axes.
    let x0 = (font + side + 1.5 * font) as i32;
    let key = (2.2 * font) as i32;
    let mut y = top + 0.5 * font;
    let symbol = |entry: usize, x: i32, y: i32| -> Result<(), Box<dyn std::error::Error>> {
        let dashed = (0.6 * font) as u32;
        match entry {
            0 => {
                let half = (0.45 * font) as i32;
                let corners = [(x, y - half), (x + key, y + half)];
                area.draw(&Rectangle::new(corners, SAND.filled()))?;
                area.draw(&Rectangle::new(corners, SAND_EDGE.stroke_width(1)))?;
            }
            1 => {
                area.draw(&PathElement::new(
                    [(x, y), (x + key, y)],
                    LINE.stroke_width(3),
                ))?;
                let dot = (0.25 * font) as i32;
                area.draw(&Circle::new((x + key / 2, y), dot, LINE.filled()))?;
            }
            2 => area.draw(&DashedPathElement::new(
                [(x, y), (x + key, y)],
                dashed,
                2 * dashed / 3,
                DIRECTION.stroke_width(3),
            ))?,
            _ => area.draw(&PathElement::new(
                [(x, y), (x + key, y)],
                INK.stroke_width(2),
            ))?,
        }
        Ok(())
    };
    for (entry, name) in chart.legend.iter().enumerate() {
        if name.is_empty() {
            continue;
        }
        symbol(entry, x0, y as i32)?;
        let style = text(0.9).pos(Pos::new(HPos::Left, VPos::Center));
        for line in name.lines() {
            area.draw_text(line, &style, (x0 + key + (0.6 * font) as i32, y as i32))?;
            y += 0.9 * line_px;
        }
        y += 0.35 * line_px;
    }
    y += line_px;
    // a note's text after a tab starts at one column for all
    let mut column = 0;
    for note in chart.notes {
        if let Some((head, _)) = note.split_once('\t') {
            column = column.max(area.estimate_text_size(head, &text(0.9))?.0);
        }
    }
    let column = x0 + column as i32 + font as i32;
    for note in chart.notes {
        match note.split_once('\t') {
            Some((head, tail)) => {
                area.draw_text(head, &text(0.9), (x0, y as i32))?;
                area.draw_text(tail, &text(0.9), (column, y as i32))?;
            }
            None => area.draw_text(note, &text(0.9), (x0, y as i32))?,
        }
        y += line_px;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_are_about_four_round_numbers_apart() {
        assert_eq!(ring_step(1.0), 0.25);
        assert_eq!(ring_step(1.2), 0.5);
        assert_eq!(ring_step(3.0), 1.0);
        assert_eq!(ring_step(7.0), 2.0);
    }

    #[test]
    fn a_sector_is_drawn_towards_its_angle() {
        // The mean x of the sand pixels of one sector of radius 1 (the legend names none, so
        // that its swatch is not drawn), and their number.
        let drawn = |angle: f64| {
            let sectors = [([angle - 0.2, angle + 0.2], 1.0)];
            let chart = RoseChart {
                title: "a rose",
                sectors: &sectors,
                line: &[],
                directions: &[],
                legend: ["", "", "", "1"],
                rim: &[],
                notes: &[],
                caption: &[],
            };
            let image = rose(&chart, (800, 600)).unwrap();
            assert_eq!(image.dimensions(), (800, 600));
            let sand = image
                .enumerate_pixels()
                .filter(|(_, _, p)| p.0[..3] == [SAND.0, SAND.1, SAND.2])
                .map(|(x, _, _)| f64::from(x));
            let (n, sum) = sand.fold((0.0, 0.0), |(n, s), x| (n + 1.0, s + x));
            (sum / n, n)
        };
        let (right, left) = (drawn(0.0), drawn(std::f64::consts::PI));
        assert!(right.0 > left.0, "{right:?} {left:?}");
        assert!(left.1 > 1000.0 && (left.1 - right.1).abs() < 0.1 * left.1);
        let empty = RoseChart {
            title: "",
            sectors: &[],
            line: &[],
            directions: &[],
            legend: [""; 4],
            rim: &[],
            notes: &[],
            caption: &[],
        };
        assert!(rose(&empty, (100, 100)).is_err());
        assert!(rose(&empty, (400, 300)).is_ok());
    }
}
