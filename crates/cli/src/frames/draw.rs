//! A snapshot drawn as a frame with its run's framing: the grains in the colour mode's
//! colours, the walls cut to the view (a 2D floor slab as a filled band), the 3D floor and its
//! grid, the time stamp and the legend.

use talus_render::{Frame, Grain, Segment, Triangle, palette};
use talus_snapshot::{Snapshot, WallState};

use super::paint::Paint;
use super::{FrameStyle, Framing, label, to_f32};

/// Width of wall outlines and of the flank lines (pixels).
pub(super) const WALL_PX: f64 = 2.0;
/// Width of the floor's grid lines in the 3D perspective view (pixels).
const GRID_PX: f64 = 1.0;
/// The colour of a 2D wall drawn as a band (the floor slab).
pub(super) const BAND_COLOR: [f32; 4] = [0.80, 0.78, 0.75, 1.0];

/// The frame of `snapshot` drawn as `style` says, with the run's `framing`.
pub fn frame(snapshot: &Snapshot, framing: &Framing, style: &FrameStyle) -> Frame {
    let paint = Paint::new(snapshot, framing, style.color);
    // In 3D the links would be hidden inside the spheres they join: shrink the spheres.
    let shrink = if snapshot.dim == 3 && !paint.links.is_empty() {
        0.35
    } else {
        1.0
    };
    let grains = snapshot
        .grains
        .iter()
        .zip(paint.colors)
        .map(|(g, color)| Grain {
            center: to_f32(g.position),
            radius: (shrink * g.radius) as f32,
            // fixed grains are part of the scene: drawn as the walls' bands are
            color: if g.fixed { BAND_COLOR } else { color },
        })
        .collect();
    let (bands, walls) = walls(snapshot, framing);
    let floor_grid = framing
        .floor
        .as_ref()
        .map_or(Vec::new(), |f| f.grid(framing.pixels(GRID_PX)));
    let (w, h) = style.size;
    let size = (h as f32 / 24.0).max(12.0);
    let margin = 0.5 * size;
    let time = format!("t = {:.3} s", snapshot.time);
    Frame {
        width: w,
        height: h,
        background: [1.0, 1.0, 1.0, 1.0],
        camera: framing.camera,
        ground: framing.floor.as_ref().map_or(Vec::new(), Floor::triangles),
        grains,
        segments: floor_grid
            .into_iter()
            .chain(walls)
            .chain(paint.links)
            .collect(),
        triangles: bands,
        labels: vec![
            label(time, margin, margin, size),
            label(paint.legend, margin, margin + 1.3 * size, 0.7 * size),
        ],
        scale_bar: Some(framing.scale_bar.clone()),
        key: paint.key,
    }
}

/// The walls of `snapshot` cut to the view of `framing`: the triangles of the filled bands and
/// the segments of the outlines.
fn walls(snapshot: &Snapshot, framing: &Framing) -> (Vec<Triangle>, Vec<Segment>) {
    // In 2D a wall that closes a loop (the floor slab) is a filled band, not its outline.
    let filled = |w: &&WallState| snapshot.dim == 2 && corners(&w.outline).is_some();
    let bands = snapshot.walls.iter().filter(filled).flat_map(|w| {
        let corners = corners(&w.outline).unwrap_or_default();
        fan(&clip_polygon(corners, &framing.walls_box), BAND_COLOR)
    });
    let outlines = snapshot
        .walls
        .iter()
        .filter(|w| !filled(w))
        .flat_map(|w| &w.outline)
        .filter_map(|&[a, b]| {
            let [a, b] = clip(a, b, &framing.walls_box)?;
            Some(Segment {
                a: to_f32(a),
                b: to_f32(b),
                width: framing.pixels(WALL_PX),
                color: framing.wall_color,
            })
        });
    (bands.collect(), outlines.collect())
}

/// A square of floor under the pile, with a grid whose step is the scale bar's length.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Floor {
    /// Its centre, on the floor (m).
    pub(super) centre: [f64; 3],
    /// Half its side, and the grid's step (m).
    pub(super) half: f64,
    pub(super) step: f64,
}

impl Floor {
    /// Its two triangles, an opaque light grey (the grid is drawn on it).
    fn triangles(&self) -> Vec<Triangle> {
        let corner = |sx: f64, sy: f64| {
            to_f32([
                self.centre[0] + sx * self.half,
                self.centre[1] + sy * self.half,
                self.centre[2],
            ])
        };
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
        Triangle::quad(corners.map(|(sx, sy)| corner(sx, sy)), palette::floor()).to_vec()
    }

    /// The grid's lines, along x and y through the centre and every `step` from it.
    fn grid(&self, width: f32) -> Vec<Segment> {
        let lines = (self.half / self.step).floor() as i32;
        let color = palette::srgb(0xa8, 0xa4, 0x9c);
        let [x, y, z] = self.centre;
        (-lines..=lines)
            .flat_map(|k| {
                let o = f64::from(k) * self.step;
                [
                    ([x + o, y - self.half, z], [x + o, y + self.half, z]),
                    ([x - self.half, y + o, z], [x + self.half, y + o, z]),
                ]
            })
            .map(|(a, b)| Segment {
                a: to_f32(a),
                b: to_f32(b),
                width,
                color,
            })
            .collect()
    }
}

/// The corners of a wall outline that closes a loop (every end shared by two of its
/// segments: a box), in order around their centre; `None` for an open one (a segment, the
/// two sides of an enclosure). In the plane of x and y, as a 2D outline is.
pub(super) fn corners(outline: &[[[f64; 3]; 2]]) -> Option<Vec<[f64; 3]>> {
    let ends: Vec<[f64; 3]> = outline.iter().flatten().copied().collect();
    let mut corners: Vec<[f64; 3]> = Vec::new();
    for p in &ends {
        if !corners.contains(p) {
            corners.push(*p);
        }
    }
    let shared_twice = corners
        .iter()
        .all(|c| ends.iter().filter(|p| *p == c).count() == 2);
    if outline.len() < 3 || !shared_twice {
        return None;
    }
    let n = corners.len() as f64;
    let centre: [f64; 2] = std::array::from_fn(|k| corners.iter().map(|c| c[k]).sum::<f64>() / n);
    let angle = |c: &[f64; 3]| (c[1] - centre[1]).atan2(c[0] - centre[0]);
    corners.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
    Some(corners)
}

/// The convex polygon `points` cut to the box `[lo, hi]` (Sutherland–Hodgman; an infinite
/// bound cuts nothing).
pub(super) fn clip_polygon(mut points: Vec<[f64; 3]>, [lo, hi]: &[[f64; 3]; 2]) -> Vec<[f64; 3]> {
    for k in 0..3 {
        for (bound, side) in [(lo[k], 1.0), (hi[k], -1.0)] {
            if !bound.is_finite() {
                continue;
            }
            let inside = |p: &[f64; 3]| side * (p[k] - bound) >= 0.0;
            let mut cut = Vec::with_capacity(points.len() + 1);
            for (i, p) in points.iter().enumerate() {
                let q = &points[(i + 1) % points.len()];
                if inside(p) {
                    cut.push(*p);
                }
                if inside(p) != inside(q) {
                    let t = (bound - p[k]) / (q[k] - p[k]);
                    cut.push(std::array::from_fn(|c| p[c] + t * (q[c] - p[c])));
                }
            }
            points = cut;
        }
    }
    points
}

/// The convex polygon `points` as a fan of triangles of `color`.
pub(super) fn fan(points: &[[f64; 3]], color: [f32; 4]) -> Vec<Triangle> {
    (2..points.len())
        .map(|k| Triangle {
            p: [points[0], points[k - 1], points[k]].map(to_f32),
            color,
        })
        .collect()
}

/// The part of segment `ab` inside the box `[lo, hi]` (Liang–Barsky), if any.
pub(super) fn clip(a: [f64; 3], b: [f64; 3], [lo, hi]: &[[f64; 3]; 2]) -> Option<[[f64; 3]; 2]> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let d = b[k] - a[k];
        if d == 0.0 {
            if a[k] < lo[k] || a[k] > hi[k] {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((lo[k] - a[k]) / d, (hi[k] - a[k]) / d);
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
        if t0 > t1 {
            return None;
        }
    }
    let at = |t: f64| std::array::from_fn(|k| a[k] + t * (b[k] - a[k]));
    Some([at(t0), at(t1)])
}
