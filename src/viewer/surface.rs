//! The window's surface: its format, its configuration, resizing, and acquiring the
//! texture a frame is drawn into (reconfiguring when it is lost or outdated).

use std::sync::Arc;

use anyhow::{Result, anyhow};
use winit::window::Window;

use raysandbox::gpu::{Gpu, OFFSCREEN_FORMAT};

/// The surface and how it is configured.
pub struct WindowSurface {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The format the scene is traced in when it is shown as it is: the surface's own
    /// sRGB format, so that an image the size of the window is copied, not blitted.
    pub trace_format: wgpu::TextureFormat,
    /// The surface takes texture copies of `trace_format` and ignores alpha (opaque), so
    /// that a copy of the overlay's premultiplied pixels shows what blending them over
    /// black would (src/viewer/compositor.rs).
    pub takes_copies: bool,
}

/// The texture of one frame, or why there is none this time.
pub enum Acquired {
    Frame(wgpu::SurfaceTexture),
    /// Nothing to draw into now (lost, outdated, occluded, timed out): try next frame.
    Skip,
}

impl WindowSurface {
    /// Configures `surface` (created for `window` on `gpu`'s instance).
    pub fn new(
        surface: wgpu::Surface<'static>,
        gpu: &Gpu,
        window: &Arc<Window>,
        vsync: bool,
    ) -> Result<Self> {
        let size = window.inner_size();
        let caps = surface.get_capabilities(&gpu.adapter);
        // An sRGB surface, so linear colour is encoded as in the offscreen PNGs.
        let format = caps.formats.iter().copied().find(|f| f.is_srgb()).unwrap_or(caps.formats[0]);
        let trace_format = if format.is_srgb() { format } else { OFFSCREEN_FORMAT };
        let opaque = caps.alpha_modes.contains(&wgpu::CompositeAlphaMode::Opaque);
        let takes_copies =
            trace_format == format && opaque && caps.usages.contains(wgpu::TextureUsages::COPY_DST);
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| anyhow!("the adapter cannot present to this window"))?;
        config.format = format;
        config.present_mode =
            if vsync { wgpu::PresentMode::AutoVsync } else { wgpu::PresentMode::AutoNoVsync };
        if takes_copies {
            config.usage |= wgpu::TextureUsages::COPY_DST;
            config.alpha_mode = wgpu::CompositeAlphaMode::Opaque;
        }
        config.desired_maximum_frame_latency = 2;
        let surface = WindowSurface { surface, config, trace_format, takes_copies };
        if size.width > 0 && size.height > 0 {
            surface.surface.configure(&gpu.device, &surface.config);
        }
        log::info!("surface {format:?}, {:?}", surface.config.present_mode);
        Ok(surface)
    }

    /// The surface's format (what the blit and egui draw in).
    pub fn format(&self) -> wgpu::TextureFormat {
        self.config.format
    }

    /// Whether presenting waits for vertical sync (`--no-vsync` turns it off).
    pub fn vsync(&self) -> bool {
        self.config.present_mode == wgpu::PresentMode::AutoVsync
    }

    /// The configured size in physical pixels.
    pub fn size(&self) -> [u32; 2] {
        [self.config.width, self.config.height]
    }

    /// Follows the window to `size`; a zero size (minimised) keeps the old configuration
    /// until the window is restored.
    pub fn resize(&mut self, gpu: &Gpu, size: [u32; 2]) {
        if size[0] > 0 && size[1] > 0 && size != self.size() {
            [self.config.width, self.config.height] = size;
            self.surface.configure(&gpu.device, &self.config);
        }
    }

    /// The texture to draw this frame into.
    pub fn acquire(&self, gpu: &Gpu) -> Result<Acquired> {
        Ok(match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(texture) => Acquired::Frame(texture),
            wgpu::CurrentSurfaceTexture::Suboptimal(texture) => {
                self.surface.configure(&gpu.device, &self.config);
                Acquired::Frame(texture)
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                log::info!("surface outdated or lost: reconfiguring");
                self.surface.configure(&gpu.device, &self.config);
                Acquired::Skip
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => Acquired::Skip,
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(anyhow!("the window surface failed validation"));
            }
        })
    }
}
