//! Choosing the graphics adapter and opening its device, the device's errors kept for the
//! renderer to report rather than panicked on.

use std::sync::{Arc, Mutex, PoisonError};

use crate::RenderError;

/// Environment variable pinning the wgpu backend: `vulkan` or `gl`.
const BACKEND_VAR: &str = "TALUS_WGPU_BACKEND";

/// A graphics API wgpu can drive on Linux, for pinning the adapter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// Vulkan; on machines without a GPU, Mesa's lavapipe (`mesa-vulkan-drivers libvulkan1`).
    Vulkan,
    /// OpenGL ES through EGL; without a GPU, Mesa's llvmpipe (`libegl1 libgl1-mesa-dri`).
    Gl,
}

/// How [`Renderer::with_options`](crate::Renderer::with_options) picks its adapter.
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

/// The first adapter `options` allow, each backend tried with a hardware adapter before a
/// software one; the failures of every try in the error when none is found.
pub(crate) fn request_adapter(options: &RendererOptions) -> Result<wgpu::Adapter, RenderError> {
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
    for &backends in backend_order {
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
                Ok(adapter) => return Ok(adapter),
                Err(e) => failures.push(format!(
                    "{backends:?} with force_fallback_adapter={force_fallback_adapter}: {e}"
                )),
            }
        }
    }
    Err(RenderError::NoAdapter(failures.join("; ")))
}

/// The device of `adapter` with all its `limits` (large frames need its largest textures).
pub(crate) fn request_device(
    adapter: &wgpu::Adapter,
    limits: &wgpu::Limits,
) -> Result<(wgpu::Device, wgpu::Queue), RenderError> {
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("talus-render"),
        required_limits: limits.clone(),
        ..Default::default()
    }))
    .map_err(|e| RenderError::Device(e.to_string()))
}

/// Keeps the first error `device` reports in the slot returned, until the renderer takes it.
///
/// wgpu's default handler of the device's errors (a shader its backend cannot translate, a
/// failed validation) panics; they are kept instead, on one line: "Validation Error: In
/// Device::create_render_pipeline, label = ...: ...".
pub(crate) fn keep_errors(device: &wgpu::Device) -> Arc<Mutex<Option<String>>> {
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
    errors
}
