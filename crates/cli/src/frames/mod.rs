//! From a [`Snapshot`] to a [`Frame`]: camera, grain colours, walls, contacts, bridges, time
//! stamp and scale bar. Free of the dimension: a snapshot's vectors have three coordinates, the
//! height along y in 2D (z = 0) and along z in 3D.
//!
//! [`Framing`] fixes a run's camera and scales (`framing`) and crops them to the figures'
//! strips (`strip`); [`frame`] draws a snapshot with it (`draw`) in the colours of its
//! [`ColorMode`] (`paint`); [`draw_slopes`] adds the flanks to a final figure (`slopes`).
//!
//! [`Frame`]: talus_render::Frame

mod draw;
mod framing;
mod paint;
mod slopes;
mod strip;
#[cfg(test)]
mod tests;

pub use draw::frame;
pub use framing::Framing;
pub use slopes::{Slope, draw_slopes};
pub use strip::PANEL_ROOM;

use talus_render::{Label, palette};
use talus_snapshot::{GrainState, Snapshot};

/// What the grains' colours show.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorMode {
    /// Initial layer: horizontal strata of the deposit by each grain's starting height, in
    /// alternating sand colours, so that the deformation shows.
    #[default]
    Layer,
    /// Speed, viridis from rest to the speed of a fall from two mean grain diameters: the speed
    /// scale of grains flowing over each other.
    Speed,
    /// Contact-force network: segments between the centres of touching grains, of a width
    /// proportional to the normal force (half a mean radius at the frame's mean force, up to
    /// two radii).
    Force,
    /// Capillary bridges: wet grains blue, dry grains sand, bridges as segments.
    Bridges,
    /// Coordination: force-carrying grain–grain contacts per grain, viridis from 0 to the
    /// kissing number (6 in 2D, 12 in 3D).
    Coordination,
}

/// How a 3D run is seen; a 2D run is always seen face on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    /// From the side and above, in perspective.
    #[default]
    Perspective,
    /// A cut through the pile's axis (the plane y = 0), seen face on: the grains behind it.
    Cut,
    /// From the side, orthographic: the whole pile's profile, its flanks drawn on it.
    Side,
    /// From above, orthographic: the spread.
    Top,
}

/// How frames are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameStyle {
    /// What the colours show.
    pub color: ColorMode,
    /// Image width and height in pixels.
    pub size: (u32, u32),
    /// The 3D view.
    pub view: View,
    /// The normal force (N) drawn half a mean radius wide in the force mode, the same in
    /// every frame; none: the mean force of the first snapshot (the settled deposit).
    pub force_scale: Option<f64>,
}

impl Default for FrameStyle {
    fn default() -> Self {
        FrameStyle {
            color: ColorMode::default(),
            size: (1280, 720),
            view: View::default(),
            force_scale: None,
        }
    }
}

/// The grains of `snapshot` that are not fixed: the pile, which the view frames (fixed grains
/// are the scene's, as walls are).
fn free(snapshot: &Snapshot) -> impl Iterator<Item = &GrainState> {
    snapshot.grains.iter().filter(|g| !g.fixed)
}

fn to_f32(v: [f64; 3]) -> [f32; 3] {
    v.map(|c| c as f32)
}

/// A line of text of `size` pixels at `(x, y)`, in the frames' dark ink.
fn label(text: String, x: f32, y: f32, size: f32) -> Label {
    Label {
        text,
        x,
        y,
        size,
        color: palette::srgb(0x20, 0x20, 0x20),
    }
}
