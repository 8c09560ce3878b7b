//! The camera and the scales of a run, fixed from its first snapshot: [`Framing`].

use talus_render::{Camera, ScaleBar, palette};
use talus_snapshot::Snapshot;

use super::draw::Floor;
use super::{FrameStyle, View, free, to_f32};

/// Standard gravity (m/s^2): the snapshot does not carry the scenario's, and the speed scale
/// only needs its order of magnitude.
const G: f64 = 9.81;
/// The angle of the heap the framing makes room for (degrees): well below the usual angles of
/// repose, so that the feet of a real pile stay inside.
const HEAP_ANGLE_DEG: f64 = 15.0;
/// Strata across the initial deposit's height.
const STRATA: f64 = 10.0;
/// 3D camera: elevation above the horizon and vertical field of view (degrees).
const ELEVATION_DEG: f64 = 25.0;
const FOV_Y_DEG: f64 = 30.0;

/// What stays fixed over the frames of a run, computed once from its first snapshot so that
/// the camera and the colour scales do not jump from frame to frame.
///
/// The view holds the initial deposit and the floor it will spread over: horizontally the
/// larger of three times the deposit's width and the base of the heap of the same area (2D)
/// or volume (3D) at 15 degrees, with 10 % margins; vertically the deposit and the floor below
/// it, the floor near the bottom edge.
#[derive(Clone, Debug, PartialEq)]
pub struct Framing {
    pub(super) camera: Camera,
    /// World length of a pixel where the scale bar holds (m).
    pub(super) px: f64,
    /// Which coordinate is the height: 1 (y) in 2D, 2 (z) in 3D.
    pub(super) up: usize,
    /// The initial deposit's lowest point and the thickness of one stratum (m).
    pub(super) bottom: f64,
    pub(super) layer: f64,
    /// Speed at the top of the colour scale (m/s).
    pub(super) speed: f64,
    /// Normal force drawn half a mean radius wide (N), in every frame.
    pub(super) force: f64,
    /// Mean grain radius (m): the width scale of the contact segments.
    pub(super) radius: f64,
    pub(super) scale_bar: ScaleBar,
    /// The box (m) wall outlines are clipped to: unbounded walls (the floor) have outlines
    /// far longer than the view, which perspective would show as long bands.
    pub(super) walls_box: [[f64; 3]; 2],
    /// Wall colour: see-through in 3D, where the enclosure stands in front of the grains.
    pub(super) wall_color: [f32; 4],
    /// The floor drawn in the 3D perspective view, so that the grains stand on something.
    pub(super) floor: Option<Floor>,
}

impl Framing {
    /// The framing of a run whose first snapshot is `first`, drawn as `style` says.
    pub fn new(first: &Snapshot, style: &FrameStyle) -> Framing {
        let up = if first.dim == 3 { 2 } else { 1 };
        let deposit = Deposit::new(first, up);
        let (w, h) = (f64::from(style.size.0), f64::from(style.size.1));
        let aspect = w / h;
        // orthographic views (2D and cut) hold the reach, and the deposit with room above it
        let half_width = deposit.reach.max(0.6 * deposit.span * aspect);
        let (camera, px) = deposit.camera(first.dim, style.view, (w, h), half_width);
        let clip_reach = if first.dim == 3 {
            (1.2 * deposit.reach).max(1.05 * half_width)
        } else {
            1.05 * half_width
        };
        let mut wall_color = palette::srgb(0x80, 0x80, 0x80);
        if first.dim == 3 {
            wall_color[3] = 0.5;
        }
        let scale_bar = scale_bar(w * px / 6.0);
        let floor = matches!(camera, Camera::Perspective { .. }).then(|| Floor {
            centre: [deposit.centre[0], deposit.centre[1], deposit.base],
            half: clip_reach,
            step: f64::from(scale_bar.length),
        });
        Framing {
            camera,
            px,
            up,
            bottom: deposit.lo[up],
            layer: deposit.height / STRATA,
            speed: (2.0 * G * 4.0 * deposit.radius).sqrt(),
            force: style.force_scale.unwrap_or_else(|| force_scale(first)),
            radius: deposit.radius,
            scale_bar,
            walls_box: deposit.walls_box(clip_reach),
            wall_color,
            floor,
        }
    }

    /// The pixel of the world point `p` in a frame of `size` pixels, for the orthographic 2D
    /// view; None for the 3D views.
    pub fn to_pixel(&self, p: [f64; 3], size: (u32, u32)) -> Option<[f32; 2]> {
        let Camera::Ortho2d { center, half_width } = self.camera else {
            return None;
        };
        let (w, h) = (size.0 as f32, size.1 as f32);
        let per_world = 0.5 * w / half_width;
        Some([
            0.5 * w + (p[0] as f32 - center[0]) * per_world,
            0.5 * h - (p[1] as f32 - center[1]) * per_world,
        ])
    }

    /// The width (m) of a band `pixels` wide where the scale bar holds.
    pub fn pixels(&self, pixels: f64) -> f32 {
        (pixels * self.px) as f32
    }
}

/// The initial deposit, as the view frames it: its free grains' box, the floor under them and
/// the room the pile may spread over.
struct Deposit {
    /// Which coordinate is the height, and the horizontal ones.
    up: usize,
    horizontal: &'static [usize],
    /// The corners and the centre of the free grains' box (m).
    lo: [f64; 3],
    hi: [f64; 3],
    centre: [f64; 3],
    /// The box's height (m).
    height: f64,
    /// Mean grain radius (m).
    radius: f64,
    /// The floor's height, and the deposit's top above it (m).
    base: f64,
    span: f64,
    /// Half the width of floor the view holds (m).
    reach: f64,
}

impl Deposit {
    /// The deposit of the first snapshot `first`, of height along the coordinate `up`.
    fn new(first: &Snapshot, up: usize) -> Deposit {
        let horizontal: &'static [usize] = if first.dim == 3 { &[0, 1] } else { &[0] };
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for g in free(first) {
            for k in 0..3 {
                lo[k] = lo[k].min(g.position[k] - g.radius);
                hi[k] = hi[k].max(g.position[k] + g.radius);
            }
        }
        if free(first).next().is_none() {
            (lo, hi) = ([-0.01; 3], [0.01; 3]);
            lo[up] = 0.0;
        }
        let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let width = horizontal
            .iter()
            .map(|&k| hi[k] - lo[k])
            .fold(0.0, f64::max);
        let height = (hi[up] - lo[up]).max(f64::MIN_POSITIVE);
        let radius = free(first).map(|g| g.radius).sum::<f64>() / free(first).count().max(1) as f64;
        // The floor the deposit rests on or will fall to: the highest wall point below it
        // (within a deposit's height; a grain on it may overlap it a little), else the
        // deposit's bottom.
        let base = first
            .walls
            .iter()
            .flat_map(|w| w.outline.iter().flatten())
            .map(|p| p[up])
            .filter(|&h| h <= lo[up] + 0.5 * radius && h >= lo[up] - height)
            .reduce(f64::max)
            .unwrap_or(lo[up]);
        let span = hi[up] - base;
        let tan = HEAP_ANGLE_DEG.to_radians().tan();
        let heap = if first.dim == 3 {
            (3.0 * (0.5 * width).powi(2) * height / tan).cbrt()
        } else {
            (width * height / tan).sqrt()
        };
        Deposit {
            up,
            horizontal,
            lo,
            hi,
            centre,
            height,
            radius,
            base,
            span,
            reach: 1.1 * (1.5 * width).max(heap),
        }
    }

    /// The camera of the `dim`-dimensional run seen as `view` in a frame of `w` x `h` pixels,
    /// orthographic ones `half_width` (m) from their centre to their sides, with the world
    /// length of a pixel where the scale bar holds.
    fn camera(&self, dim: usize, view: View, (w, h): (f64, f64), half_width: f64) -> (Camera, f64) {
        let Deposit {
            up,
            hi,
            centre,
            base,
            span,
            reach,
            ..
        } = *self;
        let aspect = w / h;
        // Orthographic (2D and cut): the floor 9 % of the image height above its bottom edge,
        // leaving the scale bar a strip of its own below.
        let ortho_centre_height = base + 0.82 * half_width / aspect;
        match (dim, view) {
            (3, View::Perspective) => {
                let (tan_y, elevation) = (
                    (0.5 * FOV_Y_DEG.to_radians()).tan(),
                    ELEVATION_DEG.to_radians(),
                );
                let distance =
                    1.15 * (reach / (tan_y * aspect)).max(0.6 * span / tan_y) + 0.5 * reach;
                let target = [centre[0], centre[1], base + 0.35 * span];
                let eye = [
                    target[0],
                    target[1] - distance * elevation.cos(),
                    target[2] + distance * elevation.sin(),
                ];
                let camera = Camera::Perspective {
                    eye: to_f32(eye),
                    target: to_f32(target),
                    fov_y_deg: FOV_Y_DEG as f32,
                };
                (camera, 2.0 * distance * tan_y / h)
            }
            (3, View::Cut | View::Side) => {
                // the side view: a cut in front of every grain
                let front = if view == View::Side {
                    centre[1] - 100.0 * reach
                } else {
                    0.0
                };
                let camera = Camera::CutAway {
                    origin: to_f32([centre[0], front, ortho_centre_height]),
                    normal: [0.0, -1.0, 0.0],
                    up: [0.0, 0.0, 1.0],
                    half_width: half_width as f32,
                };
                (camera, 2.0 * half_width / w)
            }
            (3, View::Top) => {
                // the spread's disc, `reach` in radius, fits the frame's height
                let half_width = reach * aspect;
                let camera = Camera::CutAway {
                    origin: to_f32([centre[0], centre[1], hi[up] + 100.0 * reach]),
                    normal: [0.0, 0.0, 1.0],
                    up: [0.0, 1.0, 0.0],
                    half_width: half_width as f32,
                };
                (camera, 2.0 * half_width / w)
            }
            _ => {
                let camera = Camera::Ortho2d {
                    center: [centre[0] as f32, ortho_centre_height as f32],
                    half_width: half_width as f32,
                };
                (camera, 2.0 * half_width / w)
            }
        }
    }

    /// The box (m) the wall outlines are clipped to: `clip_reach` around the deposit's centre
    /// horizontally, from a deposit's height below the floor to four above it.
    fn walls_box(&self, clip_reach: f64) -> [[f64; 3]; 2] {
        let (centre, up, base, span) = (self.centre, self.up, self.base, self.span);
        let mut walls_box = [[f64::NEG_INFINITY; 3], [f64::INFINITY; 3]];
        for &k in self.horizontal {
            walls_box[0][k] = centre[k] - clip_reach;
            walls_box[1][k] = centre[k] + clip_reach;
        }
        (walls_box[0][up], walls_box[1][up]) = (base - span, base + 4.0 * span);
        walls_box
    }
}

/// The force scale of a run whose first snapshot is `first`: its mean contact force, or,
/// with no contacts yet, the mean grain weight.
fn force_scale(first: &Snapshot) -> f64 {
    let contacts = &first.contacts;
    if contacts.is_empty() {
        let mass = free(first).map(|g| g.mass).sum::<f64>();
        G * mass / free(first).count().max(1) as f64
    } else {
        contacts.iter().map(|c| c.normal_force).sum::<f64>() / contacts.len() as f64
    }
}

/// A bar of a round length (1, 2 or 5 times a power of ten metres) no longer than `longest`.
pub(super) fn scale_bar(longest: f64) -> ScaleBar {
    let decade = 10f64.powf(longest.log10().floor());
    let length = [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&l| l <= longest)
        .unwrap_or(decade);
    let label = if length >= 1.0 {
        format!("{length} m")
    } else if length >= 1e-3 {
        format!("{} mm", round(length * 1e3))
    } else {
        format!("{} \u{b5}m", round(length * 1e6))
    };
    ScaleBar {
        length: length as f32,
        label,
    }
}

/// Drops the float noise of a scaled round number (0.005 * 1e3 = 5.000000000000001).
fn round(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}
