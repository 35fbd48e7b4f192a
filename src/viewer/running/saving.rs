//! Saving from the running viewer: the PNG of the view (or of a multipass shader's
//! frame as shown), "save view to scene", and telling the user what was saved or not.

use std::path::Path;
use std::time::Instant;

use raysandbox::accumulation::{self, ACCUMULATION_FORMAT};

use super::super::events::Event;
use super::super::reload::SceneSource;
use super::super::save;
use super::{Running, window_title};

impl Running {
    /// Writes the current view at the image area's full resolution through the headless
    /// path; while accumulating, the running mean the window shows (at the trace size).
    pub(super) fn save_png(&mut self) {
        let image = if self.graph_runs() {
            // A multipass shader's frame cannot be drawn again: its buffers moved on.
            self.compositor
                .shown_texture()
                .ok_or_else(|| anyhow::anyhow!("nothing has been drawn yet"))
                .and_then(|texture| {
                    Ok(raysandbox::gpu::read_texture(&self.gpu, texture, self.compositor.shown_bottom_up())?)
                })
        } else if self.renderer.target_format() == ACCUMULATION_FORMAT {
            self.compositor
                .shown_texture()
                .ok_or_else(|| anyhow::anyhow!("nothing has been traced yet"))
                .and_then(|texture| Ok(accumulation::read_linear(&self.gpu, texture)?.to_rgba8()))
        } else {
            let size = self.view.image_area.size.map(|s| s.max(1));
            save::render_view(&self.gpu, &self.renderer, &self.view.camera, size)
        };
        match image.and_then(|image| Ok((save::write_png(&image)?, image.dimensions()))) {
            Ok((path, (w, h))) => {
                self.tell_saved("png", &path, format!("saved {} ({w}x{h})", path.display()))
            }
            Err(error) => self.tell_failure("png", format!("could not save the PNG: {error:#}")),
        }
    }

    /// Writes the camera and film into the scene file (or a new one for the built-in
    /// scene), which then becomes the scene's source.
    pub(super) fn save_view(&mut self) {
        match save::save_view(&self.source, &self.view.camera, &self.path.keys) {
            Ok(path) => {
                self.source = SceneSource::File(path.clone());
                self.view.home = self.view.camera;
                self.window.set_title(&window_title(&self.source));
                self.editor.title_marked = false; // The editor's mark goes back on next frame.
                self.reload.watch(&self.source);
                self.tell_saved("view", &path, format!("saved the view to {}", path.display()));
            }
            Err(error) => self.tell_failure("view", format!("could not save the view: {error:#}")),
        }
    }

    pub(super) fn tell_saved(&mut self, what: &'static str, path: &Path, message: String) {
        self.events.emit(Event::Saved { what, path: path.display().to_string() });
        self.message = Some((message, Instant::now()));
    }

    pub(super) fn tell_failure(&mut self, what: &'static str, message: String) {
        self.events.emit(Event::Failed { what, message: message.clone() });
        self.message = Some((message, Instant::now()));
    }
}
