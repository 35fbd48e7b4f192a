//! Compositing a window frame: the trace targets the scene is drawn into, the copy or
//! blit that puts the traced image into the image area of the window, and egui's
//! paint on top.
//!
//! When the image fills the window at render scale 1 in the surface's own format, the
//! frame is a texture copy; otherwise one render pass clears the window, blits the
//! image into the image area's viewport and puts egui's painting on top, painted again
//! only when it changed ([`OverlayCache`]).

use raysandbox::gpu::Gpu;
use raysandbox::pipeline::DISPLAY_ENCODED_FORMAT;
use raysandbox::renderer::{FrameParams, RenderExtras, Renderer};

use super::overlay_cache::OverlayCache;
use super::view::ImageArea;

/// One trace target: the texture, and the bind groups that read it.
struct TraceTarget {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    /// Reads this texture in the blit.
    blit: wgpu::BindGroup,
    /// Shows this texture to the shader as `previous_frame`.
    history: wgpu::BindGroup,
}

/// Two trace targets, drawn alternately: each trace reads the other as its previous
/// frame (GLSL Sandbox's backbuffer, and the running mean of accumulation).
struct TracePair {
    targets: [TraceTarget; 2],
    /// The one holding the latest trace.
    shown: usize,
    size: [u32; 2],
    format: wgpu::TextureFormat,
    /// The image has GL's rows, bottom-up (a GLSL shader's).
    bottom_up: bool,
}

/// The GPU objects of compositing.
pub struct Compositor {
    blit_pipeline: wgpu::RenderPipeline,
    /// The blit that flips a bottom-up image.
    flipping_blit_pipeline: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
    egui: egui_wgpu::Renderer,
    /// egui's last painting, and the surface format it paints in.
    overlay: OverlayCache,
    format: wgpu::TextureFormat,
    /// egui textures to free after the next submitted frame.
    textures_to_free: Vec<egui::TextureId>,
    trace: Option<TracePair>,
}

/// What egui draws this frame.
pub struct Overlay {
    pub paint_jobs: Vec<egui::ClippedPrimitive>,
    pub pixels_per_point: f32,
}

impl Compositor {
    /// The blit and egui's renderer for a surface of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Compositor {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit.wgsl"),
            source: wgpu::ShaderSource::Wgsl(raysandbox::builtin_shaders::text(
                "blit.wgsl",
                include_str!("../../shaders/blit.wgsl"),
            )),
        });
        let blit_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    // Read with textureLoad: any float format, filterable or not.
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit pipeline layout"),
            bind_group_layouts: &[Some(&blit_layout)],
            immediate_size: 0,
        });
        let blit = |label, flip: bool| {
            let constants = [("FLIP_Y", f64::from(u8::from(flip)))];
            raysandbox::renderer::fullscreen_pipeline(
                device,
                label,
                &module,
                &pipeline_layout,
                format,
                &constants,
            )
        };
        let blit_pipeline = blit("blit pipeline", false);
        let flipping_blit_pipeline = blit("flipping blit pipeline", true);
        let egui = egui_wgpu::Renderer::new(device, format, egui_wgpu::RendererOptions::default());
        let overlay = OverlayCache::new(device, format, &blit_layout);
        Compositor {
            overlay,
            blit_pipeline,
            flipping_blit_pipeline,
            blit_layout,
            egui,
            format,
            textures_to_free: Vec::new(),
            trace: None,
        }
    }

    /// Makes the trace targets `size` in the renderer's format; true when they were
    /// made anew (then they hold no image yet).
    pub fn ensure_targets(&mut self, device: &wgpu::Device, renderer: &Renderer, size: [u32; 2]) -> bool {
        self.ensure_targets_as(device, renderer, size, renderer.target_format(), renderer.rows_bottom_up())
    }

    /// [`Compositor::ensure_targets`] in `format` with rows `bottom_up` or not, whatever
    /// the renderer draws (a multipass shader's image; `renderer` only gives the
    /// targets' previous-frame bind groups).
    pub fn ensure_targets_as(
        &mut self,
        device: &wgpu::Device,
        renderer: &Renderer,
        size: [u32; 2],
        format: wgpu::TextureFormat,
        bottom_up: bool,
    ) -> bool {
        if self
            .trace
            .as_ref()
            .is_some_and(|t| t.size == size && t.format == format && t.bottom_up == bottom_up)
        {
            return false;
        }
        // Display values (a GLSL shader's) are shown through an sRGB view, which decodes
        // them for the sRGB surface to encode again: the bytes reach the screen as written.
        let shown_as = (format == DISPLAY_ENCODED_FORMAT).then_some(wgpu::TextureFormat::Rgba8UnormSrgb);
        let target = |label| {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: shown_as.as_slice(),
            });
            let view = texture.create_view(&Default::default());
            let blit_view =
                texture.create_view(&wgpu::TextureViewDescriptor { format: shown_as, ..Default::default() });
            let blit = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit bind group"),
                layout: &self.blit_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&blit_view),
                }],
            });
            let history = renderer.history_bind_group(device, &view);
            TraceTarget { texture, view, blit, history }
        };
        let targets = [target("trace target A"), target("trace target B")];
        self.trace = Some(TracePair { targets, shown: 0, size, format, bottom_up });
        true
    }

    /// Records a trace of `frame` into the back target, with the front one as its
    /// previous frame, and makes it the front.
    pub fn trace(
        &mut self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        renderer: &Renderer,
        frame: &FrameParams,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let Some(pair) = &mut self.trace else {
            return;
        };
        let next = 1 - pair.shown;
        let extras = RenderExtras { timestamps, history: Some(&pair.targets[pair.shown].history) };
        renderer.render_with(queue, encoder, &pair.targets[next].view, frame, extras);
        pair.shown = next;
    }

    /// Records a frame of the multipass shader `graph` into the back target and makes it
    /// the front ([`Compositor::ensure_targets_as`] made them in its format).
    pub fn trace_graph(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        graph: &mut raysandbox::multipass::runner::PassGraph,
        frame: &FrameParams,
        keyboard: &raysandbox::keyboard::Keyboard,
        timestamps: Option<&wgpu::QuerySet>,
    ) {
        let Some(pair) = &mut self.trace else {
            return;
        };
        let next = 1 - pair.shown;
        graph.encode(gpu, encoder, &pair.targets[next].view, frame, keyboard, timestamps);
        pair.shown = next;
    }

    /// Whether the latest trace has GL's rows, bottom-up.
    pub fn shown_bottom_up(&self) -> bool {
        self.trace.as_ref().is_some_and(|pair| pair.bottom_up)
    }

    /// The texture holding the latest trace, if there is one.
    pub fn shown_texture(&self) -> Option<&wgpu::Texture> {
        self.trace.as_ref().map(|pair| &pair.targets[pair.shown].texture)
    }

    /// Uploads egui's new textures and schedules the freed ones. Call before a frame
    /// may be skipped, so that no upload is lost.
    pub fn update_textures(&mut self, gpu: &Gpu, mut delta: egui::TexturesDelta) {
        if !delta.set.is_empty() || !delta.free.is_empty() {
            self.overlay.textures_changed();
        }
        for (id, images) in delta.set.drain() {
            for image in images {
                self.egui.update_texture(&gpu.device, &gpu.queue, id, &image);
            }
        }
        self.textures_to_free.extend(delta.free.drain());
    }

    /// Puts the traced image into `area` of `target` (the surface texture) and the
    /// overlay on top, painting it first if it changed. Returns the command buffers egui
    /// needs submitted first.
    pub fn compose(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::Texture,
        copy_allowed: bool,
        area: ImageArea,
        overlay: Overlay,
    ) -> Vec<wgpu::CommandBuffer> {
        let surface_size = [target.width(), target.height()];
        let image = self.trace.as_ref().filter(|_| !area.is_empty()).map(|p| (p, &p.targets[p.shown]));
        let copied = match image {
            Some((pair, shown))
                if copy_allowed
                    && !pair.bottom_up
                    && pair.format == target.format()
                    && pair.size == surface_size
                    && area == (ImageArea { origin: [0, 0], size: surface_size }) =>
            {
                encoder.copy_texture_to_texture(
                    shown.texture.as_image_copy(),
                    target.as_image_copy(),
                    wgpu::Extent3d { width: pair.size[0], height: pair.size[1], depth_or_array_layers: 1 },
                );
                true
            }
            _ => false,
        };
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: surface_size,
            pixels_per_point: overlay.pixels_per_point,
        };
        let empty = overlay.paint_jobs.is_empty();
        let mut buffers = Vec::new();
        if self.overlay.is_stale(&overlay.paint_jobs, &screen) {
            let jobs = overlay.paint_jobs;
            buffers = self.egui.update_buffers(&gpu.device, &gpu.queue, encoder, &jobs, &screen);
            self.overlay.paint(&gpu.device, encoder, &self.egui, self.format, jobs, &screen);
        }
        if copied && empty {
            return buffers;
        }
        let view = target.create_view(&Default::default());
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("window pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: if copied {
                            wgpu::LoadOp::Load
                        } else {
                            wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                        },
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime();
        if let (false, Some((pair, shown))) = (copied, image) {
            let [x, y] = area.origin.map(|v| v as f32);
            let [w, h] = area.size.map(|v| v as f32);
            pass.set_viewport(x, y, w, h, 0.0, 1.0);
            pass.set_pipeline(if pair.bottom_up {
                &self.flipping_blit_pipeline
            } else {
                &self.blit_pipeline
            });
            pass.set_bind_group(0, &shown.blit, &[]);
            pass.draw(0..3, 0..1);
        }
        self.overlay.composite(&mut pass);
        buffers
    }

    /// After the frame was submitted: free the textures egui no longer uses.
    pub fn frame_submitted(&mut self) {
        for id in self.textures_to_free.drain(..) {
            self.egui.free_texture(&id);
        }
    }
}
