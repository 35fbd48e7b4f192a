//! The viewer's event stream: what happened, as one JSON object per line on standard
//! output (`raysandbox --events`), for scripts and end-to-end tests. The format is an
//! interface, documented in docs/viewer.md ("Event stream"): add fields and events, never
//! rename them.
//!
//! Every event is also logged (errors at `error`, the per-frame `frame` and `trace` at
//! `debug`, the rest at `info`), and handed to the running
//! [`super::script::Script`] with the time it happened.

use std::io::Write as _;
use std::time::Instant;

use serde::Serialize;

use raysandbox::accuracy::Accuracy;
use raysandbox::location::Location;

use super::stats::FrameStages;

/// One thing that happened in the viewer.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// The first frame was presented.
    FirstFrame {
        /// The window's inner size in physical pixels.
        window: [u32; 2],
        /// Where the image is drawn: left, top, width, height.
        image: [u32; 4],
        /// The adapter, as `name (backend, type)`.
        adapter: String,
        /// Whether presenting waits for vertical sync (`--no-vsync`: false).
        vsync: bool,
    },
    /// A frame was presented, with where its CPU time went (milliseconds per stage).
    Frame { traced: bool, ms: FrameStages },
    /// The scene was traced.
    Trace {
        /// The traced size in pixels.
        size: [u32; 2],
        /// Frames in the running mean, this one included (1 without accumulation).
        accumulated: u32,
        /// The accuracy knobs it was traced with, as in a scene's `[render]` table.
        accuracy: Accuracy,
        /// The camera's lens radius (0: the pinhole) and focus distance.
        aperture: f64,
        focus: f64,
        /// Primary rays of the trace: pixels × samples.
        rays: u64,
        /// Millions of primary rays a second at the last GPU-timed trace (`None` without
        /// timestamp queries, or before the first reading).
        mrays_per_s: Option<f64>,
    },
    /// Progressive accumulation reached its last frame.
    AccumulationComplete { frames: u32 },
    /// A shader or scene file was reloaded and is drawing.
    Reloaded {
        /// "shader" or "scene".
        what: &'static str,
        /// The main file.
        file: String,
        /// Milliseconds to rebuild (naga and the pipeline, or parsing and upload).
        build_ms: f64,
        /// Milliseconds from the file event until the rebuild was done.
        since_change_ms: f64,
        /// A scene's BVH: "kept" (the geometry did not change: neither built nor
        /// uploaded again) or "built"; `null` for a shader.
        tree: Option<&'static str>,
    },
    /// A reloaded file (or the one at start) has an error: the last good version keeps
    /// drawing.
    ReloadFailed {
        /// "shader" or "scene".
        what: &'static str,
        /// Where the error is, when it has a place.
        file: Option<String>,
        line: Option<usize>,
        column: Option<usize>,
        /// The whole message, as the overlay shows it.
        message: String,
    },
    /// A PNG or the view was written.
    Saved {
        /// "png" or "view".
        what: &'static str,
        path: String,
    },
    /// A click on the image selected an object (or nothing: `object` is null).
    Selected {
        /// "sphere N" or "triangle N", by index in the scene.
        object: Option<String>,
        /// The material's name in backticks, or "its own colour".
        material: Option<String>,
        /// "diffuse", "mirror" or "glass".
        kind: Option<&'static str>,
    },
    /// The error view finished the current image: its numbers, `compare`'s over the
    /// GPU's image and the f64 reference's at `size`.
    ErrorView {
        size: [u32; 2],
        /// Pixels where some channel differs by more than `ImageDiff::NOTICEABLE`.
        noticeable_pixels: usize,
        /// Pixels whose hit/miss differs (the GPU's f32 rays, by the f32 CPU mode).
        hit_miss: usize,
        /// Largest channel difference, 0..=255.
        max: u8,
        /// Mean absolute channel difference, 0..1.
        mean: f64,
    },
    /// `auto` picked another variant of a knob for the current view.
    Auto {
        /// "sphere", "triangle", "offset" or "accel".
        knob: &'static str,
        /// The variant now, as a scene file writes it.
        variant: String,
        /// Why, as `raysandbox check` says it.
        reason: String,
    },
    /// Something the user asked for failed (saving a PNG, saving the view).
    Failed { what: &'static str, message: String },
    /// A camera key was added at the view: the path now has `keys`.
    CameraKey { keys: usize, time: f64 },
    /// The camera path started or stopped playing.
    Path { playing: bool, keys: usize },
    /// A recording started (it ends with `saved`, what `recording`, or `failed`).
    Recording { path: String, frames: u32, size: [u32; 2] },
    /// Inspect mode went on or off (I, or the panel).
    InspectMode { on: bool },
    /// A click in inspect mode inspected `pixel` of the image (`size`, physical pixels):
    /// its rays on the GPU and in f64, and the first on which they disagree about what is
    /// hit (docs/inspector.md).
    Inspected { pixel: [u32; 2], size: [u32; 2], rays: usize, first_disagreement: Option<usize> },
    /// The viewer is closing.
    Exit,
    /// The code editor: "opened", "closed", "compiled" (the typed text was built, or
    /// `line` has its error), "saved", "conflict" (the file changed on disk under unsaved
    /// edits), "quit_asked" (quitting waits for the unsaved-changes answer).
    Editor { what: &'static str, file: Option<String>, line: Option<usize>, ok: bool },
    /// The labelled widgets on screen changed (src/viewer/widgets.rs).
    Widgets { widgets: Vec<WidgetPlace> },
}

/// One widget on screen that takes a click or the keyboard, as egui describes it to
/// screen readers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WidgetPlace {
    /// Its text ("mirror", "save and quit", a slider's label).
    pub label: String,
    /// AccessKit's role ("Button", "RadioButton", "CheckBox", "Slider", ...).
    pub role: String,
    /// Left, top, width, height in logical pixels from the window's top-left.
    pub rect: [i32; 4],
    /// A radio button's or checkbox's state.
    pub checked: Option<bool>,
    /// A slider's or number field's value.
    pub value: Option<f64>,
}

impl Event {
    /// A reload error, located where the error has a location.
    pub fn reload_failed(what: &'static str, location: Option<&Location>, message: String) -> Event {
        Event::ReloadFailed {
            what,
            file: location.map(|l| l.file.clone()),
            line: location.map(|l| l.line),
            column: location.map(|l| l.column),
            message,
        }
    }
}

/// Where events go: the log, standard output when asked, and the script.
pub struct EventLog {
    /// Write JSON lines to standard output.
    stdout: bool,
    /// Events since the script last took them, with when they happened.
    pending: Vec<(Instant, Event)>,
}

impl EventLog {
    pub fn new(stdout: bool) -> EventLog {
        EventLog { stdout, pending: Vec::new() }
    }

    /// Reports `event`.
    pub fn emit(&mut self, event: Event) {
        match &event {
            Event::ReloadFailed { message, .. } | Event::Failed { message, .. } => log::error!("{message}"),
            Event::Trace { .. } | Event::Frame { .. } | Event::Widgets { .. } => log::debug!("{event:?}"),
            _ => log::info!("{event:?}"),
        }
        if self.stdout {
            // One line, written whole and flushed, so a reader never sees half an event.
            let line = serde_json::to_string(&event).expect("events serialise");
            let mut out = std::io::stdout().lock();
            let _ = writeln!(out, "{line}").and_then(|()| out.flush());
        }
        self.pending.push((Instant::now(), event));
    }

    /// The events since the last call.
    pub fn take(&mut self) -> Vec<(Instant, Event)> {
        std::mem::take(&mut self.pending)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_are_one_json_object_tagged_by_name() {
        let trace = Event::Trace {
            size: [4, 2],
            accumulated: 1,
            accuracy: Accuracy::default(),
            aperture: 0.0,
            focus: 6.0,
            rays: 8,
            mrays_per_s: None,
        };
        assert_eq!(
            serde_json::to_string(&trace).unwrap(),
            r#"{"event":"trace","size":[4,2],"accumulated":1,"accuracy":{"sphere":"lecture","triangle":"cramer","offset":"fixed","samples":1,"depth":5,"fresnel":"schlick","accel":"bvh","quadric":"lecture","torus":"closed","implicit":"sphere-trace","steps":128,"gradient":"fixed","epsilon":5,"omega":16},"aperture":0.0,"focus":6.0,"rays":8,"mrays_per_s":null}"#
        );
        let location = Location::from_span("a.wgsl", "\n\nfn x( {", 8..9);
        let failed =
            serde_json::to_value(Event::reload_failed("shader", Some(&location), "bad".into())).unwrap();
        assert_eq!(failed["event"], "reload_failed");
        assert_eq!((failed["file"].as_str(), failed["line"].as_u64()), (Some("a.wgsl"), Some(3)));
        assert_eq!(serde_json::to_string(&Event::Exit).unwrap(), r#"{"event":"exit"}"#);
    }
}
