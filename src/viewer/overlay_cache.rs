//! egui's painting kept in a texture: painted again only when what egui draws changed
//! (its meshes, its textures, the window's size or scale), and otherwise put over the
//! window by one blended triangle (shaders/overlay.wgsl). On lavapipe painting the
//! panel's text costs about as much as tracing a small scene; most frames of an
//! animation change only the image.

/// The texture of egui's last painting and what it was painted from.
pub struct OverlayCache {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    painted: Option<Painted>,
    /// egui's textures changed since the last painting (a glyph was added).
    textures_changed: bool,
}

struct Painted {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
    size: [u32; 2],
    pixels_per_point: f32,
    jobs: Vec<egui::ClippedPrimitive>,
    /// The pixels egui drew into (x, y, width, height): all the composite covers.
    bounds: [u32; 4],
}

/// The pixels of a `size` window that `jobs` draw into, at `pixels_per_point`: their
/// vertices' box within their clip rectangles, rounded out.
fn drawn_bounds(jobs: &[egui::ClippedPrimitive], pixels_per_point: f32, size: [u32; 2]) -> [u32; 4] {
    let mut drawn = egui::Rect::NOTHING;
    for job in jobs {
        if let egui::epaint::Primitive::Mesh(mesh) = &job.primitive {
            let mut rect = egui::Rect::NOTHING;
            for vertex in &mesh.vertices {
                rect.extend_with(vertex.pos);
            }
            drawn = drawn.union(rect.intersect(job.clip_rect));
        } else {
            drawn = drawn.union(job.clip_rect);
        }
    }
    if !drawn.is_positive() {
        return [0; 4];
    }
    let px = |v: f32, max: u32| ((v * pixels_per_point).max(0.0) as u32).min(max);
    let [x0, y0] = [px(drawn.min.x.floor(), size[0]), px(drawn.min.y.floor(), size[1])];
    let [x1, y1] = [px(drawn.max.x.ceil() + 1.0, size[0]), px(drawn.max.y.ceil() + 1.0, size[1])];
    [x0, y0, x1 - x0, y1 - y0]
}

/// The pixels two rectangles (x, y, width, height) share, as a rectangle (empty: zero
/// width or height).
fn intersection(a: [u32; 4], b: [u32; 4]) -> [u32; 4] {
    let (x0, y0) = (a[0].max(b[0]), a[1].max(b[1]));
    let (x1, y1) = ((a[0] + a[2]).min(b[0] + b[2]), (a[1] + a[3]).min(b[1] + b[3]));
    [x0, y0, x1.saturating_sub(x0), y1.saturating_sub(y0)]
}

/// The rectangles that cover a `size` window outside `area` (x, y, width, height): the
/// full-height strips left and right of it, the strips above and below it; the empty
/// ones left out.
fn outside(area: [u32; 4], size: [u32; 2]) -> impl Iterator<Item = [u32; 4]> {
    let [x, y, w, h] = area;
    let [width, height] = size;
    let (right, bottom) = ((x + w).min(width), (y + h).min(height));
    [
        [0, 0, x.min(width), height],
        [right, 0, width - right, height],
        [x.min(width), 0, right.saturating_sub(x), y.min(height)],
        [x.min(width), bottom, right.saturating_sub(x), height - bottom],
    ]
    .into_iter()
    .filter(|r| r[2] > 0 && r[3] > 0)
}

/// Whether two lists of egui's primitives draw the same.
fn same_jobs(a: &[egui::ClippedPrimitive], b: &[egui::ClippedPrimitive]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(a, b)| {
            a.clip_rect == b.clip_rect
                && match (&a.primitive, &b.primitive) {
                    (egui::epaint::Primitive::Mesh(a), egui::epaint::Primitive::Mesh(b)) => {
                        a.texture_id == b.texture_id && a.indices == b.indices && a.vertices == b.vertices
                    }
                    // A callback draws whatever it likes: never the same.
                    _ => false,
                }
        })
}

impl OverlayCache {
    /// The blended pipeline for a window of `format`; `layout` is the compositor's blit
    /// layout (one texture read with `textureLoad`), which the overlay's texture shares.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        layout: &wgpu::BindGroupLayout,
    ) -> OverlayCache {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("overlay.wgsl"),
            source: wgpu::ShaderSource::Wgsl(raysandbox::builtin_shaders::text(
                "overlay.wgsl",
                include_str!("../../shaders/overlay.wgsl"),
            )),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("overlay pipeline layout"),
            bind_group_layouts: &[Some(layout)],
            immediate_size: 0,
        });
        let premultiplied = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
            operation: wgpu::BlendOperation::Add,
        };
        let pipeline = raysandbox::pipeline::fullscreen_pipeline_blended(
            device,
            "overlay pipeline",
            raysandbox::pipeline::Stages::of(&module),
            &pipeline_layout,
            format,
            &[],
            Some(wgpu::BlendState { color: premultiplied, alpha: premultiplied }),
        );
        OverlayCache { pipeline, layout: layout.clone(), painted: None, textures_changed: true }
    }

    /// egui uploaded or freed a texture: the next frame paints again.
    pub fn textures_changed(&mut self) {
        self.textures_changed = true;
    }

    /// Whether `jobs` at `screen` draw something other than the texture holds.
    pub fn is_stale(&self, jobs: &[egui::ClippedPrimitive], screen: &egui_wgpu::ScreenDescriptor) -> bool {
        self.textures_changed
            || !self.painted.as_ref().is_some_and(|p| {
                p.size == screen.size_in_pixels
                    && p.pixels_per_point == screen.pixels_per_point
                    && same_jobs(&p.jobs, jobs)
            })
    }

    /// Paints `jobs` into the texture (made anew for a new size), cleared to
    /// transparent, and keeps them to compare with the next frame's.
    pub fn paint(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        egui: &egui_wgpu::Renderer,
        format: wgpu::TextureFormat,
        jobs: Vec<egui::ClippedPrimitive>,
        screen: &egui_wgpu::ScreenDescriptor,
    ) {
        let size = screen.size_in_pixels;
        self.textures_changed = false;
        if jobs.is_empty() {
            // Nothing to draw: nothing is composited until egui draws again (and then
            // the texture is cleared first).
            if let Some(painted) = &mut self.painted {
                painted.jobs.clear();
            }
            return;
        }
        let mut painted = match self.painted.take() {
            Some(p) if p.size == size => p,
            _ => self.target(device, format, size),
        };
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("overlay paint"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &painted.view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            egui.render(&mut pass, &jobs, screen);
        }
        painted.bounds = drawn_bounds(&jobs, screen.pixels_per_point, size);
        painted.jobs = jobs;
        painted.pixels_per_point = screen.pixels_per_point;
        self.painted = Some(painted);
        self.textures_changed = false;
    }

    fn target(&self, device: &wgpu::Device, format: wgpu::TextureFormat, size: [u32; 2]) -> Painted {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("overlay"),
            size: wgpu::Extent3d { width: size[0].max(1), height: size[1].max(1), depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("overlay bind group"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            }],
        });
        Painted { texture, view, bind_group, size, pixels_per_point: 0.0, jobs: Vec::new(), bounds: [0; 4] }
    }

    /// Copies the last painting into `target` (the window's surface, opaque, in the
    /// painting's format) everywhere outside `area`, and returns what of the painting lies
    /// inside it (x, y, width, height; maybe empty), for [`OverlayCache::composite`] to
    /// put over the image there; None, copying nothing, when there is no painting of the
    /// target's size. Where egui drew nothing the copy is transparent black, which an
    /// opaque surface shows as the black the window is cleared to; a premultiplied pixel
    /// blended over black is the pixel itself: so the copy shows what clearing and
    /// compositing would, without running a fragment for the panel's pixels.
    pub fn copy_outside(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::Texture,
        area: [u32; 4],
    ) -> Option<[u32; 4]> {
        let size = [target.width(), target.height()];
        let painted = self.painted.as_ref().filter(|p| !p.jobs.is_empty() && p.size == size)?;
        for [x, y, w, h] in outside(area, size) {
            let origin = wgpu::Origin3d { x, y, z: 0 };
            encoder.copy_texture_to_texture(
                wgpu::TexelCopyTextureInfo { origin, ..painted.texture.as_image_copy() },
                wgpu::TexelCopyTextureInfo { origin, ..target.as_image_copy() },
                wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            );
        }
        Some(intersection(painted.bounds, area))
    }

    /// Puts the last painting over what `pass` drew, over the pixels egui drew into
    /// within `within` only (x, y, width, height; nothing when it drew nothing there).
    pub fn composite(&self, pass: &mut wgpu::RenderPass<'_>, within: [u32; 4]) {
        let Some(painted) = self.painted.as_ref().filter(|p| !p.jobs.is_empty()) else { return };
        let [x, y, w, h] = intersection(painted.bounds, within);
        if w == 0 || h == 0 {
            return;
        }
        pass.set_viewport(0.0, 0.0, painted.size[0] as f32, painted.size[1] as f32, 0.0, 1.0);
        pass.set_scissor_rect(x, y, w, h);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &painted.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(x: f32) -> egui::ClippedPrimitive {
        let mut mesh = egui::epaint::Mesh::default();
        mesh.colored_vertex(egui::pos2(x, 0.0), egui::Color32::WHITE);
        mesh.add_triangle(0, 0, 0);
        egui::ClippedPrimitive {
            clip_rect: egui::Rect::EVERYTHING,
            primitive: egui::epaint::Primitive::Mesh(mesh),
        }
    }

    #[test]
    fn the_composite_covers_the_vertices_within_their_clip() {
        let mut mesh = egui::epaint::Mesh::default();
        for (x, y) in [(10.0, 20.0), (30.0, 5.0), (12.0, 40.0)] {
            mesh.colored_vertex(egui::pos2(x, y), egui::Color32::WHITE);
        }
        let clip = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(100.0, 30.0));
        let job = egui::ClippedPrimitive { clip_rect: clip, primitive: egui::epaint::Primitive::Mesh(mesh) };
        // Points 10..30 across and 5..30 down (the clip), at 2 pixels a point, rounded out.
        assert_eq!(drawn_bounds(&[job], 2.0, [1000, 1000]), [20, 10, 42, 52]);
        assert_eq!(drawn_bounds(&[], 2.0, [1000, 1000]), [0; 4]);
    }

    fn overlaps(a: [u32; 4], b: [u32; 4]) -> bool {
        let [_, _, w, h] = intersection(a, b);
        w > 0 && h > 0
    }

    #[test]
    fn the_strips_outside_an_area_cover_the_rest_of_the_window_once() {
        let size = [100, 60];
        for area in [[30, 0, 70, 60], [0, 0, 70, 60], [10, 5, 50, 40], [0, 0, 100, 60], [0, 0, 0, 0]] {
            let strips: Vec<[u32; 4]> = outside(area, size).collect();
            for y in 0..size[1] {
                for x in 0..size[0] {
                    let pixel = [x, y, 1, 1];
                    let covers = strips.iter().filter(|s| overlaps(**s, pixel)).count();
                    let inside = overlaps(area, pixel);
                    assert_eq!(covers, usize::from(!inside), "{area:?} at {x},{y}: {strips:?}");
                }
            }
        }
        assert_eq!(intersection([0, 0, 30, 60], [30, 0, 70, 60])[2], 0);
        assert_eq!(intersection([0, 0, 32, 60], [30, 5, 70, 40]), [30, 5, 2, 40]);
    }

    #[test]
    fn jobs_are_the_same_only_when_every_vertex_is() {
        assert!(same_jobs(&[job(1.0)], &[job(1.0)]));
        assert!(!same_jobs(&[job(1.0)], &[job(2.0)]));
        assert!(!same_jobs(&[job(1.0)], &[job(1.0), job(1.0)]));
        assert!(same_jobs(&[], &[]));
    }
}
