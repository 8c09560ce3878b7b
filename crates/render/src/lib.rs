//! Off-screen rendering of granular frames to PNG.
//!
//! `talus-render` knows nothing of the physics engine: a [`Frame`] is plain data (grains,
//! segments, triangles, labels) and [`Renderer::render`] turns it into an [`image::RgbaImage`]
//! with `wgpu`, on a GPU or on Mesa's CPU drivers (lavapipe, llvmpipe) with no display.
//!
//! - 2D ([`Camera::Ortho2d`]): grains are anti-aliased discs, drawn as instanced quads whose
//!   coverage is computed in the fragment shader.
//! - 3D ([`Camera::Perspective`], [`Camera::CutAway`]): grains are ray-cast sphere impostors that
//!   write their true depth, so touching and overlapping spheres intersect correctly; a
//!   screen-space ambient occlusion pass over that depth (and the ground's) darkens the
//!   hollows between grains and the floor under them, so that one sees where grains touch.
//! - Segments (force network, bridges, wall outlines) are instanced quads of a width in world
//!   units; triangles (3D walls) are drawn semi-transparent on top.
//! - Labels and the scale bar are rasterised on the CPU after read-back with the embedded DejaVu
//!   font, so no system font is ever needed.
//!
//! [`figure`] composes rendered panels into a labelled figure, [`plot`] draws line plots,
//! [`rose`] rose diagrams, and [`palette`] holds the colours of the figures.

#![warn(missing_docs)]

mod adapter;
pub mod figure;
mod overlay;
pub mod palette;
mod pipelines;
pub mod plot;
mod renderer;
pub mod rose;
mod target;
mod text;
mod view;

pub use adapter::{Backend, RendererOptions};
pub use image::RgbaImage;
pub use renderer::Renderer;

/// Everything drawn in one image.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Background colour, linear RGBA.
    pub background: [f32; 4],
    /// How the world is projected onto the image.
    pub camera: Camera,
    /// Opaque surfaces under the grains (the 3D floor), drawn first: in 3D the ambient
    /// occlusion darkens them where a grain stands, a contact shadow. May be empty.
    pub ground: Vec<Triangle>,
    /// Grains: discs with [`Camera::Ortho2d`], spheres with the 3D cameras.
    pub grains: Vec<Grain>,
    /// Segments drawn over the grains: force network, capillary bridges, 2D wall outlines.
    pub segments: Vec<Segment>,
    /// Triangles drawn semi-transparent over everything else (3D wall geometry); may be empty.
    pub triangles: Vec<Triangle>,
    /// Text in pixel coordinates (time stamp, angles...).
    pub labels: Vec<Label>,
    /// A bar of a given world length with its label, in the bottom-left corner.
    pub scale_bar: Option<ScaleBar>,
    /// What the colours or line widths stand for, in the top-right corner.
    pub key: Option<Key>,
}

/// The key to what a frame's colours or line widths show, drawn in its top-right corner under
/// its `title`.
#[derive(Clone, Debug, PartialEq)]
pub enum Key {
    /// A colour bar: the colours from its low end to its high end (linear RGBA), the labels
    /// of the two ends.
    Colors {
        /// What the colours show, with the unit.
        title: String,
        /// The colours, low end first, drawn as equal bands.
        colors: Vec<[f32; 4]>,
        /// The labels of the low and the high end.
        ends: [String; 2],
    },
    /// Lines of given widths in pixels, each with its label, in one colour.
    Widths {
        /// What the widths show, with the unit.
        title: String,
        /// The lines: width in pixels and label.
        lines: Vec<(f32, String)>,
        /// Their colour (linear RGBA).
        color: [f32; 4],
    },
}

/// A grain: a disc in 2D (`center[2] = 0`), a sphere in 3D.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Grain {
    /// Centre in world units.
    pub center: [f32; 3],
    /// Radius in world units.
    pub radius: f32,
    /// Linear RGBA colour.
    pub color: [f32; 4],
}

/// A straight band from `a` to `b`, facing the camera.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Segment {
    /// First end, world units.
    pub a: [f32; 3],
    /// Second end, world units.
    pub b: [f32; 3],
    /// Width in world units; bands thinner than a pixel are drawn one pixel wide and fainter.
    pub width: f32,
    /// Linear RGBA colour.
    pub color: [f32; 4],
}

/// A triangle of wall geometry, drawn with its colour's alpha over the grains.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Triangle {
    /// Corners in world units.
    pub p: [[f32; 3]; 3],
    /// Linear RGBA colour; alpha below one makes the wall see-through.
    pub color: [f32; 4],
}

impl Triangle {
    /// The two triangles of the flat quadrilateral with corners `corners` in order around it.
    pub fn quad(corners: [[f32; 3]; 4], color: [f32; 4]) -> [Triangle; 2] {
        let [a, b, c, d] = corners;
        [
            Triangle {
                p: [a, b, c],
                color,
            },
            Triangle {
                p: [a, c, d],
                color,
            },
        ]
    }
}

/// A line of text drawn on the finished image.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// The text (one line).
    pub text: String,
    /// Left edge in pixels from the image's left.
    pub x: f32,
    /// Top edge in pixels from the image's top.
    pub y: f32,
    /// Font size (line height) in pixels.
    pub size: f32,
    /// Linear RGBA colour.
    pub color: [f32; 4],
}

/// A scale bar in the bottom-left corner of the image.
///
/// In perspective views its length holds at the distance of the camera's target.
#[derive(Clone, Debug, PartialEq)]
pub struct ScaleBar {
    /// Length of the bar in world units.
    pub length: f32,
    /// Text written above the bar, e.g. `"1 cm"`.
    pub label: String,
}

/// How the world is projected onto the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Camera {
    /// 2D orthographic view of the x-y plane: world point `center` at the image centre,
    /// `half_width` world units from centre to the left/right edge.
    Ortho2d {
        /// World point at the image centre.
        center: [f32; 2],
        /// World distance from the image centre to its left or right edge.
        half_width: f32,
    },
    /// 3D perspective view, z up.
    Perspective {
        /// Camera position.
        eye: [f32; 3],
        /// Point at the image centre.
        target: [f32; 3],
        /// Vertical field of view in degrees.
        fov_y_deg: f32,
    },
    /// 3D cut-away: only grains with `(p - origin)·normal <= 0` are drawn (a cut through the
    /// axis), seen along `-normal` orthographically. Segments and triangles are kept or dropped
    /// by the same test on their midpoint and centroid.
    CutAway {
        /// A point of the cutting plane, shown at the image centre.
        origin: [f32; 3],
        /// Normal of the cutting plane, pointing towards the camera (need not be unit).
        normal: [f32; 3],
        /// Direction shown upwards in the image.
        up: [f32; 3],
        /// World distance from the image centre to its left or right edge.
        half_width: f32,
    },
}

/// What can go wrong while rendering or writing images.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU or CPU (Mesa) adapter was found.
    #[error(
        "no wgpu adapter found ({0}); on Debian/Ubuntu install Mesa's CPU drivers: \
         `apt-get install mesa-vulkan-drivers libvulkan1` (Vulkan, lavapipe) \
         or `apt-get install libegl1 libgl1-mesa-dri` (GL, llvmpipe)"
    )]
    NoAdapter(String),
    /// `TALUS_WGPU_BACKEND` names no backend this crate knows.
    #[error("TALUS_WGPU_BACKEND={0:?} is not one of `vulkan`, `gl`")]
    UnknownBackend(String),
    /// The adapter refused to create a device.
    #[error("could not create a wgpu device: {0}")]
    Device(String),
    /// The device refused a shader, a pipeline or a command (wgpu's validation, or a
    /// shader its backend cannot translate).
    #[error(
        "the graphics adapter failed: {error} (adapter: {adapter}; \
         TALUS_WGPU_BACKEND=vulkan or =gl picks another backend)"
    )]
    Gpu {
        /// The adapter, as [`Renderer::adapter_info`] names it.
        adapter: String,
        /// What the device reported, on one line.
        error: String,
    },
    /// The frame cannot be rendered as asked (zero or oversized image).
    #[error("invalid frame: {0}")]
    InvalidFrame(String),
    /// Reading the rendered image back from the device failed.
    #[error("reading the image back failed: {0}")]
    Readback(String),
    /// Encoding a PNG failed.
    #[error("PNG encoding failed: {0}")]
    Encode(#[from] image::ImageError),
    /// Drawing a plot failed.
    #[error("plot failed: {0}")]
    Plot(String),
    /// Writing a file failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
}

/// Encodes `img` as PNG in memory: as RGB where it is opaque (as frames, figures and plots
/// are), zlib's default level without row filters. Measured on a 2D frame, a plot and a
/// figure, that is the smallest of the encoder's settings (a 1280x720 frame: 90 kB against
/// 146 kB at the fast level with adaptive filters) for about 40 ms a frame.
pub fn encode_png(img: &image::RgbaImage) -> Result<Vec<u8>, RenderError> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let mut bytes = Vec::with_capacity(img.as_raw().len() / 8);
    let encoder =
        PngEncoder::new_with_quality(&mut bytes, CompressionType::Default, FilterType::NoFilter);
    let (width, height) = img.dimensions();
    if img.pixels().all(|p| p.0[3] == u8::MAX) {
        let rgb: Vec<u8> = img
            .pixels()
            .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
            .collect();
        encoder.write_image(&rgb, width, height, image::ExtendedColorType::Rgb8)?;
    } else {
        encoder.write_image(img.as_raw(), width, height, image::ExtendedColorType::Rgba8)?;
    }
    Ok(bytes)
}
