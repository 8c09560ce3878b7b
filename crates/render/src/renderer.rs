//! The off-screen wgpu renderer: adapter selection, pipelines, reused buffers, read-back.

use std::sync::{Arc, Mutex, PoisonError, mpsc};

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::view::Eye;
use crate::{Camera, Frame, Grain, RenderError, Segment, Triangle, overlay};

/// Environment variable pinning the wgpu backend: `vulkan` or `gl`.
const BACKEND_VAR: &str = "TALUS_WGPU_BACKEND";
const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The ambient occlusion's factor on the colour, a pixel's, before it is smoothed.
const OCCLUSION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;
/// Quads are 4-vertex strips; the shaders compute their corners from the vertex index.
const STRIP: wgpu::PrimitiveTopology = wgpu::PrimitiveTopology::TriangleStrip;

/// A graphics API wgpu can drive on Linux, for pinning the adapter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// Vulkan; on machines without a GPU, Mesa's lavapipe (`mesa-vulkan-drivers libvulkan1`).
    Vulkan,
    /// OpenGL ES through EGL; without a GPU, Mesa's llvmpipe (`libegl1 libgl1-mesa-dri`).
    Gl,
}

/// How [`Renderer::with_options`] picks its adapter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RendererOptions {
    /// Only this backend (`None`: any).
    pub backend: Option<Backend>,
    /// Only a software (CPU) adapter, for images that must not depend on the machine's GPU.
    pub fallback_only: bool,
}

impl RendererOptions {
    /// Options from the environment: `TALUS_WGPU_BACKEND` (`vulkan` or `gl`, unset or empty for
    /// any) pins the backend; any adapter type is allowed.
    pub fn from_env() -> Result<RendererOptions, RenderError> {
        let backend = match std::env::var(BACKEND_VAR) {
            Err(_) => None,
            Ok(name) => match name.to_ascii_lowercase().as_str() {
                "" => None,
                "vulkan" => Some(Backend::Vulkan),
                "gl" => Some(Backend::Gl),
                _ => return Err(RenderError::UnknownBackend(name)),
            },
        };
        Ok(RendererOptions {
            backend,
            fallback_only: false,
        })
    }
}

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
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// The layouts of the ambient occlusion's bindings: the depth buffer, and the depth
    /// buffer with the occlusion to smooth.
    depth_layout: wgpu::BindGroupLayout,
    smooth_layout: wgpu::BindGroupLayout,
    ground: wgpu::RenderPipeline,
    occlusion: wgpu::RenderPipeline,
    shade: wgpu::RenderPipeline,
    disc: wgpu::RenderPipeline,
    sphere: wgpu::RenderPipeline,
    segment: wgpu::RenderPipeline,
    triangle: wgpu::RenderPipeline,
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

/// Uniforms shared by all pipelines; mirrors `Globals` in `render.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Globals {
    view: [[f32; 4]; 4],
    proj: [[f32; 4]; 4],
    inv_proj: [[f32; 4]; 4],
    px: [f32; 2],
    ortho: f32,
    occlusion_radius: f32,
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
        // Unpinned, Vulkan (or the platform's primary API) is tried before GL: GL's EGL probing
        // is slower and noisier, and a fixed order keeps the choice reproducible.
        let backend_order: &[wgpu::Backends] = match options.backend {
            None => &[wgpu::Backends::PRIMARY, wgpu::Backends::GL],
            Some(Backend::Vulkan) => &[wgpu::Backends::VULKAN],
            Some(Backend::Gl) => &[wgpu::Backends::GL],
        };
        let fallback_order: &[bool] = if options.fallback_only {
            &[true]
        } else {
            &[false, true]
        };
        let mut failures = Vec::new();
        let mut found = None;
        'search: for &backends in backend_order {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends,
                ..wgpu::InstanceDescriptor::new_without_display_handle()
            });
            for &force_fallback_adapter in fallback_order {
                let request = instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter,
                    compatible_surface: None,
                    apply_limit_buckets: false,
                });
                match pollster::block_on(request) {
                    Ok(adapter) => {
                        found = Some(adapter);
                        break 'search;
                    }
                    Err(e) => failures.push(format!(
                        "{backends:?} with force_fallback_adapter={force_fallback_adapter}: {e}"
                    )),
                }
            }
        }
        let adapter = found.ok_or_else(|| RenderError::NoAdapter(failures.join("; ")))?;
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("talus-render"),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        // wgpu's default handler of the device's errors (a shader its backend cannot
        // translate, a failed validation) panics; they are kept instead, for `check`, on one
        // line: "Validation Error: In Device::create_render_pipeline, label = ...: ...".
        let errors = Arc::new(Mutex::new(None));
        let slot = Arc::clone(&errors);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let text = e.to_string();
            let line: Vec<&str> = text
                .lines()
                .map(|l| l.trim().trim_end_matches(':'))
                .filter(|l| !l.is_empty() && *l != "Caused by")
                .collect();
            let mut slot = slot.lock().unwrap_or_else(PoisonError::into_inner);
            slot.get_or_insert_with(|| line.join(": "));
        }));

        let globals = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("globals"),
            contents: bytemuck::bytes_of(&Globals::zeroed()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let texture = |binding, sample_type| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type,
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        // The depth buffer too is read as unfilterable floats: GLSL cannot load a depth texture.
        let unfiltered = wgpu::TextureSampleType::Float { filterable: false };
        let depth = texture(0, unfiltered);
        let depth_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("depth"),
            entries: &[depth],
        });
        let smooth_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("smooth"),
            entries: &[depth, texture(1, unfiltered)],
        });
        let pipelines = Pipelines {
            device: &device,
            layout: device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("talus-render"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            }),
            shader: device.create_shader_module(wgpu::include_wgsl!("render.wgsl")),
        };
        let with = |second: &wgpu::BindGroupLayout| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("occlusion"),
                bind_group_layouts: &[Some(&layout), Some(second)],
                immediate_size: 0,
            })
        };
        let occlusion =
            pipelines.full_screen(&with(&depth_layout), "occlusion_fs", OCCLUSION_FORMAT, None);
        let shade = pipelines.full_screen(
            &with(&smooth_layout),
            "shade_fs",
            COLOR_FORMAT,
            Some(MULTIPLY),
        );
        const GRAIN: &[wgpu::VertexAttribute] =
            &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32, 2 => Float32x4];
        const SEGMENT: &[wgpu::VertexAttribute] = &wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32, 3 => Float32x4
        ];
        const TRIANGLE: &[wgpu::VertexAttribute] = &wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x4
        ];
        // Discs blend in draw order; the ground and the spheres own the depth buffer; segments
        // and see-through walls are depth-tested against them without hiding each other.
        let ground = pipelines.build::<Triangle>(
            "triangle",
            TRIANGLE,
            wgpu::PrimitiveTopology::TriangleList,
            true,
            wgpu::CompareFunction::Less,
        );
        let disc =
            pipelines.build::<Grain>("disc", GRAIN, STRIP, false, wgpu::CompareFunction::Always);
        let sphere =
            pipelines.build::<Grain>("sphere", GRAIN, STRIP, true, wgpu::CompareFunction::Less);
        let segment = pipelines.build::<Segment>(
            "segment",
            SEGMENT,
            STRIP,
            false,
            wgpu::CompareFunction::LessEqual,
        );
        let triangle = pipelines.build::<Triangle>(
            "triangle",
            TRIANGLE,
            wgpu::PrimitiveTopology::TriangleList,
            false,
            wgpu::CompareFunction::LessEqual,
        );
        let renderer = Renderer {
            info: adapter.get_info(),
            errors,
            max_dimension: limits.max_texture_dimension_2d,
            globals,
            bind_group,
            depth_layout,
            smooth_layout,
            ground,
            occlusion,
            shade,
            disc,
            sphere,
            segment,
            triangle,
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
        let proj = eye.projection(depths, height);
        let mean_radius = grains.iter().map(|g| g.radius).sum::<f32>() / grains.len().max(1) as f32;
        let globals = Globals {
            view: eye.view.to_cols_array_2d(),
            proj: proj.to_cols_array_2d(),
            inv_proj: proj.inverse().to_cols_array_2d(),
            px: [eye.px.0, eye.px.1],
            ortho: if eye.ortho { 1.0 } else { 0.0 },
            occlusion_radius: OCCLUSION_RADII * mean_radius,
        };
        self.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        let (device, queue) = (&self.device, &self.queue);
        let ground_slice = self.ground_buffer.upload(device, queue, ground);
        let grain_slice = self.grain_buffer.upload(device, queue, grains);
        let segment_slice = self.segment_buffer.upload(device, queue, segments);
        let triangle_slice = self.triangle_buffer.upload(device, queue, triangles);

        if self
            .target
            .as_ref()
            .is_none_or(|t| (t.width, t.height) != (width, height))
        {
            self.target = Some(Target::new(
                device,
                [&self.depth_layout, &self.smooth_layout],
                width,
                height,
            ));
        }
        let target = self.target.as_ref().expect("target was just ensured");

        let mut encoder = device.create_command_encoder(&Default::default());
        let grain_pipeline = if spheres { &self.sphere } else { &self.disc };
        let solid = [
            (&self.ground, ground_slice, 3),
            (grain_pipeline, grain_slice, 4),
        ];
        let overlays = [
            (&self.segment, segment_slice, 4),
            (&self.triangle, triangle_slice, 3),
        ];
        let clear = frame.background.map(f64::from);
        // 2D: everything in one pass. 3D: the ground and the spheres, their depth kept; the
        // ambient occlusion of each pixel from that depth; the colour multiplied by it,
        // smoothed; the segments and walls on top, depth-tested.
        let color = &target.color_view;
        if spheres {
            let mut pass = target.pass(&mut encoder, color, Some(clear), Some(true));
            draw(&mut pass, &self.bind_group, &solid);
            drop(pass);
            let white = Some([1.0; 4]);
            for (view, clear, pipeline, group) in [
                (
                    &target.occlusion_view,
                    white,
                    &self.occlusion,
                    &target.depth_group,
                ),
                (color, None, &self.shade, &target.smooth_group),
            ] {
                let mut pass = target.pass(&mut encoder, view, clear, None);
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &self.bind_group, &[]);
                pass.set_bind_group(1, group, &[]);
                pass.draw(0..3, 0..1);
            }
            let mut pass = target.pass(&mut encoder, color, None, Some(false));
            draw(&mut pass, &self.bind_group, &overlays);
        } else {
            let mut pass = target.pass(&mut encoder, color, Some(clear), Some(false));
            draw(&mut pass, &self.bind_group, &solid);
            draw(&mut pass, &self.bind_group, &overlays);
        }
        encoder.copy_texture_to_buffer(
            target.color.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &target.staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(target.padded_row),
                    rows_per_image: None,
                },
            },
            target.color.size(),
        );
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

struct Pipelines<'a> {
    device: &'a wgpu::Device,
    layout: wgpu::PipelineLayout,
    shader: wgpu::ShaderModule,
}

impl Pipelines<'_> {
    /// A pipeline drawing one `T` per instance with the `{name}_vs` / `{name}_fs` entry points.
    fn build<T>(
        &self,
        name: &str,
        attributes: &[wgpu::VertexAttribute],
        topology: wgpu::PrimitiveTopology,
        depth_write: bool,
        depth_compare: wgpu::CompareFunction,
    ) -> wgpu::RenderPipeline {
        let (vs, fs) = (format!("{name}_vs"), format!("{name}_fs"));
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(name),
                layout: Some(&self.layout),
                vertex: wgpu::VertexState {
                    module: &self.shader,
                    entry_point: Some(&vs),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: size_of::<T>() as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(depth_compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &self.shader,
                    entry_point: Some(&fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}

/// A blend that multiplies the colour below by the fragment's colour (alpha kept).
const MULTIPLY: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::Src,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

impl Pipelines<'_> {
    /// A pass of the ambient occlusion: one triangle over the whole image (`occlusion_vs`),
    /// its fragments `fragment` written to a target of `format`, blended as `blend` says.
    fn full_screen(
        &self,
        layout: &wgpu::PipelineLayout,
        fragment: &str,
        format: wgpu::TextureFormat,
        blend: Option<wgpu::BlendState>,
    ) -> wgpu::RenderPipeline {
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(fragment),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &self.shader,
                    entry_point: Some("occlusion_vs"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &self.shader,
                    entry_point: Some(fragment),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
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

/// The colour and depth attachments of one image size and the buffer it is read back through.
struct Target {
    width: u32,
    height: u32,
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    /// Each pixel's ambient occlusion, before it is smoothed.
    occlusion_view: wgpu::TextureView,
    /// The depth buffer bound for the ambient occlusion's pass, and with the occlusion for
    /// the pass that smooths it onto the colour.
    depth_group: wgpu::BindGroup,
    smooth_group: wgpu::BindGroup,
    staging: wgpu::Buffer,
    /// Bytes per row in `staging`: the image row padded to wgpu's 256-byte copy alignment.
    padded_row: u32,
}

impl Target {
    fn new(
        device: &wgpu::Device,
        [depth_layout, smooth_layout]: [&wgpu::BindGroupLayout; 2],
        width: u32,
        height: u32,
    ) -> Target {
        let texture = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let color = texture(
            "color",
            COLOR_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = texture(
            "depth",
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let depth_view = depth.create_view(&Default::default());
        let occlusion_view = texture(
            "occlusion",
            OCCLUSION_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        )
        .create_view(&Default::default());
        let group = |layout, views: &[&wgpu::TextureView]| {
            let entries: Vec<wgpu::BindGroupEntry> = (0..)
                .zip(views)
                .map(|(binding, view)| wgpu::BindGroupEntry {
                    binding,
                    resource: wgpu::BindingResource::TextureView(view),
                })
                .collect();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("occlusion"),
                layout,
                entries: &entries,
            })
        };
        let depth_group = group(depth_layout, &[&depth_view]);
        let smooth_group = group(smooth_layout, &[&depth_view, &occlusion_view]);
        let padded_row = (4 * width).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("staging"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Target {
            width,
            height,
            color_view: color.create_view(&Default::default()),
            depth_view,
            occlusion_view,
            depth_group,
            smooth_group,
            color,
            staging,
            padded_row,
        }
    }

    /// A render pass on `view`, cleared to `clear` or loaded; with the depth buffer cleared
    /// (with `clear`) or loaded, and kept for a later pass or not as `depth` says, or without
    /// it (`None`: the pass reads it as a texture).
    fn pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        clear: Option<[f64; 4]>,
        depth: Option<bool>,
    ) -> wgpu::RenderPass<'e> {
        let load = match clear {
            Some([r, g, b, a]) => wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
            None => wgpu::LoadOp::Load,
        };
        let depth_load = match clear {
            Some(_) => wgpu::LoadOp::Clear(1.0),
            None => wgpu::LoadOp::Load,
        };
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: depth.map(|keep| wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: depth_load,
                    store: if keep {
                        wgpu::StoreOp::Store
                    } else {
                        wgpu::StoreOp::Discard
                    },
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// Waits for the submitted copy and strips the row padding.
    fn read_back(&self, device: &wgpu::Device) -> Result<image::RgbaImage, RenderError> {
        let (tx, rx) = mpsc::channel();
        self.staging
            .map_async(wgpu::MapMode::Read, .., move |result| {
                // The receiver outlives the poll below; a failed send cannot happen.
                let _ = tx.send(result);
            });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let row = 4 * self.width as usize;
        let mut pixels = Vec::with_capacity(row * self.height as usize);
        {
            let mapped = self
                .staging
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for line in mapped.chunks_exact(self.padded_row as usize) {
                pixels.extend_from_slice(&line[..row]);
            }
        }
        self.staging.unmap();
        image::RgbaImage::from_raw(self.width, self.height, pixels)
            .ok_or_else(|| RenderError::Readback("pixel buffer of the wrong size".into()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
