//! The viewer's benchmarks, `raysandbox bench viewer` and `raysandbox bench reload`,
//! driving the app through its one hook, [`Script`] (src/viewer/script.rs), and
//! `setup`, which picks the script of a benchmark (the editor's is in
//! src/viewer/bench_editor.rs).

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};

use super::script::publish;
use raysandbox::gpu::{Gpu, Offscreen};
use raysandbox::renderer::FrameParams;

use super::events::Event;
use super::panel::lean_style;
use super::reload::WATCH_DEBOUNCE;
use super::script::{FrameDone, Interactive, Script};
use super::stats::FrameStages;
use super::view::ViewState;

/// The viewer's benchmarks.
#[derive(Clone, Debug)]
pub enum BenchKind {
    /// Frame times of the window (`raysandbox bench viewer`), this many frames a phase.
    Frames(usize),
    /// Save-to-new-pixels latency over this many saves (`raysandbox bench reload`).
    Reload(usize),
    /// The in-window editor: frames idle and typing, pause-to-pixels latency
    /// (`raysandbox bench editor`).
    Editor,
    /// A multipass shader's frames in the window against its headless figures
    /// (`raysandbox bench passes --window`), this many frames.
    Passes(usize, Box<raysandbox::bench::passes::PassesReport>),
}

/// What a benchmark needs set up before the window opens.
pub struct Setup {
    pub script: Box<dyn Script>,
    /// The shader the viewer must open instead of the one asked for.
    pub shader: Option<PathBuf>,
}

/// The script for `kind` (interactive without one), writing its report into `report`.
pub fn setup(bench: Option<(BenchKind, Option<PathBuf>)>) -> Result<Setup> {
    let Some((kind, report)) = bench else {
        return Ok(Setup { script: Box::new(Interactive), shader: None });
    };
    // A directory that cannot be made fails now, not after the benchmark ran.
    if let Some(dir) = &report {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    Ok(match kind {
        BenchKind::Frames(frames) => {
            Setup { script: Box::new(ViewerBench::new(frames, report)), shader: None }
        }
        BenchKind::Reload(saves) => {
            let bench = ReloadBench::start(saves, report)?;
            let shader = Some(bench.path.clone());
            Setup { script: Box::new(bench), shader }
        }
        BenchKind::Editor => {
            let bench = super::bench_editor::EditorBench::start(report)?;
            let shader = Some(bench.path.clone());
            Setup { script: Box::new(bench), shader }
        }
        BenchKind::Passes(frames, headless) => Setup {
            script: Box::new(super::bench_passes::PassesWindowBench::new(frames, *headless, report)),
            shader: None,
        },
    })
}

/// Median of `samples` (NaN when empty).
fn median(samples: impl Iterator<Item = f64>) -> f64 {
    raysandbox::stats::median(samples).unwrap_or(f64::NAN)
}

/// The `q` quantile of `values`, nearest rank (NaN when empty).
fn percentile(values: Vec<f64>, q: f64) -> f64 {
    raysandbox::stats::percentile(values, q).unwrap_or(f64::NAN)
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// `raysandbox bench viewer`: drives the real window through a fixed script and times
/// each phase. Every window frame that traces is paired with a bare offscreen render of
/// the same shader, camera and size, timed right after it, and the report gives the
/// median of the per-pair ratios: on a shared, noisy machine the pairs drift together.
struct ViewerBench {
    /// Where `--report` writes viewer.md.
    report: Option<PathBuf>,
    frames_per_phase: usize,
    phase: usize,
    frame_in_phase: usize,
    /// Per phase, per frame.
    samples: Vec<Vec<Sample>>,
    traces: Vec<u64>,
    /// Per phase: the size traced.
    sizes: Vec<[u32; 2]>,
    offscreen: Option<Offscreen>,
}

/// One measured window frame.
#[derive(Clone, Copy, Debug)]
struct Sample {
    /// The whole frame, waiting for the GPU at its end, in milliseconds.
    window: f64,
    /// The paired offscreen render.
    paired: Option<f64>,
    /// Where the frame's CPU time went.
    stages: FrameStages,
    /// Waiting for the GPU after the frame was presented.
    gpu_wait: f64,
}

const BENCH_PHASES: [&str; 6] = [
    "panel hidden, tracing every frame",
    "panel shown (lean style: no shadows), tracing every frame",
    "panel shown (lean style, no anti-aliasing feathering), tracing every frame",
    "panel shown (egui default style), tracing every frame",
    "panel shown (lean style), repainted, nothing on it changes",
    "panel shown (lean style), its values change every frame",
];

/// The phases from which on nothing is traced: only the panel is drawn again.
const PANEL_ONLY_PHASE: usize = 4;
/// The phase whose panel shows a new value every frame (the draft camera's `from`).
const PANEL_CHANGES_PHASE: usize = 5;

/// Frames at the start of each phase that are not counted: they pay for style changes
/// and warm-up.
const WARM_UP_FRAMES: usize = 3;

impl ViewerBench {
    fn new(frames_per_phase: usize, report: Option<PathBuf>) -> ViewerBench {
        ViewerBench {
            report,
            frames_per_phase: frames_per_phase.max(5),
            phase: 0,
            frame_in_phase: 0,
            samples: vec![Vec::new(); BENCH_PHASES.len()],
            traces: vec![0; BENCH_PHASES.len()],
            sizes: vec![[0, 0]; BENCH_PHASES.len()],
            offscreen: None,
        }
    }

    fn report(&self, gpu: &Gpu) {
        use std::fmt::Write;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "Viewer frame times on {}, vsync off, medians of {} frames.",
            gpu.adapter_summary(),
            self.frames_per_phase
        );
        let _ = writeln!(
            out,
            "Each tracing frame is paired with a bare offscreen render of the same shader, timed right after it."
        );
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "| window frame | trace size | ms/frame | paired offscreen ms | ratio (median of pairs) | traces |"
        );
        let _ = writeln!(out, "|---|---|---:|---:|---:|---:|");
        for (k, name) in BENCH_PHASES.iter().enumerate() {
            let window = median(self.samples[k].iter().map(|s| s.window));
            let (traces, [w, h]) = (self.traces[k], self.sizes[k]);
            if k >= PANEL_ONLY_PHASE {
                let _ = writeln!(out, "| {name} | – | {window:.2} | – | – | {traces} |");
                continue;
            }
            let offscreen = median(self.samples[k].iter().filter_map(|s| s.paired));
            let _ = writeln!(
                out,
                "| {name} | {w}x{h} | {window:.2} | {offscreen:.2} | {:.2} | {traces} |",
                self.ratio(k)
            );
        }
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "The panel's cost while the image animates: panel shown / panel hidden, each as window over \
             offscreen, {:.2} (lean style); in time, the window's frame over its offscreen render with the \
             panel shown less that with it hidden, {:.2} ms. The panel's painting is kept in a texture and \
             painted again only when what it shows changes; its lines that change every frame (rate, \
             traces, clock) are refreshed four times a second.",
            self.ratio(1) / self.ratio(0),
            self.overhead_ms(1) - self.overhead_ms(0)
        );
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "Where a window frame's time went (medians, ms): the CPU stages, then the wait for the GPU."
        );
        let _ = writeln!(out);
        let _ = writeln!(out, "| window frame | panel | acquire | record | submit | present | GPU wait |");
        let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|---:|");
        for (k, name) in BENCH_PHASES.iter().enumerate() {
            let m = |f: fn(&Sample) -> f64| median(self.samples[k].iter().map(f));
            let _ = writeln!(
                out,
                "| {name} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
                m(|s| s.stages.panel),
                m(|s| s.stages.acquire),
                m(|s| s.stages.record),
                m(|s| s.stages.submit),
                m(|s| s.stages.present),
                m(|s| s.gpu_wait)
            );
        }
        // One line for scripts (`bench viewer --runs`): the ratio of each tracing phase.
        let ratios: Vec<f64> = (0..PANEL_ONLY_PHASE).map(|k| self.ratio(k)).collect();
        let stages: Vec<[f64; 6]> = (0..BENCH_PHASES.len())
            .map(|k| {
                let m = |f: fn(&Sample) -> f64| median(self.samples[k].iter().map(f));
                [
                    m(|s| s.stages.panel),
                    m(|s| s.stages.acquire),
                    m(|s| s.stages.record),
                    m(|s| s.stages.submit),
                    m(|s| s.stages.present),
                    m(|s| s.gpu_wait),
                ]
            })
            .collect();
        publish(self.report.as_deref(), "viewer.md", "The viewer's frame times", &out);
        println!();
        println!("{}", serde_json::json!({ "viewer_bench": { "ratios": ratios, "stages": stages } }));
    }

    /// The median of phase `k`'s window frame less its offscreen render, in milliseconds.
    fn overhead_ms(&self, k: usize) -> f64 {
        median(self.samples[k].iter().filter_map(|s| s.paired.map(|o| s.window - o)))
    }

    /// The median of phase `k`'s window-to-offscreen ratios.
    fn ratio(&self, k: usize) -> f64 {
        median(self.samples[k].iter().filter_map(|s| s.paired.map(|o| s.window / o)))
    }
}

impl Script for ViewerBench {
    fn before_frame(&mut self, view: &mut ViewState, egui: &egui::Context) {
        if self.frame_in_phase == 0 {
            view.panel_visible = self.phase > 0;
            match self.phase {
                2 => egui.tessellation_options_mut(|o| o.feathering = false),
                3 => {
                    egui.tessellation_options_mut(|o| o.feathering = true);
                    egui.all_styles_mut(|s| *s = egui::Style::default());
                }
                PANEL_ONLY_PHASE | PANEL_CHANGES_PHASE => lean_style(egui),
                _ => {}
            }
        }
        if self.phase == PANEL_CHANGES_PHASE {
            // A value on the panel changes, not the drawn camera: no trace.
            // Quarter steps are exact in binary, so the drag value shows them as they are
            // and does not report an edit (which would commit the draft and trace).
            view.draft.from.x += 0.25;
            egui.request_repaint();
        } else if self.phase >= PANEL_ONLY_PHASE {
            // egui repaints, nothing changes.
            egui.request_repaint();
        } else {
            // A camera move too small to see: a full trace, like a real drag.
            view.change_camera(|camera| camera.orbit(1e-6, 0.0));
        }
    }

    fn after_frame(&mut self, frame: &FrameDone<'_>) -> ControlFlow<()> {
        let wait = Instant::now();
        frame.gpu.wait_idle();
        let gpu_wait = ms(wait.elapsed());
        let elapsed = ms(frame.started.elapsed());
        let size = frame.trace_size;
        if self.offscreen.as_ref().is_none_or(|o| o.size() != size) {
            let target = Offscreen::with_format(&frame.gpu.device, size, frame.renderer.target_format());
            self.offscreen = Some(target.expect("a target of the window's trace size"));
        }
        self.sizes[self.phase] = size;
        let paired = (self.phase < PANEL_ONLY_PHASE).then(|| {
            let target = self.offscreen.as_ref().expect("created above");
            let params = FrameParams::new(frame.camera, size).expect("the drawn camera is valid");
            let start = Instant::now();
            target.render(frame.gpu, frame.renderer, &params).expect("offscreen render");
            ms(start.elapsed())
        });
        if self.frame_in_phase >= WARM_UP_FRAMES {
            self.samples[self.phase].push(Sample { window: elapsed, paired, stages: frame.stages, gpu_wait });
            self.traces[self.phase] += u64::from(frame.traced);
        }
        self.frame_in_phase += 1;
        if self.frame_in_phase < self.frames_per_phase + WARM_UP_FRAMES {
            return ControlFlow::Continue(());
        }
        self.phase += 1;
        self.frame_in_phase = 0;
        if self.phase < BENCH_PHASES.len() {
            return ControlFlow::Continue(());
        }
        self.report(frame.gpu);
        ControlFlow::Break(())
    }

    fn keeps_drawing(&self) -> bool {
        true
    }
}

/// `raysandbox bench reload`: a writer thread saves the running shader `saves` times,
/// 300 ms apart (a new colour each time, by truncate-and-write), and each save is timed
/// through the stages: the save until the debounced event arrives, the event until the
/// new pipeline is built (naga + wgpu), and the build until the first frame with it has
/// been presented and finished on the GPU. The stages come from the viewer's events.
struct ReloadBench {
    saves: usize,
    /// When each save happened, written by the writer thread.
    saved_at: Arc<Mutex<Vec<Instant>>>,
    /// Per reload: (file event arrived, compile started, compile done).
    compiled: Vec<(Instant, Instant, Instant)>,
    /// Per reload: first frame presented.
    presented: Vec<Instant>,
    /// The shader file being edited.
    /// Where `--report` writes reload.md.
    report: Option<PathBuf>,
    path: PathBuf,
    _dir: tempfile::TempDir,
}

/// Time between two saves of the reload benchmark.
const SAVE_INTERVAL: Duration = Duration::from_millis(300);

impl ReloadBench {
    /// Writes the shader into a temporary directory and starts the writer thread.
    fn start(saves: usize, report: Option<PathBuf>) -> Result<ReloadBench> {
        let dir = tempfile::tempdir()?;
        let path = dir.path().join("reload-bench.wgsl");
        std::fs::write(&path, reload_bench_shader(0))?;
        let saved_at = Arc::new(Mutex::new(Vec::new()));
        let (times, target) = (saved_at.clone(), path.clone());
        std::thread::spawn(move || {
            // Give the window time to open and draw before the first save.
            std::thread::sleep(Duration::from_millis(1500));
            for k in 1..=saves {
                times.lock().expect("not poisoned").push(Instant::now());
                if std::fs::write(&target, reload_bench_shader(k)).is_err() {
                    return;
                }
                std::thread::sleep(SAVE_INTERVAL);
            }
        });
        Ok(ReloadBench {
            saves,
            saved_at,
            compiled: Vec::new(),
            presented: Vec::new(),
            path,
            report,
            _dir: dir,
        })
    }

    fn report(&self) {
        use std::fmt::Write;
        let mut out = String::new();
        let saved = self.saved_at.lock().expect("not poisoned").clone();
        let n = saved.len().min(self.presented.len());
        let mut stages: [Vec<f64>; 4] = Default::default();
        for k in 0..n {
            let (event, started, done) = self.compiled[k];
            stages[0].push(ms(event.saturating_duration_since(saved[k])));
            stages[1].push(ms(done.saturating_duration_since(started)));
            stages[2].push(ms(self.presented[k].saturating_duration_since(done)));
            stages[3].push(ms(self.presented[k].saturating_duration_since(saved[k])));
        }
        let beyond: Vec<f64> = (0..n).map(|k| stages[3][k] - stages[1][k]).collect();
        let _ = writeln!(
            out,
            "Save-to-new-pixels latency over {n} saves (truncate-and-write, {} ms debounce).",
            WATCH_DEBOUNCE.as_millis()
        );
        let _ = writeln!(out);
        let _ = writeln!(out, "| stage | p50 ms | p95 ms |");
        let _ = writeln!(out, "|---|---:|---:|");
        let names = [
            "save -> debounced event",
            "compile (naga + pipeline)",
            "compiled -> first frame presented",
            "total",
        ];
        for (name, values) in names.iter().zip(stages) {
            let _ = writeln!(
                out,
                "| {name} | {:.1} | {:.1} |",
                percentile(values.clone(), 0.5),
                percentile(values, 0.95)
            );
        }
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "p95 beyond the compile itself: {:.1} ms (target <= 150 ms)",
            percentile(beyond, 0.95)
        );
        publish(self.report.as_deref(), "reload.md", "Hot reload: save to new pixels", &out);
    }
}

impl Script for ReloadBench {
    fn before_frame(&mut self, view: &mut ViewState, _egui: &egui::Context) {
        view.panel_visible = false;
    }

    fn after_frame(&mut self, frame: &FrameDone<'_>) -> ControlFlow<()> {
        for (at, event) in frame.events {
            if let Event::Reloaded { what: "shader", build_ms, since_change_ms, .. } = event {
                let back = |ms: f64| at.checked_sub(Duration::from_secs_f64(ms / 1e3)).unwrap_or(*at);
                self.compiled.push((back(*since_change_ms), back(*build_ms), *at));
            }
        }
        if frame.traced && self.presented.len() < self.compiled.len() {
            frame.gpu.wait_idle();
            self.presented.push(Instant::now());
        }
        if self.presented.len() < self.saves {
            return ControlFlow::Continue(());
        }
        self.report();
        ControlFlow::Break(())
    }
}

/// The benchmark's shader, version `k`: a different colour each time.
fn reload_bench_shader(k: usize) -> String {
    let v = (k % 10) as f32 / 10.0;
    format!(
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {{\n    return vec4<f32>({v:.1}, 0.5, 1.0 - {v:.1}, 1.0);\n}}\n"
    )
}
