//! The panel's camera path and record sections: keys, play, and the record control with
//! its progress.

use super::recording::{RecordFormat, RecordSettings};

/// The camera path, as the panel shows it.
pub struct PathStatus {
    pub keys: usize,
    /// The last key's time.
    pub duration: f64,
    pub playing: bool,
}

/// What the path's buttons asked for.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathActions {
    pub add_key: bool,
    pub play: bool,
    pub clear: bool,
}

/// The camera path: how many keys and how long, add a key, play, clear.
pub fn path_ui(ui: &mut egui::Ui, path: &PathStatus) -> PathActions {
    let mut actions = PathActions::default();
    let summary = match path.keys {
        0 => "camera path: no keys".to_string(),
        1 => "camera path: 1 key".to_string(),
        n => format!("camera path: {n} keys over {:.2} s", path.duration),
    };
    ui.label(summary);
    ui.horizontal_wrapped(|ui| {
        actions.add_key =
            ui.button("add key (K)").on_hover_text("a key at the current view, 2 s after the last").clicked();
        let play = if path.playing { "stop path (L)" } else { "play path (L)" };
        actions.play = ui.add_enabled(path.keys > 0, egui::Button::new(play)).clicked();
        actions.clear = ui.add_enabled(path.keys > 0, egui::Button::new("clear keys")).clicked();
    });
    actions
}

/// The record control: format, length and frame rate, then the button, or the progress
/// and a cancel button while a recording runs. `path_seconds` is the camera path's
/// length, offered as the recording's. True when the button (record, or cancel) was
/// clicked.
pub fn record_ui(
    ui: &mut egui::Ui,
    settings: &mut RecordSettings,
    recording: Option<(u32, u32)>,
    path_seconds: f64,
) -> bool {
    if let Some((done, total)) = recording {
        let fraction = done as f32 / total.max(1) as f32;
        let text = match done {
            // The worker builds its own pipeline before the first frame.
            0 => "recording: building the pipeline".to_string(),
            _ => format!("recording: {done} of {total} frames"),
        };
        ui.add(egui::ProgressBar::new(fraction).text(text));
        return ui.button("cancel recording (V)").clicked();
    }
    ui.horizontal(|ui| {
        egui::ComboBox::from_id_salt("record format").selected_text(settings.format.label()).show_ui(
            ui,
            |ui| {
                for format in RecordFormat::ALL {
                    ui.selectable_value(&mut settings.format, format, format.label());
                }
            },
        );
        ui.add(egui::DragValue::new(&mut settings.seconds).range(0.05..=3600.0).speed(0.1).suffix(" s"));
        ui.add(egui::DragValue::new(&mut settings.fps).range(1.0..=240.0).speed(1.0).suffix(" fps"));
    });
    ui.horizontal(|ui| {
        let record = ui
            .button("record (V)")
            .on_hover_text("records the view offline from 0 s, frame by frame, into the working folder")
            .clicked();
        if path_seconds > 0.0 && ui.button("length of the path").clicked() {
            settings.seconds = path_seconds;
        }
        record
    })
    .inner
}
