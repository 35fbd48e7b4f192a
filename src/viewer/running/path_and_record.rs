//! The running viewer's camera path (add a key at the view, play the path on the clock)
//! and its record control (the view recorded offline on a worker, with progress).

use std::time::{Duration, Instant};

use raysandbox::accuracy::Accuracy;
use raysandbox::renderer::FrameParams;
use raysandbox::snapshot::setup::Prepared;

use super::super::events::Event;
use super::super::recording::{Finished, Recording};
use super::super::view::TimeControl;
use super::Running;

/// How often the panel's progress is refreshed while a recording runs.
pub(super) const RECORD_PROGRESS_EVERY: Duration = Duration::from_millis(250);

impl Running {
    /// Adds a key at the current view (K); the record control's length follows the path.
    pub(super) fn add_camera_key(&mut self) {
        let time = self.path.add(self.view.camera);
        let keys = self.path.keys.len();
        if keys > 1 {
            self.view.record.seconds = self.path.duration();
        }
        self.events.emit(Event::CameraKey { keys, time });
        self.message = Some((format!("camera key {keys} at {time:.2} s"), Instant::now()));
    }

    /// Starts or stops playing the path (L): playing starts the clock again from 0 s.
    pub(super) fn toggle_path(&mut self) {
        if self.path.keys.is_empty() {
            self.message = Some(("no camera keys: K adds one at the current view".into(), Instant::now()));
            return;
        }
        self.path.playing = !self.path.playing;
        if self.path.playing {
            self.time_control(TimeControl::Reset);
            if !self.clock.running() {
                self.time_control(TimeControl::PauseResume);
            }
        }
        self.events.emit(Event::Path { playing: self.path.playing, keys: self.path.keys.len() });
    }

    /// Forgets the keys (the scene file keeps its own until saved).
    pub(super) fn clear_path(&mut self) {
        self.path = Default::default();
        self.events.emit(Event::Path { playing: false, keys: 0 });
    }

    /// While the path plays, the view is the path's camera at the clock's time; past the
    /// last key the clock starts again, so the path loops.
    pub(super) fn follow_path(&mut self) {
        let mut time = self.clock.seconds();
        if self.path.playing && self.path.keys.len() > 1 && time > self.path.duration() {
            self.time_control(TimeControl::Reset);
            time = self.clock.seconds();
        }
        if let Some(camera) = self.path.camera_at(time, &self.view.camera) {
            self.view.change_camera(|c| *c = camera);
        }
    }

    /// Starts recording the current view (V, or the panel's button); a second press
    /// while one runs cancels it.
    pub(super) fn record(&mut self) {
        if let Some(recording) = &self.recording {
            recording.cancel();
            return;
        }
        let settings = self.view.record;
        let prepared = match self.recording_setup() {
            Ok(prepared) => prepared,
            Err(error) => return self.tell_failure("recording", format!("cannot record: {error:#}")),
        };
        let size = prepared.frame.resolution;
        match Recording::start(prepared, settings) {
            Ok(recording) => {
                let path = recording.path.display().to_string();
                self.events.emit(Event::Recording { path: path.clone(), frames: recording.total, size });
                self.message = Some((format!("recording {path}"), Instant::now()));
                self.recording = Some(recording);
            }
            Err(error) => self.tell_failure("recording", format!("cannot record: {error}")),
        }
    }

    /// What the recording draws: the scene as shown (knobs, edits, the view's camera or
    /// the path from 0 s), the shader as built with the panel's parameters, at the image
    /// area's size; a multipass shader from its files.
    fn recording_setup(&self) -> anyhow::Result<Prepared> {
        let format = self.view.record.format;
        let [w, h] = format.frame_size(self.view.image_area.size);
        if let Some(graph) = self.graph.as_ref().filter(|_| self.graph_runs()) {
            return Ok(raysandbox::snapshot::Setup::shader(&graph.path).size(w, h).prepare()?);
        }
        let mut scene = self.scene.clone();
        scene.camera = self.view.camera;
        scene.camera_keys = self.path.keys.clone();
        if !scene.camera_keys.is_empty() {
            scene.camera = raysandbox::camera::keys::camera_at(&scene.camera_keys, 0.0);
        }
        // Each recorded frame is one trace: the window's running mean is not recorded.
        scene.accuracy = Accuracy { progressive: false, ..self.renderer.accuracy() };
        let frame = FrameParams::new(&scene.camera, [w, h])?;
        let shader = Some(self.renderer.base_shader().clone());
        let params = match (self.renderer.params_layout(), &self.params) {
            (Some(layout), Some(values)) => Some(layout.bytes(values)),
            _ => None,
        };
        let (passes, warnings, decisions) = (None, Vec::new(), Vec::new());
        Ok(Prepared { scene, shader, passes, warnings, frame, decisions, params })
    }

    /// Looks at the running recording: tells the user when it ends.
    pub(super) fn poll_recording(&mut self) {
        let Some(finished) = self.recording.as_mut().and_then(Recording::poll) else { return };
        self.recording = None;
        match finished {
            Finished::Done { path, recorded } => {
                let how = if recorded.cancelled { "cancelled: wrote" } else { "recorded" };
                let message = format!("{how} {} frames to {}", recorded.frames, path.display());
                self.tell_saved("recording", &path, message);
            }
            Finished::Failed(error) => {
                self.tell_failure("recording", format!("the recording failed: {error}"))
            }
        }
        self.repaint_now();
    }
}
