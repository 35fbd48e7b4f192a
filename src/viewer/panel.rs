//! The egui side panel beside the image (camera, film, accuracy, parameters, clock,
//! status) and the error overlay over the image. The panel only reports what the user
//! asked for ([`PanelActions`]); the viewer applies it.

use super::live_lines::LiveLines;
use super::record_panel::{PathActions, PathStatus};
use std::time::{Duration, Instant};

use raysandbox::accuracy::{Accuracy, Knob, Widget};
use raysandbox::auto::{AutoKnobs, Decision};
use raysandbox::camera::Camera;
use raysandbox::gpu::Gpu;
use raysandbox::params::{ParamKind, ParamValues, ParamsLayout};
use raysandbox::scene::{Material, Scene};

use super::selection::{self, Selection};
use super::stats::{GpuTimer, Stats};
use super::view::{Clock, RENDER_SCALE_RANGE, TimeControl, ViewState};

/// The panel's width when the viewer opens, in points.
const DEFAULT_WIDTH: f32 = 300.0;

/// What the panel asked for this frame.
#[derive(Default)]
pub struct PanelActions {
    /// The camera or film was edited (or the aspect lock toggled).
    pub draft_changed: bool,
    pub params_changed: bool,
    pub accuracy: Option<(Accuracy, AutoKnobs)>,
    /// The selected object's material was edited.
    pub material_changed: bool,
    pub accumulate_changed: bool,
    pub time: Option<TimeControl>,
    pub reset: bool,
    /// Arm click-to-focus.
    pub pick_focus: bool,
    pub save_png: bool,
    pub save_view: bool,
    /// Show or hide the code editor.
    pub toggle_editor: bool,
    /// Add a camera key at the view; play or stop the path; forget the keys.
    pub path: PathActions,
    /// Start recording (or cancel the recording running).
    pub record: bool,
    /// Turn the ray inspector's mode on or off.
    pub toggle_inspect: bool,
}

/// What the status section shows.
pub struct Status<'a> {
    pub accuracy: Accuracy,
    /// The shader can accumulate frames (it declares the `PROGRESSIVE` knob).
    pub can_accumulate: bool,
    pub accumulated: u32,
    /// The frame rate, the traces and the clock, as last refreshed.
    pub live: &'a LiveLines,
    pub gpu: &'a Gpu,
    pub message: &'a Option<(String, Instant)>,
    pub clock: &'a Clock,
    /// A scene file is loading on the loader thread.
    pub loading: bool,
    /// The scene's BVH: nodes, depth, build time.
    pub bvh: &'a raysandbox::gpu_scene::GpuBvh,
    /// How the running pipeline came to be: what it is specialised for, its build.
    pub pipeline: raysandbox::renderer::PipelineBuild,
    /// The shader is the built-in ray tracer (it declares the `HAS_*` features).
    pub specialisable: bool,
    /// The knobs that follow `auto`, and its decisions with their reasons.
    pub auto: AutoKnobs,
    pub decisions: &'a [Decision],
    /// A multipass shader's passes (one line each) and its warnings, when one runs.
    pub passes: Option<(Vec<String>, &'a [String])>,
    pub path: PathStatus,
    /// Frames written and to write, while a recording runs.
    pub recording: Option<(u32, u32)>,
}

/// The colour of error text in the overlay.
const ERROR_COLOR: egui::Color32 = egui::Color32::from_rgb(255, 120, 100);

/// The selected object and an editable copy of its material.
pub struct Selected<'a> {
    pub scene: &'a Scene,
    pub selection: Selection,
    pub material: &'a mut Material,
}

/// The side panel, collapsible (H, or dragging its edge) and resizable; returns what
/// the user asked for and the rectangle left for the image, in points.
pub fn side_panel(
    ui: &mut egui::Ui,
    view: &mut ViewState,
    params: Option<(&ParamsLayout, &mut ParamValues)>,
    selected: Option<Selected<'_>>,
    status: &Status<'_>,
) -> (PanelActions, egui::Rect) {
    let mut actions = PanelActions::default();
    let mut expanded = view.panel_visible;
    // At most half the window, so the image always keeps the other half.
    let max_width = (ui.available_width() * 0.5).max(120.0);
    egui::Panel::left("raysandbox panel")
        .resizable(true)
        .default_size(DEFAULT_WIDTH.min(max_width))
        .size_range(120.0..=max_width)
        .show_collapsible(ui, &mut expanded, |ui| {
            egui::ScrollArea::both().auto_shrink([false, false]).show(ui, |ui| {
                actions = panel_contents(ui, view, params, selected, status);
            });
        });
    view.panel_visible = expanded;
    (actions, ui.available_rect_before_wrap())
}

/// Sliders for three coordinates; true when one changed.
fn vec3_row(ui: &mut egui::Ui, label: &str, v: &mut glam::DVec3, speed: f64) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label(label);
        for (axis, value) in ["x", "y", "z"].iter().zip([&mut v.x, &mut v.y, &mut v.z]) {
            changed |= ui
                .add(egui::DragValue::new(value).speed(speed).prefix(format!("{axis} ")).max_decimals(4))
                .changed();
        }
    });
    changed
}

fn panel_contents(
    ui: &mut egui::Ui,
    view: &mut ViewState,
    params: Option<(&ParamsLayout, &mut ParamValues)>,
    selected: Option<Selected<'_>>,
    status: &Status<'_>,
) -> PanelActions {
    let clock = status.clock;
    let mut actions = PanelActions::default();
    ui.heading("raysandbox");
    if let Some((lines, warnings)) = &status.passes {
        return passes_contents(ui, view, lines, warnings, status);
    }
    let draft = &mut view.draft;
    let scale = (draft.from - draft.to).length().max(1e-3) * 0.005;
    actions.draft_changed |= vec3_row(ui, "from", &mut draft.from, scale);
    actions.draft_changed |= vec3_row(ui, "to  ", &mut draft.to, scale);
    actions.draft_changed |= vec3_row(ui, "up  ", &mut draft.up, 0.01);
    ui.separator();
    let film = &mut draft.film;
    fn film_slider<'a>(value: &'a mut f64, label: &str) -> egui::Slider<'a> {
        egui::Slider::new(value, 1e-3..=1e3).logarithmic(true).text(label).max_decimals(4)
    }
    actions.draft_changed |= ui.add(film_slider(&mut film.width, "film width")).changed();
    actions.draft_changed |=
        ui.add_enabled(!view.lock_aspect, film_slider(&mut film.height, "film height")).changed();
    actions.draft_changed |= ui.add(film_slider(&mut film.distance, "film distance")).changed();
    actions.draft_changed |= ui.checkbox(&mut view.lock_aspect, "lock film aspect to image").changed();
    ui.label(format!("horizontal FOV {:.2}°", view.draft.horizontal_fov().to_degrees()));
    actions.draft_changed |= lens_ui(ui, &mut view.draft, view.picking_focus, &mut actions.pick_focus);
    ui.add(egui::Slider::new(&mut view.render_scale, RENDER_SCALE_RANGE).text("render scale").step_by(0.05));
    if let Some(error) = &view.draft_error {
        ui.colored_label(ERROR_COLOR, format!("not applied: {error}"));
    }
    ui.horizontal_wrapped(|ui| {
        actions.reset = ui.button("reset (R)").clicked();
        actions.save_png = ui.button("save PNG (P)").clicked();
        actions.save_view = ui
            .button("save view to scene")
            .on_hover_text("the camera, the film and the camera path")
            .clicked();
        actions.toggle_editor = ui.button("edit shader (Ctrl+E)").clicked();
        actions.toggle_inspect = ui
            .button("inspect a pixel (I)")
            .on_hover_text("then click the image: its rays, the GPU's f32 beside f64")
            .clicked();
    });
    ui.separator();
    status_ui(ui, status);
    ui.separator();
    actions.accuracy = accuracy_ui(ui, status.accuracy, status.auto, status.decisions);
    ui.checkbox(&mut view.show_error, "show the error against the f64 reference (D)").on_hover_text(
        "a heatmap of |GPU - reference| over the image; the reference renders in the background",
    );
    let accumulate = egui::Checkbox::new(&mut view.accumulate, "accumulate frames (progressive)");
    actions.accumulate_changed = ui
        .add_enabled(status.can_accumulate, accumulate)
        .on_disabled_hover_text("this shader has no PROGRESSIVE constant")
        .changed();
    if view.accumulate && status.can_accumulate {
        let samples = status.accuracy.samples;
        ui.label(format!(
            "{} frames x {samples} spp = {} samples per pixel",
            status.accumulated,
            u64::from(status.accumulated) * u64::from(samples)
        ));
    }
    ui.separator();
    match selected {
        Some(Selected { scene, selection, material }) => {
            actions.material_changed = selection::selection_ui(ui, scene, &selection, material);
        }
        None => {
            ui.weak("click an object in the image to edit its material");
        }
    }
    if let Some((layout, values)) = params {
        ui.separator();
        ui.label("shader parameters");
        actions.params_changed = params_ui(ui, layout, values);
    }
    ui.separator();
    actions.time = clock_ui(ui, clock, &status.live.clock);
    ui.separator();
    actions.path = super::record_panel::path_ui(ui, &status.path);
    actions.record =
        super::record_panel::record_ui(ui, &mut view.record, status.recording, status.path.duration);
    ui.weak("drag: orbit · right/middle drag: pan · wheel: dolly · F: click to focus · H hides the panel");
    actions
}

/// The panel of a multipass shader: its passes, the render scale, the status and the
/// clock (it has no camera, scene or knobs).
fn passes_contents(
    ui: &mut egui::Ui,
    view: &mut ViewState,
    lines: &[String],
    warnings: &[String],
    status: &Status<'_>,
) -> PanelActions {
    let mut actions = PanelActions::default();
    ui.label(egui::RichText::new("passes, in the order they run").strong());
    for line in lines {
        ui.label(line);
    }
    for warning in warnings {
        ui.colored_label(ERROR_COLOR, warning);
    }
    ui.separator();
    ui.add(egui::Slider::new(&mut view.render_scale, RENDER_SCALE_RANGE).text("render scale").step_by(0.05));
    actions.save_png = ui.button("save PNG (P)").clicked();
    ui.separator();
    status_ui(ui, status);
    ui.separator();
    actions.time = clock_ui(ui, status.clock, &status.live.clock);
    ui.separator();
    actions.record = super::record_panel::record_ui(ui, &mut view.record, status.recording, 0.0);
    ui.weak("keys go to the shader while it reads the keyboard (then Esc quits, F5 restarts, F12 saves)");
    actions
}

/// The status lines: frame rate and times, the trace, the adapter, the BVH, the
/// pipeline, a scene loading, and the last message.
/// The status's lines that change with every frame, as they would read now: the rate,
/// the traces, the clock ([`LiveLines`] shows them a few times a second). `rays` are
/// the primary rays of a trace (pixels × samples), for the GPU's rate.
pub fn live_lines(stats: &Stats, timer: Option<&GpuTimer>, rays: u64, clock: &Clock) -> [String; 3] {
    let gpu_ms = match timer {
        Some(timer) => timer.ms().map_or("pending".to_string(), |ms| {
            format!("{ms:.2} ms ({:.1} Mrays/s)", super::stats::mrays_per_s(rays, ms))
        }),
        None => "n/a (no timestamp queries)".to_string(),
    };
    let fps = stats.fps().map_or("idle".to_string(), |fps| format!("{fps:.1} fps"));
    [
        format!("{fps}, frame {:.2} ms CPU, last trace {gpu_ms} GPU", stats.cpu_ms),
        format!(
            "trace {}x{}, {} traces in {} frames",
            stats.trace_size[0], stats.trace_size[1], stats.traces, stats.frames
        ),
        format!("time {:.2} s, frame {}", clock.seconds(), clock.frame),
    ]
}

fn status_ui(ui: &mut egui::Ui, status: &Status<'_>) {
    let Status { live, gpu, message, .. } = *status;
    let info = gpu.adapter.get_info();
    ui.label(&live.rate);
    ui.label(&live.traces);
    ui.label(format!("{} ({:?})", info.name, info.backend));
    if status.passes.is_some() {
        return message_ui(ui, message);
    }
    let bvh = status.bvh;
    ui.label(format!(
        "BVH: {} nodes over {} objects, depth {}, built in {:.1} ms",
        bvh.nodes.len(),
        bvh.primitives.len(),
        bvh.depth,
        bvh.build_time.as_secs_f64() * 1e3
    ));
    ui.label(pipeline_summary(status.pipeline, status.specialisable)).on_hover_text(
        "the pipeline contains only what the scene uses; pipelines are cached per feature set and knobs",
    );
    if status.loading {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label("loading the scene; the last one keeps drawing");
        });
    }
    message_ui(ui, message);
}

/// The last message, for a few seconds.
fn message_ui(ui: &mut egui::Ui, message: &Option<(String, Instant)>) {
    if let Some((text, at)) = message
        && at.elapsed() < Duration::from_secs(8)
    {
        ui.label(text);
    }
}

/// The clock: its time and frame, and pause, step and reset; what was asked of it.
fn clock_ui(ui: &mut egui::Ui, clock: &Clock, line: &str) -> Option<TimeControl> {
    let mut time = None;
    ui.label(line);
    ui.horizontal_wrapped(|ui| {
        let pause = if clock.running() { "pause (Space)" } else { "resume (Space)" };
        if ui.button(pause).clicked() {
            time = Some(TimeControl::PauseResume);
        }
        if ui.button("step (N)").clicked() {
            time = Some(TimeControl::Step);
        }
        if ui.button("reset (T or F5)").clicked() {
            time = Some(TimeControl::Reset);
        }
    });
    time
}

/// The thin lens: aperture (0 is the pinhole), focus distance (automatic: `|to - from|`),
/// and click-to-focus; true when the lens changed.
fn lens_ui(ui: &mut egui::Ui, camera: &mut Camera, picking: bool, pick: &mut bool) -> bool {
    let mut changed = false;
    let scale = (camera.from - camera.to).length().max(1e-3);
    let lens = &mut camera.lens;
    changed |= ui
        .add(
            egui::Slider::new(&mut lens.aperture, 0.0..=0.1 * scale)
                .text("lens aperture")
                .max_decimals(4)
                .clamping(egui::SliderClamping::Never),
        )
        .on_hover_text("lens radius in world units; 0 is the pinhole")
        .changed();
    let mut manual = lens.focus.is_some();
    ui.horizontal(|ui| {
        changed |= ui.checkbox(&mut manual, "focus").changed();
        let mut focus = lens.focus.unwrap_or(scale);
        let response = ui.add_enabled(
            manual,
            egui::DragValue::new(&mut focus).speed(0.005 * scale).range(1e-6..=f64::MAX).max_decimals(4),
        );
        changed |= response.changed();
        lens.focus = manual.then_some(focus);
        if !manual {
            ui.weak("at to");
        }
        let label = if picking { "click the image…" } else { "pick (F)" };
        *pick = ui.button(label).on_hover_text("the next click on the image focuses there").clicked();
    });
    changed
}

/// The accuracy knobs, one row each as the knob table gives it (src/accuracy.rs); the
/// new knobs when one changed.
fn accuracy_ui(
    ui: &mut egui::Ui,
    current: Accuracy,
    current_auto: AutoKnobs,
    decisions: &[Decision],
) -> Option<(Accuracy, AutoKnobs)> {
    let mut accuracy = current;
    let mut auto = current_auto;
    for knob in Knob::ALL {
        match knob.widget() {
            Widget::Radio(values) => {
                let reason =
                    decisions.iter().find(|d| d.knob == knob.name()).map_or("", |d| d.reason.as_str());
                knob_row(ui, knob, &values, &mut accuracy, &mut auto, reason);
            }
            Widget::Slider(min, max) => {
                let mut value = accuracy.code(knob);
                ui.add(egui::Slider::new(&mut value, min..=max).text(knob.label()))
                    .on_hover_text(knob.help());
                accuracy.set_code(knob, value);
            }
        }
    }
    for d in decisions.iter().filter(|d| d.automatic) {
        ui.label(
            egui::RichText::new(format!("auto {}: {} — {}", d.knob, d.variant, d.reason)).small().weak(),
        );
    }
    (accuracy != current || auto != current_auto).then_some((accuracy, auto))
}

/// One knob's radio buttons: `auto` (its reason on hover) where `auto` decides the knob,
/// then each value; the value `auto` picked is shown selected under it.
fn knob_row(
    ui: &mut egui::Ui,
    knob: Knob,
    values: &[u32],
    accuracy: &mut Accuracy,
    auto: &mut AutoKnobs,
    reason: &str,
) {
    ui.horizontal_wrapped(|ui| {
        ui.label(knob.label()).on_hover_text(knob.help());
        let automatic = auto.has(knob);
        if knob.auto() && ui.radio(automatic, "auto").on_hover_text(reason).clicked() {
            auto.insert(knob);
        }
        let current = accuracy.code(knob);
        for &value in values {
            let name = knob.value_name(value).unwrap_or_default();
            let selected = current == value;
            let text = if automatic && selected { egui::RichText::new(name).weak() } else { name.into() };
            if ui.radio(!automatic && selected, text).clicked() {
                accuracy.set_code(knob, value);
                *auto = auto.without(knob);
            }
        }
    });
}

/// Shader and scene errors, in red, at the bottom left of the image area: the old
/// image keeps drawing under them.
///
/// Painted, not an `egui::Window`: a window is placed by its size in the frame before,
/// so the frame that first shows an error drew it where the measuring pass's wrapping
/// put it, over the top of the image. Here every line is laid out first and the box
/// grows up from the image's bottom edge in the same frame. Message lines wrap at the
/// image's width; the source lines under a located error (`2 | code`, `  |   ^`) stay
/// whole, so the caret stays under its column, and are cut at the box's edge.
pub fn error_overlay(ctx: &egui::Context, image: egui::Rect, errors: &[&str]) {
    const MARGIN: f32 = 8.0;
    const PAD: f32 = 6.0;
    let style = ctx.global_style();
    let wrap = (image.width() - 2.0 * (MARGIN + PAD)).max(60.0);
    let mono = egui::TextStyle::Monospace.resolve(&style);
    let body = egui::TextStyle::Body.resolve(&style);
    let hint = "the last good version keeps drawing; save the file again to retry";
    let galleys: Vec<_> = ctx.fonts_mut(|fonts| {
        let mut galleys: Vec<_> = errors
            .iter()
            .flat_map(|error| error.lines())
            .map(|line| {
                let width = if is_source_line(line) { f32::INFINITY } else { wrap };
                fonts.layout(line.to_string(), mono.clone(), ERROR_COLOR, width)
            })
            .collect();
        galleys.push(fonts.layout(hint.to_string(), body, style.visuals.weak_text_color(), wrap));
        galleys
    });
    let width = galleys.iter().map(|g| g.size().x).fold(0.0, f32::max).min(wrap);
    let height: f32 = galleys.iter().map(|g| g.size().y).sum();
    let size = egui::vec2(width, height) + egui::Vec2::splat(2.0 * PAD);
    // From the bottom up; one taller than the image starts at its top and is cut below.
    let top = (image.bottom() - MARGIN - size.y).max(image.top() + MARGIN);
    let rect = egui::Rect::from_min_size(egui::pos2(image.left() + MARGIN, top), size)
        .intersect(image.shrink(MARGIN));
    let painter = ctx.layer_painter(egui::LayerId::new(
        egui::Order::Foreground,
        egui::Id::unique("raysandbox error overlay"),
    ));
    let painter = painter.with_clip_rect(rect);
    let visuals = &style.visuals;
    painter.rect(
        rect,
        visuals.window_corner_radius,
        visuals.window_fill,
        visuals.window_stroke,
        egui::StrokeKind::Inside,
    );
    let mut y = rect.top() + PAD;
    for galley in galleys {
        let h = galley.size().y;
        painter.galley(egui::pos2(rect.left() + PAD, y), galley, ERROR_COLOR);
        y += h;
    }
}

/// A line of the source excerpt under a located error (`2 |   code`, `  |   ^`):
/// optional spaces and a line number, then `|`.
fn is_source_line(line: &str) -> bool {
    let rest = line.trim_start().trim_start_matches(|c: char| c.is_ascii_digit());
    rest.trim_start().starts_with('|')
}

/// egui styled for a software rasteriser: no shadows, which are most of egui's cost on
/// lavapipe (`raysandbox bench viewer` measures it), and no animations.
pub fn lean_style(ctx: &egui::Context) {
    ctx.all_styles_mut(|style| {
        style.visuals.window_shadow = egui::epaint::Shadow::NONE;
        style.visuals.popup_shadow = egui::epaint::Shadow::NONE;
        style.animation_time = 0.0;
    });
}

/// Widgets for the shader's declared parameters; true when one changed.
fn params_ui(ui: &mut egui::Ui, layout: &ParamsLayout, values: &mut ParamValues) -> bool {
    let mut changed = false;
    for (field, value) in layout.fields.iter().zip(values.0.iter_mut()) {
        ui.horizontal(|ui| {
            let range = field.range.map(|(lo, hi)| lo..=hi);
            match field.kind {
                ParamKind::Toggle => {
                    let mut on = value[0] != 0.0;
                    if ui.checkbox(&mut on, field.name.as_str()).changed() {
                        value[0] = f64::from(u8::from(on));
                        changed = true;
                    }
                }
                ParamKind::Color(n) => {
                    let mut rgba = [value[0] as f32, value[1] as f32, value[2] as f32, value[3] as f32];
                    let response = if n == 4 {
                        ui.color_edit_button_rgba_unmultiplied(&mut rgba)
                    } else {
                        let mut rgb = [rgba[0], rgba[1], rgba[2]];
                        let r = ui.color_edit_button_rgb(&mut rgb);
                        rgba[..3].copy_from_slice(&rgb);
                        r
                    };
                    if response.changed() {
                        for (v, c) in value.iter_mut().zip(rgba) {
                            *v = f64::from(c);
                        }
                        changed = true;
                    }
                    ui.label(field.name.as_str());
                }
                ParamKind::Float | ParamKind::Int | ParamKind::Uint => {
                    let integer = field.kind != ParamKind::Float;
                    let response = match range {
                        Some(range) => ui.add(
                            egui::Slider::new(&mut value[0], range).integer_if(integer).text(&field.name),
                        ),
                        None => {
                            ui.label(field.name.as_str());
                            ui.add(egui::DragValue::new(&mut value[0]).speed(if integer {
                                1.0
                            } else {
                                0.01
                            }))
                        }
                    };
                    changed |= response.changed();
                }
                ParamKind::Vector(n) => {
                    ui.label(field.name.as_str());
                    for v in value.iter_mut().take(n as usize) {
                        let drag = egui::DragValue::new(v).speed(0.01);
                        let drag = match &range {
                            Some(range) => drag.range(range.clone()),
                            None => drag,
                        };
                        changed |= ui.add(drag).changed();
                    }
                }
            }
        });
    }
    changed
}

/// `Slider::integer` when `integer`.
trait IntegerIf {
    fn integer_if(self, integer: bool) -> Self;
}

impl IntegerIf for egui::Slider<'_> {
    fn integer_if(self, integer: bool) -> Self {
        if integer { self.integer() } else { self }
    }
}

/// What the running pipeline contains and how it came to be, one line.
fn pipeline_summary(build: raysandbox::renderer::PipelineBuild, specialisable: bool) -> String {
    let how = if build.cached {
        "from the cache".to_string()
    } else {
        format!("built in {:.0} ms", build.build_time.as_secs_f64() * 1e3)
    };
    if !specialisable {
        return format!("pipeline: the shader as written, {how}");
    }
    format!("compiled in: {}; {how}", build.features.describe(build.accuracy))
}

#[cfg(test)]
mod tests {
    use super::is_source_line;

    #[test]
    fn the_source_lines_of_a_located_error_are_told_from_its_message() {
        let error = "g.frag:2:29: Expected LeftParen, found Semicolon\n  |\n2 |   x +;\n  |      ^";
        let lines: Vec<bool> = error.lines().map(is_source_line).collect();
        assert_eq!(lines, [false, true, true, true]);
        assert!(!is_source_line("2 errors | see below") && !is_source_line("internal error in naga"));
        assert!(is_source_line("123 | let x = 1;"));
    }
}
