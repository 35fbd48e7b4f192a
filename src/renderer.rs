//! The one render path: [`Renderer::render`] draws the traced image into any
//! `&wgpu::TextureView`: the offscreen texture of the CLI and the tests, and the texture
//! the viewer traces into. Nothing is drawn any other way.
//!
//! This module owns the per-frame uniform buffer and chooses the pipeline for the scene
//! and its knobs: the one specialised for what the scene uses ([`Features`]), from the
//! cache of every pipeline built for the shader where it can. The scene's GPU twins and
//! buffers are `src/gpu_scene.rs`'s; the layouts, the building and the cache
//! `src/pipeline.rs`'s.

use std::sync::Arc;
use std::time::Duration;

use wgpu::util::DeviceExt;

pub use crate::frame::{FrameParams, Output, RenderError};
use crate::gpu_scene::GpuBvh;
pub use crate::gpu_scene::{
    FrameUniforms, GpuLight, GpuMaterial, GpuSceneData, GpuSphere, GpuTriangle, LIGHT_DIRECTIONAL,
    LIGHT_POINT,
};
use crate::scene::Scene;
use crate::scene_buffers::{SceneBuffers, upload_scene};

use crate::accuracy::Accuracy;
use crate::features::Features;
use crate::params::{PARAMS_GROUP, ParamsLayout};
use crate::pipeline::{
    ACCUMULATION_FORMAT, DISPLAY_ENCODED_FORMAT, Layouts, PipelineCache, PipelineKey, UNIFORM_BLOCK_USAGE,
    build_pipeline, history_bind_group,
};
pub use crate::pipeline::{fullscreen_pipeline, pipeline_constants, shader_constants};
use crate::shader::ComposedShader;
pub use crate::shader::RAYTRACE_WGSL;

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
    /// The shader is GLSL: [`DISPLAY_ENCODED_FORMAT`], rows bottom-up.
    glsl: bool,
    output: Output,
    accuracy: Accuracy,
    /// What the uploaded scene uses: the pipeline is specialised for it.
    features: Features,
    /// Build the pipeline for these features instead of the scene's, for comparisons
    /// ([`Features::ALL`]: the generic pipeline).
    forced: Option<Features>,
    /// The shader as given, before the scene's implicit functions go in.
    base: ComposedShader,
    /// The scene's implicit functions spliced into `shader`.
    functions: Vec<crate::scene::implicit::ImplicitFunction>,
    /// `base` with `functions` spliced in: what the pipelines are built from.
    shader: ComposedShader,
    /// The override constants `shader` declares.
    overrides: Vec<String>,
    /// Every pipeline built for `shader`.
    cache: PipelineCache,
    /// How the current pipeline came to be.
    build: PipelineBuild,
    /// The current pipeline writes the ray inspector's log (an [`Output::Inspect`]
    /// pipeline of the built-in tracer): `inspect_log` is bound at its group.
    writes_inspect_log: bool,
    /// The ray inspector's log, made the first time a pipeline needs it.
    inspect_log: Option<InspectLog>,
}

/// The ray inspector's log buffer and its bind group.
struct InspectLog {
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl InspectLog {
    fn new(device: &wgpu::Device, layouts: &Layouts) -> InspectLog {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("inspect log"),
            size: crate::gpu_scene::INSPECT_LOG_BYTES as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("inspect log bind group"),
            layout: layouts.inspect(device),
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }],
        });
        InspectLog { buffer, bind_group }
    }
}

/// How the current pipeline came to be, for the panel and the log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipelineBuild {
    /// The features it was specialised for ([`Features::ALL`]: generic).
    pub features: Features,
    /// The knobs it was built with ([`Features::built_accuracy`]).
    pub accuracy: Accuracy,
    /// How long its build took (when it was built, not when it came from the cache).
    pub build_time: Duration,
    /// Where that time went.
    pub stages: crate::pipeline::BuildStages,
    /// It came from the cache: nothing was compiled for it this time.
    pub cached: bool,
}

/// The BVH for `scene` (whose f32 copy is `data`): `previous`'s when the spheres,
/// triangles and shapes are the same as there, so that a reload that moves only the camera, the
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
        && previous.data.shapes == data.shapes
    {
        return previous.bvh.clone();
    }
    let tree = prebuilt.unwrap_or_else(|| crate::bvh::Bvh::of(scene));
    let bvh = GpuBvh::from_bvh(&tree, data, &scene.shapes);
    log::info!(
        "BVH: {} nodes over {} primitives, depth {}, built in {:.1} ms",
        bvh.nodes.len(),
        bvh.primitives.len(),
        bvh.depth,
        bvh.build_time.as_secs_f64() * 1e3
    );
    Arc::new(bvh)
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
        base: ComposedShader,
    ) -> Result<Renderer, RenderError> {
        let layouts = Layouts::new(device);
        let functions = scene.functions.clone();
        let shader = base.with_scene_functions(&functions);
        let accuracy = scene.accuracy;
        let features = Features::of(scene);
        let key = pipeline_key(output, target_format, accuracy, features, None);
        let (pipeline, reflected) = build_pipeline(device, &layouts, &shader, key)?;
        let key = PipelineKey { features: specialised_for(features, None, &reflected.overrides), ..key };
        log::info!(
            "pipeline built in {:.0} ms for {}",
            pipeline.build_time.as_secs_f64() * 1e3,
            key.features.names().join(", ")
        );
        let mut cache = PipelineCache::default();
        cache.insert(key, pipeline.clone());
        let build = PipelineBuild {
            features: key.features,
            accuracy: key.accuracy,
            build_time: pipeline.build_time,
            stages: pipeline.stages,
            cached: false,
        };
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniforms"),
            size: size_of::<FrameUniforms>() as u64,
            usage: UNIFORM_BLOCK_USAGE,
            mapped_at_creation: false,
        });
        let data = GpuSceneData::from_scene(scene);
        let bvh = scene_bvh(scene, &data, None, None);
        let scene = upload_scene(device, &layouts.scene, &frame_buffer, data, bvh)?;
        let params = params_buffer(device, &layouts.params, reflected.params);
        let inspect_log = pipeline.inspect.then(|| InspectLog::new(device, &layouts));
        Ok(Renderer {
            pipeline: pipeline.pipeline,
            layouts,
            frame_buffer,
            scene,
            params,
            base_format: target_format,
            accumulating: pipeline.accumulating,
            glsl: pipeline.glsl,
            output,
            accuracy,
            features,
            forced: None,
            base,
            functions,
            shader,
            overrides: reflected.overrides,
            cache,
            build,
            writes_inspect_log: pipeline.inspect,
            inspect_log,
        })
    }

    /// Replaces the shader: validates it with naga, builds the pipeline inside a wgpu
    /// error scope, and swaps it in only when both succeed. On error the previous shader
    /// keeps drawing and the error says where, in the user's file.
    /// The pipelines built for the previous shader are forgotten.
    pub fn set_shader(&mut self, device: &wgpu::Device, base: ComposedShader) -> Result<(), RenderError> {
        let shader = base.with_scene_functions(&self.functions);
        self.swap_shader(device, base, shader, self.accuracy, self.features)
    }

    /// Builds `shader` (`base` with the scene's functions) for `accuracy` and `features`
    /// and swaps it in, forgetting the pipelines built before; on error nothing changes.
    fn swap_shader(
        &mut self,
        device: &wgpu::Device,
        base: ComposedShader,
        shader: ComposedShader,
        accuracy: Accuracy,
        features: Features,
    ) -> Result<(), RenderError> {
        // The key's features are only known once the shader says which constants it has.
        let key = pipeline_key(self.output, self.base_format, accuracy, features, self.forced);
        let (pipeline, reflected) = build_pipeline(device, &self.layouts, &shader, key)?;
        let key =
            PipelineKey { features: specialised_for(features, self.forced, &reflected.overrides), ..key };
        self.cache.clear();
        self.cache.insert(key, pipeline.clone());
        self.params = params_buffer(device, &self.layouts.params, reflected.params);
        self.base = base;
        self.shader = shader;
        self.overrides = reflected.overrides;
        self.accuracy = accuracy;
        self.features = features;
        self.swap_in(device, key, pipeline, false);
        Ok(())
    }

    /// Whether the shader declares the override constant `name` (the built-in ray
    /// tracer's knobs; `PROGRESSIVE` means it can accumulate frames).
    pub fn declares_override(&self, name: &str) -> bool {
        self.overrides.iter().any(|o| o == name)
    }

    /// The shader being drawn (with the scene's implicit functions spliced in).
    pub fn shader(&self) -> &ComposedShader {
        &self.shader
    }

    /// The shader as given, before the scene's implicit functions went in: what a
    /// reload of the shader's files compares with.
    pub fn base_shader(&self) -> &ComposedShader {
        &self.base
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
    /// shader when its implicit functions did, the BVH only when its spheres or triangles
    /// did). On error (a function that does not compile with the shader) the previous
    /// scene stays in place.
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
        if scene.functions != self.functions {
            let shader = self.base.with_scene_functions(&scene.functions);
            self.swap_shader(device, self.base.clone(), shader, scene.accuracy, Features::of(scene))?;
            self.functions = scene.functions.clone();
        } else {
            self.build(device, scene.accuracy, Features::of(scene))?;
        }
        self.scene = buffers;
        Ok(())
    }

    /// Replaces the scene's materials in place (the viewer's material editor): no new
    /// buffers, and a pipeline rebuild only when a material feature comes or goes (the
    /// first glass, the last checker). The scene must have as many materials as the one
    /// uploaded; otherwise nothing changes and `false` is returned.
    pub fn set_materials(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        materials: &[crate::scene::Material],
    ) -> Result<bool, RenderError> {
        if materials.len() != self.scene.data.materials.len() {
            return Ok(false);
        }
        self.build(device, self.accuracy, self.features.with_materials(materials))?;
        Ok(self.scene.set_materials(queue, materials))
    }

    /// The accuracy knobs the pipeline was built with.
    pub fn accuracy(&self) -> Accuracy {
        self.accuracy
    }

    /// Rebuilds the pipeline with other accuracy knobs; on error the old one stays.
    /// Switching progressive accumulation on or off changes [`Renderer::target_format`].
    pub fn set_accuracy(&mut self, device: &wgpu::Device, accuracy: Accuracy) -> Result<(), RenderError> {
        self.build(device, accuracy, self.features)
    }

    /// Builds the generic pipeline, with every feature compiled in, instead of the one
    /// specialised for the scene (or back); for comparisons of the two.
    pub fn set_generic(&mut self, device: &wgpu::Device, generic: bool) -> Result<(), RenderError> {
        self.set_forced_features(device, generic.then_some(Features::ALL))
    }

    /// Builds the pipeline for `features` instead of the scene's (`None`: the scene's),
    /// for comparisons. Features the scene uses must be among them.
    pub fn set_forced_features(
        &mut self,
        device: &wgpu::Device,
        features: Option<Features>,
    ) -> Result<(), RenderError> {
        self.forced = features;
        self.build(device, self.accuracy, self.features)
    }

    /// What the scene uses, as uploaded.
    pub fn features(&self) -> Features {
        self.features
    }

    /// How the current pipeline came to be: what it is specialised for, its knobs, its
    /// build time, whether it came from the cache.
    pub fn pipeline_build(&self) -> PipelineBuild {
        self.build
    }

    /// How many pipelines are cached for the current shader.
    pub fn cached_pipelines(&self) -> usize {
        self.cache.len()
    }

    /// Makes the pipeline for `accuracy` and `features` current: from the cache where it
    /// was built before, else built now (and logged). On error the old one stays.
    fn build(
        &mut self,
        device: &wgpu::Device,
        accuracy: Accuracy,
        features: Features,
    ) -> Result<(), RenderError> {
        let key = pipeline_key(self.output, self.base_format, accuracy, features, self.forced);
        let key = PipelineKey { features: specialised_for(features, self.forced, &self.overrides), ..key };
        if (key.features, key.accuracy) != (self.build.features, self.build.accuracy) {
            let (pipeline, cached) = self.cache.get_or_build(device, &self.layouts, &self.shader, key)?;
            if !cached {
                log::info!(
                    "pipeline built in {:.0} ms for {}",
                    pipeline.build_time.as_secs_f64() * 1e3,
                    key.features.names().join(", ")
                );
            }
            self.swap_in(device, key, pipeline, cached);
        }
        self.accuracy = accuracy;
        self.features = features;
        Ok(())
    }

    fn swap_in(
        &mut self,
        device: &wgpu::Device,
        key: PipelineKey,
        pipeline: crate::pipeline::Pipeline,
        cached: bool,
    ) {
        if pipeline.inspect && self.inspect_log.is_none() {
            self.inspect_log = Some(InspectLog::new(device, &self.layouts));
        }
        self.pipeline = pipeline.pipeline;
        self.writes_inspect_log = pipeline.inspect;
        self.accumulating = pipeline.accumulating;
        self.glsl = pipeline.glsl;
        self.build = PipelineBuild {
            features: key.features,
            accuracy: key.accuracy,
            build_time: pipeline.build_time,
            stages: pipeline.stages,
            cached,
        };
    }

    /// The format of the views this renderer draws into now: [`ACCUMULATION_FORMAT`]
    /// while it accumulates, [`DISPLAY_ENCODED_FORMAT`] for a GLSL shader, else the
    /// format it was made for.
    pub fn target_format(&self) -> wgpu::TextureFormat {
        if self.accumulating {
            ACCUMULATION_FORMAT
        } else if self.glsl {
            DISPLAY_ENCODED_FORMAT
        } else {
            self.base_format
        }
    }

    /// Whether the image is stored with GL's rows, bottom-up (a GLSL shader's): who
    /// shows or reads it back flips it (src/glsl/mod.rs).
    pub fn rows_bottom_up(&self) -> bool {
        self.glsl
    }

    /// The scene as uploaded.
    pub fn scene_data(&self) -> &GpuSceneData {
        &self.scene.data
    }

    /// The BVH of the uploaded scene (the same `Arc` for as long as the geometry stays).
    /// The ray inspector's log buffer ([`crate::gpu_scene::GpuInspectHeader`], then the
    /// rays) while the pipeline writes it: an [`Output::Inspect`] renderer of the
    /// built-in tracer.
    pub fn inspect_log(&self) -> Option<&wgpu::Buffer> {
        self.inspect_log.as_ref().filter(|_| self.writes_inspect_log).map(|log| &log.buffer)
    }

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
        let uniforms = self.scene.data.frame_uniforms(frame, Some(&self.scene.bvh));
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
        if let Some(log) = self.inspect_log.as_ref().filter(|_| self.writes_inspect_log) {
            pass.set_bind_group(crate::pipeline::INSPECT_GROUP, &log.bind_group, &[]);
        }
        pass.draw(0..3, 0..1);
    }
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
        usage: UNIFORM_BLOCK_USAGE,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("params bind group"),
        layout: bind_layout,
        entries: &[wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }],
    });
    ParamsBuffer { layout, buffer, bind_group }
}

/// The key of the pipeline for these knobs and features, before the shader is known to
/// declare the `HAS_*` constants ([`specialised_for`] settles that).
fn pipeline_key(
    output: Output,
    format: wgpu::TextureFormat,
    accuracy: Accuracy,
    features: Features,
    forced: Option<Features>,
) -> PipelineKey {
    let features = forced.unwrap_or(features);
    PipelineKey { output, format, accuracy: features.built_accuracy(accuracy), features }
}

/// The features a pipeline of a shader with `overrides` is specialised for: the scene's,
/// unless others were forced or the shader has no `HAS_*` constants (a user's shader:
/// all of its pipelines are the same).
fn specialised_for(features: Features, forced: Option<Features>, overrides: &[String]) -> Features {
    if !overrides.iter().any(|o| o == "HAS_SPHERES") {
        return Features::ALL;
    }
    forced.unwrap_or(features)
}
