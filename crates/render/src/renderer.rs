//! The off-screen renderer: reused instance buffers and scratch lists, the passes of a frame
//! and its overlays. The adapter, the pipelines and the render target have their own modules.

use std::sync::{Arc, Mutex, PoisonError};

use bytemuck::Pod;

use crate::adapter::{RendererOptions, keep_errors, request_adapter, request_device};
use crate::pipelines::{Globals, Pipelines};
use crate::target::Target;
use crate::view::Eye;
use crate::{Camera, Frame, Grain, RenderError, Segment, Triangle, overlay};

/// Renders [`Frame`]s off-screen, with no window and no display.
///
/// Pipelines, instance buffers and the render target are kept between frames (the target is
/// rebuilt only when the image size changes), so rendering thousands of frames allocates little.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    /// The first error the device reported since [`Renderer::check`] last looked.
    errors: Arc<Mutex<Option<String>>>,
    max_dimension: u32,
    pipelines: Pipelines,
    ground_buffer: InstanceBuffer,
    grain_buffer: InstanceBuffer,
    segment_buffer: InstanceBuffer,
    triangle_buffer: InstanceBuffer,
    target: Option<Target>,
    // Per-frame scratch for the 3D paths (cut-away filtering, back-to-front sorting).
    order: Vec<(f32, u32)>,
    grains: Vec<Grain>,
    segments: Vec<Segment>,
    triangles: Vec<Triangle>,
}

/// The ambient occlusion's reach, in mean grain radii: a grain darkens the surfaces within
/// about that distance above their tangent plane (its neighbours, the floor under it).
const OCCLUSION_RADII: f32 = 1.0;

impl Renderer {
    /// A renderer on the first adapter found: Vulkan before GL, on each a hardware adapter if
    /// any, else a software one (`force_fallback_adapter`); `TALUS_WGPU_BACKEND` (`vulkan` or
    /// `gl`) pins the backend.
    pub fn new() -> Result<Renderer, RenderError> {
        Renderer::with_options(&RendererOptions::from_env()?)
    }

    /// A renderer on an adapter chosen by `options` (golden tests pin Vulkan and a CPU adapter).
    pub fn with_options(options: &RendererOptions) -> Result<Renderer, RenderError> {
        let adapter = request_adapter(options)?;
        let limits = adapter.limits();
        let (device, queue) = request_device(&adapter, &limits)?;
        let errors = keep_errors(&device);
        let renderer = Renderer {
            info: adapter.get_info(),
            errors,
            max_dimension: limits.max_texture_dimension_2d,
            pipelines: Pipelines::new(&device),
            ground_buffer: InstanceBuffer::new("ground"),
            grain_buffer: InstanceBuffer::new("grains"),
            segment_buffer: InstanceBuffer::new("segments"),
            triangle_buffer: InstanceBuffer::new("triangles"),
            target: None,
            order: Vec::new(),
            grains: Vec::new(),
            segments: Vec::new(),
            triangles: Vec::new(),
            device,
            queue,
        };
        renderer.check()?;
        Ok(renderer)
    }

    /// Fails with the first error the device reported since the last check, if any.
    fn check(&self) -> Result<(), RenderError> {
        let error = self
            .errors
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        error.map_or(Ok(()), |error| {
            Err(RenderError::Gpu {
                adapter: self.adapter_info(),
                error,
            })
        })
    }

    /// The adapter in use, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu, llvmpipe ...)`.
    pub fn adapter_info(&self) -> String {
        let info = &self.info;
        format!(
            "{} ({:?}, {:?}, {} {})",
            info.name, info.backend, info.device_type, info.driver, info.driver_info
        )
    }

    /// Renders `frame` and reads it back as an sRGB image, labels and scale bar included.
    pub fn render(&mut self, frame: &Frame) -> Result<image::RgbaImage, RenderError> {
        let (width, height) = (frame.width, frame.height);
        if width == 0 || height == 0 || width.max(height) > self.max_dimension {
            return Err(RenderError::InvalidFrame(format!(
                "size {width}x{height} outside 1..={} pixels",
                self.max_dimension
            )));
        }
        let eye = Eye::new(&frame.camera, width, height)?;
        let spheres = !matches!(frame.camera, Camera::Ortho2d { .. });
        let (grains, segments, triangles) = if spheres {
            self.prepare_3d(frame, &eye);
            (&self.grains[..], &self.segments[..], &self.triangles[..])
        } else {
            (&frame.grains[..], &frame.segments[..], &frame.triangles[..])
        };
        let ground = &frame.ground[..];
        let depths = depth_range(&eye, grains, segments, [ground, triangles]);
        let globals = globals(&eye, depths, height, grains);
        self.queue
            .write_buffer(&self.pipelines.globals, 0, bytemuck::bytes_of(&globals));
        let (device, queue) = (&self.device, &self.queue);
        let slices = [
            self.ground_buffer.upload(device, queue, ground),
            self.grain_buffer.upload(device, queue, grains),
            self.segment_buffer.upload(device, queue, segments),
            self.triangle_buffer.upload(device, queue, triangles),
        ];

        if self
            .target
            .as_ref()
            .is_none_or(|t| (t.width, t.height) != (width, height))
        {
            let layouts = [&self.pipelines.depth_layout, &self.pipelines.smooth_layout];
            self.target = Some(Target::new(device, layouts, width, height));
        }
        let target = self.target.as_ref().expect("target was just ensured");

        let mut encoder = device.create_command_encoder(&Default::default());
        let clear = frame.background.map(f64::from);
        encode_passes(
            &mut encoder,
            &self.pipelines,
            target,
            spheres,
            slices,
            clear,
        );
        target.copy_to_staging(&mut encoder);
        queue.submit([encoder.finish()]);
        self.check()?;

        let mut img = target.read_back(device)?;
        self.check()?;
        overlay::draw_labels(&mut img, &frame.labels);
        if let Some(key) = &frame.key {
            overlay::draw_key(&mut img, key);
        }
        if let Some(bar) = &frame.scale_bar {
            overlay::draw_scale_bar(&mut img, bar, eye.scale_bar_px, frame.background);
        }
        Ok(img)
    }

    /// Fills the scratch lists for a 3D view: cut-away filtering, spheres and walls sorted back
    /// to front so that their anti-aliased (blended) edges composite over what lies behind.
    fn prepare_3d(&mut self, frame: &Frame, eye: &Eye) {
        self.order.clear();
        self.order.extend(
            (0u32..)
                .zip(&frame.grains)
                .filter(|(_, g)| eye.keeps(g.center))
                .map(|(i, g)| (eye.depth(g.center), i)),
        );
        self.order.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
        self.grains.clear();
        self.grains
            .extend(self.order.iter().map(|&(_, i)| frame.grains[i as usize]));

        self.segments.clear();
        self.segments.extend(
            frame
                .segments
                .iter()
                .filter(|s| eye.keeps(centroid(&[s.a, s.b])))
                .copied(),
        );

        self.triangles.clear();
        self.triangles.extend(
            frame
                .triangles
                .iter()
                .filter(|t| eye.keeps(centroid(&t.p)))
                .copied(),
        );
        self.triangles.sort_unstable_by(|a, b| {
            let depth = |t: &Triangle| eye.depth(centroid(&t.p));
            depth(b).total_cmp(&depth(a))
        });
    }
}

/// A pipeline, its instances (if any) and the vertices of one instance.
type Batch<'a> = (
    &'a wgpu::RenderPipeline,
    Option<(wgpu::BufferSlice<'a>, u32)>,
    u32,
);

/// Draws each batch that has instances.
fn draw(pass: &mut wgpu::RenderPass<'_>, globals: &wgpu::BindGroup, batches: &[Batch<'_>]) {
    pass.set_bind_group(0, globals, &[]);
    for (pipeline, slice, vertices) in batches {
        if let Some((slice, count)) = slice {
            pass.set_pipeline(pipeline);
            pass.set_vertex_buffer(0, *slice);
            pass.draw(0..*vertices, 0..*count);
        }
    }
}

/// The instances of the ground, the grains, the segments and the triangles, as uploaded.
type Slices<'a> = [Option<(wgpu::BufferSlice<'a>, u32)>; 4];

/// Records the passes of a frame, cleared to `clear`, on `target`. 2D: everything in one
/// pass. 3D (`spheres`): the ground and the spheres, their depth kept; the ambient occlusion
/// of each pixel from that depth; the colour multiplied by it, smoothed; the segments and
/// walls on top, depth-tested.
fn encode_passes(
    encoder: &mut wgpu::CommandEncoder,
    pipelines: &Pipelines,
    target: &Target,
    spheres: bool,
    [ground_slice, grain_slice, segment_slice, triangle_slice]: Slices<'_>,
    clear: [f64; 4],
) {
    let grain_pipeline = if spheres {
        &pipelines.sphere
    } else {
        &pipelines.disc
    };
    let solid = [
        (&pipelines.ground, ground_slice, 3),
        (grain_pipeline, grain_slice, 4),
    ];
    let overlays = [
        (&pipelines.segment, segment_slice, 4),
        (&pipelines.triangle, triangle_slice, 3),
    ];
    let globals = &pipelines.bind_group;
    let color = &target.color_view;
    if spheres {
        let mut pass = target.pass(encoder, color, Some(clear), Some(true));
        draw(&mut pass, globals, &solid);
        drop(pass);
        let white = Some([1.0; 4]);
        for (view, clear, pipeline, group) in [
            (
                &target.occlusion_view,
                white,
                &pipelines.occlusion,
                &target.depth_group,
            ),
            (color, None, &pipelines.shade, &target.smooth_group),
        ] {
            let mut pass = target.pass(encoder, view, clear, None);
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, globals, &[]);
            pass.set_bind_group(1, group, &[]);
            pass.draw(0..3, 0..1);
        }
        let mut pass = target.pass(encoder, color, None, Some(false));
        draw(&mut pass, globals, &overlays);
    } else {
        let mut pass = target.pass(encoder, color, Some(clear), Some(false));
        draw(&mut pass, globals, &solid);
        draw(&mut pass, globals, &overlays);
    }
}

/// The uniforms of a frame seen by `eye`, its depth within `depths`, `height` pixels high:
/// the ambient occlusion reaches [`OCCLUSION_RADII`] mean radii of its `grains`.
fn globals(eye: &Eye, depths: Option<(f32, f32)>, height: u32, grains: &[Grain]) -> Globals {
    let proj = eye.projection(depths, height);
    let mean_radius = grains.iter().map(|g| g.radius).sum::<f32>() / grains.len().max(1) as f32;
    Globals {
        view: eye.view.to_cols_array_2d(),
        proj: proj.to_cols_array_2d(),
        inv_proj: proj.inverse().to_cols_array_2d(),
        px: [eye.px.0, eye.px.1],
        ortho: if eye.ortho { 1.0 } else { 0.0 },
        occlusion_radius: OCCLUSION_RADII * mean_radius,
    }
}

/// Mean of some points (the cut-away keeps or drops a segment or a triangle by it).
fn centroid(points: &[[f32; 3]]) -> [f32; 3] {
    let n = points.len() as f32;
    std::array::from_fn(|k| points.iter().map(|p| p[k]).sum::<f32>() / n)
}

/// View-depth interval `[near, far]` covered by everything drawn (the ground's triangles and
/// the others), `None` when nothing is.
fn depth_range(
    eye: &Eye,
    grains: &[Grain],
    segments: &[Segment],
    triangles: [&[Triangle]; 2],
) -> Option<(f32, f32)> {
    let spans = grains
        .iter()
        .map(|g| (g.center, g.radius))
        .chain(
            segments
                .iter()
                .flat_map(|s| [(s.a, s.width), (s.b, s.width)]),
        )
        .chain(
            triangles
                .into_iter()
                .flatten()
                .flat_map(|t| t.p.map(|p| (p, 0.0))),
        );
    spans
        .map(|(p, extent)| {
            let s = eye.depth(p);
            (s - extent, s + extent)
        })
        .reduce(|(lo, hi), (l, h)| (lo.min(l), hi.max(h)))
}

/// A vertex buffer of instances, grown (never shrunk) to fit the largest frame seen.
struct InstanceBuffer {
    label: &'static str,
    buffer: Option<wgpu::Buffer>,
}

impl InstanceBuffer {
    fn new(label: &'static str) -> InstanceBuffer {
        InstanceBuffer {
            label,
            buffer: None,
        }
    }

    /// Copies `items` to the device; returns the slice to bind and the instance count.
    fn upload<T: Pod>(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        items: &[T],
    ) -> Option<(wgpu::BufferSlice<'_>, u32)> {
        if items.is_empty() {
            return None;
        }
        let bytes: &[u8] = bytemuck::cast_slice(items);
        let size = bytes.len() as u64;
        if self.buffer.as_ref().is_none_or(|b| b.size() < size) {
            self.buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: size.next_power_of_two(),
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        let buffer = self.buffer.as_ref().expect("buffer was just ensured");
        queue.write_buffer(buffer, 0, bytes);
        Some((buffer.slice(..size), items.len() as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipelines::COLOR_FORMAT;

    /// An error of the device (here a texture of no size) is the next check's `Err`, once,
    /// rather than wgpu's default panic.
    #[test]
    fn device_errors_are_returned_not_panicked() {
        let renderer = Renderer::new().unwrap_or_else(|e| panic!("{e}"));
        let _empty = renderer.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("empty"),
            size: wgpu::Extent3d {
                width: 0,
                ..Default::default()
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOR_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        match renderer.check() {
            Err(e @ RenderError::Gpu { .. }) => {
                let message = e.to_string();
                assert!(
                    message.contains("empty") && !message.contains('\n'),
                    "{message}"
                );
            }
            other => panic!("expected the texture's error, got {other:?}"),
        }
        renderer.check().expect("reported once");
    }
}
