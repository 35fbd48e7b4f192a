//! `raysandbox bench editor`: the in-window editor on a 500-line shader, driven through
//! egui's input like a user at the keyboard. Measures the frame while the editor is open
//! and idle, each keystroke to the frame that shows its glyph (the frame that handled
//! it, until it was presented), and a keystroke followed by a pause to the frame with
//! the recompiled shader's pixels; and counts traces, which frames where only the text
//! changed must not do.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;

use super::editor::text_id;
use super::events::Event;
use super::script::{FrameDone, Script, publish};
use super::view::ViewState;

/// Frames per measured phase.
const FRAMES: usize = 30;
/// Pauses measured (a keystroke, then waiting for the new pixels).
const PAUSES: usize = 5;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Open the editor and put the cursor in the first line (a comment).
    Open,
    Idle,
    Typing,
    /// Waiting for the new pixels after the keystroke of pause `k`.
    Pause(usize),
}

/// The editor benchmark's script.
pub struct EditorBench {
    phase: Phase,
    frame: usize,
    /// Frame times (ms) and traces per phase.
    idle: Vec<f64>,
    typing: Vec<f64>,
    idle_traces: usize,
    typing_traces: usize,
    /// Keystroke to the frame with new pixels, and to the compile, per pause (ms).
    pauses: Vec<(f64, f64)>,
    keystroke_at: Option<Instant>,
    compiled_at: Option<Instant>,
    /// Inject this keystroke into the next frame.
    pending: Option<egui::Event>,
    /// Where `--report` writes editor.md.
    report: Option<PathBuf>,
    pub path: PathBuf,
    _dir: tempfile::TempDir,
}

/// A WGSL shader of `lines` lines: a comment first (where the benchmark types), helper
/// functions, and a gradient.
fn shader(lines: usize) -> String {
    let mut text = String::from("// typed here: \n");
    let mut k = 0;
    while text.lines().count() + 6 < lines {
        text.push_str(&format!("fn helper_{k}(x: f32) -> f32 {{\n    let y = x * {k}.0 + 1.0;\n    return y / (1.0 + y * y);\n}}\n\n"));
        k += 1;
    }
    text.push_str("fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    let uv = pixel / frame.resolution;\n");
    text.push_str("    return vec4<f32>(uv.x, uv.y, helper_0(0.5), 1.0);\n}\n");
    text
}

impl EditorBench {
    /// Writes the shader into a temporary directory.
    pub fn start(report: Option<PathBuf>) -> Result<EditorBench> {
        let dir = tempfile::tempdir()?;
        let path = dir.path().join("editor-bench.wgsl");
        std::fs::write(&path, shader(500))?;
        Ok(EditorBench {
            phase: Phase::Open,
            frame: 0,
            idle: Vec::new(),
            typing: Vec::new(),
            idle_traces: 0,
            typing_traces: 0,
            pauses: Vec::new(),
            keystroke_at: None,
            compiled_at: None,
            pending: None,
            path,
            report,
            _dir: dir,
        })
    }

    fn report(&self) {
        use std::fmt::Write;
        let mut out = String::new();
        let p = |values: &[f64], q: f64| {
            raysandbox::stats::percentile(values.iter().copied(), q).unwrap_or(f64::NAN)
        };
        let lines = shader(500).lines().count();
        let _ = writeln!(out, "Editor on a {lines}-line WGSL shader, vsync off (ms).\n");
        let _ = writeln!(out, "| measure | p50 | p95 | traces |");
        let _ = writeln!(out, "|---|---:|---:|---:|");
        let _ = writeln!(
            out,
            "| frame, editor open and idle | {:.2} | {:.2} | {} of {} |",
            p(&self.idle, 0.5),
            p(&self.idle, 0.95),
            self.idle_traces,
            self.idle.len()
        );
        let _ = writeln!(
            out,
            "| keystroke -> glyph presented (a frame while typing) | {:.2} | {:.2} | {} of {} |",
            p(&self.typing, 0.5),
            p(&self.typing, 0.95),
            self.typing_traces,
            self.typing.len()
        );
        let new_pixels: Vec<f64> = self.pauses.iter().map(|(px, _)| *px).collect();
        let compiled: Vec<f64> = self.pauses.iter().map(|(_, c)| *c).collect();
        let _ = writeln!(
            out,
            "| keystroke, pause -> compiled | {:.1} | {:.1} | |",
            p(&compiled, 0.5),
            p(&compiled, 0.95)
        );
        let _ = writeln!(
            out,
            "| keystroke, pause -> new pixels presented | {:.1} | {:.1} | |",
            p(&new_pixels, 0.5),
            p(&new_pixels, 0.95)
        );
        publish(self.report.as_deref(), "editor.md", "The in-window editor", &out);
        println!(
            "{}",
            serde_json::json!({ "editor_bench": {
                "idle_ms": p(&self.idle, 0.5), "typing_ms": p(&self.typing, 0.5),
                "idle_traces": self.idle_traces, "typing_traces": self.typing_traces,
                "pause_to_pixels_ms": p(&new_pixels, 0.5),
            }})
        );
    }
}

fn ctrl(key: egui::Key) -> egui::Event {
    egui::Event::Key {
        key,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: egui::Modifiers::COMMAND,
    }
}

impl Script for EditorBench {
    fn before_frame(&mut self, _view: &mut ViewState, egui: &egui::Context) {
        match self.phase {
            Phase::Open if self.frame == 2 => self.pending = Some(ctrl(egui::Key::E)),
            Phase::Open if self.frame == 5 => {
                // The cursor at the end of the first line, the editor focused.
                let id = text_id();
                let mut state = egui::text_edit::TextEditState::load(egui, id).unwrap_or_default();
                let end = egui::text::CCursor::new("// typed here: ".len());
                state.cursor.set_char_range(Some(egui::text::CCursorRange::one(end)));
                state.store(egui, id);
                egui.memory_mut(|m| m.request_focus(id));
            }
            // Warm-up keystrokes: the first edits settle the editor's layout (its scroll
            // area), which moves the image's edge by a few pixels once.
            Phase::Open if (7..10).contains(&self.frame) => {
                self.pending = Some(egui::Event::Text(" ".into()))
            }
            Phase::Typing => self.pending = Some(egui::Event::Text("x".into())),
            Phase::Pause(_) if self.keystroke_at.is_none() => {
                self.pending = Some(egui::Event::Text("y".into()));
            }
            _ => {}
        }
    }

    fn input(&mut self) -> Vec<egui::Event> {
        let event = self.pending.take();
        if event.is_some() && matches!(self.phase, Phase::Pause(_)) {
            self.keystroke_at = Some(Instant::now());
        }
        event.into_iter().collect()
    }

    fn after_frame(&mut self, frame: &FrameDone<'_>) -> ControlFlow<()> {
        let ms = frame.started.elapsed().as_secs_f64() * 1e3;
        for (at, event) in frame.events {
            if matches!(event, Event::Editor { what: "compiled", .. }) {
                self.compiled_at = Some(*at);
            }
        }
        self.frame += 1;
        match self.phase {
            Phase::Open => {
                // Past the warm-up's compile (a pause after its keystrokes).
                if self.frame >= 10 && self.compiled_at.is_some() && frame.traced {
                    self.compiled_at = None;
                    self.phase = Phase::Idle;
                    self.frame = 0;
                }
            }
            Phase::Idle => {
                self.idle.push(ms);
                self.idle_traces += usize::from(frame.traced);
                if self.frame >= FRAMES {
                    self.phase = Phase::Typing;
                    self.frame = 0;
                }
            }
            Phase::Typing => {
                self.typing.push(ms);
                self.typing_traces += usize::from(frame.traced);
                if self.frame >= FRAMES {
                    self.phase = Phase::Pause(0);
                    self.frame = 0;
                    self.compiled_at = None;
                }
            }
            Phase::Pause(k) => {
                // The typing phase's own compile comes first: wait for it to be traced.
                if let (Some(key), true) = (self.keystroke_at, frame.traced) {
                    let compiled = self.compiled_at.filter(|c| *c > key);
                    if let Some(compiled) = compiled {
                        let pixels = Instant::now().duration_since(key).as_secs_f64() * 1e3;
                        self.pauses.push((pixels, compiled.duration_since(key).as_secs_f64() * 1e3));
                        self.keystroke_at = None;
                        self.compiled_at = None;
                        if k + 1 == PAUSES {
                            self.report();
                            return ControlFlow::Break(());
                        }
                        self.phase = Phase::Pause(k + 1);
                    }
                }
            }
        }
        ControlFlow::Continue(())
    }

    fn keeps_drawing(&self) -> bool {
        true
    }
}
