//! `raysandbox bench passes --window`: a multipass shader's frames in the window (panel
//! hidden, vsync off, each frame waited for) against the same shader's frame headless,
//! measured just before in the same process at the same size
//! (`raysandbox::bench::passes`): what the window adds to a frame of the graph.

use std::ops::ControlFlow;
use std::path::PathBuf;

use raysandbox::bench::passes::PassesReport;

use super::script::{FrameDone, Script, publish};
use super::view::ViewState;

/// Frames at the start that are not counted: the first builds and warm-up.
const WARM_UP_FRAMES: usize = 5;

pub struct PassesWindowBench {
    frames: usize,
    headless: PassesReport,
    report: Option<PathBuf>,
    /// Milliseconds of each counted window frame, waited for.
    samples: Vec<f64>,
    seen: usize,
}

impl PassesWindowBench {
    pub fn new(frames: usize, headless: PassesReport, report: Option<PathBuf>) -> PassesWindowBench {
        PassesWindowBench { frames: frames.max(5), headless, report, samples: Vec::new(), seen: 0 }
    }

    fn report(&self) {
        let mut sorted = self.samples.clone();
        sorted.sort_by(f64::total_cmp);
        let window = sorted.get(sorted.len() / 2).copied().unwrap_or(f64::NAN);
        let headless = &self.headless;
        let text = format!(
            "{headless}\nIn the window (panel hidden, vsync off, each frame waited for), medians of {} frames at \
             {}x{}:\n\n| drawn | ms |\n|---|---:|\n| a window frame | {window:.3} |\n| the headless frame, frames in a row | {:.3} |\n\
             | what the window adds | {:.3} |\n",
            self.samples.len(),
            headless.size[0],
            headless.size[1],
            headless.in_a_row_ms,
            window - headless.in_a_row_ms
        );
        publish(
            self.report.as_deref(),
            "passes.md",
            "A multipass shader's frame against its passes alone",
            &text,
        );
    }
}

impl Script for PassesWindowBench {
    fn before_frame(&mut self, view: &mut ViewState, _egui: &egui::Context) {
        view.panel_visible = false;
    }

    fn after_frame(&mut self, frame: &FrameDone<'_>) -> ControlFlow<()> {
        frame.gpu.wait_idle();
        let elapsed = frame.started.elapsed().as_secs_f64() * 1e3;
        if frame.traced && frame.trace_size == self.headless.size {
            self.seen += 1;
            if self.seen > WARM_UP_FRAMES {
                self.samples.push(elapsed);
            }
        }
        if self.samples.len() < self.frames {
            return ControlFlow::Continue(());
        }
        self.report();
        ControlFlow::Break(())
    }

    fn keeps_drawing(&self) -> bool {
        true
    }
}
