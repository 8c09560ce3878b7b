//! The render target of one image size: its colour, depth and occlusion attachments, the
//! passes drawing on them, and the read-back of the finished image.

use std::sync::mpsc;

use crate::RenderError;
use crate::pipelines::{COLOR_FORMAT, DEPTH_FORMAT, OCCLUSION_FORMAT};

/// The colour and depth attachments of one image size and the buffer it is read back through.
pub(crate) struct Target {
    pub width: u32,
    pub height: u32,
    color: wgpu::Texture,
    pub color_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    /// Each pixel's ambient occlusion, before it is smoothed.
    pub occlusion_view: wgpu::TextureView,
    /// The depth buffer bound for the ambient occlusion's pass, and with the occlusion for
    /// the pass that smooths it onto the colour.
    pub depth_group: wgpu::BindGroup,
    pub smooth_group: wgpu::BindGroup,
    staging: wgpu::Buffer,
    /// Bytes per row in `staging`: the image row padded to wgpu's 256-byte copy alignment.
    padded_row: u32,
}

impl Target {
    /// The target of a `width` x `height` image, its occlusion's textures bound with the
    /// pipelines' layouts.
    pub fn new(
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
    pub fn pass<'e>(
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

    /// Records the copy of the finished colour to the staging buffer, for [`Target::read_back`].
    pub fn copy_to_staging(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            self.color.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: None,
                },
            },
            self.color.size(),
        );
    }

    /// Waits for the submitted copy and strips the row padding.
    pub fn read_back(&self, device: &wgpu::Device) -> Result<image::RgbaImage, RenderError> {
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
