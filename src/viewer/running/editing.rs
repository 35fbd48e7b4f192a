//! The code editor's part of [`Running`]: toggling it, compiling its text after a pause
//! in typing, saving, the disk changing under unsaved edits, and quitting with them.

use std::time::Instant;

use super::super::editor::{EditorActions, EditorError};
use super::super::events::Event;
use super::Running;

impl Running {
    /// Ctrl+E or the panel's button: shows or hides the editor.
    pub(super) fn toggle_editor(&mut self) {
        self.editor.toggle();
        let what = if self.editor.open { "opened" } else { "closed" };
        let file = self.editor.path().map(|p| p.display().to_string());
        self.emit_editor(what, file.clone(), true);
        if self.editor.take_just_recovered() {
            self.emit_editor("recovered", file, true);
        }
        self.repaint_now();
    }

    /// Compiles the editor's text once typing has paused, exactly as a save of it would
    /// be: the last good pipeline keeps drawing on an error, which is marked at its line.
    pub(super) fn compile_editor_if_due(&mut self, now: Instant) {
        let Some(text) = self.editor.due(now) else { return };
        if self.graph.is_some() {
            self.editor.error = self.compile_tab(&text);
            let file = self.editor.error.as_ref().map(|e| e.file.clone());
            self.emit_editor("compiled", file, self.editor.error.is_none());
            return;
        }
        self.reload_shader_text(Some(&text));
        self.editor.error = self.reload.shader_error.as_ref().map(|message| {
            let at = self.reload.shader_error_at.as_ref();
            let file = at
                .map(|l| l.file.clone())
                .unwrap_or_else(|| self.editor.path().map(|p| p.display().to_string()).unwrap_or_default());
            EditorError { file, line: at.map(|l| l.line), message: message.clone() }
        });
        let line = self.editor.error.as_ref().and_then(|e| e.line);
        let file = self.editor.error.as_ref().map(|e| e.file.clone());
        self.emit_editor("compiled", file, self.editor.error.is_none());
        if let Some(line) = line {
            log::debug!("editor: error at line {line}");
        }
        self.repaint_now();
    }

    /// Whether a change of the shader's files on disk should reload it: not while the
    /// editor holds unsaved edits that the disk's text would replace (the user chooses).
    pub(super) fn editor_follows_disk(&mut self) -> bool {
        self.editor.disk_changed();
        if self.editor.conflict.is_some() {
            let file = self.editor.path().map(|p| p.display().to_string());
            self.emit_editor("conflict", file, false);
            self.repaint_now();
            return false;
        }
        true
    }

    /// Quitting with unsaved edits asks first; true when the viewer may quit now.
    pub(super) fn may_quit(&mut self) -> bool {
        if !self.editor.is_dirty() {
            // Another tab's unsaved text asks too, shown.
            let Some(tab) = self.dirty_hidden_tab() else { return true };
            self.switch_tab(tab);
        }
        self.editor.open = true;
        self.editor.asking_to_quit = true;
        self.emit_editor("quit_asked", self.editor.path().map(|p| p.display().to_string()), false);
        self.repaint_now();
        false
    }

    /// What the editor asked for this frame.
    pub(super) fn apply_editor(&mut self, actions: EditorActions) {
        if actions.toggle {
            self.toggle_editor();
        }
        if let Some(tab) = actions.tab {
            // The text typed in the tab left is compiled now, not lost to a pause.
            let pending = self.editor.due(Instant::now() + self.editor.pause);
            if let Some(text) = pending {
                self.editor.error = self.compile_tab(&text);
            }
            self.switch_tab(tab);
        }
        if actions.save {
            match self.editor.save() {
                Ok(path) => self.emit_editor("saved", Some(path.display().to_string()), true),
                Err(e) => {
                    self.editor.status = Some(e.clone());
                    self.emit_editor("saved", None, false);
                    if actions.quit {
                        // Nothing lost: a failed save does not quit.
                        self.editor.asking_to_quit = false;
                        return;
                    }
                }
            }
        }
        if actions.took_disk {
            self.reload_shader();
        }
        if actions.quit {
            self.quit_now = true;
            self.window.request_redraw();
        }
        let dirty = self.editor.is_dirty();
        if dirty != self.editor.title_marked {
            self.editor.title_marked = dirty;
            self.window.set_title(&format!(
                "{}{}",
                super::window_title(&self.source),
                self.editor.title_mark()
            ));
        }
    }

    pub(super) fn emit_editor(&mut self, what: &'static str, file: Option<String>, ok: bool) {
        let line = self.editor.error.as_ref().and_then(|e| e.line).filter(|_| what == "compiled");
        self.events.emit(Event::Editor { what, file, line, ok });
    }
}
