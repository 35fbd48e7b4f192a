//! The interactive viewer: a winit window, the traced image, and an egui panel.
//!
//! Each frame the scene is traced by [`Renderer::render`] into an offscreen texture at
//! the render scale — only when something that affects the image changed — and that
//! texture is drawn over the window by a small blit pass, with the egui overlay on top.
//! Hovering the panel, or any change that only affects the panel, therefore costs a
//! blit and egui, never a trace; a still camera traces nothing at all.
//!
//! The app owns the frame: raw winit + egui-winit + egui-wgpu, one encoder per frame.

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, anyhow};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, StartCause, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use raysandbox::accuracy::{Accuracy, OffsetMethod, SphereForm, TriangleForm};
use raysandbox::camera::Camera;
use raysandbox::gpu::{Gpu, OFFSCREEN_FORMAT, render_image};
use raysandbox::params::{ParamKind, ParamValues, ParamsLayout};
use raysandbox::renderer::{FrameParams, Output, RenderError, RenderExtras, Renderer};
use raysandbox::scene::{self, DEFAULT_SCENE_SOURCE, Scene};
use raysandbox::shader::{ComposedShader, Disk, ShaderError};

/// What the command line asks of the viewer.
pub struct ViewerOptions {
    /// The scene file; the built-in scene when `None`.
    pub scene_path: Option<PathBuf>,
    /// Wait for vertical sync when presenting.
    pub vsync: bool,
    /// The fragment shader; the built-in ray tracer when `None`.
    pub shader_path: Option<PathBuf>,
    /// Applies the command line's accuracy knobs to a loaded scene (they override its
    /// `[render]` table).
    pub knobs: Box<dyn Fn(&mut Scene)>,
    /// Initial inner size of the window in logical pixels.
    pub size: [u32; 2],
    /// Start with progressive accumulation on.
    pub accumulate: bool,
    /// Run a scripted benchmark instead of waiting for input.
    pub bench: Option<BenchKind>,
}

/// The viewer's benchmarks.
#[derive(Clone, Copy, Debug)]
pub enum BenchKind {
    /// Frame times of the window (`raysandbox bench viewer`), this many frames a phase.
    Frames(usize),
    /// Save-to-new-pixels latency over this many saves (`raysandbox bench reload`).
    Reload(usize),
}

/// The render scale's range: a quarter of the window's pixels up to twice as many per side.
const RENDER_SCALE_RANGE: std::ops::RangeInclusive<f32> = 0.25..=2.0;

/// Radians of orbit per pixel of drag, relative to the window height: dragging the
/// whole height turns the view half way around.
const ORBIT_PER_HEIGHT: f64 = std::f64::consts::PI;

/// Distance factor per scroll line.
const DOLLY_PER_LINE: f64 = 0.9;

/// Opens the window and runs until it is closed.
pub fn run(options: ViewerOptions) -> Result<()> {
    let (mut scene, source) = match &options.scene_path {
        Some(path) => (Scene::load(path)?, SceneSource::File(path.clone())),
        None => (Scene::builtin(), SceneSource::Builtin),
    };
    (options.knobs)(&mut scene);
    scene.accuracy.progressive = options.accumulate;
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .context("cannot open a window: no display connection")?;
    let proxy = event_loop.create_proxy();
    let mut app = App { options, scene, source, running: None, error: None, proxy };
    event_loop.run_app(&mut app).context("the event loop failed")?;
    match app.error {
        Some(error) => Err(error),
        None => Ok(()),
    }
}

/// Where the scene came from, which decides where "save view" writes.
#[derive(Clone, Debug)]
enum SceneSource {
    Builtin,
    File(PathBuf),
}

/// Events from outside the event loop.
#[derive(Debug)]
enum UserEvent {
    /// The watcher saw these paths change (debounced).
    FilesChanged(Vec<PathBuf>),
}

struct App {
    proxy: winit::event_loop::EventLoopProxy<UserEvent>,
    options: ViewerOptions,
    scene: Scene,
    source: SceneSource,
    running: Option<Running>,
    error: Option<anyhow::Error>,
}

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match Running::new(
            event_loop,
            &self.options,
            self.scene.clone(),
            self.source.clone(),
            self.proxy.clone(),
        ) {
            Ok(running) => self.running = Some(running),
            Err(error) => {
                self.error = Some(error);
                event_loop.exit();
            }
        }
    }

    fn new_events(&mut self, _event_loop: &ActiveEventLoop, cause: StartCause) {
        if let (StartCause::ResumeTimeReached { .. }, Some(running)) = (cause, &mut self.running) {
            if running.reload.retry_at.is_some_and(|at| at <= Instant::now()) {
                running.reload.retry_at = None;
                running.reload_shader();
            }
            running.window.request_redraw();
        }
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, event: UserEvent) {
        let Some(running) = &mut self.running else {
            return;
        };
        match event {
            UserEvent::FilesChanged(paths) => running.files_changed(&paths),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(running) = &mut self.running else {
            return;
        };
        if let Err(error) = running.window_event(event_loop, event) {
            self.error = Some(error);
            event_loop.exit();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(running) = &self.running else {
            return;
        };
        let wake = match (running.next_repaint, running.reload.retry_at) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        event_loop.set_control_flow(match wake {
            Some(at) => ControlFlow::WaitUntil(at),
            None => ControlFlow::Wait,
        });
    }
}

/// The camera as the panel and the mouse edit it.
struct ViewState {
    /// The camera being drawn: always valid.
    camera: Camera,
    /// What the panel shows and edits; becomes `camera` when it is valid.
    draft: Camera,
    /// Why `draft` is not drawn, if it is not.
    draft_error: Option<String>,
    /// The camera of the scene file, for "reset".
    home: Camera,
    /// Keep the film's aspect equal to the window's, so pixels stay square.
    lock_aspect: bool,
    /// Trace resolution relative to the window's.
    render_scale: f32,
    /// Whether the panel is drawn.
    panel_visible: bool,
    /// Progressive accumulation: keep tracing jittered frames into a running mean while
    /// nothing changes.
    accumulate: bool,
}

/// Frames averaged at most by progressive accumulation: beyond this the 8-bit sRGB
/// target cannot resolve the next frame's 1/(n+1) share.
const MAX_ACCUMULATED: u32 = 64;

/// Everything that changes the traced image; accumulation restarts when it changes.
#[derive(Clone, PartialEq)]
struct ImageKey {
    camera: Camera,
    size: [u32; 2],
    accuracy: Accuracy,
    shader: u64,
    scene: u64,
    params: Vec<u8>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Drag {
    Orbit,
    Pan,
}

/// Frame statistics for the status section.
#[derive(Default)]
struct Stats {
    frame_starts: std::collections::VecDeque<Instant>,
    cpu_ms: f64,
    traces: u64,
    frames: u64,
    trace_size: [u32; 2],
}

impl Stats {
    /// Frames per second over the second before the latest frame: the viewer draws only
    /// on change, so an average over idle time would mean nothing.
    fn fps(&self) -> Option<f64> {
        let last = *self.frame_starts.back()?;
        let recent = self.frame_starts.iter().filter(|t| last.duration_since(**t) < Duration::from_secs(1));
        let (count, first) = recent.fold((0, last), |(n, first), t| (n + 1, first.min(*t)));
        let span = last.duration_since(first).as_secs_f64();
        (count > 1 && span > 0.0).then(|| (count - 1) as f64 / span)
    }
}

/// GPU time of the trace pass, read back from timestamp queries a frame or more later.
struct GpuTimer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f32,
    /// Nanoseconds of the last trace, as f64 bits; 0 until one was read.
    last_ns: Arc<AtomicU64>,
    /// Set while `readback` is mapped or being mapped.
    busy: Arc<std::sync::atomic::AtomicBool>,
}

impl GpuTimer {
    /// A timer, where the adapter has timestamp queries.
    fn new(gpu: &Gpu) -> Option<GpuTimer> {
        if !gpu.device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let queries = gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("trace timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let buffer = |label, usage| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(GpuTimer {
            queries,
            resolve: buffer(
                "trace timestamps resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "trace timestamps readback",
                wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            ),
            period_ns: gpu.queue.get_timestamp_period(),
            last_ns: Arc::new(AtomicU64::new(0)),
            busy: Arc::new(std::sync::atomic::AtomicBool::new(false)),
        })
    }

    fn ms(&self) -> Option<f64> {
        let ns = f64::from_bits(self.last_ns.load(Ordering::Relaxed));
        (ns > 0.0).then_some(ns / 1e6)
    }

    /// Whether this frame can take a measurement (the previous one has been read).
    fn available(&self) -> bool {
        !self.busy.load(Ordering::Acquire)
    }

    fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..2, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, 16);
    }

    /// After the submit that resolved the queries: map and read them when ready.
    fn read_after_submit(&self) {
        self.busy.store(true, Ordering::Release);
        let readback = self.readback.clone();
        let (last_ns, busy, period) = (self.last_ns.clone(), self.busy.clone(), self.period_ns);
        self.readback.slice(..).map_async(wgpu::MapMode::Read, move |result| {
            if result.is_ok() {
                if let Ok(view) = readback.slice(..).get_mapped_range() {
                    let ticks: [u64; 2] = bytemuck::pod_read_unaligned(&view[..16]);
                    let ns = ticks[1].saturating_sub(ticks[0]) as f64 * f64::from(period);
                    last_ns.store(ns.to_bits(), Ordering::Relaxed);
                }
                readback.unmap();
            }
            busy.store(false, Ordering::Release);
        });
    }
}

/// The traced image's texture and the bind group the blit reads it through.
struct TraceTarget {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    /// Reads this texture in the blit.
    blit: wgpu::BindGroup,
    /// Shows this texture to the shader as `previous_frame`.
    history: wgpu::BindGroup,
}

/// Two trace targets, drawn alternately: each trace reads the other as its previous
/// frame (GLSL Sandbox's backbuffer).
struct TracePair {
    targets: [TraceTarget; 2],
    /// The one holding the latest trace.
    shown: usize,
    size: [u32; 2],
}

/// Everything that exists once the window is open.
struct Running {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The surface has the trace target's format and takes copies: at render scale 1 the
    /// traced image is copied, not blitted.
    copy_to_surface: bool,
    gpu: Gpu,
    renderer: Renderer,
    blit_pipeline: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    trace: Option<TracePair>,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    view: ViewState,
    source: SceneSource,
    drag: Option<(Drag, winit::dpi::PhysicalPosition<f64>)>,
    cursor: winit::dpi::PhysicalPosition<f64>,
    needs_trace: bool,
    next_repaint: Option<Instant>,
    stats: Stats,
    timer: Option<GpuTimer>,
    /// When the last timed trace was recorded.
    last_timed: Option<Instant>,
    /// The last thing the user should know about (saved files, errors), with its time.
    message: Option<(String, Instant)>,
    first_frame_logged: bool,
    bench: Option<ViewerBench>,
    reload_bench: Option<ReloadBench>,
    /// egui textures to free after the next submitted frame.
    textures_to_free: Vec<egui::TextureId>,
    /// The shader clock.
    clock: Clock,
    /// Mouse buttons held, as the shader sees them.
    mouse_buttons: u32,
    /// Hot reload: the watcher, where the shader comes from, and the errors shown.
    reload: Reload,
    /// The scene as last loaded from its file.
    scene: Scene,
    /// Values of the shader's declared parameters.
    param_values: Option<ParamValues>,
    /// Frames in the running mean of progressive accumulation, and what they showed.
    accumulated: u32,
    accumulated_key: Option<ImageKey>,
    /// Counts scene reloads, for [`ImageKey`].
    scene_generation: u64,
}

/// Where the shader comes from.
#[derive(Clone, Debug)]
enum ShaderOrigin {
    /// The copy compiled into the binary.
    Embedded,
    /// A file on disk (the built-in shader in the source tree, or the user's).
    File(PathBuf),
}

impl ShaderOrigin {
    fn compose(&self) -> Result<ComposedShader, ShaderError> {
        match self {
            ShaderOrigin::Embedded => Ok(ComposedShader::builtin()),
            ShaderOrigin::File(path) => ComposedShader::compose(path, &Disk),
        }
    }
}

/// How long a file may stay missing during a save before that is an error.
const MISSING_FILE_GRACE: Duration = Duration::from_millis(500);

/// Debounce window of the file watcher: editors write a file in several steps.
const WATCH_DEBOUNCE: Duration = Duration::from_millis(30);

/// Hot-reload state.
struct Reload {
    watcher: Option<Watcher>,
    origin: ShaderOrigin,
    shader_error: Option<String>,
    scene_error: Option<String>,
    /// When a vanished file is looked for again.
    retry_at: Option<Instant>,
    /// Since when the shader file has been missing.
    missing_since: Option<Instant>,
    /// When the last change was seen, for the latency report.
    changed_at: Option<Instant>,
    /// The shader's files as last composed (also when it then failed to validate, so
    /// that fixing an included file is seen).
    files: Vec<PathBuf>,
}

/// Watches the directories of the files in use (not the files: editors replace them).
struct Watcher {
    debouncer:
        notify_debouncer_full::Debouncer<notify::RecommendedWatcher, notify_debouncer_full::RecommendedCache>,
    dirs: std::collections::BTreeSet<PathBuf>,
    /// The files that matter, as canonical directory + file name.
    files: Vec<PathBuf>,
}

/// A path as the watcher reports it: canonical directory, then the file name (the file
/// itself may be missing for a moment).
fn watch_key(path: &Path) -> Option<PathBuf> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Some(std::fs::canonicalize(dir).ok()?.join(path.file_name()?))
}

impl Watcher {
    fn new(proxy: winit::event_loop::EventLoopProxy<UserEvent>) -> notify::Result<Watcher> {
        let debouncer = notify_debouncer_full::new_debouncer(
            WATCH_DEBOUNCE,
            None,
            move |result: notify_debouncer_full::DebounceEventResult| match result {
                Ok(events) => {
                    let paths: Vec<PathBuf> = events.into_iter().flat_map(|e| e.event.paths).collect();
                    if !paths.is_empty() {
                        let _ = proxy.send_event(UserEvent::FilesChanged(paths));
                    }
                }
                Err(errors) => log::warn!("file watcher: {errors:?}"),
            },
        )
        .map_err(|e| notify::Error::generic(&e.to_string()))?;
        Ok(Watcher { debouncer, dirs: Default::default(), files: Vec::new() })
    }

    /// Watches exactly the directories of `files`.
    fn watch(&mut self, files: &[PathBuf]) {
        self.files = files.iter().filter_map(|f| watch_key(f)).collect();
        let dirs: std::collections::BTreeSet<PathBuf> =
            self.files.iter().filter_map(|f| f.parent().map(Path::to_path_buf)).collect();
        for gone in self.dirs.difference(&dirs) {
            let _ = self.debouncer.unwatch(gone);
        }
        for new in dirs.difference(&self.dirs) {
            if let Err(e) = self.debouncer.watch(new, notify::RecursiveMode::NonRecursive) {
                log::warn!("cannot watch {}: {e}", new.display());
            }
        }
        self.dirs = dirs;
    }

    fn is_watched(&self, path: &Path) -> bool {
        watch_key(path).is_some_and(|k| self.files.contains(&k))
    }
}

/// Seconds and frames since the start, for shaders that animate; pausable.
struct Clock {
    /// Seconds accumulated before the current run.
    base: f64,
    /// Since when the clock has been running; `None` while paused.
    running_since: Option<Instant>,
    /// Frames traced since the start.
    frame: u32,
}

impl Clock {
    /// One frame at 60 Hz: what a single step advances.
    const STEP: f64 = 1.0 / 60.0;

    fn new() -> Clock {
        Clock { base: 0.0, running_since: Some(Instant::now()), frame: 0 }
    }

    fn seconds(&self) -> f64 {
        self.base + self.running_since.map_or(0.0, |t| t.elapsed().as_secs_f64())
    }

    fn running(&self) -> bool {
        self.running_since.is_some()
    }

    fn toggle_pause(&mut self) {
        match self.running_since.take() {
            Some(since) => self.base += since.elapsed().as_secs_f64(),
            None => self.running_since = Some(Instant::now()),
        }
    }

    /// Pauses, and moves one frame on.
    fn step(&mut self) {
        if let Some(since) = self.running_since.take() {
            self.base += since.elapsed().as_secs_f64();
        }
        self.base += Clock::STEP;
    }

    fn reset(&mut self) {
        self.base = 0.0;
        self.frame = 0;
        if self.running_since.is_some() {
            self.running_since = Some(Instant::now());
        }
    }

    fn frame_drawn(&mut self) {
        self.frame = self.frame.wrapping_add(1);
    }
}

impl Running {
    fn new(
        event_loop: &ActiveEventLoop,
        options: &ViewerOptions,
        scene: Scene,
        source: SceneSource,
        proxy: winit::event_loop::EventLoopProxy<UserEvent>,
    ) -> Result<Running> {
        let title = match &source {
            SceneSource::Builtin => "raysandbox — built-in scene".to_string(),
            SceneSource::File(path) => format!("raysandbox — {}", path.display()),
        };
        let attributes = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::LogicalSize::new(options.size[0], options.size[1]));
        let window = Arc::new(event_loop.create_window(attributes).context("cannot create the window")?);

        let instance = Gpu::instance();
        let surface = instance
            .create_surface(window.clone())
            .context("cannot create a drawing surface for the window")?;
        let gpu = Gpu::new(instance, Some(&surface))?;
        // Anything wgpu reports outside an error scope is logged, not fatal: the viewer
        // keeps the last good state rather than exiting.
        gpu.device.on_uncaptured_error(std::sync::Arc::new(|error| log::error!("wgpu: {error}")));
        let size = window.inner_size();
        let caps = surface.get_capabilities(&gpu.adapter);
        // An sRGB surface, so linear colour is encoded as in the offscreen PNGs. The scene
        // is traced in the surface's format, so that at render scale 1 a frame is a
        // texture copy, not a blit pass (1.2 ms of a 23 ms frame on lavapipe at 640x360).
        let format = caps.formats.iter().copied().find(|f| f.is_srgb()).unwrap_or(caps.formats[0]);
        let trace_format = if format.is_srgb() { format } else { OFFSCREEN_FORMAT };
        let copy_to_surface = trace_format == format && caps.usages.contains(wgpu::TextureUsages::COPY_DST);
        let present_mode =
            if options.vsync { wgpu::PresentMode::AutoVsync } else { wgpu::PresentMode::AutoNoVsync };
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| anyhow!("the adapter cannot present to this window"))?;
        config.format = format;
        config.present_mode = present_mode;
        if copy_to_surface {
            config.usage |= wgpu::TextureUsages::COPY_DST;
        }
        config.desired_maximum_frame_latency = 2;
        if size.width > 0 && size.height > 0 {
            surface.configure(&gpu.device, &config);
        }

        // The shader: the user's, or the built-in one from the source tree (so editing
        // shaders/raytrace.wgsl reloads), or the embedded copy. One that fails at start
        // leaves the built-in ray tracer drawing under the error.
        let reload_bench = match options.bench {
            Some(BenchKind::Reload(saves)) => Some(ReloadBench::start(saves)?),
            _ => None,
        };
        let origin = match (&reload_bench, &options.shader_path) {
            (Some(bench), _) => ShaderOrigin::File(bench.path.clone()),
            (None, Some(path)) => ShaderOrigin::File(path.clone()),
            (None, None) => {
                let in_tree = Path::new(raysandbox::shader::SHADER_DIR).join("raytrace.wgsl");
                if in_tree.exists() { ShaderOrigin::File(in_tree) } else { ShaderOrigin::Embedded }
            }
        };
        let mut shader_error = None;
        let mut shader_files = Vec::new();
        let renderer = match origin.compose().map_err(RenderError::from).and_then(|shader| {
            shader_files = shader.files.clone();
            Renderer::with_shader(&gpu.device, trace_format, &scene, Output::Shaded, shader)
        }) {
            Ok(renderer) => renderer,
            Err(error) => {
                log::error!("{error}");
                shader_error = Some(error.to_string());
                Renderer::new(&gpu.device, trace_format, &scene, Output::Shaded)?
            }
        };
        let watcher = match Watcher::new(proxy) {
            Ok(watcher) => Some(watcher),
            Err(error) => {
                log::warn!("hot reload is off: {error}");
                None
            }
        };
        let (blit_pipeline, blit_layout) = blit_pipeline(&gpu.device, format);
        let sampler = gpu.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("trace sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });

        let egui_ctx = egui::Context::default();
        lean_style(&egui_ctx);
        let max_texture_side = gpu.device.limits().max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_texture_side),
        );
        let egui_renderer =
            egui_wgpu::Renderer::new(&gpu.device, format, egui_wgpu::RendererOptions::default());
        let timer = GpuTimer::new(&gpu);
        log::info!("viewer on {}, surface {format:?}, {present_mode:?}", gpu.adapter_summary());

        let camera = scene.camera;
        let mut running = Running {
            window,
            surface,
            config,
            copy_to_surface,
            gpu,
            renderer,
            blit_pipeline,
            blit_layout,
            sampler,
            trace: None,
            egui_ctx,
            egui_state,
            egui_renderer,
            view: ViewState {
                camera,
                draft: camera,
                draft_error: None,
                home: camera,
                lock_aspect: true,
                render_scale: 1.0,
                panel_visible: options.bench.is_none(),
                accumulate: options.accumulate,
            },
            source,
            drag: None,
            cursor: Default::default(),
            needs_trace: true,
            next_repaint: None,
            stats: Stats::default(),
            timer,
            last_timed: None,
            message: None,
            first_frame_logged: false,
            bench: match options.bench {
                Some(BenchKind::Frames(frames)) => Some(ViewerBench::new(frames)),
                _ => None,
            },
            reload_bench,
            textures_to_free: Vec::new(),
            clock: Clock::new(),
            mouse_buttons: 0,
            reload: Reload {
                watcher,
                origin,
                shader_error,
                scene_error: None,
                retry_at: None,
                missing_since: None,
                changed_at: None,
                files: shader_files,
            },
            scene,
            param_values: None,
            accumulated: 0,
            accumulated_key: None,
            scene_generation: 0,
        };
        running.apply_aspect_lock();
        running.param_values = running.renderer.params_layout().map(ParamsLayout::defaults);
        running.watch_current_files();
        running.window.request_redraw();
        Ok(running)
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, event: WindowEvent) -> Result<()> {
        let response = self.egui_state.on_window_event(&self.window, &event);
        // egui-winit asks for a repaint on every RedrawRequested too; honouring that
        // would redraw forever.
        if response.repaint && !matches!(event, WindowEvent::RedrawRequested) {
            self.window.request_redraw();
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if size.width > 0 && size.height > 0 {
                    self.config.width = size.width;
                    self.config.height = size.height;
                    self.surface.configure(&self.gpu.device, &self.config);
                    self.apply_aspect_lock();
                    self.needs_trace = true;
                }
                self.window.request_redraw();
            }
            WindowEvent::ScaleFactorChanged { .. } => self.window.request_redraw(),
            WindowEvent::RedrawRequested => self.redraw(event_loop)?,
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = position;
                if let Some((kind, last)) = self.drag {
                    self.drag_by(kind, position.x - last.x, position.y - last.y);
                    self.drag = Some((kind, position));
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let bit = match button {
                    MouseButton::Left => 1,
                    MouseButton::Right => 2,
                    MouseButton::Middle => 4,
                    _ => 0,
                };
                match state {
                    ElementState::Pressed => self.mouse_buttons |= bit,
                    ElementState::Released => self.mouse_buttons &= !bit,
                }
                let kind = match button {
                    MouseButton::Left => Some(Drag::Orbit),
                    MouseButton::Right | MouseButton::Middle => Some(Drag::Pan),
                    _ => None,
                };
                match (state, kind) {
                    // A press on the panel belongs to egui, and so does the drag it starts.
                    (ElementState::Pressed, Some(kind))
                        if !response.consumed && !self.egui_ctx.is_pointer_over_egui() =>
                    {
                        self.drag = Some((kind, self.cursor));
                    }
                    (ElementState::Released, Some(kind)) if self.drag.is_some_and(|(k, _)| k == kind) => {
                        self.drag = None
                    }
                    _ => {}
                }
            }
            WindowEvent::MouseWheel { delta, .. }
                if !response.consumed && !self.egui_ctx.is_pointer_over_egui() =>
            {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => f64::from(y),
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                self.change_camera(|camera| camera.dolly(DOLLY_PER_LINE.powf(lines)));
            }
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed
                    && !response.consumed
                    && !self.egui_ctx.egui_wants_keyboard_input() =>
            {
                match event.logical_key.as_ref() {
                    Key::Named(NamedKey::Escape) => event_loop.exit(),
                    Key::Character(c) if c.eq_ignore_ascii_case("q") => event_loop.exit(),
                    Key::Character(c) if c.eq_ignore_ascii_case("r") => self.reset_camera(),
                    Key::Named(NamedKey::Space) => self.time_control(TimeControl::PauseResume),
                    Key::Character(c) if c.eq_ignore_ascii_case("n") => self.time_control(TimeControl::Step),
                    Key::Character(c) if c.eq_ignore_ascii_case("t") => self.time_control(TimeControl::Reset),
                    Key::Character(c) if c.eq_ignore_ascii_case("h") => {
                        self.view.panel_visible = !self.view.panel_visible;
                        self.window.request_redraw();
                    }
                    Key::Named(NamedKey::F12) => self.save_png(),
                    Key::Character(c) if c.eq_ignore_ascii_case("p") => self.save_png(),
                    _ => {}
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// Points the watcher at the shader's files and the scene file.
    fn watch_current_files(&mut self) {
        let mut files: Vec<PathBuf> = match &self.reload.origin {
            ShaderOrigin::File(main) => {
                let mut files = self.reload.files.clone();
                if !files.contains(main) {
                    files.push(main.clone());
                }
                files
            }
            ShaderOrigin::Embedded => Vec::new(),
        };
        if let SceneSource::File(path) = &self.source {
            files.push(path.clone());
        }
        if let Some(watcher) = &mut self.reload.watcher {
            watcher.watch(&files);
        }
    }

    /// The watcher reports changed paths: reload what they belong to.
    fn files_changed(&mut self, paths: &[PathBuf]) {
        let Some(watcher) = &self.reload.watcher else {
            return;
        };
        let relevant: Vec<&PathBuf> = paths.iter().filter(|p| watcher.is_watched(p)).collect();
        if relevant.is_empty() {
            return;
        }
        self.reload.changed_at = Some(Instant::now());
        let scene_key = match &self.source {
            SceneSource::File(path) => watch_key(path),
            SceneSource::Builtin => None,
        };
        let scene_changed = relevant.iter().any(|p| watch_key(p).is_some() && watch_key(p) == scene_key);
        let shader_changed = relevant.iter().any(|p| watch_key(p) != scene_key);
        if shader_changed {
            self.reload_shader();
        }
        if scene_changed {
            self.reload_scene();
        }
    }

    /// Recomposes the shader from disk and swaps it in if it changed and is valid; else
    /// the running pipeline stays and the error is shown.
    fn reload_shader(&mut self) {
        let composed = match self.reload.origin.compose() {
            Ok(composed) => composed,
            // Editors that delete and recreate, or rename over, leave a moment without
            // the file: look again shortly, and only complain if it stays gone.
            Err(error) if error.is_missing_file() => {
                let since = *self.reload.missing_since.get_or_insert_with(Instant::now);
                if since.elapsed() < MISSING_FILE_GRACE {
                    self.reload.retry_at = Some(Instant::now() + Duration::from_millis(50));
                } else {
                    self.show_shader_error(error.to_string());
                }
                return;
            }
            Err(error) => {
                self.reload.missing_since = None;
                self.show_shader_error(error.to_string());
                return;
            }
        };
        self.reload.missing_since = None;
        if composed.files != self.reload.files {
            self.reload.files = composed.files.clone();
            self.watch_current_files();
        }
        if composed.content_hash() == self.renderer.shader().content_hash() {
            // Same text as what is drawing (a save without changes, or an error undone).
            if self.reload.shader_error.take().is_some() {
                self.window.request_redraw();
            }
            log::debug!("shader unchanged: no rebuild");
            return;
        }
        let old_params = self.renderer.params_layout().cloned().zip(self.param_values.clone());
        let started = Instant::now();
        match self.renderer.set_shader(&self.gpu.device, composed) {
            Ok(()) => {
                log::info!("shader reloaded in {:.1} ms", started.elapsed().as_secs_f64() * 1e3);
                if let Some(bench) = &mut self.reload_bench {
                    bench.compiled(self.reload.changed_at, started, Instant::now());
                }
                self.reload.shader_error = None;
                self.param_values = self
                    .renderer
                    .params_layout()
                    .map(|layout| layout.carry_over(old_params.as_ref().map(|(l, v)| (l, v))));
                if let (Some(layout), Some(values)) = (self.renderer.params_layout(), &self.param_values) {
                    self.renderer.set_params(&self.gpu.queue, &layout.bytes(values));
                }
                self.watch_current_files();
                self.needs_trace = true;
                self.window.request_redraw();
            }
            Err(error) => self.show_shader_error(error.to_string()),
        }
    }

    fn show_shader_error(&mut self, message: String) {
        log::error!("{message}");
        self.reload.shader_error = Some(message);
        self.window.request_redraw();
    }

    /// Reloads the scene file; on error the previous scene keeps drawing.
    fn reload_scene(&mut self) {
        let SceneSource::File(path) = &self.source else {
            return;
        };
        match Scene::load(path) {
            Ok(mut scene) => {
                // Accumulation is the viewer's setting, not the file's.
                scene.accuracy.progressive = self.view.accumulate;
                if let Err(error) = self.renderer.set_scene(&self.gpu.device, &scene) {
                    self.reload.scene_error = Some(error.to_string());
                    return;
                }
                // A camera edited in the file wins; otherwise the user's view stays.
                if scene.camera != self.scene.camera {
                    self.view.home = scene.camera;
                    self.view.camera = scene.camera;
                    self.view.draft = scene.camera;
                    self.apply_aspect_lock();
                }
                self.scene = scene;
                self.scene_generation += 1;
                self.reload.scene_error = None;
                log::info!("scene reloaded");
                self.needs_trace = true;
            }
            Err(error) => {
                log::error!("{error}");
                self.reload.scene_error = Some(error.to_string());
            }
        }
        self.window.request_redraw();
    }

    fn drag_by(&mut self, kind: Drag, dx: f64, dy: f64) {
        let size = self.window.inner_size();
        match kind {
            Drag::Orbit => {
                let per_pixel = ORBIT_PER_HEIGHT / f64::from(size.height.max(1));
                // Drag right: the eye moves left, so the scene turns with the cursor.
                self.change_camera(|camera| camera.orbit(-dx * per_pixel, dy * per_pixel));
            }
            Drag::Pan => {
                self.change_camera(|camera| {
                    let units = camera.units_per_pixel_at_target(f64::from(size.width));
                    // The scene follows the cursor: the camera moves the other way.
                    camera.pan(-dx * units, dy * units);
                });
            }
        }
    }

    /// Applies a mouse move to the drawn camera; the panel follows.
    fn change_camera(&mut self, change: impl FnOnce(&mut Camera)) {
        let mut camera = self.view.camera;
        change(&mut camera);
        if camera != self.view.camera && camera.basis().is_ok() {
            self.view.camera = camera;
            self.view.draft = camera;
            self.view.draft_error = None;
            self.needs_trace = true;
            self.window.request_redraw();
        }
    }

    fn reset_camera(&mut self) {
        self.view.camera = self.view.home;
        self.view.draft = self.view.home;
        self.view.draft_error = None;
        self.apply_aspect_lock();
        self.needs_trace = true;
        self.window.request_redraw();
    }

    /// With the aspect lock on, the film's height follows the window's aspect.
    fn apply_aspect_lock(&mut self) {
        let size = self.window.inner_size();
        if self.view.lock_aspect && size.width > 0 && size.height > 0 {
            let aspect = f64::from(size.height) / f64::from(size.width);
            for camera in [&mut self.view.camera, &mut self.view.draft] {
                camera.film.height = camera.film.width * aspect;
            }
        }
    }

    fn tell(&mut self, message: String) {
        log::info!("{message}");
        self.message = Some((message, Instant::now()));
        self.window.request_redraw();
    }

    /// Writes the current view at the window's full resolution through the headless
    /// path to the first free `raysandbox-N.png` in the working directory.
    fn save_png(&mut self) {
        let size = self.window.inner_size();
        let result = (|| -> Result<PathBuf> {
            let frame = FrameParams::new(&self.view.camera, [size.width, size.height])?;
            let image = render_image(&self.gpu, &self.renderer, &frame)?;
            let path = free_path("raysandbox", "png");
            image.save(&path).with_context(|| format!("cannot write {}", path.display()))?;
            Ok(path)
        })();
        // The shared uniform buffer now holds the PNG's frame: trace again.
        self.needs_trace = true;
        match result {
            Ok(path) => self.tell(format!("saved {} ({}x{})", path.display(), size.width, size.height)),
            Err(error) => self.tell(format!("could not save the PNG: {error:#}")),
        }
    }

    /// Writes the camera and film into the scene file, keeping everything else in it.
    fn save_view(&mut self) {
        let camera = self.view.camera;
        let result = (|| -> Result<PathBuf> {
            let (path, source) = match &self.source {
                SceneSource::File(path) => {
                    // Re-read: the file may have been edited since it was loaded.
                    let text = std::fs::read_to_string(path)
                        .with_context(|| format!("cannot read {}", path.display()))?;
                    (path.clone(), text)
                }
                SceneSource::Builtin => (free_path("scene", "toml"), DEFAULT_SCENE_SOURCE.to_string()),
            };
            let updated = scene::write_view(&source, &path.display().to_string(), &camera)?;
            write_atomically(&path, &updated)?;
            Ok(path)
        })();
        match result {
            Ok(path) => {
                self.source = SceneSource::File(path.clone());
                self.view.home = camera;
                self.window.set_title(&format!("raysandbox — {}", path.display()));
                self.tell(format!("saved the view to {}", path.display()));
            }
            Err(error) => self.tell(format!("could not save the view: {error:#}")),
        }
    }

    fn trace_size(&self) -> [u32; 2] {
        let size = self.window.inner_size();
        let scale = f64::from(self.view.render_scale);
        let side = |s: u32| {
            ((f64::from(s) * scale).round() as u32)
                .clamp(1, self.gpu.device.limits().max_texture_dimension_2d)
        };
        [side(size.width), side(size.height)]
    }

    fn ensure_trace_target(&mut self) {
        let size = self.trace_size();
        if self.trace.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let target = |label| {
            let texture = self.gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: self.renderer.target_format(),
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let view = texture.create_view(&Default::default());
            let blit = self.gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit bind group"),
                layout: &self.blit_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view) },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                ],
            });
            let history = self.renderer.history_bind_group(&self.gpu.device, &view);
            TraceTarget { texture, view, blit, history }
        };
        self.trace =
            Some(TracePair { targets: [target("trace target A"), target("trace target B")], shown: 0, size });
        self.needs_trace = true;
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(()); // Minimised: nothing to draw until it is restored.
        }
        let start = Instant::now();
        if let Some(bench) = &mut self.bench {
            bench.before_frame(&mut self.view, &mut self.needs_trace, &self.egui_ctx);
        }

        // The panel first: what it changes is drawn in this same frame.
        let raw_input = self.egui_state.take_egui_input(&self.window);
        let mut actions = PanelActions::default();
        let errors: Vec<&str> = [&self.reload.shader_error, &self.reload.scene_error]
            .into_iter()
            .flatten()
            .map(String::as_str)
            .collect();
        let mut full_output = self.egui_ctx.run_ui(raw_input, |ui| {
            if self.view.panel_visible {
                let status = Status {
                    accuracy: self.renderer.accuracy(),
                    accumulated: self.accumulated,
                    stats: &self.stats,
                    timer: self.timer.as_ref(),
                    gpu: &self.gpu,
                    message: &self.message,
                    clock: &self.clock,
                };
                let params = self.renderer.params_layout().zip(self.param_values.as_mut());
                actions = panel(ui, &mut self.view, params, &status);
            }
            // Errors show even with the panel hidden: the old image keeps drawing under them.
            if !errors.is_empty() {
                error_overlay(ui, &errors);
            }
        });
        self.egui_state
            .handle_platform_output(&self.window, std::mem::take(&mut full_output.platform_output));
        self.apply_panel(actions);
        // Texture uploads go first, so that a frame skipped below loses none of them;
        // frees wait until a frame that no longer uses the textures has been submitted.
        let mut textures = std::mem::take(&mut full_output.textures_delta);
        for (id, deltas) in textures.set.drain() {
            for delta in deltas {
                self.egui_renderer.update_texture(&self.gpu.device, &self.gpu.queue, id, &delta);
            }
        }
        self.textures_to_free.extend(textures.free.drain());

        let surface_texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => t,
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                self.surface.configure(&self.gpu.device, &self.config);
                t
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                log::info!("surface outdated or lost: reconfiguring");
                self.surface.configure(&self.gpu.device, &self.config);
                self.window.request_redraw();
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                self.window.request_redraw();
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(anyhow!("the window surface failed validation"));
            }
        };
        let surface_view = surface_texture.texture.create_view(&Default::default());
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("viewer frame") });

        self.ensure_trace_target();
        let pair = self.trace.as_mut().expect("ensured above");
        let traced = self.needs_trace;
        // Timing every trace costs a few percent on lavapipe (resolve, copy, map); four
        // samples a second are plenty for the status line.
        let timed = traced
            && self.timer.as_ref().is_some_and(GpuTimer::available)
            && self.last_timed.is_none_or(|at| at.elapsed() > Duration::from_millis(250));
        if timed {
            self.last_timed = Some(Instant::now());
        }
        if traced {
            let mut frame = FrameParams::new(&self.view.camera, pair.size)?;
            frame.time = self.clock.seconds() as f32;
            frame.frame_index = self.clock.frame;
            let [w, h] = [f64::from(pair.size[0]), f64::from(pair.size[1])];
            let size = self.window.inner_size();
            let scale = [w / f64::from(size.width.max(1)), h / f64::from(size.height.max(1))];
            let (mx, my) = (self.cursor.x * scale[0], self.cursor.y * scale[1]);
            frame.mouse = [mx as f32, my as f32, (mx / w) as f32, (my / h) as f32];
            frame.mouse_buttons = self.mouse_buttons;
            // Accumulate onto the previous frame only if it showed the same image.
            let key = ImageKey {
                camera: self.view.camera,
                size: pair.size,
                accuracy: self.renderer.accuracy(),
                shader: self.renderer.shader().content_hash(),
                scene: self.scene_generation,
                params: match (self.renderer.params_layout(), &self.param_values) {
                    (Some(layout), Some(values)) => layout.bytes(values),
                    _ => Vec::new(),
                },
            };
            let same = self.accumulated_key.as_ref() == Some(&key);
            frame.accumulated = if self.view.accumulate && same { self.accumulated } else { 0 };
            self.accumulated = frame.accumulated + 1;
            if self.view.accumulate && self.accumulated == MAX_ACCUMULATED {
                log::info!("accumulation complete: {MAX_ACCUMULATED} frames");
            }
            self.accumulated_key = Some(key);
            let timestamps = self.timer.as_ref().filter(|_| timed).map(|t| wgpu::RenderPassTimestampWrites {
                query_set: &t.queries,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            });
            let next = 1 - pair.shown;
            let extras = RenderExtras { timestamps, history: Some(&pair.targets[pair.shown].history) };
            self.renderer.render_with(
                &self.gpu.queue,
                &mut encoder,
                &pair.targets[next].view,
                &frame,
                extras,
            );
            pair.shown = next;
            if let (Some(timer), true) = (&self.timer, timed) {
                timer.resolve(&mut encoder);
            }
            self.needs_trace = false;
            self.stats.traces += 1;
            self.stats.trace_size = pair.size;
            self.clock.frame_drawn();
        }
        let size_of_trace = pair.size;
        let trace = &pair.targets[pair.shown];

        if self.copy_to_surface && size_of_trace == [self.config.width, self.config.height] {
            encoder.copy_texture_to_texture(
                trace.texture.as_image_copy(),
                surface_texture.texture.as_image_copy(),
                wgpu::Extent3d {
                    width: size_of_trace[0],
                    height: size_of_trace[1],
                    depth_or_array_layers: 1,
                },
            );
        } else {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("blit pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &surface_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.blit_pipeline);
            pass.set_bind_group(0, &trace.blit, &[]);
            pass.draw(0..3, 0..1);
        }

        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: full_output.pixels_per_point,
        };
        let paint_jobs = self.egui_ctx.tessellate(full_output.shapes, full_output.pixels_per_point);
        let mut command_buffers = self.egui_renderer.update_buffers(
            &self.gpu.device,
            &self.gpu.queue,
            &mut encoder,
            &paint_jobs,
            &screen,
        );
        if !paint_jobs.is_empty() {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &surface_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.egui_renderer.render(&mut pass.forget_lifetime(), &paint_jobs, &screen);
        }
        command_buffers.push(encoder.finish());
        self.gpu.queue.submit(command_buffers);
        if let (Some(timer), true) = (&self.timer, timed) {
            timer.read_after_submit();
        }
        self.window.pre_present_notify();
        self.gpu.queue.present(surface_texture);
        for id in self.textures_to_free.drain(..) {
            self.egui_renderer.free_texture(&id);
        }
        // Collect finished timestamp readbacks without blocking.
        let _ = self.gpu.device.poll(wgpu::PollType::Poll);

        self.stats.frames += 1;
        self.stats.frame_starts.push_back(start);
        while self.stats.frame_starts.len() > 60 {
            self.stats.frame_starts.pop_front();
        }
        self.stats.cpu_ms = start.elapsed().as_secs_f64() * 1e3;
        if !self.first_frame_logged {
            self.first_frame_logged = true;
            log::info!(
                "first frame presented: {}x{} window, {}x{} trace",
                size.width,
                size.height,
                size_of_trace[0],
                size_of_trace[1]
            );
        }

        // Redraw again only when egui or the benchmark asks.
        let repaint_delay = full_output.viewport_output.get(&egui::ViewportId::ROOT).map(|v| v.repaint_delay);
        log::trace!("repaint delay {repaint_delay:?}, causes {:?}", self.egui_ctx.repaint_causes());
        self.next_repaint = None;
        match repaint_delay {
            Some(delay) if delay.is_zero() => self.window.request_redraw(),
            Some(delay) if delay < Duration::from_secs(3600) => {
                self.next_repaint = Some(Instant::now() + delay)
            }
            _ => {}
        }
        // Accumulation keeps tracing until the mean has enough frames.
        if self.view.accumulate && self.accumulated < MAX_ACCUMULATED && self.bench.is_none() {
            self.needs_trace = true;
            self.window.request_redraw();
        }
        // A shader that reads time, the mouse or its previous frame keeps drawing while
        // the clock runs.
        if self.renderer.shader().is_animated() && self.clock.running() && self.bench.is_none() {
            self.needs_trace = true;
            self.window.request_redraw();
        }
        if let Some(bench) = &mut self.reload_bench {
            if traced {
                self.gpu.wait_idle();
                if bench.presented(Instant::now()) {
                    event_loop.exit();
                }
            }
        }
        if let Some(bench) = &mut self.bench {
            self.gpu.wait_idle();
            let camera = self.view.camera;
            if bench.after_frame(start.elapsed(), traced, &self.gpu, &self.renderer, &camera, size_of_trace) {
                event_loop.exit();
            } else {
                self.window.request_redraw();
            }
        }
        Ok(())
    }

    fn time_control(&mut self, control: TimeControl) {
        match control {
            TimeControl::PauseResume => self.clock.toggle_pause(),
            TimeControl::Step => self.clock.step(),
            TimeControl::Reset => self.clock.reset(),
        }
        self.needs_trace = true;
        self.window.request_redraw();
    }

    fn apply_panel(&mut self, actions: PanelActions) {
        if actions.params_changed {
            if let (Some(layout), Some(values)) = (self.renderer.params_layout(), &self.param_values) {
                self.renderer.set_params(&self.gpu.queue, &layout.bytes(values));
                self.needs_trace = true;
            }
        }
        if let Some(control) = actions.time {
            self.time_control(control);
        }
        if actions.accumulate_changed {
            // Jitter and the running mean are compiled in only while accumulating.
            let accuracy = Accuracy { progressive: self.view.accumulate, ..self.renderer.accuracy() };
            match self.renderer.set_accuracy(&self.gpu.device, accuracy) {
                Ok(()) => self.needs_trace = true,
                Err(error) => self.show_shader_error(error.to_string()),
            }
        }
        if let Some(accuracy) = actions.accuracy {
            match self.renderer.set_accuracy(&self.gpu.device, accuracy) {
                Ok(()) => self.needs_trace = true,
                Err(error) => self.show_shader_error(error.to_string()),
            }
        }
        if actions.lock_changed || actions.draft_changed {
            self.apply_aspect_lock();
        }
        if actions.draft_changed || actions.lock_changed {
            match self.view.draft.basis() {
                Ok(_) => {
                    if self.view.draft != self.view.camera {
                        self.view.camera = self.view.draft;
                        self.needs_trace = true;
                    }
                    self.view.draft_error = None;
                }
                // The last good camera keeps drawing; the panel says why the edit is not used.
                Err(error) => self.view.draft_error = Some(error.to_string()),
            }
        }
        if actions.scale_changed {
            self.needs_trace = true;
        }
        if actions.reset {
            self.reset_camera();
        }
        if actions.save_png {
            self.save_png();
        }
        if actions.save_view {
            self.save_view();
        }
        if self.needs_trace {
            self.window.request_redraw();
        }
    }
}

/// What the panel asked for this frame.
#[derive(Default)]
struct PanelActions {
    draft_changed: bool,
    lock_changed: bool,
    scale_changed: bool,
    params_changed: bool,
    accuracy: Option<Accuracy>,
    accumulate_changed: bool,
    time: Option<TimeControl>,
    reset: bool,
    save_png: bool,
    save_view: bool,
}

/// The time controls, from keys or the panel.
#[derive(Clone, Copy, Debug)]
enum TimeControl {
    PauseResume,
    Step,
    Reset,
}

/// What the status section shows.
struct Status<'a> {
    accuracy: Accuracy,
    accumulated: u32,
    stats: &'a Stats,
    timer: Option<&'a GpuTimer>,
    gpu: &'a Gpu,
    message: &'a Option<(String, Instant)>,
    clock: &'a Clock,
}

/// The colour of error text in the overlay.
const ERROR_COLOR: egui::Color32 = egui::Color32::from_rgb(255, 120, 100);

/// Shader and scene errors, in red, at the bottom of the window.
fn error_overlay(ui: &mut egui::Ui, errors: &[&str]) {
    egui::Window::new("error")
        .anchor(egui::Align2::LEFT_BOTTOM, [8.0, -8.0])
        .title_bar(false)
        .resizable(false)
        .show(ui.ctx(), |ui| {
            for error in errors {
                // No wrapping: the caret line must stay under the column it points at.
                let text = egui::RichText::new(*error).monospace().color(ERROR_COLOR);
                ui.add(egui::Label::new(text).wrap_mode(egui::TextWrapMode::Extend));
            }
            ui.weak("the last good version keeps drawing; save the file again to retry");
        });
}

/// Widgets for the shader's declared parameters; true when one changed.
fn params_ui(ui: &mut egui::Ui, layout: &ParamsLayout, values: &mut ParamValues) -> bool {
    let mut changed = false;
    for (field, value) in layout.fields.iter().zip(values.0.iter_mut()) {
        ui.horizontal(|ui| {
            let range = field.range.map(|(lo, hi)| lo..=hi);
            match field.kind {
                ParamKind::Toggle => {
                    let mut on = value[0] != 0.0;
                    if ui.checkbox(&mut on, field.name.as_str()).changed() {
                        value[0] = f64::from(u8::from(on));
                        changed = true;
                    }
                }
                ParamKind::Color(n) => {
                    let mut rgba = [value[0] as f32, value[1] as f32, value[2] as f32, value[3] as f32];
                    let response = if n == 4 {
                        ui.color_edit_button_rgba_unmultiplied(&mut rgba)
                    } else {
                        let mut rgb = [rgba[0], rgba[1], rgba[2]];
                        let r = ui.color_edit_button_rgb(&mut rgb);
                        rgba[..3].copy_from_slice(&rgb);
                        r
                    };
                    if response.changed() {
                        for (v, c) in value.iter_mut().zip(rgba) {
                            *v = f64::from(c);
                        }
                        changed = true;
                    }
                    ui.label(field.name.as_str());
                }
                ParamKind::Float | ParamKind::Int | ParamKind::Uint => {
                    let integer = field.kind != ParamKind::Float;
                    let response = match range {
                        Some(range) => ui.add(
                            egui::Slider::new(&mut value[0], range).integer_if(integer).text(&field.name),
                        ),
                        None => {
                            ui.label(field.name.as_str());
                            ui.add(egui::DragValue::new(&mut value[0]).speed(if integer {
                                1.0
                            } else {
                                0.01
                            }))
                        }
                    };
                    changed |= response.changed();
                }
                ParamKind::Vector(n) => {
                    ui.label(field.name.as_str());
                    for v in value.iter_mut().take(n as usize) {
                        let drag = egui::DragValue::new(v).speed(0.01);
                        let drag = match &range {
                            Some(range) => drag.range(range.clone()),
                            None => drag,
                        };
                        changed |= ui.add(drag).changed();
                    }
                }
            }
        });
    }
    changed
}

/// `Slider::integer` when `integer`.
trait IntegerIf {
    fn integer_if(self, integer: bool) -> Self;
}

impl IntegerIf for egui::Slider<'_> {
    fn integer_if(self, integer: bool) -> Self {
        if integer { self.integer() } else { self }
    }
}

/// Sliders for three coordinates; true when one changed.
fn vec3_row(ui: &mut egui::Ui, label: &str, v: &mut glam::DVec3, speed: f64) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label(label);
        for (axis, value) in ["x", "y", "z"].iter().zip([&mut v.x, &mut v.y, &mut v.z]) {
            changed |= ui
                .add(egui::DragValue::new(value).speed(speed).prefix(format!("{axis} ")).max_decimals(4))
                .changed();
        }
    });
    changed
}

/// The camera and film panel, with status. Returns what the user asked for.
fn panel(
    ui: &mut egui::Ui,
    view: &mut ViewState,
    params: Option<(&ParamsLayout, &mut ParamValues)>,
    status: &Status<'_>,
) -> PanelActions {
    let Status { stats, timer, gpu, message, clock, .. } = *status;
    let mut actions = PanelActions::default();
    // Sized to its contents (egui keeps windows inside the screen; the title bar's
    // arrow collapses it when the window is short).
    egui::Window::new("raysandbox").default_pos([8.0, 8.0]).default_width(260.0).resizable(false).show(
        ui.ctx(),
        |ui| {
            let draft = &mut view.draft;
            let scale = (draft.from - draft.to).length().max(1e-3) * 0.005;
            egui::Grid::new("camera").num_columns(1).show(ui, |ui| {
                actions.draft_changed |= vec3_row(ui, "from", &mut draft.from, scale);
                ui.end_row();
                actions.draft_changed |= vec3_row(ui, "to  ", &mut draft.to, scale);
                ui.end_row();
                actions.draft_changed |= vec3_row(ui, "up  ", &mut draft.up, 0.01);
                ui.end_row();
            });
            ui.separator();
            let film = &mut draft.film;
            fn film_slider<'a>(value: &'a mut f64, label: &str) -> egui::Slider<'a> {
                egui::Slider::new(value, 1e-3..=1e3).logarithmic(true).text(label).max_decimals(4)
            }
            actions.draft_changed |= ui.add(film_slider(&mut film.width, "film width")).changed();
            actions.draft_changed |=
                ui.add_enabled(!view.lock_aspect, film_slider(&mut film.height, "film height")).changed();
            actions.draft_changed |= ui.add(film_slider(&mut film.distance, "film distance")).changed();
            actions.lock_changed |=
                ui.checkbox(&mut view.lock_aspect, "lock film aspect to window").changed();
            ui.label(format!("horizontal FOV {:.2}°", draft.horizontal_fov().to_degrees()));
            actions.scale_changed |= ui
                .add(
                    egui::Slider::new(&mut view.render_scale, RENDER_SCALE_RANGE)
                        .text("render scale")
                        .step_by(0.05),
                )
                .changed();
            if let Some(error) = &view.draft_error {
                ui.colored_label(egui::Color32::from_rgb(255, 110, 90), format!("not applied: {error}"));
            }
            ui.horizontal(|ui| {
                actions.reset = ui.button("reset (R)").clicked();
                actions.save_png = ui.button("save PNG (P)").clicked();
                actions.save_view = ui.button("save view to scene").clicked();
            });
            ui.separator();
            let info = gpu.adapter.get_info();
            let gpu_ms = match timer {
                Some(timer) => timer.ms().map_or("pending".to_string(), |ms| format!("{ms:.2} ms")),
                None => "n/a (no timestamp queries)".to_string(),
            };
            let fps = stats.fps().map_or("idle".to_string(), |fps| format!("{fps:.1} fps"));
            ui.label(format!("{fps}, frame {:.2} ms CPU, last trace {gpu_ms} GPU", stats.cpu_ms));
            ui.label(format!(
                "trace {}x{}, {} traces in {} frames",
                stats.trace_size[0], stats.trace_size[1], stats.traces, stats.frames
            ));
            ui.label(format!("{} ({:?})", info.name, info.backend));
            if let Some((text, at)) = message {
                if at.elapsed() < Duration::from_secs(8) {
                    ui.label(text);
                }
            }
            ui.separator();
            let mut accuracy = status.accuracy;
            let mut changed = false;
            ui.horizontal(|ui| {
                ui.label("sphere");
                for v in SphereForm::ALL {
                    changed |= ui.radio_value(&mut accuracy.sphere, v, v.to_string()).changed();
                }
            });
            ui.horizontal(|ui| {
                ui.label("triangle");
                for v in TriangleForm::ALL {
                    changed |= ui.radio_value(&mut accuracy.triangle, v, v.to_string()).changed();
                }
            });
            ui.horizontal(|ui| {
                ui.label("offset");
                for v in OffsetMethod::ALL {
                    changed |= ui.radio_value(&mut accuracy.offset, v, v.to_string()).changed();
                }
            });
            ui.horizontal(|ui| {
                ui.label("samples/pixel");
                for n in [1, 4, 9, 16] {
                    changed |= ui.radio_value(&mut accuracy.samples, n, n.to_string()).changed();
                }
            });
            if changed {
                actions.accuracy = Some(accuracy);
            }
            if ui.checkbox(&mut view.accumulate, "accumulate frames (progressive)").changed() {
                actions.accumulate_changed = true;
            }
            if view.accumulate {
                ui.label(format!(
                    "{} frames x {} spp = {} samples per pixel",
                    status.accumulated,
                    accuracy.samples,
                    status.accumulated * accuracy.samples
                ));
            }
            if let Some((layout, values)) = params {
                ui.separator();
                ui.label("shader parameters");
                actions.params_changed = params_ui(ui, layout, values);
            }
            ui.separator();
            ui.horizontal(|ui| {
                ui.label(format!("time {:.2} s, frame {}", clock.seconds(), clock.frame));
                let pause = if clock.running() { "pause (Space)" } else { "resume (Space)" };
                if ui.button(pause).clicked() {
                    actions.time = Some(TimeControl::PauseResume);
                }
                if ui.button("step (N)").clicked() {
                    actions.time = Some(TimeControl::Step);
                }
                if ui.button("reset (T)").clicked() {
                    actions.time = Some(TimeControl::Reset);
                }
            });
            ui.weak("drag: orbit · right/middle drag: pan · wheel: dolly · H hides");
        },
    );
    actions
}

/// egui styled for a software rasteriser: no shadows, which are most of egui's cost on
/// lavapipe (measured by `raysandbox bench viewer`).
fn lean_style(ctx: &egui::Context) {
    ctx.all_styles_mut(|style| {
        style.visuals.window_shadow = egui::epaint::Shadow::NONE;
        style.visuals.popup_shadow = egui::epaint::Shadow::NONE;
        style.animation_time = 0.0;
    });
}

fn blit_pipeline(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("blit.wgsl"),
        source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(include_str!("../shaders/blit.wgsl"))),
    });
    let layout = raysandbox::renderer::texture_sampler_layout(device, "blit layout");
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("blit pipeline layout"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = raysandbox::renderer::fullscreen_pipeline(
        device,
        "blit pipeline",
        &module,
        &pipeline_layout,
        format,
        &[],
    );
    (pipeline, layout)
}

/// The first `stem-N.ext` (N = 1, 2, …) in the working directory that does not exist.
fn free_path(stem: &str, ext: &str) -> PathBuf {
    (1..)
        .map(|n| PathBuf::from(format!("{stem}-{n}.{ext}")))
        .find(|p| !p.exists())
        .expect("some name is free")
}

/// Writes through a temporary file and a rename, so a crash never leaves half a file.
fn write_atomically(path: &Path, contents: &str) -> Result<()> {
    let tmp = path.with_extension("toml.raysandbox-tmp");
    std::fs::write(&tmp, contents).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot replace {}", path.display()))
}

/// `raysandbox bench viewer`: drives the real window through a fixed script and times
/// each phase. Every window frame that traces is paired with a bare offscreen render of
/// the same shader, camera and size, timed right after it, and the report gives the
/// median of the per-pair ratios: on a shared, noisy machine the pairs drift together.
struct ViewerBench {
    frames_per_phase: usize,
    phase: usize,
    frame_in_phase: usize,
    /// Per phase: window frame time, and the paired offscreen render's.
    samples: Vec<Vec<(Duration, Option<Duration>)>>,
    traces: Vec<u64>,
    offscreen: Option<raysandbox::gpu::Offscreen>,
    size: [u32; 2],
}

const BENCH_PHASES: [&str; 5] = [
    "panel hidden, tracing every frame",
    "panel shown (lean style: no shadows), tracing every frame",
    "panel shown (lean style, no anti-aliasing feathering), tracing every frame",
    "panel shown (egui default style), tracing every frame",
    "panel shown (lean style), only the panel changes",
];

/// The phase in which only the panel changes (no camera change, no trace expected).
const PANEL_ONLY_PHASE: usize = 4;

impl ViewerBench {
    fn new(frames_per_phase: usize) -> ViewerBench {
        ViewerBench {
            frames_per_phase: frames_per_phase.max(5),
            phase: 0,
            frame_in_phase: 0,
            samples: vec![Vec::new(); BENCH_PHASES.len()],
            traces: vec![0; BENCH_PHASES.len()],
            offscreen: None,
            size: [0, 0],
        }
    }

    fn before_frame(&mut self, view: &mut ViewState, needs_trace: &mut bool, ctx: &egui::Context) {
        if self.frame_in_phase == 0 {
            view.panel_visible = self.phase > 0;
            match self.phase {
                2 => ctx.tessellation_options_mut(|o| o.feathering = false),
                3 => {
                    ctx.tessellation_options_mut(|o| o.feathering = true);
                    ctx.all_styles_mut(|s| *s = egui::Style::default());
                }
                PANEL_ONLY_PHASE => lean_style(ctx),
                _ => {}
            }
        }
        if self.phase == PANEL_ONLY_PHASE {
            // Only the panel changes: egui repaints, the camera stays.
            ctx.request_repaint();
        } else {
            // A camera move too small to see: forces a full trace like a real drag.
            view.camera.orbit(1e-6, 0.0);
            view.draft = view.camera;
            *needs_trace = true;
        }
    }

    /// Records a frame (and its paired offscreen render); true when the script is done.
    fn after_frame(
        &mut self,
        elapsed: Duration,
        traced: bool,
        gpu: &Gpu,
        renderer: &Renderer,
        camera: &Camera,
        size: [u32; 2],
    ) -> bool {
        if self.offscreen.as_ref().is_none_or(|o| o.size() != size) {
            self.offscreen = Some(
                raysandbox::gpu::Offscreen::with_format(&gpu.device, size, renderer.target_format())
                    .expect("window-sized target"),
            );
            self.size = size;
        }
        let paired = (self.phase != PANEL_ONLY_PHASE).then(|| {
            let target = self.offscreen.as_ref().expect("created above");
            let frame = FrameParams::new(camera, size).expect("valid camera");
            let start = Instant::now();
            target.render(gpu, renderer, &frame).expect("offscreen render");
            start.elapsed()
        });
        // The first frames of each phase pay for style changes and warm-up.
        if self.frame_in_phase >= 3 {
            self.samples[self.phase].push((elapsed, paired));
            self.traces[self.phase] += u64::from(traced);
        }
        self.frame_in_phase += 1;
        if self.frame_in_phase < self.frames_per_phase + 3 {
            return false;
        }
        self.phase += 1;
        self.frame_in_phase = 0;
        if self.phase < BENCH_PHASES.len() {
            return false;
        }
        self.report(gpu);
        true
    }

    fn report(&self, gpu: &Gpu) {
        let [w, h] = self.size;
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        println!(
            "Viewer frame times at {w}x{h} on {}, vsync off, medians of {} frames.",
            gpu.adapter_summary(),
            self.frames_per_phase
        );
        println!(
            "Each tracing frame is paired with a bare offscreen render of the same shader, timed right after it."
        );
        println!();
        println!("| window frame | ms/frame | paired offscreen ms | ratio (median of pairs) | traces |");
        println!("|---|---:|---:|---:|---:|");
        for (k, name) in BENCH_PHASES.iter().enumerate() {
            let window = ms(median(self.samples[k].iter().map(|s| s.0)));
            let traces = self.traces[k];
            if k == PANEL_ONLY_PHASE {
                println!("| {name} | {window:.2} | – | – | {traces} |");
                continue;
            }
            let offscreen = ms(median(self.samples[k].iter().filter_map(|s| s.1)));
            let ratio = median_f64(
                self.samples[k].iter().filter_map(|(w, o)| o.map(|o| w.as_secs_f64() / o.as_secs_f64())),
            );
            println!("| {name} | {window:.2} | {offscreen:.2} | {ratio:.2} | {traces} |");
        }
    }
}

fn median_f64(samples: impl Iterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = samples.collect();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

fn median(samples: impl Iterator<Item = Duration>) -> Duration {
    let mut v: Vec<Duration> = samples.collect();
    v.sort();
    v.get(v.len() / 2).copied().unwrap_or_default()
}

/// `raysandbox bench reload`: a writer thread saves the running shader `saves` times,
/// 300 ms apart (a new colour each time, by truncate-and-write), and each save is timed
/// through the stages: the save until the debounced event arrives, the event until the
/// new pipeline is built (naga + wgpu), and the build until the first frame with it has
/// been presented and finished on the GPU.
struct ReloadBench {
    saves: usize,
    /// When each save happened, written by the writer thread.
    saved_at: Arc<std::sync::Mutex<Vec<Instant>>>,
    /// Per reload: (event arrived, compile started, compile done).
    compiled: Vec<(Instant, Instant, Instant)>,
    /// Per reload: first frame presented.
    presented: Vec<Instant>,
    /// The shader file being edited.
    path: PathBuf,
    _dir: tempfile::TempDir,
}

impl ReloadBench {
    /// Writes the shader into a temporary directory and starts the writer thread. The
    /// viewer is started on that file (see `cli.rs`).
    fn start(saves: usize) -> Result<ReloadBench> {
        let dir = tempfile::tempdir()?;
        let path = reload_bench_shader_path(dir.path());
        std::fs::write(&path, reload_bench_shader(0))?;
        let saved_at = Arc::new(std::sync::Mutex::new(Vec::new()));
        let (times, target) = (saved_at.clone(), path.clone());
        std::thread::spawn(move || {
            // Give the window time to open and draw before the first save.
            std::thread::sleep(Duration::from_millis(1500));
            for k in 1..=saves {
                times.lock().expect("not poisoned").push(Instant::now());
                if std::fs::write(&target, reload_bench_shader(k)).is_err() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(300));
            }
        });
        Ok(ReloadBench { saves, saved_at, compiled: Vec::new(), presented: Vec::new(), path, _dir: dir })
    }

    fn compiled(&mut self, event: Option<Instant>, started: Instant, done: Instant) {
        self.compiled.push((event.unwrap_or(started), started, done));
    }

    /// After a frame that traced; true when all saves are measured.
    fn presented(&mut self, at: Instant) -> bool {
        if self.presented.len() < self.compiled.len() {
            self.presented.push(at);
        }
        if self.presented.len() < self.saves {
            return false;
        }
        self.report();
        true
    }

    fn report(&self) {
        let saved = self.saved_at.lock().expect("not poisoned").clone();
        let n = saved.len().min(self.presented.len());
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        let mut stages: [Vec<f64>; 4] = Default::default();
        for k in 0..n {
            let (event, started, done) = self.compiled[k];
            stages[0].push(ms(event.saturating_duration_since(saved[k])));
            stages[1].push(ms(done.saturating_duration_since(started)));
            stages[2].push(ms(self.presented[k].saturating_duration_since(done)));
            stages[3].push(ms(self.presented[k].saturating_duration_since(saved[k])));
        }
        println!(
            "Save-to-new-pixels latency over {n} saves (truncate-and-write, {} ms debounce).",
            WATCH_DEBOUNCE.as_millis()
        );
        println!();
        println!("| stage | p50 ms | p95 ms |");
        println!("|---|---:|---:|");
        for (name, values) in [
            "save -> debounced event",
            "compile (naga + pipeline)",
            "compiled -> first frame presented",
            "total",
        ]
        .iter()
        .zip(stages.iter_mut())
        {
            values.sort_by(f64::total_cmp);
            let at = |q: f64| {
                values.get(((values.len() as f64 - 1.0) * q).round() as usize).copied().unwrap_or(f64::NAN)
            };
            println!("| {name} | {:.1} | {:.1} |", at(0.5), at(0.95));
        }
        let beyond: Vec<f64> = (0..n).map(|k| stages[3][k] - stages[1][k]).collect();
        let mut beyond = beyond;
        beyond.sort_by(f64::total_cmp);
        let p95 =
            beyond.get(((beyond.len() as f64 - 1.0) * 0.95).round() as usize).copied().unwrap_or(f64::NAN);
        println!();
        println!("p95 beyond the compile itself: {p95:.1} ms (target <= 150 ms)");
    }
}

/// The shader file the reload benchmark edits.
fn reload_bench_shader_path(dir: &Path) -> PathBuf {
    dir.join("reload-bench.wgsl")
}

/// The benchmark's shader, version `k`: a different colour each time.
fn reload_bench_shader(k: usize) -> String {
    let v = (k % 10) as f32 / 10.0;
    format!(
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {{\n    return vec4<f32>({v:.1}, 0.5, 1.0 - {v:.1}, 1.0);\n}}\n"
    )
}
