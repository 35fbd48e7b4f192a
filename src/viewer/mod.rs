//! The interactive viewer: a winit window with the egui panel beside the traced image.
//!
//! The app owns the frame: raw winit + egui-winit + egui-wgpu, one encoder per frame.
//! Each part has a file of its own:
//!
//! - this file: the options, the event loop and the app's lifecycle (the window opens
//!   on `resumed`; events are routed to [`running::Running`]);
//! - `running.rs`: everything that exists once the window is open, and a frame as a
//!   short sequence of named steps;
//! - `surface.rs`: the window's surface (format, configure, resize, acquire);
//! - `compositor.rs`: the trace targets, the blit or copy into the window, egui's paint;
//! - `input.rs`: mouse and keys mapped to [`input::Action`]s;
//! - `view.rs`: the camera as the panel and the mouse edit it, the layout, the clock,
//!   and the key that decides whether the image is stale;
//! - `panel.rs`: the egui side panel and the error overlay;
//! - `reload.rs`: watching files and rebuilding the shader and the scene;
//! - `stats.rs`: frame statistics and the GPU timer;
//! - `events.rs`: the machine-readable event stream (`--events`), and `widgets.rs`
//!   the widgets on screen by label, for it;
//! - `save.rs`: the PNG and "save view to scene";
//! - `bench.rs`: `raysandbox bench viewer` and `bench reload`, which drive the app
//!   through one hook, [`script::Script`] (`script.rs`).
//!
//! The scene is traced into an offscreen texture only when the image is stale (see
//! [`view::ImageKey`]); otherwise a frame is that texture plus the panel, and a still
//! window draws nothing at all.

mod bench;
mod bench_editor;
mod bench_passes;
mod camera_path;
mod compositor;
mod editor;
mod error_view;
mod events;
mod input;
mod inspector;
mod js_keys;
mod live_lines;
mod multipass;
mod overlay_cache;
mod panel;
mod record_panel;
mod recording;
mod reload;
mod running;
mod save;
mod scene_load;
mod script;
mod selection;
mod site_input;
mod stats;
mod surface;
mod view;
mod widgets;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context as _, Result};
use winit::application::ApplicationHandler;
use winit::event::{StartCause, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

use raysandbox::accuracy::Knobs;
use raysandbox::scene::Scene;

pub use bench::BenchKind;

/// What the command line asks of the viewer.
pub struct ViewerOptions {
    /// The scene file; the built-in scene when `None`.
    pub scene_path: Option<PathBuf>,
    /// Wait for vertical sync when presenting.
    pub vsync: bool,
    /// The fragment shader; the built-in ray tracer when `None`.
    pub shader_path: Option<PathBuf>,
    /// The shader's dialect from `--dialect`; detected when `None`.
    pub dialect: Option<raysandbox::dialect::Dialect>,
    /// The editor compiles its text this long after the last keystroke.
    pub compile_pause: std::time::Duration,
    /// The accuracy knobs given on the command line: they win over the scene file's
    /// `[render]` table, also when the file reloads.
    pub knobs: Knobs,
    /// Initial inner size of the window in logical pixels.
    pub size: [u32; 2],
    /// Start with progressive accumulation on.
    pub accumulate: bool,
    /// Write the event stream (JSON lines) to standard output.
    pub events: bool,
    /// Run a scripted benchmark instead of waiting for input, writing its report into
    /// the directory given (`--report`).
    pub bench: Option<(BenchKind, Option<PathBuf>)>,
}

/// Opens the window and runs until it is closed.
pub fn run(mut options: ViewerOptions) -> Result<()> {
    // `raysandbox shader.json` or `raysandbox passes.toml`: a multipass shader, not a scene.
    if let Some(path) = options.scene_path.take_if(|p| raysandbox::multipass::is_multipass(p)) {
        options.shader_path = Some(path);
    }
    let scene = match &options.scene_path {
        Some(path) => raysandbox::loader::load(path)?,
        None => raysandbox::loader::builtin(),
    };
    let setup = bench::setup(options.bench.clone())?;
    let shader_path = setup.shader.or_else(|| options.shader_path.clone());
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .context("cannot open a window: no display connection")?;
    let proxy = event_loop.create_proxy();
    let start = Start { scene, script: setup.script, shader_path };
    let mut app = App { options, start: Some(start), running: None, error: None, proxy };
    event_loop.run_app(&mut app).context("the event loop failed")?;
    if let Some(running) = &mut app.running {
        running.exit();
    }
    match app.error {
        Some(error) => Err(error),
        None => Ok(()),
    }
}

/// Events from outside the event loop.
#[derive(Debug)]
enum UserEvent {
    /// The watcher saw these paths change (debounced).
    FilesChanged(Vec<PathBuf>),
    /// A scene file finished loading on the loader thread.
    SceneLoaded(Box<scene_load::Loaded>),
}

/// What the window opens with.
struct Start {
    scene: Scene,
    script: Box<dyn script::Script>,
    shader_path: Option<PathBuf>,
}

/// The app before and after its window exists.
struct App {
    proxy: winit::event_loop::EventLoopProxy<UserEvent>,
    options: ViewerOptions,
    /// Until the window opens and takes it.
    start: Option<Start>,
    running: Option<running::Running>,
    error: Option<anyhow::Error>,
}

impl App {
    /// Stops the event loop with `error` as the viewer's result.
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: anyhow::Error) {
        self.error = Some(error);
        event_loop.exit();
    }
}

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        let Some(Start { scene, script, shader_path }) = self.start.take() else {
            return; // Already open.
        };
        let proxy = self.proxy.clone();
        match running::Running::new(event_loop, &self.options, scene, script, shader_path.as_deref(), proxy) {
            Ok(running) => self.running = Some(running),
            Err(error) => self.fail(event_loop, error),
        }
    }

    fn new_events(&mut self, _event_loop: &ActiveEventLoop, cause: StartCause) {
        if let (StartCause::ResumeTimeReached { .. }, Some(running)) = (cause, &mut self.running) {
            running.wake_up(Instant::now());
        }
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, event: UserEvent) {
        let Some(running) = &mut self.running else {
            return;
        };
        match event {
            UserEvent::FilesChanged(paths) => running.files_changed(&paths),
            UserEvent::SceneLoaded(loaded) => running.scene_loaded(*loaded),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(running) = &mut self.running else {
            return;
        };
        match running.window_event(event) {
            Ok(running::Flow::Continue) => {}
            Ok(running::Flow::Quit) => event_loop.exit(),
            Err(error) => self.fail(event_loop, error),
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(running) = &mut self.running else {
            return;
        };
        // The one place that asks for frames: the image is stale, or egui asked.
        event_loop.set_control_flow(match running.schedule() {
            Some(at) => ControlFlow::WaitUntil(at),
            None => ControlFlow::Wait,
        });
    }
}
