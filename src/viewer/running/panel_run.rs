//! The running viewer's panel each frame: egui's run (the side panel, the editor, the
//! error view, the inspector's window), the image area it leaves, and what the panel
//! asked for applied to the view, the renderer and the clock.

use std::time::{Duration, Instant};

use raysandbox::accuracy::Accuracy;

use super::super::compositor::Overlay;
use super::super::events::Event;
use super::super::multipass::GraphView;
use super::super::panel::{self, PanelActions, Selected, Status};
use super::super::stats::primary_rays;
use super::super::view::ImageArea;
use super::Running;

impl Running {
    /// Runs egui: the panel and the overlay. Applies what the panel asked for and lays
    /// out the image area; returns what egui paints.
    pub(super) fn run_panel(&mut self) -> Overlay {
        self.label_tabs();
        let mut raw_input = self.egui_state.take_egui_input(&self.window);
        raw_input.events.extend(self.script.input());
        let mut actions = PanelActions::default();
        let mut image_rect = egui::Rect::NOTHING;
        let mut errors = self.reload.errors();
        errors.extend(self.graph.iter().flat_map(GraphView::errors));
        let rays = primary_rays(self.stats.trace_size, self.renderer.accuracy().samples);
        let [rate, traces, clock] = panel::live_lines(&self.stats, self.timer.as_ref(), rays, &self.clock);
        let catch_up = self.live.refresh(Instant::now(), rate, traces, clock);
        let status = Status {
            accuracy: self.renderer.accuracy(),
            can_accumulate: self.can_accumulate(),
            accumulated: self.accumulated,
            live: &self.live,
            gpu: &self.gpu,
            message: &self.message,
            clock: &self.clock,
            loading: self.reload.loader.busy(),
            bvh: self.renderer.bvh(),
            pipeline: self.renderer.pipeline_build(),
            specialisable: self.renderer.declares_override("HAS_SPHERES"),
            auto: self.scene.auto,
            decisions: &self.decisions,
            path: super::super::record_panel::PathStatus {
                keys: self.path.keys.len(),
                duration: self.path.duration(),
                playing: self.path.playing,
            },
            recording: self.recording.as_ref().map(|r| (r.done(), r.total)),
            passes: self.graph.as_ref().map(|g| {
                (g.lines(|k| self.timer.as_ref().and_then(|t| t.pass_ms(k))), g.warnings.as_slice())
            }),
        };
        let mut params = self.renderer.params_layout().zip(self.params.as_mut());
        let selection = self.selection.filter(|s| s.material < self.scene.materials.len());
        let mut material = selection.map(|s| self.scene.materials[s.material].clone());
        let scene = &self.scene;
        let mut editor_actions = Default::default();
        // The side panel's width, from the last frame's layout: where the image began.
        let panel_width = self.view.image_area.origin[0] as f32 / self.window.scale_factor() as f32;
        let mut output = self.egui_ctx.run_ui(raw_input, |ui| {
            editor_actions = self.editor.ui(ui, panel_width);
            let params = params.as_mut().map(|(layout, values)| (*layout, &mut **values));
            let selected = selection.zip(material.as_mut()).map(|(selection, material)| Selected {
                scene,
                selection,
                material,
            });
            (actions, image_rect) = panel::side_panel(ui, &mut self.view, params, selected, &status);
            self.error_view.paint(ui.ctx(), image_rect);
            let was_on = self.inspector.on;
            self.inspector.ui(ui.ctx(), image_rect);
            if was_on && !self.inspector.on {
                self.events.emit(Event::InspectMode { on: false });
            }
            if !errors.is_empty() {
                panel::error_overlay(ui.ctx(), image_rect, &errors);
            }
        });
        self.widgets.observe(&output.platform_output, &mut self.events);
        self.egui_state.handle_platform_output(&self.window, std::mem::take(&mut output.platform_output));
        self.compositor.update_textures(&self.gpu, std::mem::take(&mut output.textures_delta));
        let delay = output.viewport_output.get(&egui::ViewportId::ROOT).map(|v| v.repaint_delay);
        self.repaint_at = match delay {
            Some(delay) if delay < Duration::from_secs(3600) => Some(Instant::now() + delay),
            _ => None,
        };
        // The live lines are behind: draw again when they may change.
        if let Some(at) = catch_up {
            self.repaint_at = Some(self.repaint_at.map_or(at, |r| r.min(at)));
        }
        let ppp = output.pixels_per_point;
        self.view.set_image_area(physical_area(image_rect, ppp, self.surface.size()));
        if actions.material_changed
            && let (Some(selection), Some(material)) = (selection, material)
        {
            self.edit_material(selection.material, material);
        }
        if actions.toggle_editor {
            self.toggle_editor();
        }
        self.apply_panel(actions);
        self.apply_editor(editor_actions);
        Overlay { paint_jobs: self.egui_ctx.tessellate(output.shapes, ppp), pixels_per_point: ppp }
    }

    /// Applies what the panel asked for.
    fn apply_panel(&mut self, actions: PanelActions) {
        if actions.params_changed
            && let (Some(layout), Some(values)) = (self.renderer.params_layout(), &self.params)
        {
            self.renderer.set_params(&self.gpu.queue, &layout.bytes(values));
        }
        if let Some(control) = actions.time {
            self.time_control(control);
        }
        if let Some((accuracy, auto)) = actions.accuracy {
            self.knobs.choose_changes(self.renderer.accuracy(), accuracy);
            self.knobs.choose_auto(self.scene.auto, auto, accuracy);
            self.scene.auto = auto;
            self.decided_for = None;
            self.set_accuracy(accuracy);
        }
        if actions.accumulate_changed {
            // Jitter and the running mean are compiled in only while accumulating.
            self.set_accuracy(Accuracy { progressive: self.view.accumulate, ..self.renderer.accuracy() });
        }
        if actions.draft_changed {
            self.view.commit_draft();
        }
        if actions.reset {
            self.view.reset_camera();
        }
        if actions.pick_focus {
            self.view.picking_focus = true;
        }
        if actions.save_png {
            self.save_png();
        }
        if actions.save_view {
            self.save_view();
        }
        if actions.path.add_key {
            self.add_camera_key();
        }
        if actions.path.play {
            self.toggle_path();
        }
        if actions.path.clear {
            self.clear_path();
        }
        if actions.record {
            self.record();
        }
        if actions.toggle_inspect {
            self.toggle_inspect();
        }
    }

    /// Material `index` edited in the panel: live on the GPU without a rebuild, and kept
    /// across reloads that leave it alone in the file.
    fn edit_material(&mut self, index: usize, material: raysandbox::scene::Material) {
        self.material_edits.record(index, &self.scene.materials[index], &material);
        self.scene.materials[index] = material;
        match self.renderer.set_materials(&self.gpu.device, &self.gpu.queue, &self.scene.materials) {
            Ok(_) => self.scene_generation += 1,
            Err(error) => self.tell_failure("material", format!("{error}")),
        }
    }
}

/// The physical pixels of `rect` (points), inside a surface of `surface` pixels.
fn physical_area(rect: egui::Rect, pixels_per_point: f32, surface: [u32; 2]) -> ImageArea {
    if !rect.is_positive() {
        return ImageArea::default();
    }
    let px = |v: f32, max: u32| ((v * pixels_per_point).round().max(0.0) as u32).min(max);
    let (x0, y0) = (px(rect.min.x, surface[0]), px(rect.min.y, surface[1]));
    let (x1, y1) = (px(rect.max.x, surface[0]), px(rect.max.y, surface[1]));
    ImageArea { origin: [x0, y0], size: [x1.saturating_sub(x0), y1.saturating_sub(y0)] }
}
