//! The framings of the figures' strips, cropped to the pile's grains: the evolution figure's
//! panels and the final figure.

use talus_render::Camera;
use talus_snapshot::Snapshot;
use talus3d::Vector as DVec3;

use super::draw::Floor;
use super::framing::{Framing, scale_bar};
use super::free;

/// Height of the band below the floor of an evolution figure's strip, for the scale bar
/// (pixels).
pub(super) const STRIP_BAND_PX: f64 = 40.0;
/// The room above the grains of an evolution panel, in their height.
pub const PANEL_ROOM: f64 = 0.15;
/// The room above the final pile of a final figure, for the time stamp and the flank labels:
/// this much of the pile's width (which sets the frame's scale), so that a standing column
/// is framed as closely as a low heap, between [`FINAL_ROOM_MIN`] and [`FINAL_ROOM_MAX`] of
/// its height.
const FINAL_ROOM: f64 = 0.15;
/// The least room above the final pile, in its height: the labels' band above a column that
/// the frame's height holds.
const FINAL_ROOM_MIN: f64 = 0.35;
/// The most room above the final pile, in its height: a layer one grain thick gets as much
/// room as a low heap, not a hundred times its height.
const FINAL_ROOM_MAX: f64 = 1.5;

impl Framing {
    /// `size` pixels, cropped to the grains of `panels` (the deposit's height, the spread's
    /// width, leaving out the 2 % outermost grains of each side, which roll away alone) with
    /// margins (`above`: room above the grains, in their height), the walls clipped at its
    /// top; with its size in pixels. In 3D the perspective camera keeps its direction, aimed
    /// at the panels' grains and as close as they let it ([`Framing::perspective_strip`]).
    /// None in the other 3D views, and where a 2D strip would be higher than the frame (a
    /// pile higher than wide): the panels keep the run's framing.
    pub fn strip(
        &self,
        panels: &[Snapshot],
        size: (u32, u32),
        above: f64,
    ) -> Option<(Framing, (u32, u32))> {
        let width = size.0;
        if panels.iter().all(|s| free(s).next().is_none()) {
            return None;
        }
        if self.up == 2 {
            return self.perspective_strip(panels, size, above);
        }
        let (left, right) = self.extent(panels, 0);
        let top = self.top(panels);
        let half_width = 0.6 * (right - left);
        let px = 2.0 * half_width / f64::from(width);
        // below the floor, a band for the scale bar; above the pile, a margin
        let (below, above) = (STRIP_BAND_PX * px, above * (top - self.bottom));
        let bottom = self.bottom - below;
        let height = ((top + above - bottom) / px).ceil().max(64.0);
        if height > f64::from(size.1) {
            return None;
        }
        let centre = [0.5 * (left + right), bottom + 0.5 * height * px];
        let mut walls_box = self.walls_box;
        walls_box[0][0] = centre[0] - 1.05 * half_width;
        walls_box[1][0] = centre[0] + 1.05 * half_width;
        walls_box[1][1] = bottom + height * px;
        let framing = Framing {
            camera: Camera::Ortho2d {
                center: centre.map(|c| c as f32),
                half_width: half_width as f32,
            },
            px,
            walls_box,
            scale_bar: scale_bar(f64::from(width) * px / 6.0),
            floor: None,
            ..self.clone()
        };
        Some((framing, (width, height as u32)))
    }

    /// The framing of the final figure of `last`: [`Framing::strip`] with [`FINAL_ROOM`] of
    /// the pile's width above it, between [`FINAL_ROOM_MIN`] and [`FINAL_ROOM_MAX`] of its
    /// height.
    pub fn final_strip(&self, last: &Snapshot, size: (u32, u32)) -> Option<(Framing, (u32, u32))> {
        let panels = std::slice::from_ref(last);
        let (left, right) = self.extent(panels, 0);
        let height = self.top(panels) - self.bottom;
        // max: a NaN (no grain) gives the least room
        let above = (FINAL_ROOM * (right - left) / height).max(FINAL_ROOM_MIN);
        self.strip(panels, size, above.min(FINAL_ROOM_MAX))
    }

    /// [`Framing::strip`] in the 3D perspective view: the grains of the panels (but the 2 %
    /// farthest from their axis, which roll away alone) and `above` of their height over
    /// their top, seen in the run's direction from as close as fits them in the frame's width
    /// (or height), the camera turned up or down to centre them, the frame cut to their
    /// height.
    fn perspective_strip(
        &self,
        panels: &[Snapshot],
        size: (u32, u32),
        above: f64,
    ) -> Option<(Framing, (u32, u32))> {
        let Camera::Perspective {
            eye,
            target,
            fov_y_deg,
        } = self.camera
        else {
            return None;
        };
        let (w, h) = (f64::from(size.0), f64::from(size.1));
        let Seen {
            points,
            centre,
            r,
            base,
            top,
        } = self.seen(panels, above);
        let forward =
            (DVec3::from(target.map(f64::from)) - DVec3::from(eye.map(f64::from))).normalize();
        // back from the middle of what is seen until the disc fits the frame's width
        let tan_x = (0.5 * f64::from(fov_y_deg).to_radians()).tan() * w / h;
        let half_diagonal = (2.0 * r * r + (0.5 * (top - base)).powi(2)).sqrt();
        let eye = centre - forward * (1.15 * r / tan_x + half_diagonal);
        // turned up or down to the middle of it: perspective moves the middle as the camera
        // turns, so a few turns
        let mut forward = forward;
        for _ in 0..4 {
            let (up, _, lo, hi) = view_extent(&points, eye, forward);
            let turn = (0.5 * (lo + hi)).atan();
            forward = (forward * turn.cos() + up * turn.sin()).normalize();
        }
        let (_, wide, lo, hi) = view_extent(&points, eye, forward);
        let tall = 2.2 * hi.max(-lo);
        let px_per_tan = (w / (2.0 * 1.05 * wide)).min(h / tall);
        let height = (tall * px_per_tan).ceil().clamp(64.0, h);
        let target = eye + forward * (centre - eye).dot(forward);
        let px = (target - eye).length() / px_per_tan;
        let scale_bar = scale_bar(w * px / 6.0);
        let floor = self.floor.as_ref().map(|f| Floor {
            step: f64::from(scale_bar.length),
            ..f.clone()
        });
        let framing = Framing {
            camera: Camera::Perspective {
                eye: eye.as_vec3().to_array(),
                target: target.as_vec3().to_array(),
                fov_y_deg: (2.0 * (0.5 * height / px_per_tan).atan()).to_degrees() as f32,
            },
            px,
            scale_bar,
            floor,
            ..self.clone()
        };
        Some((framing, (size.0, height as u32)))
    }

    /// What the perspective strip of `panels` must show, `above` of their height over them.
    fn seen(&self, panels: &[Snapshot], above: f64) -> Seen {
        let base = self.floor.as_ref().map_or(self.bottom, |f| f.centre[2]);
        // a pile spreads around its axis: the disc that holds all its grains but the 2 %
        // farthest from it
        let ((x0, x1), (y0, y1)) = (self.extent(panels, 0), self.extent(panels, 1));
        let axis = [0.5 * (x0 + x1), 0.5 * (y0 + y1)];
        let mut far: Vec<f64> = panels
            .iter()
            .flat_map(free)
            .map(|g| (g.position[0] - axis[0]).hypot(g.position[1] - axis[1]))
            .collect();
        far.sort_by(f64::total_cmp);
        let r = far[far.len() - 1 - far.len() / 50] + self.radius;
        let top = self.top(panels);
        let top = top + above * (top - base);
        // what must be seen: the grains within that disc, and the room above them
        let points = panels
            .iter()
            .flat_map(free)
            .filter(|g| (g.position[0] - axis[0]).hypot(g.position[1] - axis[1]) <= r)
            .map(|g| (DVec3::from(g.position), g.radius))
            .chain([(DVec3::new(axis[0], axis[1], top), 0.0)])
            .collect();
        Seen {
            points,
            centre: DVec3::new(axis[0], axis[1], 0.5 * (base + top)),
            r,
            base,
            top,
        }
    }

    /// The extent (m) of the free grains of `panels` along the axis `axis`, leaving out the
    /// 2 % outermost grains of each end (they roll away alone), a mean radius added.
    fn extent(&self, panels: &[Snapshot], axis: usize) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for snapshot in panels.iter().filter(|s| free(s).next().is_some()) {
            let mut xs: Vec<f64> = free(snapshot).map(|g| g.position[axis]).collect();
            xs.sort_by(f64::total_cmp);
            let trim = xs.len() / 50;
            lo = lo.min(xs[trim] - self.radius);
            hi = hi.max(xs[xs.len() - 1 - trim] + self.radius);
        }
        (lo, hi)
    }

    /// The highest top of a free grain of `panels` (m), the deposit's bottom if lower.
    fn top(&self, panels: &[Snapshot]) -> f64 {
        panels
            .iter()
            .flat_map(free)
            .map(|g| g.position[self.up] + g.radius)
            .fold(self.bottom, f64::max)
    }
}

/// What a perspective strip must show: the grains of its panels within a disc around their
/// axis, and the room above them.
struct Seen {
    /// The centres and radii of the grains, and the top of the room (radius 0) on the axis.
    points: Vec<(DVec3, f64)>,
    /// On the axis, halfway between the floor and the top of the room (m).
    centre: DVec3,
    /// The disc's radius (m).
    r: f64,
    /// The floor's height, and the room's top (m).
    base: f64,
    top: f64,
}

/// The extent of `points` (centres and radii) seen from `eye` towards `forward`, in tangents
/// of the camera's angles: the camera's up, the largest sideways, the lowest and the highest.
fn view_extent(points: &[(DVec3, f64)], eye: DVec3, forward: DVec3) -> (DVec3, f64, f64, f64) {
    let right = forward.cross(DVec3::Z).normalize();
    let up = right.cross(forward);
    let (wide, lo, hi) = points.iter().fold(
        (0.0f64, f64::INFINITY, f64::NEG_INFINITY),
        |(wide, lo, hi), &(p, radius)| {
            let q = p - eye;
            let depth = q.dot(forward);
            let (x, y, m) = (q.dot(right) / depth, q.dot(up) / depth, radius / depth);
            (wide.max(x.abs() + m), lo.min(y - m), hi.max(y + m))
        },
    );
    (up, wide, lo, hi)
}
