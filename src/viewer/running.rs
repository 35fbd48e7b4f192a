//! The open viewer: owns the window's parts and runs a frame as a short sequence of
//! named steps (see [`Running::redraw`]). Whether the scene is traced is decided in one
//! place, [`Running::image_is_stale`], by comparing [`ImageKey`]s.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use raysandbox::accumulation::ACCUMULATION_FORMAT;
use raysandbox::accuracy::{Accuracy, Knobs};
use raysandbox::auto::{Decision, GeometryFacts};
use raysandbox::gpu::Gpu;
use raysandbox::params::{ParamValues, ParamsLayout};
use raysandbox::renderer::{FrameParams, Renderer};
use raysandbox::scene::Scene;

use super::camera_path::CameraPath;
use super::compositor::Compositor;
use super::error_view::{ErrorView, error_size};
use super::events::{Event, EventLog};
use super::live_lines::LiveLines;
use super::recording::Recording;
use super::script::{FrameDone, Script};
use super::widgets::Widgets;
mod editing;
mod graph;
mod inspecting;
mod panel_run;
mod path_and_record;
mod saving;
mod window_events;

use super::editor::Editor;
use super::input::Pointer;
use super::inspector::Inspector;
use super::multipass::GraphView;
use super::panel;
use super::reload::{Reload, SceneSource, ShaderOrigin};
use super::selection::{self, MaterialEdits, Selection};
use super::site_input::SiteInput;
use super::stats::{FrameStages, GpuTimer, Laps, Stats, mrays_per_s, primary_rays};
use super::surface::{Acquired, WindowSurface};
use super::view::{Clock, ImageArea, ImageKey, MAX_ACCUMULATED, ViewState};
use super::{UserEvent, ViewerOptions};

/// Whether the event loop goes on.
pub enum Flow {
    Continue,
    Quit,
}

/// How long to wait before trying again when the surface gives no texture (occluded,
/// lost, timed out).
const SKIPPED_FRAME_RETRY: Duration = Duration::from_millis(16);

/// Everything that exists once the window is open.
pub struct Running {
    window: Arc<Window>,
    gpu: Gpu,
    surface: WindowSurface,
    compositor: Compositor,
    renderer: Renderer,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    view: ViewState,
    pointer: Pointer,
    /// The sites' mouse (GLSL Sandbox's surface, Shadertoy's iMouse) and iTimeDelta.
    site: SiteInput,
    /// The code editor (Ctrl+E).
    editor: Editor,
    /// The editor's unsaved-changes question was answered with quit.
    quit_now: bool,
    clock: Clock,
    /// The scene as last loaded, and where from.
    scene: Scene,
    source: SceneSource,
    /// Counts scene loads, for [`ImageKey`].
    scene_generation: u64,
    /// The knobs the user chose (command line, panel): they survive scene reloads.
    knobs: Knobs,
    /// The scene's facts for `auto` that do not depend on the camera.
    geometry: GeometryFacts,
    /// The heatmap of the current view's error against the f64 reference.
    error_view: ErrorView,
    /// `auto`'s last decisions, and the camera they were made for (`None`: decide
    /// again at the next trace).
    decisions: Vec<Decision>,
    decided_for: Option<raysandbox::camera::Camera>,
    /// Values of the shader's declared parameters.
    params: Option<ParamValues>,
    /// The camera path (the scene's keys and those added here) and whether it plays.
    path: CameraPath,
    /// The recording running on its worker, if one is.
    recording: Option<Recording>,
    /// The panel's lines that change every frame, as shown.
    live: LiveLines,
    /// The object clicked last, and the panel's edits of materials.
    selection: Option<Selection>,
    /// The ray inspector: its mode and the pixels inspected.
    inspector: Inspector,
    material_edits: MaterialEdits,
    reload: Reload,
    stats: Stats,
    timer: Option<GpuTimer>,
    events: EventLog,
    /// The widgets last reported in a `widgets` event.
    widgets: Widgets,
    script: Box<dyn Script>,
    /// The last thing the user should know about (saved files, errors), with its time.
    message: Option<(String, Instant)>,
    /// What the image in the trace target shows, and the frames in its running mean.
    traced: Option<ImageKey>,
    accumulated: u32,
    /// The multipass shader, when one runs (the renderer then waits unused).
    graph: Option<GraphView>,
    /// The editor's other tabs of the multipass shader.
    tabs: graph::Tabs,
    /// When egui wants the next frame.
    repaint_at: Option<Instant>,
    /// No frame before this (the surface gave no texture).
    blocked_until: Option<Instant>,
    first_frame_done: bool,
}

impl Running {
    /// Opens the window on `scene` and builds everything a frame needs.
    pub fn new(
        event_loop: &ActiveEventLoop,
        options: &ViewerOptions,
        mut scene: Scene,
        script: Box<dyn Script>,
        shader_path: Option<&Path>,
        proxy: winit::event_loop::EventLoopProxy<UserEvent>,
    ) -> Result<Running> {
        let source = match &options.scene_path {
            Some(path) => SceneSource::File(path.clone()),
            None => SceneSource::Builtin,
        };
        let attributes = Window::default_attributes()
            .with_title(window_title(&source))
            .with_inner_size(winit::dpi::LogicalSize::new(options.size[0], options.size[1]));
        let window = Arc::new(event_loop.create_window(attributes).context("cannot create the window")?);

        let instance = if is_x11(&window) { Gpu::x11_window_instance() } else { Gpu::instance() };
        let surface = instance
            .create_surface(window.clone())
            .context("cannot create a drawing surface for the window")?;
        let gpu = Gpu::new(instance, Some(&surface))?;
        // Anything wgpu reports outside an error scope is logged, not fatal: the viewer
        // keeps the last good state rather than exiting.
        gpu.device.on_uncaptured_error(Arc::new(|error| log::error!("wgpu: {error}")));
        let surface = WindowSurface::new(surface, &gpu, &window, options.vsync)?;

        let mut events = EventLog::new(options.events);
        let knobs = options.knobs;
        let geometry = GeometryFacts::of(&scene);
        let decisions = raysandbox::auto::apply_knobs(&mut scene, &knobs, &geometry);
        scene.accuracy.progressive = options.accumulate;
        // A multipass shader runs beside the renderer, which keeps the built-in one.
        let multipass = shader_path.filter(|p| raysandbox::multipass::is_multipass(p));
        let single = if multipass.is_some() { None } else { shader_path };
        let mut reload = Reload::new(ShaderOrigin::for_path(single, options.dialect), proxy);
        let renderer = reload.first_renderer(&gpu, surface.trace_format, &scene, &mut events)?;
        let graph = multipass.map(|path| GraphView::open(&gpu, path, &mut events));
        if let Some(graph) = &graph {
            reload.graph_files = graph.files();
        }
        reload.set_models(&scene.read_files(), &source);
        let editor = editor_for(&reload.origin, renderer.shader().dialect, options);

        let (egui_ctx, egui_state) = egui_for(&window, &gpu, options.events);
        log::info!("viewer on {}", gpu.adapter_summary());
        let params = renderer.params_layout().map(ParamsLayout::defaults);
        let path = CameraPath::of(&scene.camera_keys);
        let mut running = Running {
            compositor: Compositor::new(&gpu.device, surface.format()),
            timer: GpuTimer::new(&gpu),
            view: ViewState::new(scene.camera, options.accumulate),
            window,
            gpu,
            surface,
            renderer,
            egui_ctx,
            egui_state,
            pointer: Pointer::default(),
            site: SiteInput::default(),
            editor,
            quit_now: false,
            clock: Clock::new(),
            scene,
            source,
            scene_generation: 0,
            knobs,
            geometry,
            decisions,
            decided_for: None,
            error_view: ErrorView::default(),
            params,
            path,
            recording: None,
            live: LiveLines::default(),
            selection: None,
            inspector: Inspector::default(),
            material_edits: MaterialEdits::default(),
            reload,
            stats: Stats::default(),
            events,
            widgets: Widgets::default(),
            script,
            message: None,
            traced: None,
            accumulated: 0,
            graph,
            tabs: graph::Tabs::default(),
            repaint_at: Some(Instant::now()),
            blocked_until: None,
            first_frame_done: false,
        };
        running.open_tabs(options.compile_pause);
        // Unsaved text of an earlier run that did not end cleanly: shown at once, in
        // the editor, as unsaved edits.
        if running.editor.has_recovery() {
            running.toggle_editor();
        }
        Ok(running)
    }

    fn repaint_now(&mut self) {
        self.repaint_at = Some(Instant::now());
    }

    /// Asks for a frame if one is due and says when to wake up next: the one place that
    /// schedules frames.
    pub fn schedule(&mut self) -> Option<Instant> {
        let now = Instant::now();
        if self.blocked_until.is_some_and(|at| at > now) {
            return self.blocked_until;
        }
        self.blocked_until = None;
        self.poll_recording();
        if self.recording.is_some() {
            // The panel's progress bar moves while the worker records.
            let at = now + path_and_record::RECORD_PROGRESS_EVERY;
            self.repaint_at = Some(self.repaint_at.map_or(at, |r| r.min(at)));
        }
        self.follow_path();
        let egui_due = self.repaint_at.is_some_and(|at| at <= now);
        if egui_due || self.script.keeps_drawing() || self.image_is_stale() {
            self.repaint_at = None;
            self.window.request_redraw();
            return None;
        }
        let hidden = self.tabs.editors.iter().flatten().filter_map(Editor::due_at).min();
        [self.repaint_at, self.reload.retry_at, self.editor.due_at(), hidden].into_iter().flatten().min()
    }

    /// A wake-up time was reached: look again for a shader file that was missing, and
    /// compile the editor's text once typing paused.
    pub fn wake_up(&mut self, now: Instant) {
        if self.reload.retry_at.is_some_and(|at| at <= now) {
            self.reload_shader();
        }
        self.compile_editor_if_due(now);
        self.editor.write_recovery_if_due(now);
        self.hidden_editors().for_each(|e| e.write_recovery_if_due(now));
    }

    /// The watcher reports changed paths: reload what they belong to.
    pub fn files_changed(&mut self, paths: &[PathBuf]) {
        let touched = self.reload.touched(paths, &self.source);
        if touched.shader && self.editor_follows_disk() {
            self.reload_shader();
        }
        if touched.scene {
            self.reload_scene();
        }
        if touched.graph {
            self.graph_files_changed(paths);
        }
    }

    fn reload_shader(&mut self) {
        self.reload_shader_text(None);
    }

    /// Rebuilds the shader from its files, with `text` for the main one when given (the
    /// editor's unsaved text).
    fn reload_shader_text(&mut self, text: Option<&str>) {
        self.reload.reload_shader(
            &self.gpu,
            &mut self.renderer,
            &mut self.params,
            &self.source,
            &mut self.events,
            text,
        );
        // A new shader is a new image key; an error (or its end) changes the overlay.
        self.repaint_now();
    }

    fn reload_scene(&mut self) {
        self.reload.start_scene(&self.source, &self.knobs, self.view.accumulate, &self.scene);
        self.repaint_now();
    }

    /// The loader thread has read the scene file: swap it in.
    pub fn scene_loaded(&mut self, loaded: super::scene_load::Loaded) {
        let reloaded = self.reload.finish_scene(
            &self.gpu,
            &mut self.renderer,
            &self.source,
            loaded,
            &self.scene,
            &mut self.events,
        );
        if let Some((mut scene, geometry)) = reloaded {
            // A camera edited in the file wins; otherwise the user's view stays.
            if scene.camera != self.scene.camera {
                self.view.set_home(scene.camera);
            }
            // Likewise a path edited in the file; keys added here stay otherwise.
            if scene.camera_keys != self.scene.camera_keys {
                self.path = CameraPath { playing: self.path.playing, ..CameraPath::of(&scene.camera_keys) };
            }
            // So do materials the file changed; the panel's other edits stay.
            let replaced = self.material_edits.reapply(&mut scene);
            if !replaced.is_empty() {
                let names = replaced.join(", ");
                self.message =
                    Some((format!("the file changed {names}: the panel's edit gave way"), Instant::now()));
            }
            // The scene just uploaded has these materials' count: written in place.
            if let Err(error) =
                self.renderer.set_materials(&self.gpu.device, &self.gpu.queue, &scene.materials)
            {
                self.tell_failure("material", format!("{error}"));
            }
            self.selection = self.selection.filter(|s| s.material < scene.materials.len());
            self.geometry = geometry;
            self.decided_for = None;
            self.scene = scene;
            self.scene_generation += 1;
        }
        self.repaint_now();
    }

    /// The running shader's dialect.
    fn dialect(&self) -> raysandbox::dialect::Dialect {
        if self.graph_runs() {
            raysandbox::dialect::Dialect::Shadertoy
        } else {
            self.renderer.shader().dialect
        }
    }

    /// Whether a multipass shader draws the image.
    fn graph_runs(&self) -> bool {
        self.graph.as_ref().is_some_and(|g| g.runner.is_some())
    }

    /// Whether the shader can accumulate frames.
    fn can_accumulate(&self) -> bool {
        self.renderer.declares_override("PROGRESSIVE")
    }

    /// The shader's time, mouse and buttons for a trace of `size`: the mouse relative
    /// to the image area, in trace pixels.
    fn shader_inputs(&self, size: [u32; 2]) -> (f32, [f32; 4], u32) {
        let area = self.view.image_area;
        let [x, y] = self.pointer.in_area(&area);
        let [w, h] = size.map(f64::from);
        let (mx, my) = (x * w / f64::from(area.size[0].max(1)), y * h / f64::from(area.size[1].max(1)));
        let mouse = [mx as f32, my as f32, (mx / w) as f32, (my / h) as f32];
        (self.clock.seconds() as f32, mouse, self.pointer.buttons)
    }

    /// Everything the image drawn now would depend on.
    fn image_key(&self) -> ImageKey {
        let size = self.view.trace_size(self.gpu.device.limits().max_texture_dimension_2d);
        let (time, mouse, buttons) = self.shader_inputs(size);
        // A multipass shader's buffers move on every frame: its key is its clock's.
        let graph = self.graph.as_ref().filter(|g| g.runner.is_some()).map(|g| g.generation);
        let animated = graph.is_some() || self.renderer.shader().is_animated();
        ImageKey {
            camera: self.view.camera,
            size,
            accuracy: self.renderer.accuracy(),
            shader: graph.unwrap_or_else(|| self.renderer.shader().content_hash()),
            scene: self.scene_generation,
            params: match (self.renderer.params_layout(), &self.params) {
                (Some(layout), Some(values)) => layout.bytes(values),
                _ => Vec::new(),
            },
            site: self.site.key(size),
            inputs: if animated {
                let [x, y, u, v] = mouse.map(f32::to_bits);
                [time.to_bits(), x, y, u, v, buttons]
            } else {
                [0; 6]
            },
        }
    }

    /// Whether a frame drawn now must trace: the image shows something else, or
    /// accumulation has frames to add.
    fn image_is_stale(&self) -> bool {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 || self.view.image_area.is_empty() {
            return false; // Minimised, or no room for the image: nothing to trace.
        }
        self.traced.as_ref() != Some(&self.image_key()) || self.accumulating()
    }

    /// Whether the image is unchanged but its running mean wants more frames.
    fn accumulating(&self) -> bool {
        self.view.accumulate && self.can_accumulate() && self.accumulated < MAX_ACCUMULATED
    }

    /// One frame: the script's turn, the panel, then trace (if stale), compose, present.
    fn redraw(&mut self) -> Result<Flow> {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(Flow::Continue); // Minimised: nothing to draw until it is restored.
        }
        let started = Instant::now();
        self.script.before_frame(&mut self.view, &self.egui_ctx);
        self.follow_path();
        self.update_error_view();
        let mut laps = Laps::start();
        let overlay = self.run_panel();
        // After this frame's keystrokes: a pause is measured from the last one handled.
        self.compile_editor_if_due(Instant::now());
        self.editor.write_recovery_if_due(Instant::now());
        laps.stages.panel = laps.lap();
        if self.quit_now {
            return Ok(Flow::Quit);
        }
        let Acquired::Frame(frame) = self.surface.acquire(&self.gpu)? else {
            self.blocked_until = Some(Instant::now() + SKIPPED_FRAME_RETRY);
            return Ok(Flow::Continue);
        };
        laps.stages.acquire = laps.lap();
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("viewer frame") });
        let traced = self.trace_if_stale(&mut encoder)?;
        let mut buffers = self.compositor.compose(
            &self.gpu,
            &mut encoder,
            &frame.texture,
            self.surface.takes_copies,
            self.view.image_area,
            overlay,
        );
        buffers.push(encoder.finish());
        laps.stages.record = laps.lap();
        self.gpu.queue.submit(buffers);
        if let Some(timer) = &mut self.timer {
            timer.submitted();
        }
        laps.stages.submit = laps.lap();
        self.window.pre_present_notify();
        self.gpu.queue.present(frame);
        laps.stages.present = laps.lap();
        self.compositor.frame_submitted();
        // Collect finished timestamp readbacks without blocking.
        let _ = self.gpu.device.poll(wgpu::PollType::Poll);
        self.stats.frame_done(started, traced);
        self.frame_presented(size, traced, laps.stages);
        Ok(self.script_after_frame(started, traced, laps.stages))
    }

    /// Selects the object at (x, y) of the image area, or nothing, and says which.
    fn select_at(&mut self, x: f64, y: f64) {
        let camera = self.view.camera;
        self.selection = selection::pick(&self.scene, &camera, self.view.image_area.size, x, y);
        let material = self.selection.map(|s| &self.scene.materials[s.material]);
        self.events.emit(Event::Selected {
            object: self.selection.map(|s| s.object.to_string()),
            material: material.map(selection::material_label),
            kind: material.map(|m| m.kind.name()),
        });
    }

    /// Keeps the error view on the image drawn now: a new image starts the reference.
    fn update_error_view(&mut self) {
        self.error_view.enabled = self.view.show_error;
        if !self.error_view.enabled {
            self.error_view.off();
            return;
        }
        let key = self.image_key();
        let (gpu, renderer, scene) = (&self.gpu, &self.renderer, &self.scene);
        let event = self.error_view.update(&key, || {
            if !renderer.declares_override("HAS_SPHERES") {
                return Err(
                    "the error view needs the built-in ray tracer: the reference cannot run a shader",
                );
            }
            if renderer.target_format() == ACCUMULATION_FORMAT {
                return Err("the error view compares single frames: turn accumulation off");
            }
            let frame = FrameParams::new(&key.camera, error_size(key.size))
                .map_err(|_| "the camera is degenerate")?;
            let image = raysandbox::gpu::render_image(gpu, renderer, &frame)
                .map_err(|_| "the GPU image could not be read")?;
            Ok((Scene { camera: key.camera, accuracy: renderer.accuracy(), ..scene.clone() }, frame, image))
        });
        if let Some(event) = event {
            self.events.emit(event);
        }
    }

    /// Decides the knobs left to `auto` for the current view, once per camera: a switch
    /// takes its pipeline from the cache after the first time, so it does not stall.
    fn decide_auto(&mut self) {
        let camera = self.view.camera;
        if self.decided_for == Some(camera) {
            return;
        }
        self.decided_for = Some(camera);
        let current = self.renderer.accuracy();
        let (accuracy, decisions) =
            raysandbox::auto::decide(&self.scene, &camera, current, self.scene.auto, &self.geometry);
        if accuracy != current {
            for d in decisions.iter().filter(|d| d.automatic) {
                let before = self.decisions.iter().find(|p| p.knob == d.knob);
                if before.is_none_or(|b| b.variant != d.variant) {
                    self.events.emit(Event::Auto {
                        knob: d.knob,
                        variant: d.variant.clone(),
                        reason: d.reason.clone(),
                    });
                }
            }
            self.set_accuracy(accuracy);
        }
        self.decisions = decisions;
    }

    fn set_accuracy(&mut self, accuracy: Accuracy) {
        if let Err(error) = self.renderer.set_accuracy(&self.gpu.device, accuracy) {
            self.tell_failure("accuracy", format!("{error}"));
        }
    }

    /// Traces the scene into the trace target if the image is stale; returns the size
    /// traced.
    fn trace_if_stale(&mut self, encoder: &mut wgpu::CommandEncoder) -> Result<Option<[u32; 2]>> {
        if self.view.image_area.is_empty() {
            return Ok(None);
        }
        if self.graph_runs() {
            return self.trace_graph_if_stale(encoder);
        }
        // The lens code is compiled in only while the camera has an aperture.
        let lens = !self.view.camera.lens.is_pinhole();
        if self.renderer.accuracy().lens != lens {
            self.set_accuracy(Accuracy { lens, ..self.renderer.accuracy() });
        }
        self.decide_auto();
        let size = self.view.trace_size(self.gpu.device.limits().max_texture_dimension_2d);
        if self.compositor.ensure_targets(&self.gpu.device, &self.renderer, size) {
            self.traced = None; // New targets hold no image, and no running mean.
        }
        let key = self.image_key();
        let same = self.traced.as_ref() == Some(&key);
        if same && !self.accumulating() {
            return Ok(None);
        }
        let mut frame = FrameParams::new(&self.view.camera, size)?;
        (frame.time, frame.mouse, frame.mouse_buttons) = self.shader_inputs(size);
        frame.frame_index = self.clock.frame;
        self.site.fill(&mut frame, self.clock.seconds());
        // Accumulate onto the previous frame only if it showed the same image.
        frame.accumulated = if same { self.accumulated } else { 0 };
        let timestamps = self.timer.as_mut().and_then(GpuTimer::begin);
        self.compositor.trace(&self.gpu.queue, encoder, &self.renderer, &frame, timestamps);
        if let Some(timer) = &self.timer {
            timer.resolve(encoder);
        }
        self.accumulated = frame.accumulated + 1;
        self.traced = Some(key);
        self.clock.frame_drawn();
        Ok(Some(size))
    }

    /// Reports the frame just presented: the first one, and the trace it showed.
    fn frame_presented(
        &mut self,
        window: winit::dpi::PhysicalSize<u32>,
        traced: Option<[u32; 2]>,
        stages: FrameStages,
    ) {
        if !std::mem::replace(&mut self.first_frame_done, true) {
            let ImageArea { origin: [x, y], size: [w, h] } = self.view.image_area;
            self.events.emit(Event::FirstFrame {
                window: [window.width, window.height],
                image: [x, y, w, h],
                adapter: self.gpu.adapter_summary(),
                vsync: self.surface.vsync(),
            });
        }
        self.events.emit(Event::Frame { traced: traced.is_some(), ms: stages });
        let Some(size) = traced else {
            return;
        };
        let accuracy = self.renderer.accuracy();
        let camera = &self.view.camera;
        let (aperture, focus) = (camera.lens.aperture, camera.focus_distance());
        let rays = primary_rays(size, accuracy.samples);
        let rate = self.timer.as_ref().and_then(|t| t.ms()).map(|ms| mrays_per_s(rays, ms));
        let accumulated = self.accumulated;
        let trace = Event::Trace { size, accumulated, accuracy, aperture, focus, rays, mrays_per_s: rate };
        self.events.emit(trace);
        if self.view.accumulate && self.can_accumulate() && self.accumulated == MAX_ACCUMULATED {
            self.events.emit(Event::AccumulationComplete { frames: MAX_ACCUMULATED });
        }
    }

    /// The script's turn after a frame; what it says decides whether the viewer goes on.
    fn script_after_frame(
        &mut self,
        started: Instant,
        traced: Option<[u32; 2]>,
        stages: FrameStages,
    ) -> Flow {
        let events = self.events.take();
        let done = FrameDone {
            started,
            traced: traced.is_some(),
            trace_size: traced.unwrap_or(self.stats.trace_size),
            stages,
            camera: &self.view.camera,
            gpu: &self.gpu,
            renderer: &self.renderer,
            events: &events,
        };
        match self.script.after_frame(&done) {
            ControlFlow::Continue(()) => Flow::Continue,
            ControlFlow::Break(()) => Flow::Quit,
        }
    }

    /// Pauses, steps or resets the clock (and a reset clears a multipass shader's
    /// buffers).
    fn time_control(&mut self, control: super::view::TimeControl) {
        self.clock.control(control);
        if control == super::view::TimeControl::Reset {
            self.graph_reset();
        }
    }

    /// The event loop has ended.
    pub fn exit(&mut self) {
        self.events.emit(Event::Exit);
    }
}

fn window_title(source: &SceneSource) -> String {
    match source {
        SceneSource::Builtin => "raysandbox — built-in scene".to_string(),
        SceneSource::File(path) => format!("raysandbox — {}", path.display()),
    }
}

/// egui's context and its winit state for `window`; with `events`, AccessKit's tree on
/// (the `widgets` event reads it, src/viewer/widgets.rs).
fn egui_for(window: &Window, gpu: &Gpu, events: bool) -> (egui::Context, egui_winit::State) {
    let egui_ctx = egui::Context::default();
    panel::lean_style(&egui_ctx);
    if events {
        egui_ctx.enable_accesskit();
    }
    let max_texture_side = gpu.device.limits().max_texture_dimension_2d as usize;
    let egui_state = egui_winit::State::new(
        egui_ctx.clone(),
        egui::ViewportId::ROOT,
        window,
        Some(window.scale_factor() as f32),
        None,
        Some(max_texture_side),
    );
    (egui_ctx, egui_state)
}

/// Whether `window` is on an X11 display (Xlib or XCB), not Wayland or another system.
fn is_x11(window: &Window) -> bool {
    use winit::raw_window_handle::{HasDisplayHandle as _, RawDisplayHandle};
    window
        .display_handle()
        .is_ok_and(|handle| matches!(handle.as_raw(), RawDisplayHandle::Xlib(_) | RawDisplayHandle::Xcb(_)))
}

/// The editor of the shader `origin` names, set up as `options` say.
fn editor_for(
    origin: &ShaderOrigin,
    dialect: raysandbox::dialect::Dialect,
    options: &ViewerOptions,
) -> Editor {
    let mut editor = match origin {
        ShaderOrigin::File(path, _) => Editor::new(Some(path.clone()), dialect, ""),
        ShaderOrigin::Embedded => Editor::new(None, dialect, raysandbox::shader::RAYTRACE_WGSL),
    };
    editor.pause = options.compile_pause;
    if options.bench.is_some() {
        // A benchmark's edits are scripted into a temporary file: nothing to recover.
        editor.without_recovery();
    }
    editor
}
