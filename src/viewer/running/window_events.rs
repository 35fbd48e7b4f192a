//! The window's input events (mouse, keys, resizes) turned into the viewer's actions,
//! and the actions performed: the part of [`Running`] that answers the user.

use std::time::Instant;

use anyhow::Result;
use winit::event::WindowEvent;

use super::super::input::{self, Action};
use super::{Flow, Running};

impl Running {
    /// Routes a window event: egui first, then what it left becomes an [`Action`].
    pub fn window_event(&mut self, event: WindowEvent) -> Result<Flow> {
        let response = self.egui_state.on_window_event(&self.window, &event);
        // egui-winit asks for a repaint on every RedrawRequested too; honouring that
        // would redraw forever.
        if response.repaint && !matches!(event, WindowEvent::RedrawRequested) {
            self.repaint_now();
        }
        let free = !response.consumed;
        let on_image =
            free && !self.egui_ctx.is_pointer_over_egui() && self.pointer.over(&self.view.image_area);
        let action = match event {
            WindowEvent::RedrawRequested => return self.redraw(),
            WindowEvent::CloseRequested => Some(Action::Quit),
            WindowEvent::Resized(size) => {
                self.surface.resize(&self.gpu, [size.width, size.height]);
                self.repaint_now();
                None
            }
            WindowEvent::ModifiersChanged(modifiers) => {
                self.site.shift = modifiers.state().shift_key();
                None
            }
            WindowEvent::CursorMoved { position, .. } => {
                let action = self.pointer.moved(position);
                self.site.moved(self.pointer.in_image(&self.view.image_area));
                action
                    .and_then(|a| self.site.drag(self.dialect(), a, f64::from(self.view.image_area.size[1])))
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = state == winit::event::ElementState::Pressed;
                if button == winit::event::MouseButton::Left {
                    let at = self.pointer.in_image(&self.view.image_area);
                    if self.site.left_button(self.dialect(), pressed, on_image, at) {
                        self.pointer.button(state, button, false);
                        self.repaint_now();
                        return Ok(Flow::Continue);
                    }
                }
                let pick = self.view.picking_focus
                    && on_image
                    && pressed
                    && button == winit::event::MouseButton::Left;
                // A click that picks the focus does not start an orbit.
                let clicked = self.pointer.button(state, button, on_image && !pick);
                let [x, y] = self.pointer.in_area(&self.view.image_area);
                if pick { Some(Action::FocusAt(x, y)) } else { clicked.then_some(Action::SelectAt(x, y)) }
            }
            WindowEvent::MouseWheel { delta, .. } if on_image => {
                self.site.drag(self.dialect(), Action::Dolly(input::wheel_lines(delta)), 0.0)
            }
            WindowEvent::KeyboardInput { event, .. }
                if free && !self.egui_ctx.egui_wants_keyboard_input() =>
            {
                if self.graph_key(&event) {
                    None
                } else {
                    input::key_action(&event)
                }
            }
            WindowEvent::Focused(false) => {
                self.graph_focus_lost();
                None
            }
            _ => None,
        };
        Ok(match action {
            Some(action) => self.perform(action),
            None => Flow::Continue,
        })
    }

    /// Does what the user asked for with a key or the mouse.
    fn perform(&mut self, action: Action) -> Flow {
        match action {
            Action::Quit if self.may_quit() => return Flow::Quit,
            Action::Quit => {}
            Action::ResetCamera => {
                self.view.reset_camera();
                self.site.surface = Default::default();
            }
            Action::TogglePanel => self.view.panel_visible = !self.view.panel_visible,
            Action::ToggleErrorView => self.view.show_error = !self.view.show_error,
            Action::SavePng => self.save_png(),
            Action::AddCameraKey => self.add_camera_key(),
            Action::PlayPath => self.toggle_path(),
            Action::Record => self.record(),
            Action::PickFocus => self.view.picking_focus = true,
            Action::FocusAt(x, y) => {
                self.view.picking_focus = false;
                if !self.view.focus_at(&self.scene, x, y) {
                    self.message = Some(("no surface there to focus on".to_string(), Instant::now()));
                }
            }
            Action::SelectAt(x, y) if self.inspector.on => self.inspect_at(x, y),
            Action::SelectAt(x, y) => self.select_at(x, y),
            Action::ToggleInspect => self.toggle_inspect(),
            Action::Time(control) => self.time_control(control),
            // Moving the camera by hand takes it off the path.
            Action::Orbit(dx, dy) => {
                self.path.playing = false;
                self.view.orbit_by(dx, dy);
            }
            Action::Pan(dx, dy) => {
                self.path.playing = false;
                self.view.pan_by(dx, dy);
            }
            Action::Dolly(lines) => {
                self.path.playing = false;
                self.view.dolly_by(lines);
            }
        }
        // The panel shows the result (and the image, if it changed, is stale).
        self.repaint_now();
        Flow::Continue
    }
}
