//! Compositing a window frame: the trace targets the scene is drawn into, the copy or
//! blit that puts the traced image into the image area of the window, and egui's
//! paint on top.
//!
//! egui's painting is kept in a texture, painted again only when it changed
//! ([`OverlayCache`]). When the image is its area's size (render scale 1) in the
//! surface's own format, the frame is texture copies: the image into its area, and the
//! painting around it when egui drew nothing over the image. Otherwise one render pass
//! clears the window, blits the image into the image area's viewport and composites the
//! painting on top.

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
        let whole = ImageArea { origin: [0, 0], size: surface_size };
        let image = self.trace.as_ref().filter(|_| !area.is_empty()).map(|p| (p, &p.targets[p.shown]));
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
        // The image is copied when it is its area's size in the surface's format, and
        // the rest of the window is then the overlay's copy; what egui drew over the
        // image (the panel's edge) is composited over the copy. A frame of the panel
        // beside an animation so runs few fragments besides the trace's.
        let copyable = image.filter(|(pair, _)| {
            copy_allowed && !pair.bottom_up && pair.format == target.format() && pair.size == area.size
        });
        let [x, y] = area.origin;
        let rect = [x, y, area.size[0], area.size[1]];
        // Where the painting must be composited over the copied image.
        let over_image = match copyable {
            None => None,
            Some(_) if area == whole => Some(rect),
            Some(_) => self.overlay.copy_outside(encoder, target, rect),
        };
        if let (Some(_), Some((pair, shown))) = (over_image, copyable) {
            encoder.copy_texture_to_texture(
                shown.texture.as_image_copy(),
                wgpu::TexelCopyTextureInfo {
                    origin: wgpu::Origin3d { x, y, z: 0 },
                    ..target.as_image_copy()
                },
                wgpu::Extent3d { width: pair.size[0], height: pair.size[1], depth_or_array_layers: 1 },
            );
        }
        let copied = over_image.is_some();
        if (empty && copied) || over_image.is_some_and(|[_, _, w, h]| w == 0 || h == 0) {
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
        self.overlay.composite(&mut pass, over_image.unwrap_or([0, 0, surface_size[0], surface_size[1]]));
        buffers
    }

    /// After the frame was submitted: free the textures egui no longer uses.
    pub fn frame_submitted(&mut self) {
        for id in self.textures_to_free.drain(..) {
            self.egui.free_texture(&id);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use raysandbox::renderer::Output;

    const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
    const WINDOW: [u32; 2] = [96, 48];
    const PANEL: f32 = 40.0;

    /// egui's painting of a side panel `PANEL` points wide and a line over the image
    /// (as the inspector's rays are), one point a pixel.
    fn panel(compositor: &mut Compositor, gpu: &Gpu) -> Overlay {
        let ctx = egui::Context::default();
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(WINDOW[0] as f32, WINDOW[1] as f32),
            )),
            ..Default::default()
        };
        let output = ctx.run_ui(input, |ui| {
            let panel = egui::Panel::left("panel").resizable(false).default_size(PANEL);
            panel.size_range(PANEL..=PANEL).show(ui, |ui| {
                ui.label("panel");
            });
            let stroke = egui::Stroke::new(2.0, egui::Color32::from_rgba_unmultiplied(255, 255, 0, 128));
            ui.painter().line_segment([egui::pos2(50.0, 5.0), egui::pos2(90.0, 30.0)], stroke);
        });
        compositor.update_textures(gpu, output.textures_delta);
        Overlay { paint_jobs: ctx.tessellate(output.shapes, 1.0), pixels_per_point: 1.0 }
    }

    /// With copies the window shows, pixel for pixel, what the render pass shows: the
    /// image copied into its area, the panel's painting copied around it and composited
    /// over it where it reaches in (the line), black below the image where neither is. Only alpha
    /// tells them apart (an opaque surface ignores it): where egui drew nothing the copy
    /// leaves it 0 and the clear 255.
    #[test]
    fn copies_show_what_the_render_pass_shows() {
        let gpu = match Gpu::headless() {
            Ok(gpu) => gpu,
            Err(e) if std::env::var_os("CI").is_some() => panic!("CI needs a GPU adapter: {e}"),
            Err(_) => return,
        };
        let scene = raysandbox::scene::Scene::diffuse();
        let renderer = Renderer::new(&gpu.device, FORMAT, &scene, Output::Shaded).unwrap();
        let mut compositor = Compositor::new(&gpu.device, FORMAT);
        let area = ImageArea { origin: [PANEL as u32, 0], size: [WINDOW[0] - PANEL as u32, WINDOW[1] - 8] };
        compositor.ensure_targets(&gpu.device, &renderer, area.size);
        let mut window = |copy_allowed: bool| {
            let overlay = panel(&mut compositor, &gpu);
            let target = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("window"),
                size: wgpu::Extent3d { width: WINDOW[0], height: WINDOW[1], depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_DST
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            let frame = FrameParams::new(&scene.camera, area.size).unwrap();
            compositor.trace(&gpu.queue, &mut encoder, &renderer, &frame, None);
            let mut buffers = compositor.compose(&gpu, &mut encoder, &target, copy_allowed, area, overlay);
            buffers.push(encoder.finish());
            gpu.queue.submit(buffers);
            compositor.frame_submitted();
            raysandbox::gpu::read_texture(&gpu, &target, false).unwrap()
        };
        let (copied, drawn) = (window(true), window(false));
        let mut transparent = 0;
        for (x, y, c) in copied.enumerate_pixels() {
            let d = drawn.get_pixel(x, y);
            assert_eq!(c.0[..3], d.0[..3], "pixel {x},{y}");
            transparent += usize::from(c.0[3] != d.0[3]);
        }
        let inside = |x: u32, y: u32| x >= area.origin[0] && y < area.size[1];
        let panel_grey =
            |x: u32, y: u32| !inside(x, y) && drawn.get_pixel(x, y).0[..3].iter().all(|&v| v > 0);
        assert!(transparent > 0, "the copy path ran (egui left pixels transparent)");
        assert!((0..WINDOW[1]).all(|y| panel_grey(1, y)), "the panel is painted");
        let coloured = |(x, y, p): (u32, u32, &image::Rgba<u8>)| inside(x, y) && p.0[0] != p.0[2];
        assert!(drawn.enumerate_pixels().any(coloured), "the image is there");
    }
}
