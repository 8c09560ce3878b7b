//! The render pipelines of `render.wgsl` and what they bind: the uniforms shared by all of
//! them, and the layouts of the ambient occlusion's textures.

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::{Grain, Segment, Triangle};

pub(crate) const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The ambient occlusion's factor on the colour, a pixel's, before it is smoothed.
pub(crate) const OCCLUSION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;
/// Quads are 4-vertex strips; the shaders compute their corners from the vertex index.
const STRIP: wgpu::PrimitiveTopology = wgpu::PrimitiveTopology::TriangleStrip;

/// Uniforms shared by all pipelines; mirrors `Globals` in `render.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct Globals {
    pub view: [[f32; 4]; 4],
    pub proj: [[f32; 4]; 4],
    pub inv_proj: [[f32; 4]; 4],
    pub px: [f32; 2],
    pub ortho: f32,
    pub occlusion_radius: f32,
}

/// A renderer's pipelines and bindings, built once with its device.
pub(crate) struct Pipelines {
    /// The [`Globals`], written before each frame, and their bind group (group 0).
    pub globals: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
    /// The layouts of the ambient occlusion's bindings: the depth buffer, and the depth
    /// buffer with the occlusion to smooth.
    pub depth_layout: wgpu::BindGroupLayout,
    pub smooth_layout: wgpu::BindGroupLayout,
    pub ground: wgpu::RenderPipeline,
    pub occlusion: wgpu::RenderPipeline,
    pub shade: wgpu::RenderPipeline,
    pub disc: wgpu::RenderPipeline,
    pub sphere: wgpu::RenderPipeline,
    pub segment: wgpu::RenderPipeline,
    pub triangle: wgpu::RenderPipeline,
}

impl Pipelines {
    /// Builds them on `device`; what it rejects is the renderer's first check's error.
    pub fn new(device: &wgpu::Device) -> Pipelines {
        let (globals, layout, bind_group) = globals(device);
        let [depth_layout, smooth_layout] = occlusion_layouts(device);
        let builder = Builder {
            device,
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
            builder.full_screen(&with(&depth_layout), "occlusion_fs", OCCLUSION_FORMAT, None);
        let shade = builder.full_screen(
            &with(&smooth_layout),
            "shade_fs",
            COLOR_FORMAT,
            Some(MULTIPLY),
        );
        let [ground, disc, sphere, segment, triangle] = builder.instanced();
        Pipelines {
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
        }
    }
}

/// The buffer of the [`Globals`], its layout and its bind group.
fn globals(device: &wgpu::Device) -> (wgpu::Buffer, wgpu::BindGroupLayout, wgpu::BindGroup) {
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
    (globals, layout, bind_group)
}

/// The layouts of the ambient occlusion's textures: the depth buffer (for the occlusion's
/// pass), and the depth buffer and the occlusion (for the pass that smooths it).
fn occlusion_layouts(device: &wgpu::Device) -> [wgpu::BindGroupLayout; 2] {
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
    [depth_layout, smooth_layout]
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

/// What every pipeline is built from: the device, the layout of the globals and the shader.
struct Builder<'a> {
    device: &'a wgpu::Device,
    layout: wgpu::PipelineLayout,
    shader: wgpu::ShaderModule,
}

impl Builder<'_> {
    /// The pipelines drawing instances: the ground, discs, spheres, segments and triangles.
    fn instanced(&self) -> [wgpu::RenderPipeline; 5] {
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
        let ground = self.build::<Triangle>(
            "triangle",
            TRIANGLE,
            wgpu::PrimitiveTopology::TriangleList,
            true,
            wgpu::CompareFunction::Less,
        );
        let disc = self.build::<Grain>("disc", GRAIN, STRIP, false, wgpu::CompareFunction::Always);
        let sphere = self.build::<Grain>("sphere", GRAIN, STRIP, true, wgpu::CompareFunction::Less);
        let segment = self.build::<Segment>(
            "segment",
            SEGMENT,
            STRIP,
            false,
            wgpu::CompareFunction::LessEqual,
        );
        let triangle = self.build::<Triangle>(
            "triangle",
            TRIANGLE,
            wgpu::PrimitiveTopology::TriangleList,
            false,
            wgpu::CompareFunction::LessEqual,
        );
        [ground, disc, sphere, segment, triangle]
    }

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
