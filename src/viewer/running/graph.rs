//! The multipass shader's turn in a frame ([`super::super::multipass::GraphView`]):
//! its trace, its keys, its reloads and its clock. The part of [`Running`] that runs a
//! graph instead of the renderer.

use anyhow::Result;
use winit::event::{ElementState, KeyEvent};
use winit::keyboard::{KeyCode, PhysicalKey};

use std::path::PathBuf;

use raysandbox::dialect::Dialect;
use raysandbox::passes::Source;
use raysandbox::pipeline::DISPLAY_ENCODED_FORMAT;
use raysandbox::renderer::FrameParams;

use super::super::editor::{Editor, EditorError};
use super::super::js_keys::js_key_code;
use super::super::multipass::Part;
use super::Running;

impl Running {
    /// Draws the graph's next frame into the trace target when the image is stale;
    /// returns the size drawn. A new size clears the buffers and restarts `iFrame`.
    pub(super) fn trace_graph_if_stale(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<Option<[u32; 2]>> {
        let size = self.view.trace_size(self.gpu.device.limits().max_texture_dimension_2d);
        let Some(graph) = self.graph.as_mut() else { return Ok(None) };
        let Some(runner) = graph.runner.as_mut() else { return Ok(None) };
        let bottom_up = runner.rows_bottom_up();
        if self.compositor.ensure_targets_as(
            &self.gpu.device,
            &self.renderer,
            size,
            DISPLAY_ENCODED_FORMAT,
            bottom_up,
        ) {
            self.traced = None;
        }
        if runner.size() != size {
            // Shadertoy starts again at a new size: black buffers, frame 0.
            self.clock.frame = 0;
        }
        let key = self.image_key();
        if self.traced.as_ref() == Some(&key) {
            return Ok(None);
        }
        let mut frame = FrameParams::new(&self.view.camera, size)?;
        (frame.time, frame.mouse, frame.mouse_buttons) = self.shader_inputs(size);
        frame.frame_index = self.clock.frame;
        self.site.fill(&mut frame, self.clock.seconds());
        let Some(graph) = self.graph.as_mut() else { return Ok(None) };
        let Some(runner) = graph.runner.as_mut() else { return Ok(None) };
        let timestamps = self.timer.as_mut().and_then(|t| t.begin_passes(runner.kinds().len()));
        self.compositor.trace_graph(&self.gpu, encoder, runner, &frame, &graph.keyboard, timestamps);
        if let Some(timer) = &self.timer {
            timer.resolve(encoder);
        }
        graph.keyboard.frame_done();
        self.accumulated = 1;
        self.traced = Some(key);
        self.clock.frame_drawn();
        Ok(Some(size))
    }

    /// A key event for the graph's keyboard channel; true when the shader takes it (the
    /// viewer's own letter keys then do nothing: the game has them). Escape and the
    /// function keys stay the viewer's.
    pub(super) fn graph_key(&mut self, event: &KeyEvent) -> bool {
        let Some(graph) = self.graph.as_mut().filter(|g| g.reads_keyboard()) else { return false };
        let PhysicalKey::Code(key) = event.physical_key else { return false };
        if key == KeyCode::Escape || (KeyCode::F1..=KeyCode::F35).contains(&key) {
            return false;
        }
        let Some(code) = js_key_code(key) else { return false };
        match event.state {
            ElementState::Pressed => graph.keyboard.key_down(code),
            ElementState::Released => graph.keyboard.key_up(code),
        }
        self.repaint_now();
        true
    }

    /// The window lost the focus: its key releases will not come.
    pub(super) fn graph_focus_lost(&mut self) {
        if let Some(graph) = &mut self.graph {
            graph.keyboard.release_all();
        }
    }

    /// Files of the graph changed: rebuild what they belong to, and watch its files
    /// again (a manifest may name others now).
    pub(super) fn graph_files_changed(&mut self, paths: &[PathBuf]) {
        let paths = self.graph_paths_to_reload(paths);
        let Some(graph) = &mut self.graph else { return };
        graph.files_changed(&self.gpu, &paths, &mut self.events);
        let files = graph.files();
        if files != self.reload.graph_files {
            self.reload.graph_files = files;
            self.reload.watch(&self.source);
        }
        self.repaint_now();
    }

    /// The clock's reset also clears the graph's buffers.
    pub(super) fn graph_reset(&mut self) {
        if let Some(runner) = self.graph.as_mut().and_then(|g| g.runner.as_mut()) {
            runner.reset();
        }
        self.traced = None;
    }
}

/// The editor's tabs of a multipass shader: every text but the one shown, which is
/// [`Running`]'s editor, in the order of [`GraphView::tabs`].
#[derive(Default)]
pub struct Tabs {
    pub parts: Vec<Part>,
    /// The editors, `None` at the one shown.
    pub editors: Vec<Option<Editor>>,
    pub active: usize,
}

impl Running {
    /// Gives the editor a tab for every text of the multipass shader (a JSON export's
    /// are read-only), the Image pass's shown first.
    pub(super) fn open_tabs(&mut self, pause: std::time::Duration) {
        let Some(graph) = &self.graph else { return };
        let mut tabs = Tabs::default();
        for (part, source) in graph.tabs() {
            let mut editor = match source {
                Source::File(path) => Editor::new(Some(path.clone()), Dialect::Shadertoy, ""),
                Source::Text { name, text } => Editor::read_only(
                    name,
                    Dialect::Shadertoy,
                    text,
                    "read-only: a tab of a JSON export (`raysandbox import` writes it as a file to edit)",
                ),
            };
            editor.pause = pause;
            tabs.parts.push(part);
            tabs.editors.push(Some(editor));
        }
        if let Some(first) = tabs.editors.first_mut().and_then(Option::take) {
            self.editor = first;
        }
        self.tabs = tabs;
    }

    /// The tab bar's names, with the unsaved-changes mark, for the editor shown.
    pub(super) fn label_tabs(&mut self) {
        let names: Vec<String> = (0..self.tabs.parts.len())
            .map(|k| {
                let dirty = match &self.tabs.editors[k] {
                    Some(editor) => editor.is_dirty(),
                    None => self.editor.is_dirty(),
                };
                format!("{}{}", self.tabs.parts[k].title(), if dirty { " •" } else { "" })
            })
            .collect();
        self.editor.tabs = names;
        self.editor.active_tab = self.tabs.active;
    }

    /// Shows tab `k` in the editor, open, with the keyboard in its text.
    pub(super) fn switch_tab(&mut self, k: usize) {
        let Some(next) = self.tabs.editors.get_mut(k).and_then(Option::take) else { return };
        let mut shown = std::mem::replace(&mut self.editor, next);
        shown.open = false;
        self.tabs.editors[self.tabs.active] = Some(shown);
        self.tabs.active = k;
        if !self.editor.open {
            self.editor.toggle();
        }
        let file = self.editor.path().map(|p| p.display().to_string());
        self.emit_editor("tab", file, true);
        self.repaint_now();
    }

    /// The part of the multipass shader the shown editor edits.
    pub(super) fn shown_part(&self) -> Option<Part> {
        self.tabs.parts.get(self.tabs.active).copied()
    }

    /// Every editor not shown: their recoveries, compiles and questions go on.
    pub(super) fn hidden_editors(&mut self) -> impl Iterator<Item = &mut Editor> {
        self.tabs.editors.iter_mut().flatten()
    }

    /// The tab whose editor has unsaved text, if any besides the shown one.
    pub(super) fn dirty_hidden_tab(&self) -> Option<usize> {
        self.tabs.editors.iter().position(|e| e.as_ref().is_some_and(Editor::is_dirty))
    }

    /// Compiles the shown editor's text into the multipass shader (its tab's pass, or
    /// Common and every pass): what a save of it would do, the disk untouched.
    pub(super) fn compile_tab(&mut self, text: &str) -> Option<EditorError> {
        let part = self.shown_part()?;
        let path = self.editor.path()?.to_path_buf();
        let graph = self.graph.as_mut()?;
        let result = graph.compile_text(&self.gpu, part, &path, text, &mut self.events);
        self.repaint_now();
        result.err().map(|(message, at)| EditorError {
            file: at.as_ref().map_or_else(|| path.display().to_string(), |l| l.file.clone()),
            line: at.map(|l| l.line),
            message,
        })
    }

    /// Drops from `paths` the files whose editor keeps unsaved edits the disk would
    /// replace (the user chooses, as for a shader of one file).
    pub(super) fn graph_paths_to_reload(&mut self, paths: &[PathBuf]) -> Vec<PathBuf> {
        let mut kept = Vec::new();
        for path in paths {
            let key = super::super::reload::watch_key(path);
            let same = |e: &Editor| e.path().is_some_and(|p| super::super::reload::watch_key(p) == key);
            let mut conflict = false;
            for editor in std::iter::once(&mut self.editor).chain(self.tabs.editors.iter_mut().flatten()) {
                if same(editor) {
                    editor.disk_changed();
                    conflict |= editor.conflict.is_some();
                }
            }
            if !conflict {
                kept.push(path.clone());
            }
        }
        kept
    }
}
