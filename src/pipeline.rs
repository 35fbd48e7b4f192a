//! The ray tracer's pipelines: their bind group layouts, how one is built from a shader
//! (naga validation first, then wgpu inside a validation error scope, so that a bad
//! shader is an error value, never a panic or a lost device), the pipeline-overridable
//! constants it is built with, and the cache that keeps every pipeline built for the
//! current shader, so that going back to a seen feature set or knob setting compiles
//! nothing (docs/design.md §10).

use std::borrow::Cow;
use std::collections::HashMap;
use std::time::{Duration, Instant};

use crate::accuracy::Accuracy;
use crate::features::Features;
use crate::frame::{Output, RenderError};
use crate::params::ParamsLayout;
use crate::shader::{ComposedShader, ShaderError};

/// How a previous frame is shown to the shader (group 1): its layout, its sampler, and a
/// 1x1 black frame for renders that have none.
pub(crate) struct History {
    pub layout: wgpu::BindGroupLayout,
    pub sampler: wgpu::Sampler,
    pub none: wgpu::BindGroup,
}

impl History {
    /// `filterable`: sampled with bilinear filtering (8-bit targets); otherwise read as
    /// it is, which is what f32 targets allow everywhere.
    pub fn new(device: &wgpu::Device, filterable: bool) -> History {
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
pub(crate) struct Layouts {
    pub scene: wgpu::BindGroupLayout,
    /// The previous frame of an 8-bit target.
    history: History,
    /// The previous frame of an accumulating f32 target.
    accumulation: History,
    pub params: wgpu::BindGroupLayout,
    /// The ray inspector's log ([`INSPECT_GROUP`]), made the first time a pipeline uses it:
    /// a writable storage buffer in the fragment stage, which only that pipeline needs.
    inspect: std::sync::OnceLock<wgpu::BindGroupLayout>,
}

impl Layouts {
    pub fn new(device: &wgpu::Device) -> Layouts {
        let scene = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("raytrace scene layout"),
            entries: &[
                layout_entry(0, UNIFORM_BLOCK),
                layout_entry(1, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(2, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(3, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(4, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(5, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(6, wgpu::BufferBindingType::Storage { read_only: true }),
                layout_entry(7, wgpu::BufferBindingType::Storage { read_only: true }),
            ],
        });
        let params = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("params layout"),
            entries: &[layout_entry(0, UNIFORM_BLOCK)],
        });
        Layouts {
            scene,
            history: History::new(device, true),
            accumulation: History::new(device, false),
            params,
            inspect: std::sync::OnceLock::new(),
        }
    }

    /// The layout of the ray inspector's log: one read-write storage buffer.
    pub fn inspect(&self, device: &wgpu::Device) -> &wgpu::BindGroupLayout {
        self.inspect.get_or_init(|| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("inspect log layout"),
                entries: &[layout_entry(0, wgpu::BufferBindingType::Storage { read_only: false })],
            })
        })
    }

    pub fn history(&self, accumulating: bool) -> &History {
        if accumulating { &self.accumulation } else { &self.history }
    }
}

/// The previous frame's bind group layout: a 2D float texture (binding 0) and its
/// sampler (binding 1), read by the fragment stage; filtering or not.
pub(crate) fn texture_sampler_layout(
    device: &wgpu::Device,
    label: &str,
    filterable: bool,
) -> wgpu::BindGroupLayout {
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

pub(crate) fn history_bind_group(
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

/// The format of accumulating targets (src/accumulation.rs): an f32 mean, whose 24-bit
/// significand resolves a 1/4096 share of any colour.
pub const ACCUMULATION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// The target of GLSL shaders: 8-bit RGBA stored as written, because the sites' colours
/// are display values (WebGL writes them to the canvas unconverted). Shown through an
/// sRGB view of the same texture, so that the window's sRGB surface gets the bytes back.
pub const DISPLAY_ENCODED_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The bind group of the ray inspector's log (shaders/inspect.wgsl's `inspect_log`).
pub const INSPECT_GROUP: u32 = 3;

/// Whether `module` still reads or writes the ray inspector's log after its dead code
/// went: only an `Output::Inspect` pipeline of the built-in tracer does (or any of its
/// pipelines built whole, with the dead code kept), and only its layout has
/// [`INSPECT_GROUP`].
pub(crate) fn uses_inspect_log(module: &naga::Module) -> bool {
    module.global_variables.iter().any(|(_, g)| {
        g.name.as_deref() == Some("inspect_log")
            && g.binding.as_ref().is_some_and(|b| b.group == INSPECT_GROUP)
    })
}

/// How the shader's `var<uniform>` blocks (`frame`, `params`) are bound: as read-only
/// storage buffers, the shader's module rewritten to match ([`bind_uniforms_as_storage`]).
///
/// Why: lavapipe (Mesa 22.3, the software Vulkan of our CI) inlines the values of a
/// uniform buffer that feed branch and loop conditions into the shader each time the
/// pipeline is bound, and compiles the result anew with LLVM; only its on-disk cache
/// saves the compile, and only for values it has seen. A ray tracer's frames then cost
/// a compile each, about 900 ms instead of 40 at 640x360, in every process whose values
/// are new (docs/benchmarks.md, "The viewer"). Storage buffers are never inlined. Elsewhere
/// the two cost the same here: the blocks are small and read uniformly.
pub(crate) const UNIFORM_BLOCK: wgpu::BufferBindingType =
    wgpu::BufferBindingType::Storage { read_only: true };

/// The buffer usage of a block bound as [`UNIFORM_BLOCK`], written from the CPU.
pub(crate) const UNIFORM_BLOCK_USAGE: wgpu::BufferUsages =
    wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::COPY_DST);

/// Rewrites `module`'s `var<uniform>` globals into `var<storage, read>` ones, as they are
/// bound ([`UNIFORM_BLOCK`]). Nothing else changes: a uniform block's layout is valid
/// for storage, and loads read the same bytes.
pub(crate) fn bind_uniforms_as_storage(module: &mut naga::Module) {
    for (_, global) in module.global_variables.iter_mut() {
        if global.space == naga::AddressSpace::Uniform {
            global.space = naga::AddressSpace::Storage { access: naga::StorageAccess::LOAD };
        }
    }
}

pub(crate) fn layout_entry(binding: u32, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

/// What a pipeline is built for. Two requests with the same key draw the same image, so
/// they share one pipeline: the accuracy is the one built ([`Features::built_accuracy`],
/// knobs that change nothing for the features at their defaults), and the features of a
/// shader that declares none of the built-in ray tracer's constants are [`Features::ALL`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct PipelineKey {
    pub output: Output,
    /// The format of the targets (an accumulating pipeline draws [`ACCUMULATION_FORMAT`]).
    pub format: wgpu::TextureFormat,
    pub accuracy: Accuracy,
    pub features: Features,
}

/// One built pipeline.
#[derive(Clone)]
pub(crate) struct Pipeline {
    pub pipeline: wgpu::RenderPipeline,
    /// It draws [`ACCUMULATION_FORMAT`] and reads the previous frame unfiltered.
    pub accumulating: bool,
    /// A GLSL shader's: it draws [`DISPLAY_ENCODED_FORMAT`], rows bottom-up (src/glsl/mod.rs).
    pub glsl: bool,
    /// How long it took to build: naga validation, wgpu and the driver's compile.
    pub build_time: Duration,
    /// Where that time went.
    pub stages: BuildStages,
    /// Its layout has the ray inspector's log at [`INSPECT_GROUP`] ([`uses_inspect_log`]).
    pub inspect: bool,
}

/// Where a pipeline's build time went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BuildStages {
    /// Parsing and validating with naga, reflecting the parameters and constants.
    pub naga: Duration,
    /// Translating to SPIR-V once under the panic guard ([`check_spirv`]).
    pub spirv_check: Duration,
    /// wgpu: its own validation and SPIR-V, then the driver's compile of the pipeline.
    pub wgpu: Duration,
}

/// What [`build_pipeline`] found in the shader besides the pipeline.
pub(crate) struct Reflected {
    pub params: Option<ParamsLayout>,
    /// The names of the shader's override constants.
    pub overrides: Vec<String>,
}

/// Every pipeline built for one shader, by key: a reload or a knob change back to a seen
/// feature set or setting takes its pipeline from here and compiles nothing. Bounded, so
/// that a long session of knob changes does not keep every pipeline alive.
#[derive(Default)]
pub(crate) struct PipelineCache {
    pipelines: HashMap<PipelineKey, Pipeline>,
}

/// The most pipelines kept; past it the cache starts again (a few hundred kB of driver
/// code each on lavapipe).
const CACHE_CAPACITY: usize = 64;

impl PipelineCache {
    /// The pipeline for `key`, and whether it came from the cache; built on a miss. On
    /// error the cache is as it was.
    pub fn get_or_build(
        &mut self,
        device: &wgpu::Device,
        layouts: &Layouts,
        shader: &ComposedShader,
        key: PipelineKey,
    ) -> Result<(Pipeline, bool), RenderError> {
        if let Some(pipeline) = self.pipelines.get(&key) {
            return Ok((pipeline.clone(), true));
        }
        let (pipeline, _) = build_pipeline(device, layouts, shader, key)?;
        self.insert(key, pipeline.clone());
        Ok((pipeline, false))
    }

    /// Keeps `pipeline` for `key`.
    pub fn insert(&mut self, key: PipelineKey, pipeline: Pipeline) {
        if self.pipelines.len() >= CACHE_CAPACITY {
            self.pipelines.clear();
        }
        self.pipelines.insert(key, pipeline);
    }

    /// Forgets every pipeline: they were built for another shader.
    pub fn clear(&mut self) {
        self.pipelines.clear();
    }

    /// How many pipelines are kept.
    pub fn len(&self) -> usize {
        self.pipelines.len()
    }
}

/// Set (to anything), pipelines are built from the whole module with its constants, the
/// dead code left in (src/dead_code.rs): for measuring what removing it buys
/// (docs/benchmarks.md, "Start-up"). Nothing else reads it.
pub const KEEP_DEAD_CODE_ENV: &str = "RAYSANDBOX_KEEP_DEAD_CODE";

/// Builds the pipeline for `shader` and `key`: naga validation first (errors located in
/// the user's files), then wgpu inside a validation error scope. Also reflects the
/// shader's params and names its override constants.
pub(crate) fn build_pipeline(
    device: &wgpu::Device,
    layouts: &Layouts,
    shader: &ComposedShader,
    key: PipelineKey,
) -> Result<(Pipeline, Reflected), RenderError> {
    let started = Instant::now();
    let (module, _) = shader.validate()?;
    let params = ParamsLayout::reflect(&module, shader.user_source()).map_err(RenderError::Pipeline)?;
    let overrides: Vec<String> = module.overrides.iter().filter_map(|(_, o)| o.name.clone()).collect();
    let constants =
        shader_constants(&module, shader, pipeline_constants(key.output, key.accuracy, key.features))?;
    let mut bound = module;
    bind_uniforms_as_storage(&mut bound);
    // The knobs' constants applied and the code they switch off removed, so that the
    // driver compiles only what this pipeline runs (src/dead_code.rs). Should that fail,
    // the module goes to wgpu whole, with its constants, as before; so it does with
    // KEEP_DEAD_CODE_ENV set, to measure the difference.
    let keep = std::env::var_os(KEEP_DEAD_CODE_ENV).is_some();
    let pruning = shader.guarded("removing the code the constants switch off", || {
        if keep {
            Err("RAYSANDBOX_KEEP_DEAD_CODE is set".to_string())
        } else {
            crate::dead_code::specialised(&bound, &constants)
        }
    });
    let (bound, constants) = match pruning {
        Ok(Ok((pruned, _))) => (pruned, Vec::new()),
        Ok(Err(_)) if keep => (bound, constants),
        Ok(Err(error)) => {
            log::warn!("building the whole shader: {error}");
            (bound, constants)
        }
        Err(error) => {
            log::warn!("building the whole shader: {error}");
            (bound, constants)
        }
    };
    let glsl = shader.dialect.is_glsl();
    let fragment_entry = if glsl { crate::glsl::ENTRY_POINT } else { "fs_main" };
    let checking = Instant::now();
    let naga_time = checking - started;
    shader
        .guarded("translating the shader to SPIR-V", || check_spirv(&bound, fragment_entry, &constants))?
        .map_err(RenderError::Pipeline)?;
    let building = Instant::now();
    let spirv_check = building - checking;
    log::debug!("SPIR-V check in {:.1} ms", spirv_check.as_secs_f64() * 1e3);
    // wgpu runs the same translation again (its own options) and the driver's compile:
    // guarded too, for the panic the check above did not meet.
    crate::guard::guarded("wgpu", "building the pipeline", || {
        build_wgpu_pipeline(device, layouts, shader, bound, key, &overrides, &constants)
    })
    .map_err(|error| RenderError::Shader(shader.internal(error)))?
    .map(|(pipeline, accumulating, inspect)| {
        let stages = BuildStages { naga: naga_time, spirv_check, wgpu: building.elapsed() };
        (
            Pipeline { pipeline, accumulating, glsl, build_time: started.elapsed(), stages, inspect },
            Reflected { params, overrides },
        )
    })
}

/// The pipeline of one pass of a multipass shader (src/multipass/): `shader` (GLSL or
/// WGSL) drawn into `format` with `groups` as its bind group layouts (the frame, the
/// channels). Validated and translated under the same guards as [`build_pipeline`].
pub(crate) fn build_pass_pipeline(
    device: &wgpu::Device,
    shader: &ComposedShader,
    groups: &[&wgpu::BindGroupLayout],
    format: wgpu::TextureFormat,
) -> Result<wgpu::RenderPipeline, RenderError> {
    let (module, _) = shader.validate()?;
    let mut bound = module;
    bind_uniforms_as_storage(&mut bound);
    let glsl = shader.dialect.is_glsl();
    let fragment_entry = if glsl { crate::glsl::ENTRY_POINT } else { "fs_main" };
    shader
        .guarded("translating the shader to SPIR-V", || check_spirv(&bound, fragment_entry, &[]))?
        .map_err(RenderError::Pipeline)?;
    crate::guard::guarded("wgpu", "building the pipeline", || {
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let label = shader.files.first().map_or("pass".to_string(), |p| p.display().to_string());
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&label),
            source: wgpu::ShaderSource::Naga(Cow::Owned(bound)),
        });
        let vertex = glsl.then(|| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("prelude.wgsl (vertex stage)"),
                source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(crate::shader::PRELUDE_WGSL)),
            })
        });
        let layouts: Vec<Option<&wgpu::BindGroupLayout>> = groups.iter().copied().map(Some).collect();
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("pass pipeline layout"),
            bind_group_layouts: &layouts,
            immediate_size: 0,
        });
        let stages = Stages { vertex: vertex.as_ref().unwrap_or(&module), fragment: &module, fragment_entry };
        let pipeline = fullscreen_pipeline_with(device, "pass pipeline", stages, &layout, format, &[]);
        match pollster::block_on(scope.pop()) {
            None => Ok(pipeline),
            Some(error) => Err(RenderError::Pipeline(error.to_string())),
        }
    })
    .map_err(|error| RenderError::Shader(shader.internal(error)))?
}

/// Translates `module`'s fragment entry point `entry` to SPIR-V with naga, as wgpu's
/// Vulkan back end does when it builds the pipeline, and throws the words away: naga's
/// SPIR-V writer panics on some modules that passed validation (an expression used
/// outside the block that emitted it, "Expression [N] is not cached!"), and inside wgpu
/// that panic would unwind through its device. Here it is met first, under the guard.
/// An `Err` is a writer error (not a panic): the shader needs what SPIR-V cannot say.
fn check_spirv(module: &naga::Module, entry: &str, constants: &[(&str, f64)]) -> Result<(), String> {
    // The rebound module validated before its uniforms became storage; should it not
    // now, wgpu's own validation says why, with its words.
    let Ok(info) =
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(module)
    else {
        return Ok(());
    };
    let constants: naga::back::PipelineConstants =
        constants.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let stage = (naga::ShaderStage::Fragment, entry);
    let (module, info) =
        naga::back::pipeline_constants::process_overrides(module, &info, Some(stage), &constants)
            .map_err(|e| format!("pipeline constants: {e}"))?;
    // wgpu's Vulkan options where they change the code written: bounds checks that
    // clamp indices, loops bounded.
    let policy = naga::proc::BoundsCheckPolicy::Restrict;
    let options = naga::back::spv::Options {
        bounds_check_policies: naga::proc::BoundsCheckPolicies {
            index: policy,
            buffer: policy,
            image_load: policy,
            binding_array: naga::proc::BoundsCheckPolicy::Unchecked,
        },
        ..Default::default()
    };
    let pipeline = naga::back::spv::PipelineOptions { shader_stage: stage.0, entry_point: entry.to_string() };
    naga::back::spv::write_vec(&module, &info, &options, Some(&pipeline))
        .map(drop)
        .map_err(|e| format!("naga cannot translate the shader to SPIR-V: {e}"))
}

/// The wgpu half of [`build_pipeline`]: shader modules, layout and pipeline inside a
/// validation error scope. Returns the pipeline, whether it accumulates and whether it writes
/// the ray inspector's log.
fn build_wgpu_pipeline(
    device: &wgpu::Device,
    layouts: &Layouts,
    shader: &ComposedShader,
    bound: naga::Module,
    key: PipelineKey,
    overrides: &[String],
    constants: &[(&str, f64)],
) -> Result<(wgpu::RenderPipeline, bool, bool), RenderError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let inspect = uses_inspect_log(&bound);
    let module_label = shader.files.first().map_or("shader".to_string(), |p| p.display().to_string());
    let gpu_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(&module_label),
        source: wgpu::ShaderSource::Naga(Cow::Owned(bound)),
    });
    let glsl = shader.dialect.is_glsl();
    // A GLSL module has only its fragment entry point; the prelude's `vs_main` draws the
    // triangle.
    let vertex_module = glsl.then(|| {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("prelude.wgsl (vertex stage)"),
            source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(crate::shader::PRELUDE_WGSL)),
        })
    });
    // The running mean needs an f32 target; only a shader with the knob accumulates.
    let accumulating = key.accuracy.progressive && overrides.iter().any(|o| o == "PROGRESSIVE");
    let format = if accumulating {
        ACCUMULATION_FORMAT
    } else if glsl {
        DISPLAY_ENCODED_FORMAT
    } else {
        key.format
    };
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("raytrace pipeline layout"),
        bind_group_layouts: &[
            Some(&layouts.scene),
            Some(&layouts.history(accumulating).layout),
            Some(&layouts.params),
            inspect.then(|| layouts.inspect(device)),
        ],
        immediate_size: 0,
    });
    let stages = match &vertex_module {
        Some(vertex) => Stages { vertex, fragment: &gpu_module, fragment_entry: crate::glsl::ENTRY_POINT },
        None => Stages::of(&gpu_module),
    };
    let pipeline = fullscreen_pipeline_with(device, "raytrace pipeline", stages, &layout, format, constants);
    match pollster::block_on(scope.pop()) {
        None => Ok((pipeline, accumulating, inspect)),
        Some(error) => Err(RenderError::Pipeline(error.to_string())),
    }
}

/// The pipeline-overridable constants of the built-in ray tracer with their values for
/// `output`, `accuracy` and `features`: `OUTPUT`, the accuracy knobs, then the `HAS_*`
/// features. Their names are the `override`s of shaders/raytrace.wgsl
/// (tests/suite/shader_layout.rs checks that the shader declares each).
pub fn pipeline_constants(
    output: Output,
    accuracy: Accuracy,
    features: Features,
) -> Vec<(&'static str, f64)> {
    std::iter::once(("OUTPUT", f64::from(output as u32)))
        .chain(accuracy.constants())
        .chain(features.constants())
        .collect()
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
    fullscreen_pipeline_with(device, label, Stages::of(module), layout, format, constants)
}

/// The shader stages of a fullscreen pipeline: `vs_main` of `vertex`, and
/// `fragment_entry` of `fragment`.
pub struct Stages<'a> {
    pub vertex: &'a wgpu::ShaderModule,
    pub fragment: &'a wgpu::ShaderModule,
    pub fragment_entry: &'a str,
}

impl Stages<'_> {
    /// `vs_main` and `fs_main` of one module.
    pub fn of(module: &wgpu::ShaderModule) -> Stages<'_> {
        Stages { vertex: module, fragment: module, fragment_entry: "fs_main" }
    }
}

/// [`fullscreen_pipeline`] with its stages from different modules.
pub fn fullscreen_pipeline_with(
    device: &wgpu::Device,
    label: &str,
    stages: Stages<'_>,
    layout: &wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    fullscreen_pipeline_blended(device, label, stages, layout, format, constants, None)
}

/// [`fullscreen_pipeline_with`] blending what it draws with `blend` (`None`: replacing).
pub fn fullscreen_pipeline_blended(
    device: &wgpu::Device,
    label: &str,
    stages: Stages<'_>,
    layout: &wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    constants: &[(&str, f64)],
    blend: Option<wgpu::BlendState>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: stages.vertex,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: stages.fragment,
            entry_point: Some(stages.fragment_entry),
            compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
            targets: &[Some(wgpu::ColorTargetState { format, blend, write_mask: wgpu::ColorWrites::ALL })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::shader::{RAYTRACE_WGSL, SourceFiles};

    /// The built-in shader's two files, as given.
    struct Files<'a> {
        main: &'a str,
        intersect: &'a str,
    }

    impl SourceFiles for Files<'_> {
        fn read(&self, path: &Path) -> std::io::Result<String> {
            let name = path.file_name().and_then(|n| n.to_str());
            Ok(match name {
                Some("intersect.wgsl") => self.intersect,
                Some("shapes.wgsl") => crate::shader::SHAPES_WGSL,
                Some("implicits.wgsl") => crate::shader::IMPLICITS_WGSL,
                Some("inspect.wgsl") => crate::shader::INSPECT_WGSL,
                Some("scene_functions.wgsl") => crate::shader::SCENE_FUNCTIONS_WGSL,
                _ => self.main,
            }
            .to_string())
        }
    }

    fn constants_for(source: &str) -> Result<Vec<(&'static str, f64)>, ShaderError> {
        constants_for_files(source, crate::shader::INTERSECT_WGSL)
    }

    fn constants_for_files(main: &str, intersect: &str) -> Result<Vec<(&'static str, f64)>, ShaderError> {
        let shader = ComposedShader::compose(Path::new("raytrace.wgsl"), &Files { main, intersect })
            .unwrap_or_else(|e| panic!("{e}"));
        let (module, _) = shader.validate().unwrap_or_else(|e| panic!("{e}"));
        shader_constants(
            &module,
            &shader,
            pipeline_constants(Output::HitMask, Accuracy::default(), Features::ALL),
        )
    }

    #[test]
    fn the_builtin_shader_gets_every_pipeline_constant() {
        let constants = constants_for(RAYTRACE_WGSL).unwrap();
        assert_eq!(constants, pipeline_constants(Output::HitMask, Accuracy::default(), Features::ALL));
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

    /// lavapipe inlines uniform-buffer values and recompiles per bind (docs/benchmarks.md, "The
    /// viewer" under Benchmarks): the module wgpu gets has no uniform left, still
    /// validates, and the blocks keep their bindings and types.
    #[test]
    fn the_module_given_to_wgpu_binds_no_uniform_buffer() {
        let source = "struct Params {\n    bounces: u32,\n}\n@group(2) @binding(0) var<uniform> params: Params;\n\
                      fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    var c = 0.0;\n\
                      for (var i = 0u; i < params.bounces + frame.sphere_count; i += 1u) { c += 0.1; }\n\
                      return vec4<f32>(c);\n}\n";
        let shader = ComposedShader::compose(Path::new("user.wgsl"), &Files { main: source, intersect: "" })
            .unwrap_or_else(|e| panic!("{e}"));
        let (mut module, _) = shader.validate().unwrap_or_else(|e| panic!("{e}"));
        let uniforms = |m: &naga::Module| {
            m.global_variables
                .iter()
                .filter(|(_, g)| g.space == naga::AddressSpace::Uniform)
                .filter_map(|(_, g)| g.name.clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(uniforms(&module), ["frame", "params"], "the shader as written");
        let before: Vec<_> =
            module.global_variables.iter().map(|(_, g)| (g.name.clone(), g.binding, g.ty)).collect();
        bind_uniforms_as_storage(&mut module);
        assert_eq!(uniforms(&module), Vec::<String>::new());
        let after: Vec<_> =
            module.global_variables.iter().map(|(_, g)| (g.name.clone(), g.binding, g.ty)).collect();
        assert_eq!(before, after);
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .expect("the rewritten module validates");
    }
}
