//! The flanks of the pile drawn on its final figure: [`Slope`] and [`draw_slopes`].

use talus_render::{Frame, Label, Segment, Triangle, palette};

use super::draw::WALL_PX;
use super::{Framing, label, to_f32};

/// A flank of the pile: its fitted segment (m), its angle and the angle's standard error
/// (degrees), its foot, its top and the heights of its fit window (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slope {
    /// The segment's ends.
    pub line: [[f64; 3]; 2],
    /// The angle of repose.
    pub angle_deg: f64,
    /// The standard error of the fitted angle; NaN where no line was fitted (a layer).
    pub se_deg: f64,
    /// The foot, on the side's base.
    pub foot: [f64; 3],
    /// The side's top, on the axis.
    pub top: [f64; 3],
    /// The heights between which the flank is fitted (20 % and 80 % of the side's).
    pub window: [f64; 2],
}

/// A flank this steep or steeper stands (a wet block or column) rather than slopes.
const STANDING_DEG: f64 = 80.0;

/// Width of the fitted flank lines (pixels).
const SLOPE_PX: f64 = 4.0;

/// Draws the flanks on `frame`: each fitted line, its fit window shaded, its foot marked on
/// the floor, labelled with its angle and standard error beside it (in the corners of a
/// perspective view), and the pile's height marked on the axis.
pub fn draw_slopes(
    frame: &mut Frame,
    framing: &Framing,
    left: Option<Slope>,
    right: Option<Slope>,
) {
    let pens = Pens::new(frame);
    for (name, slope, corner) in [
        ("left", left, 0.5 * pens.size),
        ("right", right, 0.6 * frame.width as f32),
    ] {
        match slope {
            Some(s) => draw_flank(frame, framing, &pens, name, &s, corner),
            None => frame.labels.push(Label {
                color: pens.blue,
                ..label(
                    format!("{name}: no flank"),
                    corner,
                    3.0 * pens.size,
                    pens.size,
                )
            }),
        }
    }
    draw_height(frame, framing, &pens, left, right);
}

/// The colours of the flanks' drawing, and the size of its labels (pixels).
struct Pens {
    size: f32,
    /// The flanks' lines and labels, and their fit windows' shade.
    blue: [f32; 4],
    shade: [f32; 4],
    /// The foot's tick and the height's mark.
    ink: [f32; 4],
}

impl Pens {
    /// The pens of `frame`, the labels' size set by its height.
    fn new(frame: &Frame) -> Pens {
        let blue = palette::srgb(0x1f, 0x3f, 0xbf);
        let mut shade = blue;
        shade[3] = 0.12;
        Pens {
            size: (frame.height as f32 / 24.0).max(12.0),
            blue,
            shade,
            ink: palette::srgb(0x20, 0x20, 0x20),
        }
    }
}

/// Draws the flank `s` of the side `name`: its line, its foot's tick, its fit window and its
/// label, beside the line in 2D, at `corner` (pixels from the left) in the 3D views.
fn draw_flank(
    frame: &mut Frame,
    framing: &Framing,
    pens: &Pens,
    name: &str,
    s: &Slope,
    corner: f32,
) {
    let (size, up) = (pens.size, framing.up);
    let (a, b) = (to_f32(s.line[0]), to_f32(s.line[1]));
    let segment = |a: [f32; 3], b: [f32; 3], px: f64, color| Segment {
        a,
        b,
        width: framing.pixels(px),
        color,
    };
    frame.segments.push(segment(a, b, SLOPE_PX, pens.blue));
    // the foot: a tick across the floor
    let tick = framing.pixels(8.0);
    let mut foot = to_f32(s.foot);
    let mut above = foot;
    foot[up] -= tick;
    above[up] += 2.0 * tick;
    frame.segments.push(segment(foot, above, WALL_PX, pens.ink));
    let text = if s.angle_deg >= STANDING_DEG {
        format!("{name}: standing block ({:.0}\u{b0} flank)", s.angle_deg)
    } else if s.se_deg.is_nan() {
        format!("{name}: a layer, {:.1}\u{b0} mean slope", s.angle_deg)
    } else {
        shade_window(frame, s, up, pens.shade);
        format!(
            "{name} flank: {:.1}\u{b0} \u{b1} {:.1}\u{b0}",
            s.angle_deg, s.se_deg
        )
    };
    let middle: [f64; 3] = std::array::from_fn(|k| 0.5 * (s.line[0][k] + s.line[1][k]));
    // beside the line, outside the pile: above its middle, towards the foot
    let (x, y) = match framing.to_pixel(middle, (frame.width, frame.height)) {
        Some([x, y]) if name == "left" => (x - 12.0 * size, y - 2.5 * size),
        Some([x, y]) => (x + 1.0 * size, y - 2.5 * size),
        None => (corner, 3.0 * size),
    };
    // kept in the frame, a small one included
    let x = x.min(frame.width as f32 - 12.0 * size).max(0.0);
    let y = y.max(0.0);
    frame.labels.push(Label {
        color: pens.blue,
        ..label(text, x, y, size)
    });
}

/// Shades the fit window of the flank `s`: the band between its heights (along the
/// coordinate `up`), from the axis to the foot.
fn shade_window(frame: &mut Frame, s: &Slope, up: usize, shade: [f32; 4]) {
    let [lo, hi] = s.window.map(|h| h as f32);
    let corner = |along: [f64; 3], h: f32| {
        let mut p = to_f32(along);
        p[up] = h;
        p
    };
    let (axis, outer) = (corner(s.top, lo), corner(s.foot, lo));
    let (axis_hi, outer_hi) = (corner(s.top, hi), corner(s.foot, hi));
    frame.triangles.push(Triangle {
        p: [axis, outer, outer_hi],
        color: shade,
    });
    frame.triangles.push(Triangle {
        p: [axis, outer_hi, axis_hi],
        color: shade,
    });
}

/// Marks the pile's height on the axis, at the higher top of the flanks, labelled in 2D.
fn draw_height(
    frame: &mut Frame,
    framing: &Framing,
    pens: &Pens,
    left: Option<Slope>,
    right: Option<Slope>,
) {
    let (size, up) = (pens.size, framing.up);
    let sides = [left, right].into_iter().flatten();
    let Some(Slope { top, foot, .. }) = sides.max_by(|a, b| a.top[up].total_cmp(&b.top[up])) else {
        return;
    };
    let half = framing.pixels(24.0);
    let (mut a, mut b) = (to_f32(top), to_f32(top));
    a[0] -= half;
    b[0] += half;
    frame.segments.push(Segment {
        a,
        b,
        width: framing.pixels(WALL_PX),
        color: pens.ink,
    });
    if let Some([x, y]) = framing.to_pixel(top, (frame.width, frame.height)) {
        let text = format!("height {:.1} mm", 1e3 * (top[up] - foot[up]));
        frame
            .labels
            .push(label(text, x + 2.0 * size, y - 1.5 * size, 0.8 * size));
    }
}
