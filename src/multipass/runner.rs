//! A multipass shader on the GPU: every frame, Buffers A to D and then Image, each its
//! own pipeline, each buffer two float textures that swap roles every frame (one is
//! drawn, the other holds the frame before).
//!
//! A channel bound to a buffer reads the buffer's latest content: this frame's when the
//! buffer runs before the reader, the previous frame's when it is the reader itself or
//! runs after it ([`Graph::reads_previous_frame`]). Buffers are RGBA 32-bit float, as
//! Shadertoy's are where WebGL 2 can draw into float textures, and filterable where the
//! adapter can filter them (`FLOAT32_FILTERABLE`; lavapipe and desktop GPUs can); where
//! it cannot they are 16-bit float, which every adapter filters. They start black, and
//! start again black at a new size or a [`PassGraph::reset`].
//!
//! The Image pass draws into the caller's target ([`DISPLAY_ENCODED_FORMAT`]), in GL's
//! rows, bottom-up, whatever the passes' language ([`PassGraph::rows_bottom_up`]).

use crate::frame::{FrameParams, RenderError};
use crate::gpu::Gpu;
use crate::gpu_scene::GpuSceneData;
use crate::keyboard::Keyboard;
use crate::passes::{Filter, Graph, Input, PassKind, Sampler, Wrap};
use crate::pipeline::{
    DISPLAY_ENCODED_FORMAT, UNIFORM_BLOCK, UNIFORM_BLOCK_USAGE, build_pass_pipeline, layout_entry,
};
use crate::shader::ComposedShader;

use super::channels::View;
use super::media::{self, Mipmapped};
use super::mipmaps::{self, Chain, Downsampler};
use super::{ComposedPass, GraphError};

/// One pass on the GPU.
struct GpuPass {
    kind: PassKind,
    shader: ComposedShader,
    channels: [crate::passes::Channel; 4],
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    samplers: [wgpu::Sampler; 4],
    /// The channels' bind group on even and odd frames (made for the current size).
    groups: Vec<wgpu::BindGroup>,
}

/// A pass's new pipeline, built and not yet in place ([`PassGraph::prepare`]).
pub struct Replacement {
    index: usize,
    pipeline: wgpu::RenderPipeline,
    shader: ComposedShader,
}

/// A texture loaded for a channel: what it was loaded from, and the texture.
struct FileTexture {
    input: Input,
    vflip: bool,
    texture: wgpu::Texture,
}

/// The GPU half of a multipass shader.
pub struct PassGraph {
    passes: Vec<GpuPass>,
    /// Each buffer pass's two textures, by kind.
    buffers: Vec<(PassKind, [wgpu::Texture; 2])>,
    /// The buffers some channel reads with the `mipmap` filter, and their two chains.
    mipmapped: Vec<PassKind>,
    chains: Vec<(PassKind, [Chain; 2])>,
    /// Draws the mipmaps of `mipmapped` (made when there are any).
    downsampler: Option<Downsampler>,
    files: Vec<FileTexture>,
    keyboard: wgpu::Texture,
    black_flat: wgpu::Texture,
    black_cube: wgpu::Texture,
    frame_layout: wgpu::BindGroupLayout,
    frame_buffer: wgpu::Buffer,
    frame_group: wgpu::BindGroup,
    buffer_format: wgpu::TextureFormat,
    /// The buffers' size; `[0, 0]` before the first frame and after a reset.
    size: [u32; 2],
    /// Frames drawn since the buffers were made: which texture of each is drawn.
    frames: u64,
    /// What reads black or a placeholder, one line each.
    warnings: Vec<String>,
}

/// The format of the buffers on `device` (see the module's documentation).
pub fn buffer_format(device: &wgpu::Device) -> wgpu::TextureFormat {
    if device.features().contains(wgpu::Features::FLOAT32_FILTERABLE) {
        wgpu::TextureFormat::Rgba32Float
    } else {
        wgpu::TextureFormat::Rgba16Float
    }
}

impl PassGraph {
    /// Builds every pass's pipeline and loads every file its channels name. A file that
    /// cannot be loaded reads as a placeholder and is reported in
    /// [`PassGraph::warnings`] (a channel reading a missing buffer is
    /// [`super::open`]'s warning); a pass that does not build is an error.
    pub fn new(gpu: &Gpu, passes: Vec<ComposedPass>) -> Result<PassGraph, GraphError> {
        let device = &gpu.device;
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("pass frame layout"),
            entries: &[layout_entry(0, UNIFORM_BLOCK)],
        });
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pass frame"),
            size: std::mem::size_of::<crate::gpu_scene::FrameUniforms>() as u64,
            usage: UNIFORM_BLOCK_USAGE,
            mapped_at_creation: false,
        });
        let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("pass frame"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: frame_buffer.as_entire_binding() }],
        });
        let black = Mipmapped::new(image::RgbaImage::new(1, 1));
        let black_flat = media::upload(device, &gpu.queue, "black channel", std::slice::from_ref(&black));
        let black_cube = media::upload(device, &gpu.queue, "black cubemap", &vec![black; 6]);
        let mut graph = PassGraph {
            passes: Vec::new(),
            buffers: Vec::new(),
            mipmapped: Vec::new(),
            chains: Vec::new(),
            downsampler: None,
            files: Vec::new(),
            keyboard: media::keyboard_texture(device),
            black_flat,
            black_cube,
            frame_layout,
            frame_buffer,
            frame_group,
            buffer_format: buffer_format(device),
            size: [0, 0],
            frames: 0,
            warnings: Vec::new(),
        };
        media::write_keyboard(&gpu.queue, &graph.keyboard, &Keyboard::default());
        graph.mipmapped = mipmapped_buffers(&passes);
        if !graph.mipmapped.is_empty() {
            graph.downsampler = Some(Downsampler::new(device, graph.buffer_format));
        }
        for pass in passes {
            for (k, channel) in pass.channels.iter().enumerate() {
                let reader = format!("{}, iChannel{k}", pass.kind.title());
                graph.load_file(gpu, &channel.input, channel.sampler.vflip, &reader);
            }
            let kind = pass.kind;
            let gpu_pass = graph.build(device, pass).map_err(|error| GraphError::Pass { kind, error })?;
            graph.passes.push(gpu_pass);
        }
        graph.passes.sort_by_key(|p| p.kind);
        Ok(graph)
    }

    /// What reads black or a placeholder, one line each.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The passes, in the order they run.
    pub fn kinds(&self) -> Vec<PassKind> {
        self.passes.iter().map(|p| p.kind).collect()
    }

    /// The composed shader of pass `kind`.
    pub fn shader(&self, kind: PassKind) -> Option<&ComposedShader> {
        self.passes.iter().find(|p| p.kind == kind).map(|p| &p.shader)
    }

    /// The format of the buffers.
    pub fn buffer_format(&self) -> wgpu::TextureFormat {
        self.buffer_format
    }

    /// Whether the image's rows are bottom-up: always, GL's rows are the graph's, for
    /// WGSL passes too (their `pixel` is Shadertoy's `fragCoord`, counted from the
    /// bottom, so that buffers and flipped textures read the same in every pass).
    pub fn rows_bottom_up(&self) -> bool {
        true
    }

    /// The buffers' size (`[0, 0]` before the first frame).
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// Frames drawn since the buffers were cleared.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Loads the file `input` names (once for each file and flip); `reader` names the
    /// pass and channel that read it, in a warning.
    fn load_file(&mut self, gpu: &Gpu, input: &Input, vflip: bool, reader: &str) {
        let known = self.files.iter().any(|f| f.input == *input && f.vflip == vflip);
        let faces = match input {
            _ if known => return,
            Input::Texture(path) => match media::load_image(path, vflip) {
                Ok(image) => vec![image],
                Err(e) => {
                    self.warnings.push(format!("{reader}: {e}: it shows a placeholder"));
                    vec![media::placeholder()]
                }
            },
            Input::Cubemap(paths) => match media::load_cube(paths, vflip) {
                Ok(faces) => faces.into(),
                Err(e) => {
                    self.warnings.push(format!("{reader}: {e}: the cubemap shows a placeholder"));
                    vec![media::placeholder(); 6]
                }
            },
            Input::None | Input::Buffer(_) | Input::Keyboard => return,
        };
        let faces: Vec<Mipmapped> = faces.into_iter().map(Mipmapped::new).collect();
        let texture = media::upload(&gpu.device, &gpu.queue, "channel file", &faces);
        self.files.push(FileTexture { input: input.clone(), vflip, texture });
    }

    /// The pipeline, layout and samplers of `pass`.
    fn build(&self, device: &wgpu::Device, pass: ComposedPass) -> Result<GpuPass, RenderError> {
        let views = pass.channels.each_ref().map(|c| View::of(&c.input));
        let layout = channel_layout(device, views);
        let format = if pass.kind.is_buffer() { self.buffer_format } else { DISPLAY_ENCODED_FORMAT };
        let pipeline = build_pass_pipeline(device, &pass.shader, &[&self.frame_layout, &layout], format)?;
        let samplers = pass.channels.each_ref().map(|c| sampler(device, c.sampler, &c.input));
        Ok(GpuPass {
            kind: pass.kind,
            shader: pass.shader,
            channels: pass.channels,
            layout,
            pipeline,
            samplers,
            groups: Vec::new(),
        })
    }

    /// Replaces pass `pass.kind`'s shader (same channels); on error the pass keeps the
    /// last one that built.
    pub fn replace(&mut self, device: &wgpu::Device, pass: ComposedPass) -> Result<(), RenderError> {
        let built = self.prepare(device, pass)?;
        self.install(built);
        Ok(())
    }

    /// Builds the pipeline that would replace pass `pass.kind`'s (same channels),
    /// changing nothing yet: several passes replaced together are all built first.
    pub fn prepare(&self, device: &wgpu::Device, pass: ComposedPass) -> Result<Replacement, RenderError> {
        let index =
            self.passes.iter().position(|p| p.kind == pass.kind && p.channels == pass.channels).ok_or_else(
                || RenderError::Pipeline(format!("{} has other channels now", pass.kind.title())),
            )?;
        let format = if pass.kind.is_buffer() { self.buffer_format } else { DISPLAY_ENCODED_FORMAT };
        let layouts = [&self.frame_layout, &self.passes[index].layout];
        let pipeline = build_pass_pipeline(device, &pass.shader, &layouts, format)?;
        Ok(Replacement { index, pipeline, shader: pass.shader })
    }

    /// Puts a [`PassGraph::prepare`]d pass in place.
    pub fn install(&mut self, replacement: Replacement) {
        let pass = &mut self.passes[replacement.index];
        pass.pipeline = replacement.pipeline;
        pass.shader = replacement.shader;
    }

    /// Clears the buffers: the next frame is drawn as the first.
    pub fn reset(&mut self) {
        self.size = [0, 0];
        self.frames = 0;
    }

    /// Makes the buffers for `size`, black, and the bind groups that read them.
    fn resize(&mut self, device: &wgpu::Device, size: [u32; 2]) {
        self.size = size;
        self.frames = 0;
        self.buffers = self
            .passes
            .iter()
            .filter(|p| p.kind.is_buffer())
            .map(|p| {
                let levels = if self.mipmapped.contains(&p.kind) { mipmaps::levels(size) } else { 1 };
                (p.kind, [0, 1].map(|_| buffer_texture(device, size, self.buffer_format, p.kind, levels)))
            })
            .collect();
        self.chains = match &self.downsampler {
            Some(downsampler) => self
                .buffers
                .iter()
                .filter(|(kind, _)| self.mipmapped.contains(kind))
                .map(|(kind, textures)| (*kind, textures.each_ref().map(|t| downsampler.chain(device, t))))
                .collect(),
            None => Vec::new(),
        };
        let mut all_groups = Vec::new();
        for pass in &self.passes {
            let groups: Vec<wgpu::BindGroup> =
                (0..2).map(|parity| self.bind_group(device, pass, parity)).collect();
            all_groups.push(groups);
        }
        for (pass, groups) in self.passes.iter_mut().zip(all_groups) {
            pass.groups = groups;
        }
    }

    /// The channels of `pass` on frames of `parity` (0 even, 1 odd).
    fn bind_group(&self, device: &wgpu::Device, pass: &GpuPass, parity: usize) -> wgpu::BindGroup {
        let views: Vec<wgpu::TextureView> = pass
            .channels
            .iter()
            .map(|channel| match &channel.input {
                Input::None => self.black_flat.create_view(&Default::default()),
                Input::Keyboard => self.keyboard.create_view(&Default::default()),
                Input::Buffer(buffer) => match self.buffers.iter().find(|(k, _)| k == buffer) {
                    Some((_, textures)) => {
                        let latest =
                            if Graph::reads_previous_frame(pass.kind, *buffer) { 1 - parity } else { parity };
                        textures[latest].create_view(&Default::default())
                    }
                    None => self.black_flat.create_view(&Default::default()),
                },
                Input::Texture(_) | Input::Cubemap(_) => {
                    let cube = matches!(channel.input, Input::Cubemap(_));
                    let file = self
                        .files
                        .iter()
                        .find(|f| f.input == channel.input && f.vflip == channel.sampler.vflip);
                    let texture =
                        file.map_or(if cube { &self.black_cube } else { &self.black_flat }, |f| &f.texture);
                    texture.create_view(&wgpu::TextureViewDescriptor {
                        dimension: Some(if cube {
                            wgpu::TextureViewDimension::Cube
                        } else {
                            wgpu::TextureViewDimension::D2
                        }),
                        ..Default::default()
                    })
                }
            })
            .collect();
        let mut entries = Vec::new();
        for (k, (view, sampler)) in views.iter().zip(&pass.samplers).enumerate() {
            let binding = 2 * k as u32;
            entries
                .push(wgpu::BindGroupEntry { binding, resource: wgpu::BindingResource::TextureView(view) });
            entries.push(wgpu::BindGroupEntry {
                binding: binding + 1,
                resource: wgpu::BindingResource::Sampler(sampler),
            });
        }
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(pass.kind.title()),
            layout: &pass.layout,
            entries: &entries,
        })
    }

    /// Records one frame: every buffer, then Image into `target` (of
    /// `frame.resolution`, [`DISPLAY_ENCODED_FORMAT`]). A new size clears the buffers
    /// first. `keyboard` is the keyboard's state for this frame. With `timestamps`, pass
    /// `k` (in the order they run) writes its start and end at indices `2k` and `2k + 1`.
    /// Submit once per call.
    pub fn encode(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        frame: &FrameParams,
        keyboard: &Keyboard,
        timestamps: Option<&wgpu::QuerySet>,
    ) {
        self.encode_passes(gpu, encoder, target, frame, keyboard, timestamps, None);
    }

    /// [`PassGraph::encode`] of pass `only` alone (its index in the order they run), as
    /// it is drawn in a frame: `bench passes` times each pass so.
    pub fn encode_one(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        frame: &FrameParams,
        only: usize,
    ) {
        self.encode_passes(gpu, encoder, target, frame, &Keyboard::default(), None, Some(only));
    }

    #[allow(clippy::too_many_arguments)]
    fn encode_passes(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        frame: &FrameParams,
        keyboard: &Keyboard,
        timestamps: Option<&wgpu::QuerySet>,
        only: Option<usize>,
    ) {
        if self.size != frame.resolution {
            self.resize(&gpu.device, frame.resolution);
        }
        let uniforms = GpuSceneData::default().frame_uniforms(frame, None);
        gpu.queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&uniforms));
        media::write_keyboard(&gpu.queue, &self.keyboard, keyboard);
        let parity = (self.frames % 2) as usize;
        for (k, pass) in self.passes.iter().enumerate().filter(|(k, _)| only.is_none_or(|o| o == *k)) {
            let view = match self.buffers.iter().find(|(k, _)| *k == pass.kind) {
                // Drawn into its first level; the others follow from it.
                Some((_, textures)) => textures[parity].create_view(&wgpu::TextureViewDescriptor {
                    mip_level_count: Some(1),
                    ..Default::default()
                }),
                None => target.clone(),
            };
            let mut render = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(pass.kind.title()),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: timestamps.map(|query_set| wgpu::RenderPassTimestampWrites {
                    query_set,
                    beginning_of_pass_write_index: Some(2 * k as u32),
                    end_of_pass_write_index: Some(2 * k as u32 + 1),
                }),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            render.set_pipeline(&pass.pipeline);
            render.set_bind_group(0, &self.frame_group, &[]);
            render.set_bind_group(1, &pass.groups[parity], &[]);
            render.draw(0..3, 0..1);
            drop(render);
            if let (Some(downsampler), Some((_, chains))) =
                (&self.downsampler, self.chains.iter().find(|(kind, _)| *kind == pass.kind))
            {
                downsampler.encode(encoder, &chains[parity]);
            }
        }
        self.frames += 1;
    }

    /// The latest content of buffer `kind` (rows as stored), for tests and tools.
    pub fn read_buffer(
        &self,
        gpu: &Gpu,
        kind: PassKind,
    ) -> Result<crate::accumulation::LinearImage, RenderError> {
        let (_, textures) = self
            .buffers
            .iter()
            .find(|(k, _)| *k == kind)
            .ok_or_else(|| RenderError::Pipeline(format!("the shader has no {}", kind.title())))?;
        let latest = ((self.frames + 1) % 2) as usize;
        crate::accumulation::read_linear(gpu, &textures[latest])
    }
}

/// The channels' bind group layout for channels seen as `views`.
fn channel_layout(device: &wgpu::Device, views: [View; 4]) -> wgpu::BindGroupLayout {
    let mut entries = Vec::new();
    for (k, view) in views.iter().enumerate() {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: 2 * k as u32,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: view.dimension(),
                multisampled: false,
            },
            count: None,
        });
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: 2 * k as u32 + 1,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        });
    }
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("pass channels"),
        entries: &entries,
    })
}

/// The sampler of a channel: Shadertoy's `nearest` and `linear` read level 0 only,
/// `mipmap` is trilinear (GL's `LINEAR_MIPMAP_LINEAR`), over an image's chain or the one
/// a buffer read so gets every frame ([`mipmaps`]).
fn sampler(device: &wgpu::Device, sampler: Sampler, input: &Input) -> wgpu::Sampler {
    let address = match sampler.wrap {
        Wrap::Clamp => wgpu::AddressMode::ClampToEdge,
        Wrap::Repeat => wgpu::AddressMode::Repeat,
    };
    let filter = match sampler.filter {
        Filter::Nearest => wgpu::FilterMode::Nearest,
        Filter::Linear | Filter::Mipmap => wgpu::FilterMode::Linear,
    };
    let mipmapped = sampler.filter == Filter::Mipmap && input != &Input::Keyboard && input != &Input::None;
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("channel sampler"),
        address_mode_u: address,
        address_mode_v: address,
        address_mode_w: address,
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter: if mipmapped {
            wgpu::MipmapFilterMode::Linear
        } else {
            wgpu::MipmapFilterMode::Nearest
        },
        lod_max_clamp: if mipmapped { 32.0 } else { 0.0 },
        ..Default::default()
    })
}

/// The buffers some pass reads with the `mipmap` filter.
fn mipmapped_buffers(passes: &[ComposedPass]) -> Vec<PassKind> {
    let mut kinds: Vec<PassKind> = passes
        .iter()
        .flat_map(|p| &p.channels)
        .filter_map(|c| match c.input {
            Input::Buffer(kind) if c.sampler.filter == Filter::Mipmap => Some(kind),
            _ => None,
        })
        .collect();
    kinds.sort();
    kinds.dedup();
    kinds
}

/// One of a buffer's two textures, with `levels` mipmap levels.
fn buffer_texture(
    device: &wgpu::Device,
    [width, height]: [u32; 2],
    format: wgpu::TextureFormat,
    kind: PassKind,
    levels: u32,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(kind.title()),
        size: wgpu::Extent3d { width: width.max(1), height: height.max(1), depth_or_array_layers: 1 },
        mip_level_count: levels,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// Draws `frames` frames (at least one) of `graph` from `first`, 1/60 s apart, `iFrame`
/// counting from `first.frame_index`, and reads back the last image, top row first:
/// `render --frames` and `snapshot` for a multipass shader.
pub fn render_sequence(
    gpu: &Gpu,
    graph: &mut PassGraph,
    first: &FrameParams,
    frames: u32,
) -> Result<image::RgbaImage, RenderError> {
    let target = crate::gpu::Offscreen::with_format(&gpu.device, first.resolution, DISPLAY_ENCODED_FORMAT)?;
    let targets = std::slice::from_ref(&target);
    walk_sequence(gpu, graph, targets, first, frames, crate::gpu::SEQUENCE_FPS, |_, _| Ok(true))?;
    target.read_rows(gpu, graph.rows_bottom_up())
}

/// Draws `frames` frames (at least one) of `graph` from `first` at `fps` and hands each,
/// read back, to `each`, which says whether to go on: `raysandbox record`. Frame k is
/// read back while frame k + 1 draws ([`crate::gpu::ReadBehind`]).
pub fn draw_sequence(
    gpu: &Gpu,
    graph: &mut PassGraph,
    first: &FrameParams,
    frames: u32,
    fps: f64,
    mut each: impl FnMut(u32, image::RgbaImage) -> bool,
) -> Result<(), RenderError> {
    // Two targets taking turns, so that frame k is read back while frame k + 1 draws.
    let target = || crate::gpu::Offscreen::with_format(&gpu.device, first.resolution, DISPLAY_ENCODED_FORMAT);
    let targets = [target()?, target()?];
    let bottom_up = graph.rows_bottom_up();
    let mut behind = crate::gpu::ReadBehind::default();
    walk_sequence(gpu, graph, &targets, first, frames, fps, |k, target| {
        behind.push(gpu, k, target.start_read(gpu, bottom_up), &mut each)
    })?;
    behind.finish(gpu, &mut each)
}

/// Draws the frames, frame k into `targets[k % 2]` (the passes keep their own history);
/// `after(k, target)` says whether to go on.
fn walk_sequence<'t>(
    gpu: &Gpu,
    graph: &mut PassGraph,
    targets: &'t [crate::gpu::Offscreen],
    first: &FrameParams,
    frames: u32,
    fps: f64,
    mut after: impl FnMut(u32, &'t crate::gpu::Offscreen) -> Result<bool, RenderError>,
) -> Result<(), RenderError> {
    let keyboard = Keyboard::default();
    for k in 0..frames.max(1) {
        let target = &targets[k as usize % targets.len()];
        let frame = crate::gpu::sequence_frame_at(first, k, fps);
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("pass graph frame") });
        graph.encode(gpu, &mut encoder, target.view(), &frame, &keyboard, None);
        gpu.queue.submit([encoder.finish()]);
        if !after(k, target)? {
            break;
        }
    }
    Ok(())
}
