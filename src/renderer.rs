//! The one render path: [`Renderer::render`] draws the traced image into any
//! `&wgpu::TextureView`: the offscreen texture of the CLI and the tests, and the texture
//! the viewer traces into. Nothing is drawn any other way.
//!
//! This module owns the per-frame uniform buffer, the bind group layouts and the
//! pipeline (the scene's GPU twins and buffers are `src/gpu_scene.rs`'s). A pipeline is
//! built inside a validation error scope, so a bad shader is an error value, never a
//! panic or a lost device.

use std::borrow::Cow;
use std::sync::Arc;

use wgpu::util::DeviceExt;

use crate::camera::{Basis, Camera, CameraError, Film, Lens};
pub use crate::gpu_scene::{
    FrameUniforms, GpuLight, GpuMaterial, GpuSceneData, GpuSphere, GpuTriangle, LIGHT_DIRECTIONAL,
    LIGHT_POINT,
};
use crate::gpu_scene::{GpuBvh, SceneBuffers, upload_scene};
use crate::scene::Scene;

use crate::accumulation::ACCUMULATION_FORMAT;
use crate::accuracy::Accuracy;
use crate::params::{PARAMS_GROUP, ParamsLayout};
pub use crate::shader::RAYTRACE_WGSL;
use crate::shader::{ComposedShader, ShaderError};

/// What the fragment stage writes; a pipeline-overridable constant, so the choice costs
/// nothing at run time. The discriminants are the values of the shader's `OUTPUT` (its
/// `OUTPUT_*` constants; tests/suite/shader_layout.rs checks them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Output {
    /// The shaded image.
    #[default]
    Shaded = 0,
    /// White where the camera ray hits any object, black where it misses.
    HitMask = 1,
    /// The camera ray's hit distance `t` as f32 bits in the four channels; needs an
    /// `Rgba8Unorm` target (see [`crate::gpu::render_distances`]).
    Distance = 2,
    /// White where the hit distance or the shaded colour is NaN or infinite.
    NonFinite = 3,
}

/// Why the renderer could not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The shader failed validation (naga), located in the user's files.
    #[error(transparent)]
    Shader(#[from] ShaderError),
    /// wgpu refused the pipeline, or a renderer was used with the wrong target.
    #[error("shader or pipeline error:\n{0}")]
    Pipeline(String),
    /// The camera is degenerate.
    #[error(transparent)]
    Camera(#[from] CameraError),
    /// An image size of zero or one beyond what the device supports.
    #[error("image size {width}x{height} is not supported: each side must be 1..={max}")]
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The device's largest 2D texture side.
        max: u32,
    },
    /// A scene array does not fit in one storage buffer binding.
    #[error(
        "the scene's {what} take {bytes} bytes, more than this device's storage buffer limit of {limit} bytes"
    )]
    SceneTooLarge {
        /// Which array.
        what: &'static str,
        /// Its size.
        bytes: u64,
        /// The device's limit.
        limit: u64,
    },
    /// Reading the image back from the GPU failed.
    #[error("reading the image back from the GPU failed: {0}")]
    Readback(String),
}

/// Everything that may change from one frame to the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameParams {
    /// The camera's basis, built on the CPU in f64.
    pub basis: Basis,
    /// The camera's film.
    pub film: Film,
    /// The camera's lens, its `focus` resolved to [`Camera::focus_distance`] (always
    /// `Some` from [`FrameParams::new`]; a `None` here is sent as focus 1).
    pub lens: Lens,
    /// Size of the target in pixels; must equal the size of the view rendered into.
    pub resolution: [u32; 2],
    /// Seconds since the start (the viewer's clock can be paused and reset).
    pub time: f32,
    /// Frames drawn since the start.
    pub frame_index: u32,
    /// Mouse position in pixels from the top-left, then normalised to 0..1.
    pub mouse: [f32; 4],
    /// Mouse buttons held: bit 0 left, bit 1 right, bit 2 middle.
    pub mouse_buttons: u32,
    /// Frames already averaged into the previous frame; 0 draws the frame on its own.
    pub accumulated: u32,
}

impl FrameParams {
    /// Frame parameters for `camera` at `resolution` at time zero, or why that camera
    /// cannot be used.
    pub fn new(camera: &Camera, resolution: [u32; 2]) -> Result<FrameParams, CameraError> {
        Ok(FrameParams {
            basis: camera.basis()?,
            film: camera.film,
            lens: Lens { aperture: camera.lens.aperture, focus: Some(camera.focus_distance()) },
            resolution,
            time: 0.0,
            frame_index: 0,
            mouse: [0.0; 4],
            mouse_buttons: 0,
            accumulated: 0,
        })
    }
}

/// The `params` uniform buffer of the current shader.
struct ParamsBuffer {
    layout: Option<ParamsLayout>,
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// Extra inputs of one [`Renderer::render_with`] call.
#[derive(Default)]
pub struct RenderExtras<'a> {
    /// GPU timestamps at the start and end of the pass.
    pub timestamps: Option<wgpu::RenderPassTimestampWrites<'a>>,
    /// The previous frame (from [`Renderer::history_bind_group`]); black when `None`.
    pub history: Option<&'a wgpu::BindGroup>,
}

/// Draws a scene with a fragment shader (the built-in ray tracer or a user's) into a
/// texture view.
pub struct Renderer {
    pipeline: wgpu::RenderPipeline,
    layouts: Layouts,
    frame_buffer: wgpu::Buffer,
    scene: SceneBuffers,
    params: ParamsBuffer,
    /// The format of the targets the renderer is made for; while it accumulates it draws
    /// [`ACCUMULATION_FORMAT`] instead.
    base_format: wgpu::TextureFormat,
    /// Whether the pipeline accumulates (progressive, and the shader declares it).
    accumulating: bool,
    output: Output,
    accuracy: Accuracy,
    /// The uploaded scene has a mirror or glass: the pipeline is built with the
    /// accuracy's depth; without, with depth 0 ([`built_accuracy`]).
    reflective: bool,
    shader: ComposedShader,
    /// The override constants `shader` declares.
    overrides: Vec<String>,
}

/// The BVH for `scene` (whose f32 copy is `data`): `previous`'s when the spheres and
/// triangles are the same as there, so that a reload that moves only the camera, the
/// lights or the materials builds nothing; else built now, and its build time logged.
fn scene_bvh(
    scene: &Scene,
    data: &GpuSceneData,
    previous: Option<&SceneBuffers>,
    prebuilt: Option<crate::bvh::Bvh>,
) -> Arc<GpuBvh> {
    if let Some(previous) = previous
        && previous.data.spheres == data.spheres
        && previous.data.triangles == data.triangles
    {
        return previous.bvh.clone();
    }
    let tree = prebuilt.unwrap_or_else(|| crate::bvh::Bvh::build(&scene.spheres, &scene.triangles));
    let bvh = GpuBvh::from_bvh(&tree, data);
    log::info!(
        "BVH: {} nodes over {} primitives, depth {}, built in {:.1} ms",
        bvh.nodes.len(),
        bvh.primitives.len(),
        bvh.depth,
        bvh.build_time.as_secs_f64() * 1e3
    );
    Arc::new(bvh)
}

/// Whether any material of `scene` spawns secondary rays (a mirror or glass).
fn reflective(materials: &[crate::scene::Material]) -> bool {
    materials.iter().any(|m| m.kind != crate::scene::MaterialKind::Diffuse)
}

/// The knobs a pipeline is built with: `accuracy`, with depth 0 for a scene without
/// mirrors or glass. Its image is the same at every depth, and at depth 0 the bounce
/// loop folds away when the pipeline is built, which measured 1.5x faster on lavapipe for
/// the diffuse default scene (docs/design.md §7.1).
pub fn built_accuracy(accuracy: Accuracy, reflective: bool) -> Accuracy {
    Accuracy { depth: if reflective { accuracy.depth } else { 0 }, ..accuracy }
}

/// How a previous frame is shown to the shader (group 1): its layout, its sampler, and a
/// 1x1 black frame for renders that have none.
struct History {
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    none: wgpu::BindGroup,
}

impl History {
    /// `filterable`: sampled with bilinear filtering (8-bit targets); otherwise read as
    /// it is, which is what f32 targets allow everywhere.
    fn new(device: &wgpu::Device, filterable: bool) -> History {
        let label = if filterable { "previous frame" } else { "previous frame (accumulation)" };
        let layout = texture_sampler_layout(device, label, filterable);
        let filter = if filterable { wgpu::FilterMode::Linear } else { wgpu::FilterMode::Nearest };
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some(label),
            mag_filter: filter,
            min_filter: filter,
            ..Default::default()
        });
        let black = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("no previous frame"),
            size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let none = history_bind_group(device, &layout, &black.create_view(&Default::default()), &sampler);
        History { layout, sampler, none }
    }
}

/// The bind group layouts of the ray-trace pipelines.
struct Layouts {
    scene: wgpu::BindGroupLayout,
    /// The previous frame of an 8-bit target.
    history: History,
    /// The previous frame of an accumulating f32 target.
    accumulation: History,
    params: wgpu::BindGroupLayout,
}

impl Layouts {
    fn new(device: &wgpu::Device) -> Layouts {
        let scene = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("raytrace scene layout"),
            entries: &[
                layout_entry(0, wgpu::BufferBindingType::Uniform),
                layout_entry(1, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(2, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(3, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(4, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(5, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(6, wgpu::BufferBindingType::Storage { read_only: true }),
            ],
        });
        let params = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("params layout"),
            entries: &[layout_entry(0, wgpu::BufferBindingType::Uniform)],
        });
        Layouts {
            scene,
            history: History::new(device, true),
            accumulation: History::new(device, false),
            params,
        }
    }

    fn history(&self, accumulating: bool) -> &History {
        if accumulating { &self.accumulation } else { &self.history }
    }
}

impl Renderer {
    /// The built-in ray tracer for `target_format`, with `scene` uploaded.
    pub fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        scene: &Scene,
        output: Output,
    ) -> Result<Renderer, RenderError> {
        Renderer::with_shader(device, target_format, scene, output, ComposedShader::builtin())
    }

    /// A renderer running `shader` into targets of `target_format` (or, with
    /// `scene.accuracy.progressive` and a shader that can accumulate, of
    /// [`ACCUMULATION_FORMAT`]).
    pub fn with_shader(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        scene: &Scene,
        output: Output,
        shader: ComposedShader,
    ) -> Result<Renderer, RenderError> {
        let layouts = Layouts::new(device);
        let accuracy = scene.accuracy;
        let reflective = reflective(&scene.materials);
        let built = build_pipeline(
            device,
            &layouts,
            target_format,
            &shader,
            output,
            built_accuracy(accuracy, reflective),
        )?;
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniforms"),
            size: size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let data = GpuSceneData::from_scene(scene);
        let bvh = scene_bvh(scene, &data, None, None);
        let scene = upload_scene(device, &layouts.scene, &frame_buffer, data, bvh)?;
        let params = params_buffer(device, &layouts.params, built.params);
        Ok(Renderer {
            pipeline: built.pipeline,
            layouts,
            frame_buffer,
            scene,
            params,
            base_format: target_format,
            accumulating: built.accumulating,
            output,
            accuracy,
            reflective,
            shader,
            overrides: built.overrides,
        })
    }

    /// Replaces the shader: validates it with naga, builds the pipeline inside a wgpu
    /// error scope, and swaps it in only when both succeed. On error the previous shader
    /// keeps drawing and the error says where, in the user's file.
    pub fn set_shader(&mut self, device: &wgpu::Device, shader: ComposedShader) -> Result<(), RenderError> {
        let built = build_pipeline(
            device,
            &self.layouts,
            self.base_format,
            &shader,
            self.output,
            built_accuracy(self.accuracy, self.reflective),
        )?;
        self.pipeline = built.pipeline;
        self.params = params_buffer(device, &self.layouts.params, built.params);
        self.accumulating = built.accumulating;
        self.shader = shader;
        self.overrides = built.overrides;
        Ok(())
    }

    /// Whether the shader declares the override constant `name` (the built-in ray
    /// tracer's knobs; `PROGRESSIVE` means it can accumulate frames).
    pub fn declares_override(&self, name: &str) -> bool {
        self.overrides.iter().any(|o| o == name)
    }

    /// The shader being drawn.
    pub fn shader(&self) -> &ComposedShader {
        &self.shader
    }

    /// The current shader's declared parameters, if any.
    pub fn params_layout(&self) -> Option<&ParamsLayout> {
        self.params.layout.as_ref()
    }

    /// Writes the parameter block (from [`ParamsLayout::bytes`]); takes effect at the
    /// next submit.
    pub fn set_params(&self, queue: &wgpu::Queue, bytes: &[u8]) {
        if bytes.len() as u64 <= self.params.buffer.size() {
            queue.write_buffer(&self.params.buffer, 0, bytes);
        }
    }

    /// A bind group that shows `view` (a target of [`Renderer::target_format`]) to the
    /// shader as `previous_frame`.
    pub fn history_bind_group(&self, device: &wgpu::Device, view: &wgpu::TextureView) -> wgpu::BindGroup {
        let history = self.layouts.history(self.accumulating);
        history_bind_group(device, &history.layout, view, &history.sampler)
    }

    /// Replaces the scene (rebuilding the pipeline when its accuracy knobs changed, the
    /// BVH only when its spheres or triangles did). On error the previous scene stays in
    /// place.
    pub fn set_scene(&mut self, device: &wgpu::Device, scene: &Scene) -> Result<(), RenderError> {
        self.set_scene_with(device, scene, None)
    }

    /// [`Renderer::set_scene`] with the scene's tree built already (`Bvh::build` of its
    /// spheres and triangles, say on a loader thread), used when the geometry changed.
    pub fn set_scene_with(
        &mut self,
        device: &wgpu::Device,
        scene: &Scene,
        prebuilt: Option<crate::bvh::Bvh>,
    ) -> Result<(), RenderError> {
        let data = GpuSceneData::from_scene(scene);
        let bvh = scene_bvh(scene, &data, Some(&self.scene), prebuilt);
        let buffers = upload_scene(device, &self.layouts.scene, &self.frame_buffer, data, bvh)?;
        let reflective = reflective(&scene.materials);
        if scene.accuracy != self.accuracy || reflective != self.reflective {
            self.build(device, scene.accuracy, reflective)?;
        }
        self.scene = buffers;
        Ok(())
    }

    /// Replaces the scene's materials in place (the viewer's material editor): no new
    /// buffers, no pipeline rebuild. The scene must have as many materials as the one
    /// uploaded; otherwise nothing changes and `false` is returned.
    pub fn set_materials(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        materials: &[crate::scene::Material],
    ) -> Result<bool, RenderError> {
        let reflective = reflective(materials);
        if reflective != self.reflective {
            // The first mirror or glass (or the last one gone): the bounce code comes in.
            self.build(device, self.accuracy, reflective)?;
        }
        Ok(self.scene.set_materials(queue, materials))
    }

    /// The accuracy knobs the pipeline was built with.
    pub fn accuracy(&self) -> Accuracy {
        self.accuracy
    }

    /// Rebuilds the pipeline with other accuracy knobs; on error the old one stays.
    /// Switching progressive accumulation on or off changes [`Renderer::target_format`].
    pub fn set_accuracy(&mut self, device: &wgpu::Device, accuracy: Accuracy) -> Result<(), RenderError> {
        self.build(device, accuracy, self.reflective)
    }

    /// Rebuilds the pipeline; on error the old one stays.
    fn build(
        &mut self,
        device: &wgpu::Device,
        accuracy: Accuracy,
        reflective: bool,
    ) -> Result<(), RenderError> {
        let built = build_pipeline(
            device,
            &self.layouts,
            self.base_format,
            &self.shader,
            self.output,
            built_accuracy(accuracy, reflective),
        )?;
        self.pipeline = built.pipeline;
        self.accumulating = built.accumulating;
        self.accuracy = accuracy;
        self.reflective = reflective;
        Ok(())
    }

    /// The format of the views this renderer draws into now: [`ACCUMULATION_FORMAT`]
    /// while it accumulates, else the format it was made for.
    pub fn target_format(&self) -> wgpu::TextureFormat {
        if self.accumulating { ACCUMULATION_FORMAT } else { self.base_format }
    }

    /// The scene as uploaded.
    pub fn scene_data(&self) -> &GpuSceneData {
        &self.scene.data
    }

    /// The BVH of the uploaded scene (the same `Arc` for as long as the geometry stays).
    pub fn bvh(&self) -> &Arc<GpuBvh> {
        &self.scene.bvh
    }

    /// Records the drawing of one frame into `target` (whose size must be
    /// `frame.resolution`). The frame's uniforms are written through `queue`, so they
    /// take effect at the next submit: submit once per `render`.
    pub fn render(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        frame: &FrameParams,
    ) {
        self.render_with(queue, encoder, target, frame, RenderExtras::default());
    }

    /// [`Renderer::render`] with timestamps and a previous frame.
    pub fn render_with(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        frame: &FrameParams,
        extras: RenderExtras<'_>,
    ) {
        let uniforms = self.scene.data.frame_uniforms(frame);
        queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&uniforms));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("raytrace pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    // Every pixel is overwritten by the fullscreen triangle.
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: extras.timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.scene.bind_group, &[]);
        let no_history = &self.layouts.history(self.accumulating).none;
        pass.set_bind_group(1, extras.history.unwrap_or(no_history), &[]);
        pass.set_bind_group(PARAMS_GROUP, &self.params.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// The previous frame's bind group layout: a 2D float texture (binding 0) and its
/// sampler (binding 1), read by the fragment stage; filtering or not.
fn texture_sampler_layout(device: &wgpu::Device, label: &str, filterable: bool) -> wgpu::BindGroupLayout {
    let sampler =
        if filterable { wgpu::SamplerBindingType::Filtering } else { wgpu::SamplerBindingType::NonFiltering };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(sampler),
                count: None,
            },
        ],
    })
}

fn history_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    view: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("previous frame bind group"),
        layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(view) },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(sampler) },
        ],
    })
}

/// A uniform buffer big enough for `layout` (16 bytes when the shader has no params),
/// holding its defaults.
fn params_buffer(
    device: &wgpu::Device,
    bind_layout: &wgpu::BindGroupLayout,
    layout: Option<ParamsLayout>,
) -> ParamsBuffer {
    let bytes = layout.as_ref().map_or(vec![0; 16], |l| l.bytes(&l.defaults()));
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("params"),
        contents: &bytes,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("params bind group"),
        layout: bind_layout,
        entries: &[wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }],
    });
    ParamsBuffer { layout, buffer, bind_group }
}

fn layout_entry(binding: u32, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

/// A pipeline as [`build_pipeline`] made it, with what it found in the shader.
struct Built {
    pipeline: wgpu::RenderPipeline,
    params: Option<ParamsLayout>,
    overrides: Vec<String>,
    /// It draws [`ACCUMULATION_FORMAT`] and reads the previous frame unfiltered.
    accumulating: bool,
}

/// Builds the pipeline for `shader`: naga validation first (errors located in the user's
/// files), then wgpu inside a validation error scope. Also reflects the shader's params
/// and names its override constants.
fn build_pipeline(
    device: &wgpu::Device,
    layouts: &Layouts,
    target_format: wgpu::TextureFormat,
    shader: &ComposedShader,
    output: Output,
    accuracy: Accuracy,
) -> Result<Built, RenderError> {
    let (module, _) = shader.validate()?;
    let params = ParamsLayout::reflect(&module, shader.user_source()).map_err(RenderError::Pipeline)?;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module_label = shader.files.first().map_or("shader".to_string(), |p| p.display().to_string());
    let gpu_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(&module_label),
        source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(&shader.source)),
    });
    let overrides: Vec<String> = module.overrides.iter().filter_map(|(_, o)| o.name.clone()).collect();
    // The running mean needs an f32 target; only a shader with the knob accumulates.
    let accumulating = accuracy.progressive && overrides.iter().any(|o| o == "PROGRESSIVE");
    let format = if accumulating { ACCUMULATION_FORMAT } else { target_format };
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("raytrace pipeline layout"),
        bind_group_layouts: &[
            Some(&layouts.scene),
            Some(&layouts.history(accumulating).layout),
            Some(&layouts.params),
        ],
        immediate_size: 0,
    });
    let constants = shader_constants(&module, shader, pipeline_constants(output, accuracy))?;
    let pipeline = fullscreen_pipeline(device, "raytrace pipeline", &gpu_module, &layout, format, &constants);
    match pollster::block_on(scope.pop()) {
        None => Ok(Built { pipeline, params, overrides, accumulating }),
        Some(error) => Err(RenderError::Pipeline(error.to_string())),
    }
}

/// The pipeline-overridable constants of the built-in ray tracer with their values for
/// `output` and `accuracy`: `OUTPUT`, then the accuracy knobs. Their names are the
/// `override`s of shaders/raytrace.wgsl (tests/suite/shader_layout.rs checks that the
/// shader declares each).
pub fn pipeline_constants(output: Output, accuracy: Accuracy) -> Vec<(&'static str, f64)> {
    std::iter::once(("OUTPUT", f64::from(output as u32))).chain(accuracy.constants()).collect()
}

/// Which of `constants` (from [`pipeline_constants`]) to build `shader`'s `module` with.
///
/// A shader that declares none of them, such as a user's shader, gets none (wgpu refuses
/// constants a shader does not declare). A shader that declares any of them is written
/// for the built-in ray tracer's knobs and must declare them all: a knob it lost to a
/// rename or a typo would silently do nothing while every image still looked plausible.
/// That is an error at the shader's first `override` of them.
pub fn shader_constants(
    module: &naga::Module,
    shader: &ComposedShader,
    constants: Vec<(&'static str, f64)>,
) -> Result<Vec<(&'static str, f64)>, ShaderError> {
    let declared = |name: &str| module.overrides.iter().any(|(_, o)| o.name.as_deref() == Some(name));
    let missing: Vec<&str> = constants.iter().map(|(name, _)| *name).filter(|name| !declared(name)).collect();
    if missing.is_empty() {
        return Ok(constants);
    }
    let first_declared = module
        .overrides
        .iter()
        .find(|(_, o)| constants.iter().any(|(name, _)| o.name.as_deref() == Some(name)));
    let Some((handle, first)) = first_declared else {
        return Ok(Vec::new());
    };
    fn quoted<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
        names.into_iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
    }
    let message = format!(
        "this shader declares `{}` but not {}: a shader that declares any of the built-in ray \
         tracer's pipeline constants ({}) must declare all of them, or the missing ones would \
         be silently ignored",
        first.name.as_deref().unwrap_or_default(),
        quoted(missing),
        quoted(constants.iter().map(|(name, _)| *name)),
    );
    Err(shader.error_at(module.overrides.get_span(handle).to_range(), message))
}

/// A pipeline that draws one fullscreen triangle (`vs_main`, no vertex buffers) and
/// writes `fs_main` to a single unblended colour target: the ray tracer and the
/// viewer's blit.
pub fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::shader::SourceFiles;

    /// The built-in shader's two files, as given.
    struct Files<'a> {
        main: &'a str,
        intersect: &'a str,
    }

    impl SourceFiles for Files<'_> {
        fn read(&self, path: &Path) -> std::io::Result<String> {
            let intersect = path.file_name().is_some_and(|n| n == "intersect.wgsl");
            Ok(if intersect { self.intersect } else { self.main }.to_string())
        }
    }

    fn constants_for(source: &str) -> Result<Vec<(&'static str, f64)>, ShaderError> {
        constants_for_files(source, crate::shader::INTERSECT_WGSL)
    }

    fn constants_for_files(main: &str, intersect: &str) -> Result<Vec<(&'static str, f64)>, ShaderError> {
        let shader = ComposedShader::compose(Path::new("raytrace.wgsl"), &Files { main, intersect })
            .unwrap_or_else(|e| panic!("{e}"));
        let (module, _) = shader.validate().unwrap_or_else(|e| panic!("{e}"));
        shader_constants(&module, &shader, pipeline_constants(Output::HitMask, Accuracy::default()))
    }

    #[test]
    fn the_builtin_shader_gets_every_pipeline_constant() {
        let constants = constants_for(RAYTRACE_WGSL).unwrap();
        assert_eq!(constants, pipeline_constants(Output::HitMask, Accuracy::default()));
        assert_eq!(constants[0], ("OUTPUT", 1.0));
    }

    #[test]
    fn a_shader_that_declares_no_knob_gets_no_constants() {
        let minimal = "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    return vec4<f32>(1.0);\n}\n";
        assert_eq!(constants_for(minimal).unwrap(), []);
    }

    /// Renaming one knob's `override` in the shader would leave that knob doing nothing
    /// and every image plausible; it is an error at the shader's first knob instead.
    #[test]
    fn a_renamed_knob_is_an_error_not_a_silent_no_op() {
        let rename = |text: &str| text.replace("SPHERE_FORM", "SPHERE_SHAPE");
        let error =
            constants_for_files(&rename(RAYTRACE_WGSL), &rename(crate::shader::INTERSECT_WGSL)).unwrap_err();
        let message = error.to_string();
        assert!(message.contains("`SPHERE_FORM`"), "{message}");
        let at = error.location().expect("located");
        let first_knob = RAYTRACE_WGSL.lines().position(|l| l.starts_with("override OUTPUT")).unwrap() + 1;
        assert_eq!((at.file.as_str(), at.line, at.column), ("raytrace.wgsl", first_knob, 1), "{message}");
    }
}
