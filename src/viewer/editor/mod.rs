//! The code editor over the image (Ctrl+E), as on GLSL Sandbox: the running shader's
//! main file with syntax highlighting and line numbers, compiled as you type after a
//! pause, errors marked at their line, and saves that never lose an edit. The file on
//! disk stays the source of truth: saving writes it atomically, and a change on disk
//! while there are unsaved edits is the user's choice, never a silent overwrite. Unsaved
//! text is also kept in a recovery file ([`recovery`]) until it is saved or discarded,
//! so that not even the process dying loses it.

pub mod highlight;
pub mod recovery;
pub mod save;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use raysandbox::dialect::Dialect;

/// The pause in typing after which the text is compiled (GLSL Sandbox's 500 ms).
pub const COMPILE_PAUSE: Duration = Duration::from_millis(500);

/// The id of the editor's text field (the editor benchmark focuses it).
pub fn text_id() -> egui::Id {
    egui::Id::unique("raysandbox editor text")
}

/// An error the last compile of the editor's text gave.
#[derive(Clone, Debug, PartialEq)]
pub struct EditorError {
    /// The file it is in: the edited one, or an include.
    pub file: String,
    /// 1-based line in that file, when located.
    pub line: Option<usize>,
    pub message: String,
}

/// What the user asked the editor for this frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EditorActions {
    /// Write the text to disk.
    pub save: bool,
    /// Quit (answered the unsaved-changes question): after saving when `save` is set.
    pub quit: bool,
    /// The text changed.
    pub edited: bool,
    /// The conflict was decided: the disk's text was taken.
    pub took_disk: bool,
    /// Ctrl+E: show or hide the editor.
    pub toggle: bool,
    /// A tab was clicked: show that one ([`Editor::tabs`]).
    pub tab: Option<usize>,
}

/// The editor's state.
pub struct Editor {
    /// Shown.
    pub open: bool,
    /// The file edited; `None` for the embedded built-in shader.
    path: Option<PathBuf>,
    name: String,
    read_only: bool,
    dialect: Dialect,
    /// The text being edited (`\n` line breaks).
    pub text: String,
    /// The file's text as last read or written (its own line breaks).
    disk: String,
    /// `disk` with `\n` line breaks, to compare with `text`.
    disk_lf: String,
    /// The window title shows the unsaved-changes mark.
    pub title_marked: bool,
    crlf: bool,
    /// The file starts with a byte-order mark: kept on save, never shown.
    bom: bool,
    /// The last edit, while a compile is pending.
    edited_at: Option<Instant>,
    /// How long typing must pause before a compile.
    pub pause: Duration,
    /// The last compile's error.
    pub error: Option<EditorError>,
    /// The disk's text, when it changed while there were unsaved edits.
    pub conflict: Option<String>,
    /// Quitting waits for the user's answer about unsaved changes.
    pub asking_to_quit: bool,
    /// The find bar's text, while it is open.
    find: Option<String>,
    /// The find bar was just opened: its field takes the keyboard.
    focus_find: bool,
    /// A message for the status line (saved, cannot save).
    pub status: Option<String>,
    loaded: bool,
    /// Where recovery files are kept; `None` without a home directory (no recovery).
    recovery_dir: Option<PathBuf>,
    /// When the buffer is next written to (or removed from) its recovery file.
    recovery_due: Option<Instant>,
    /// The text came back from a recovery file: the notice above the text says so.
    pub recovered: Option<String>,
    /// The recovery happened at the last [`Editor::toggle`] (for the one event).
    just_recovered: bool,
    /// The keyboard goes to the text on the next frame (Ctrl+E).
    focus_text: bool,
    /// The tabs of a shader of several files, shown above the text (their names, with
    /// their unsaved-changes marks), and which is this one; empty for one file.
    pub tabs: Vec<String>,
    pub active_tab: usize,
    /// What the status line says of a read-only text.
    read_only_note: String,
}

impl Editor {
    /// An editor for `path` (the running shader's main file), read-only when it is the
    /// embedded built-in shader (`path` is `None`: `text` is its source).
    pub fn new(path: Option<PathBuf>, dialect: Dialect, embedded_text: &str) -> Editor {
        let name =
            path.as_ref().map_or("built-in shader (read-only)".to_string(), |p| p.display().to_string());
        Editor {
            open: false,
            read_only: path.is_none(),
            path,
            name,
            dialect,
            text: embedded_text.to_string(),
            disk: embedded_text.to_string(),
            disk_lf: embedded_text.to_string(),
            title_marked: false,
            crlf: false,
            bom: false,
            edited_at: None,
            pause: COMPILE_PAUSE,
            error: None,
            conflict: None,
            asking_to_quit: false,
            find: None,
            focus_find: false,
            status: None,
            loaded: false,
            recovery_dir: recovery::directory(),
            recovery_due: None,
            recovered: None,
            just_recovered: false,
            focus_text: false,
            tabs: Vec::new(),
            active_tab: 0,
            read_only_note: "read-only: run from the source tree to edit shaders/raytrace.wgsl".to_string(),
        }
    }

    /// A read-only editor of `text`, named `name`, whose status line says `note` (a
    /// JSON export's tab, which has no file).
    pub fn read_only(name: &str, dialect: Dialect, text: &str, note: &str) -> Editor {
        Editor {
            name: name.to_string(),
            read_only_note: note.to_string(),
            ..Editor::new(None, dialect, text)
        }
    }

    /// This editor with its recovery files in `dir` (tests).
    #[cfg(test)]
    fn with_recovery_dir(self, dir: &Path) -> Editor {
        Editor { recovery_dir: Some(dir.to_path_buf()), ..self }
    }

    /// Keeps no recovery file (a benchmark's scripted edits).
    pub fn without_recovery(&mut self) {
        self.recovery_dir = None;
    }

    /// Whether the edited file has unsaved text from an earlier run in its recovery file.
    pub fn has_recovery(&self) -> bool {
        match (&self.recovery_dir, &self.path) {
            (Some(dir), Some(path)) if !self.read_only => recovery::read(dir, path).is_some(),
            _ => false,
        }
    }

    /// The edited file.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Shows it with the keyboard in the text, or hides it; the first show reads the
    /// file and takes back the text of a recovery file.
    pub fn toggle(&mut self) {
        self.open = !self.open;
        self.focus_text = self.open;
        if self.open && !self.loaded {
            self.reload_from_disk();
            self.take_recovery();
        }
    }

    /// Puts the recovery file's text, if there is one and it differs from the file's,
    /// into the editor as unsaved edits (compiled at once); a recovery that matches the
    /// file is stale and goes.
    fn take_recovery(&mut self) {
        let (Some(dir), Some(path)) = (self.recovery_dir.clone(), self.path.clone()) else { return };
        if !self.loaded || self.read_only {
            return;
        }
        let Some(found) = recovery::read(&dir, &path) else { return };
        if found.text == self.disk_lf {
            let _ = recovery::remove(&dir, &path);
            return;
        }
        let changed = recovery::text_hash(self.disk.as_bytes()) != found.base_hash;
        self.recovered = Some(format!(
            "Unsaved text from {} was recovered: the viewer did not close cleanly.{} Save to keep it.",
            found.age(),
            if changed { " The file has changed on disk since." } else { "" }
        ));
        self.text = found.text;
        self.edited_at = Some(Instant::now() - self.pause);
        self.just_recovered = true;
    }

    /// Whether the last [`Editor::toggle`] took text back from a recovery file (once).
    pub fn take_just_recovered(&mut self) -> bool {
        std::mem::take(&mut self.just_recovered)
    }

    /// Writes the unsaved text to its recovery file once [`recovery::RECOVERY_DELAY`]
    /// has passed since the last change, or removes the file when nothing is unsaved.
    pub fn write_recovery_if_due(&mut self, now: Instant) {
        if self.recovery_due.is_none_or(|at| now < at) {
            return;
        }
        self.recovery_due = None;
        let (Some(dir), Some(path)) = (&self.recovery_dir, &self.path) else { return };
        let result = if self.is_dirty() {
            recovery::write(dir, path, recovery::text_hash(self.disk.as_bytes()), &self.text)
        } else {
            recovery::remove(dir, path)
        };
        if let Err(e) = result {
            self.status = Some(format!("cannot write the recovery file in {}: {e}", dir.display()));
        }
    }

    /// Forgets the recovery file: the text was saved, or its loss was chosen.
    pub fn discard_recovery(&mut self) {
        self.recovery_due = None;
        self.recovered = None;
        if let (Some(dir), Some(path)) = (&self.recovery_dir, &self.path) {
            let _ = recovery::remove(dir, path);
        }
    }

    /// Whether the text differs from the file.
    pub fn is_dirty(&self) -> bool {
        self.loaded && !self.read_only && self.text != self.disk_lf
    }

    /// Reads the file into the editor (losing unsaved edits: callers ask first).
    fn reload_from_disk(&mut self) {
        let Some(path) = &self.path else {
            self.loaded = true;
            return;
        };
        match raysandbox::files::read_text_as_stored(path, raysandbox::shader::MAX_SHADER_FILE_BYTES) {
            Ok(text) => {
                self.crlf = save::uses_crlf(&text);
                self.bom = text.starts_with(raysandbox::files::BOM);
                let shown = text.strip_prefix(raysandbox::files::BOM).unwrap_or(&text);
                self.text = shown.replace("\r\n", "\n");
                self.disk_lf = self.text.clone();
                self.disk = text;
                self.loaded = true;
                self.conflict = None;
            }
            Err(e) => self.status = Some(format!("cannot read {}: {e}", path.display())),
        }
    }

    /// The file changed on disk (a save elsewhere, or ours). Without unsaved edits the
    /// editor follows it; with them the user chooses. True when the editor took the
    /// disk's text.
    pub fn disk_changed(&mut self) -> bool {
        let Some(path) = &self.path else { return false };
        if !self.loaded {
            return false;
        }
        let Ok(now) = raysandbox::files::read_text_as_stored(path, raysandbox::shader::MAX_SHADER_FILE_BYTES)
        else {
            return false; // Gone for a moment (a save by rename); the next event tells.
        };
        if now == self.disk {
            return false; // Our own save, or nothing new.
        }
        if self.is_dirty() {
            self.conflict = Some(now);
            false
        } else {
            self.reload_from_disk();
            true
        }
    }

    /// The text to compile, once typing paused for [`Editor::pause`].
    pub fn due(&mut self, now: Instant) -> Option<String> {
        let at = self.edited_at?;
        if now.duration_since(at) < self.pause {
            return None;
        }
        self.edited_at = None;
        Some(self.text.clone())
    }

    /// When the pending compile or recovery write is due, to wake the event loop then.
    pub fn due_at(&self) -> Option<Instant> {
        [self.edited_at.map(|at| at + self.pause), self.recovery_due].into_iter().flatten().min()
    }

    /// Writes the text to the file atomically, in its line endings.
    pub fn save(&mut self) -> Result<PathBuf, String> {
        let path = self.path.clone().filter(|_| !self.read_only).ok_or("the built-in shader is read-only")?;
        if !self.loaded {
            // The file was never read into the editor: its text is not the file's.
            return Err(format!("{} is not open in the editor", path.display()));
        }
        let mut contents = save::with_line_endings(&self.text, self.crlf);
        if self.bom {
            contents.insert(0, raysandbox::files::BOM);
        }
        save::write_atomically(&path, &contents)
            .map_err(|e| format!("cannot save {}: {e}", path.display()))?;
        self.disk = contents;
        self.disk_lf = self.text.clone();
        self.conflict = None;
        self.discard_recovery();
        self.status = Some(format!("saved {}", path.display()));
        Ok(path)
    }

    /// The window title's mark of unsaved changes.
    pub fn title_mark(&self) -> &'static str {
        if self.is_dirty() { " — unsaved changes" } else { "" }
    }

    /// Draws the editor beside the image (a right panel), or over it, translucent, when
    /// beside it would leave the image less than half the window (GLSL Sandbox's
    /// layout); the conflict and quit questions; and its shortcuts (Ctrl+E, Ctrl+S,
    /// Ctrl+F). `panel_width` is the side panel's width in points (0 when hidden).
    pub fn ui(&mut self, ui: &mut egui::Ui, panel_width: f32) -> EditorActions {
        let mut actions = EditorActions::default();
        let shortcut = |key| egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, key);
        if ui.input_mut(|i| i.consume_shortcut(&shortcut(egui::Key::E))) {
            // Open but with the keyboard on the view (after Esc, or a click on the
            // image): the keyboard goes back to the text. Otherwise show or hide.
            if self.open && !ui.memory(|m| m.has_focus(text_id())) {
                self.focus_text = true;
            } else {
                actions.toggle = true;
                // Hidden, the text gives the keyboard back at once: egui would keep it
                // focused to the end of the next frame, and swallow the next key.
                ui.memory_mut(|m| m.surrender_focus(text_id()));
            }
        }
        // Only what the editor shows is saved: Ctrl+S with it closed is left to others.
        if self.open && ui.input_mut(|i| i.consume_shortcut(&shortcut(egui::Key::S))) {
            actions.save = true;
        }
        if ui.input_mut(|i| i.consume_shortcut(&shortcut(egui::Key::F))) && self.open {
            // A new search: the field starts empty, with the keyboard.
            self.find = Some(String::new());
            self.focus_find = true;
        }
        self.questions(ui.ctx(), &mut actions);
        if !self.open {
            return actions;
        }
        let window = ui.available_width();
        let max_width = (window * 0.6).max(200.0);
        let width = (window * 0.45).clamp(200.0, max_width);
        if window - panel_width - width >= 0.5 * window {
            egui::Panel::right("raysandbox editor")
                .resizable(true)
                .default_size(width)
                .size_range(200.0..=max_width)
                .show(ui, |ui| self.contents(ui, &mut actions, false));
        } else {
            // Over the image: the editor's own area, so the image keeps its size.
            let rect = ui.available_rect_before_wrap();
            let width = (window * 0.5).clamp(200.0, window - panel_width).max(120.0);
            let area = egui::Rect::from_min_max(egui::pos2(rect.right() - width, rect.top()), rect.max);
            // A window without a title bar, fixed to that rectangle: its contents scroll
            // inside it instead of widening it over the panel.
            egui::Window::new("editor over the image")
                .id(egui::Id::unique("raysandbox editor over the image"))
                .title_bar(false)
                .resizable(false)
                .collapsible(false)
                .fixed_rect(area)
                .frame(egui::Frame::new().fill(egui::Color32::from_black_alpha(170)).inner_margin(6.0))
                .show(ui.ctx(), |ui| self.contents(ui, &mut actions, true));
        }
        actions
    }

    /// The editor's contents; `over_image`: drawn over the image, the text without its
    /// own opaque background.
    fn contents(&mut self, ui: &mut egui::Ui, actions: &mut EditorActions, over_image: bool) {
        if let Some(notice) = self.recovered.clone() {
            ui.horizontal_wrapped(|ui| {
                ui.colored_label(egui::Color32::from_rgb(255, 200, 90), notice);
                if ui.button("discard it").clicked() {
                    self.discard_recovery();
                    self.reload_from_disk();
                    actions.took_disk = true;
                }
            });
        }
        if !self.tabs.is_empty() {
            ui.horizontal_wrapped(|ui| {
                for (k, name) in self.tabs.iter().enumerate() {
                    if ui.selectable_label(k == self.active_tab, name).clicked() && k != self.active_tab {
                        actions.tab = Some(k);
                    }
                }
            });
        }
        ui.horizontal(|ui| {
            if !self.read_only && ui.button("save (Ctrl+S)").clicked() {
                actions.save = true;
            }
            if ui.button("find (Ctrl+F)").clicked() {
                self.find = Some(self.find.take().unwrap_or_default());
                self.focus_find = true;
            }
            // The name last, cut to the width left: a long path must not widen the editor.
            let dirty = if self.is_dirty() { " •" } else { "" };
            ui.add(
                egui::Label::new(egui::RichText::new(format!("{}{dirty}", self.name)).strong()).truncate(),
            )
            .on_hover_text(&self.name);
        });
        let editor_id = text_id();
        if let Some(query) = &mut self.find {
            let mut next = false;
            ui.horizontal(|ui| {
                ui.label("find");
                // Focused before it runs, so that keys typed in the frame of Ctrl+F land in it.
                let find_id = egui::Id::unique("raysandbox editor find");
                if std::mem::take(&mut self.focus_find) {
                    ui.memory_mut(|m| m.request_focus(find_id));
                }
                let field = ui.add(egui::TextEdit::singleline(query).id(find_id));
                next |= field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                next |= ui.button("next").clicked();
            });
            if next && !query.is_empty() {
                // The Enter that asked for it must not reach the editor it focuses.
                ui.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Enter));
                find_next(ui.ctx(), editor_id, &self.text, query);
            }
        }
        let status_height = 2.5 * ui.text_style_height(&egui::TextStyle::Body);
        egui::ScrollArea::both()
            .auto_shrink([false, false])
            .max_height(ui.available_height() - status_height)
            .show(ui, |ui| {
                ui.horizontal_top(|ui| {
                    self.gutter(ui);
                    let language = highlight::language(self.dialect);
                    let mut layouter = |ui: &egui::Ui, text: &dyn egui::TextBuffer, _wrap: f32| {
                        // Highlighting reads egui's memory: not inside the fonts' lock.
                        let job = highlight::layout(ui, text.as_str(), language);
                        ui.fonts_mut(|f| f.layout_job(job))
                    };
                    let mut edit = egui::TextEdit::multiline(&mut self.text).id(editor_id).code_editor();
                    if over_image {
                        // The area's translucent fill shows through.
                        edit = edit.background_color(egui::Color32::TRANSPARENT);
                    }
                    let response = ui.add(
                        edit.lock_focus(true)
                            .interactive(!self.read_only)
                            .desired_width(f32::INFINITY)
                            .desired_rows(40)
                            .layouter(&mut layouter),
                    );
                    // Asked for once the widget is in this frame: a request made before
                    // `ui.add` was dropped again inside it (seen with egui 0.37).
                    if std::mem::take(&mut self.focus_text) {
                        response.request_focus();
                    }
                    if response.changed() {
                        self.edited_at = Some(Instant::now());
                        self.recovery_due = Some(Instant::now() + recovery::RECOVERY_DELAY);
                        self.status = None;
                        actions.edited = true;
                    }
                });
            });
        ui.separator();
        match (&self.error, &self.status) {
            (Some(e), _) => {
                let at = e.line.map(|l| format!(":{l}")).unwrap_or_default();
                let first = e.message.lines().next().unwrap_or("");
                ui.colored_label(egui::Color32::from_rgb(255, 120, 100), format!("{}{at}: {first}", e.file))
                    .on_hover_text(&e.message);
            }
            (None, Some(status)) => {
                ui.label(status);
            }
            (None, None) if self.read_only => {
                ui.label(&self.read_only_note);
            }
            (None, None) => {
                ui.label(if self.is_dirty() { "unsaved changes (compiled as you type)" } else { "saved" });
            }
        }
    }

    /// Line numbers, the error's line in red with the message on hover.
    fn gutter(&self, ui: &mut egui::Ui) {
        let lines = self.text.split('\n').count().max(1);
        let width = lines.to_string().len();
        let font = egui::TextStyle::Monospace.resolve(ui.style());
        let dim = ui.visuals().weak_text_color();
        let error_line = self.error.as_ref().filter(|e| self.is_own_file(&e.file)).and_then(|e| e.line);
        let mut job = egui::text::LayoutJob::default();
        for n in 1..=lines {
            let colour = if Some(n) == error_line { egui::Color32::from_rgb(255, 80, 60) } else { dim };
            let mark = if Some(n) == error_line { "●" } else { " " };
            job.append(&format!("{mark}{n:>width$}\n"), 0.0, egui::TextFormat::simple(font.clone(), colour));
        }
        let response = ui.add(egui::Label::new(job).selectable(false));
        if let Some(error) = self.error.as_ref().filter(|_| error_line.is_some()) {
            response.on_hover_text(&error.message);
        }
    }

    /// Whether an error's file name is the edited file.
    fn is_own_file(&self, file: &str) -> bool {
        self.path.as_ref().is_some_and(|p| Path::new(file) == p.as_path() || p.ends_with(file))
    }

    /// The conflict and the unsaved-changes question, as modal windows.
    fn questions(&mut self, ctx: &egui::Context, actions: &mut EditorActions) {
        if self.conflict.is_some() {
            egui::Window::new("the file changed on disk")
                .collapsible(false)
                .resizable(false)
                .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
                .show(ctx, |ui| {
                    ui.label(format!("{} changed on disk while the editor has unsaved changes.", self.name));
                    ui.horizontal(|ui| {
                        if ui.button("keep my text").clicked() {
                            // The disk's version is what a save will replace.
                            self.disk = self.conflict.take().unwrap_or_default();
                            let shown = self.disk.strip_prefix(raysandbox::files::BOM).unwrap_or(&self.disk);
                            self.disk_lf = shown.replace("\r\n", "\n");
                        }
                        if ui.button("take the disk's text").clicked() {
                            self.reload_from_disk();
                            self.discard_recovery();
                            actions.took_disk = true;
                        }
                    });
                });
        }
        if self.asking_to_quit {
            egui::Window::new("unsaved changes")
                .collapsible(false)
                .resizable(false)
                .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
                .show(ctx, |ui| {
                    ui.label(format!("{} has unsaved changes.", self.name));
                    ui.horizontal(|ui| {
                        if ui.button("save and quit").clicked() {
                            actions.save = true;
                            actions.quit = true;
                        }
                        if ui.button("quit without saving").clicked() {
                            self.discard_recovery();
                            actions.quit = true;
                        }
                        if ui.button("cancel").clicked() {
                            self.asking_to_quit = false;
                        }
                    });
                });
        }
    }
}

/// Selects the next occurrence of `query` after the cursor (wrapping around).
fn find_next(ctx: &egui::Context, id: egui::Id, text: &str, query: &str) {
    let mut state = egui::text_edit::TextEditState::load(ctx, id).unwrap_or_default();
    let from: usize = state.cursor.char_range().map_or(0, |r| r.primary.index.max(r.secondary.index).into());
    let byte_from = text.char_indices().nth(from).map_or(text.len(), |(b, _)| b);
    let found = text[byte_from..].find(query).map(|b| b + byte_from).or_else(|| text.find(query));
    if let Some(byte) = found {
        let start = text[..byte].chars().count();
        let end = start + query.chars().count();
        let range =
            egui::text::CCursorRange::two(egui::text::CCursor::new(start), egui::text::CCursor::new(end));
        state.cursor.set_char_range(Some(range));
        state.store(ctx, id);
        ctx.memory_mut(|m| m.request_focus(id));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn editor_on(text: &str) -> (tempfile::TempDir, PathBuf, Editor) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.frag");
        std::fs::write(&path, text).unwrap();
        // Recovery files in the test's own directory, never the user's.
        let editor = Editor::new(Some(path.clone()), Dialect::GlslSandbox, "")
            .with_recovery_dir(&dir.path().join("state"));
        (dir, path, editor)
    }

    /// An editor that never showed the file cannot write it: its text is not the file's.
    #[test]
    fn saving_before_the_file_was_read_writes_nothing() {
        let (_dir, path, mut editor) = editor_on("void main() {}\n");
        assert!(editor.save().is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "void main() {}\n");
        assert!(!editor.is_dirty());
    }

    #[test]
    fn the_disk_is_followed_without_edits_and_asked_about_with_them() {
        let (_dir, path, mut editor) = editor_on("a\r\nb\r\n");
        editor.toggle();
        assert_eq!(editor.text, "a\nb\n");
        std::fs::write(&path, "c\r\n").unwrap();
        assert!(editor.disk_changed(), "no edits: follows the disk");
        assert_eq!(editor.text, "c\n");
        editor.text.push_str("mine\n");
        assert!(editor.is_dirty());
        std::fs::write(&path, "theirs\r\n").unwrap();
        assert!(!editor.disk_changed());
        assert_eq!(editor.conflict.as_deref(), Some("theirs\r\n"));
        assert_eq!(editor.text, "c\nmine\n", "the edits stay");
        editor.save().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "c\r\nmine\r\n", "CRLF kept");
        assert!(!editor.is_dirty() && editor.conflict.is_none());
    }

    /// A byte-order mark is not shown, is no unsaved change, and is written back.
    #[test]
    fn a_byte_order_mark_is_kept_on_save_and_never_shown() {
        let (_dir, path, mut editor) = editor_on("\u{feff}void main() {}\r\n");
        editor.toggle();
        assert_eq!(editor.text, "void main() {}\n");
        assert!(!editor.is_dirty());
        editor.text.insert_str(0, "// mine\n");
        editor.save().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "\u{feff}// mine\r\nvoid main() {}\r\n");
        assert!(!editor.disk_changed(), "our own save is no change on disk");
        assert!(!editor.is_dirty());
    }

    /// Unsaved text reaches the recovery file after the delay, comes back in a new
    /// editor on the same file (unsaved, to compile), and goes on save.
    #[test]
    fn unsaved_text_is_recovered_by_the_next_editor_and_saving_removes_it() {
        let (dir, path, mut editor) = editor_on("void main() {}\n");
        let store = dir.path().join("state");
        editor.toggle();
        editor.text.push_str("// typed\n");
        let changed = Instant::now();
        editor.recovery_due = Some(changed + recovery::RECOVERY_DELAY);
        editor.write_recovery_if_due(changed);
        assert!(recovery::read(&store, &path).is_none(), "not before the delay");
        editor.write_recovery_if_due(changed + recovery::RECOVERY_DELAY);
        assert_eq!(recovery::read(&store, &path).unwrap().text, "void main() {}\n// typed\n");
        // The process dies here; a new viewer opens the file.
        let mut next = Editor::new(Some(path.clone()), Dialect::GlslSandbox, "").with_recovery_dir(&store);
        assert!(next.has_recovery());
        next.toggle();
        assert_eq!(next.text, "void main() {}\n// typed\n");
        assert!(next.is_dirty() && next.recovered.is_some());
        assert!(next.due(Instant::now()).is_some(), "the recovered text compiles at once");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "void main() {}\n", "the file is untouched");
        next.save().unwrap();
        assert!(!next.has_recovery() && next.recovered.is_none());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "void main() {}\n// typed\n");
    }

    /// Undoing back to the file's text removes the recovery at the next write; one that
    /// equals the file is stale and not offered.
    #[test]
    fn a_recovery_equal_to_the_file_is_not_offered() {
        let (dir, path, mut editor) = editor_on("same\n");
        let store = dir.path().join("state");
        editor.toggle();
        recovery::write(&store, &path, 0, "same\n").unwrap();
        let mut next = Editor::new(Some(path.clone()), Dialect::GlslSandbox, "").with_recovery_dir(&store);
        next.toggle();
        assert!(next.recovered.is_none() && !next.is_dirty());
        assert!(!next.has_recovery(), "the stale file is gone");
        editor.text.push('x');
        editor.recovery_due = Some(Instant::now());
        editor.write_recovery_if_due(Instant::now());
        assert!(editor.has_recovery());
        editor.text.pop();
        editor.recovery_due = Some(Instant::now());
        editor.write_recovery_if_due(Instant::now());
        assert!(!editor.has_recovery(), "nothing unsaved: nothing kept");
    }

    #[test]
    fn the_embedded_shader_is_read_only() {
        let mut editor = Editor::new(None, Dialect::Wgsl, "fn main_image() {}");
        editor.toggle();
        editor.text.push('x');
        assert!(!editor.is_dirty(), "nothing to save");
        assert!(editor.save().is_err());
    }
}
