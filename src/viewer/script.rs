//! The one hook benchmarks drive the viewer through: the app calls its [`Script`]
//! around every frame, whether or not a benchmark runs (interactively it is
//! [`Interactive`], which does nothing). Below the benchmarks (src/viewer/bench.rs,
//! src/viewer/bench_editor.rs) and the running viewer alike, so that none of them
//! imports another.

use std::ops::ControlFlow;
use std::time::Instant;

use raysandbox::camera::Camera;
use raysandbox::gpu::Gpu;
use raysandbox::renderer::Renderer;

use super::events::Event;
use super::stats::FrameStages;
use super::view::ViewState;

/// What a frame did, for the script.
pub struct FrameDone<'a> {
    /// When the frame started (before egui ran).
    pub started: Instant,
    /// Whether it traced the scene, and at what size.
    pub traced: bool,
    pub trace_size: [u32; 2],
    /// Where its CPU time went.
    pub stages: FrameStages,
    pub camera: &'a Camera,
    pub gpu: &'a Gpu,
    pub renderer: &'a Renderer,
    /// The viewer's events since the last frame, with when they happened.
    pub events: &'a [(Instant, Event)],
}

/// Drives the viewer: the one hook benchmarks get.
pub trait Script {
    /// Before a frame is laid out: may change the view and egui's style.
    fn before_frame(&mut self, _view: &mut ViewState, _egui: &egui::Context) {}
    /// After a frame was presented; `Break` closes the viewer.
    fn after_frame(&mut self, _frame: &FrameDone<'_>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
    /// Whether the viewer should draw another frame even when nothing changed.
    fn keeps_drawing(&self) -> bool {
        false
    }
    /// Input events for egui this frame, as if typed (the editor benchmark's keys).
    fn input(&mut self) -> Vec<egui::Event> {
        Vec::new()
    }
}

/// The viewer as the user drives it.
pub struct Interactive;

impl Script for Interactive {}

/// Prints a benchmark's Markdown report and, given `--report DIR`, writes it there as
/// `name`. The directory was made before the benchmark ran; a write that still fails is
/// logged, the report already printed.
pub fn publish(dir: Option<&std::path::Path>, name: &str, title: &str, markdown: &str) {
    if let Err(e) = raysandbox::bench::publish(dir, name, title, markdown) {
        log::error!("{e:#}");
    }
}
