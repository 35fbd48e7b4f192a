//! Mouse and keys, mapped to [`Action`]s. Only input that egui did not take becomes an
//! action, and the mouse acts on the image area only: a drag that starts on the panel
//! belongs to the panel.

use winit::dpi::PhysicalPosition;
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta};
use winit::keyboard::{Key, NamedKey};

use super::view::{ImageArea, TimeControl};

/// What the user asked the viewer to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    Quit,
    ResetCamera,
    TogglePanel,
    /// Show or hide the error view.
    ToggleErrorView,
    SavePng,
    /// Arm click-to-focus: the next left click on the image sets the lens's focus.
    PickFocus,
    /// Add a camera key at the current view.
    AddCameraKey,
    /// Play the camera path, or stop it.
    PlayPath,
    /// Record the view (or cancel the recording).
    Record,
    /// Turn the ray inspector's mode on or off: clicks inspect pixels instead of
    /// selecting objects.
    ToggleInspect,
    Time(TimeControl),
    /// Orbit by a drag of (dx, dy) physical pixels.
    Orbit(f64, f64),
    /// Pan by a drag of (dx, dy) physical pixels.
    Pan(f64, f64),
    /// Dolly by this many wheel lines.
    Dolly(f64),
    /// Focus the lens on the surface at (x, y) physical pixels of the image area.
    FocusAt(f64, f64),
    /// Select the object at (x, y) physical pixels of the image area (a left click that
    /// did not drag).
    SelectAt(f64, f64),
}

/// How far the cursor may move between a left press and its release for it to count as
/// a click (select) rather than a drag (orbit), in physical pixels.
const CLICK_SLOP: f64 = 3.0;

/// The key bindings (docs/viewer.md's table): a key press that egui did not take.
pub fn key_action(event: &KeyEvent) -> Option<Action> {
    if event.state != ElementState::Pressed {
        return None;
    }
    let letter = |c: &str| match event.logical_key.as_ref() {
        Key::Character(k) => k.eq_ignore_ascii_case(c),
        _ => false,
    };
    Some(match event.logical_key.as_ref() {
        Key::Named(NamedKey::Escape) => Action::Quit,
        Key::Named(NamedKey::Space) => Action::Time(TimeControl::PauseResume),
        Key::Named(NamedKey::F12) => Action::SavePng,
        // A browser's reload: the clock and a multipass shader's buffers start again.
        Key::Named(NamedKey::F5) => Action::Time(TimeControl::Reset),
        _ if letter("q") => Action::Quit,
        _ if letter("r") => Action::ResetCamera,
        _ if letter("n") => Action::Time(TimeControl::Step),
        _ if letter("t") => Action::Time(TimeControl::Reset),
        _ if letter("h") => Action::TogglePanel,
        _ if letter("d") => Action::ToggleErrorView,
        _ if letter("p") => Action::SavePng,
        _ if letter("f") => Action::PickFocus,
        _ if letter("k") => Action::AddCameraKey,
        _ if letter("l") => Action::PlayPath,
        _ if letter("v") => Action::Record,
        _ if letter("i") => Action::ToggleInspect,
        _ => return None,
    })
}

/// What a drag does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Drag {
    Orbit,
    Pan,
}

/// The mouse: where it is, which buttons are held, and the drag in progress.
#[derive(Default)]
pub struct Pointer {
    /// Physical pixels from the window's top-left corner.
    pub cursor: PhysicalPosition<f64>,
    /// Buttons held, as the shader sees them: bit 0 left, bit 1 right, bit 2 middle.
    pub buttons: u32,
    drag: Option<(Drag, PhysicalPosition<f64>)>,
    /// Where the left button went down on the image, while it is held.
    press: Option<PhysicalPosition<f64>>,
}

impl Pointer {
    /// The cursor moved; a drag in progress becomes an action.
    pub fn moved(&mut self, position: PhysicalPosition<f64>) -> Option<Action> {
        self.cursor = position;
        let (kind, last) = self.drag?;
        self.drag = Some((kind, position));
        let (dx, dy) = (position.x - last.x, position.y - last.y);
        Some(match kind {
            Drag::Orbit => Action::Orbit(dx, dy),
            Drag::Pan => Action::Pan(dx, dy),
        })
    }

    /// A button changed. A press starts a drag only when `ours` (egui did not take it
    /// and the cursor is over the image); a release ends the drag it started. Returns
    /// true for the release of a left click: pressed on the image and released within
    /// [`CLICK_SLOP`] of where it went down.
    pub fn button(&mut self, state: ElementState, button: MouseButton, ours: bool) -> bool {
        let bit = match button {
            MouseButton::Left => 1,
            MouseButton::Right => 2,
            MouseButton::Middle => 4,
            _ => 0,
        };
        let kind = match button {
            MouseButton::Left => Some(Drag::Orbit),
            MouseButton::Right | MouseButton::Middle => Some(Drag::Pan),
            _ => None,
        };
        match state {
            ElementState::Pressed => {
                self.buttons |= bit;
                if let (Some(kind), true) = (kind, ours) {
                    self.drag = Some((kind, self.cursor));
                }
                if button == MouseButton::Left {
                    self.press = ours.then_some(self.cursor);
                }
                false
            }
            ElementState::Released => {
                self.buttons &= !bit;
                if kind.is_some() && self.drag.is_some_and(|(k, _)| Some(k) == kind) {
                    self.drag = None;
                }
                if button != MouseButton::Left {
                    return false;
                }
                self.press
                    .take()
                    .is_some_and(|at| (self.cursor.x - at.x).hypot(self.cursor.y - at.y) <= CLICK_SLOP)
            }
        }
    }

    /// Whether the cursor is over the image.
    pub fn over(&self, area: &ImageArea) -> bool {
        area.contains(self.cursor.x, self.cursor.y)
    }

    /// The cursor as fractions of the image area from its top-left corner.
    pub fn in_image(&self, area: &ImageArea) -> [f64; 2] {
        let [x, y] = self.in_area(area);
        [x / f64::from(area.size[0].max(1)), y / f64::from(area.size[1].max(1))]
    }

    /// The cursor relative to the image area's top-left corner.
    pub fn in_area(&self, area: &ImageArea) -> [f64; 2] {
        [self.cursor.x - f64::from(area.origin[0]), self.cursor.y - f64::from(area.origin[1])]
    }
}

/// A wheel turn, in lines (pixel deltas count 40 pixels a line).
pub fn wheel_lines(delta: MouseScrollDelta) -> f64 {
    match delta {
        MouseScrollDelta::LineDelta(_, y) => f64::from(y),
        MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_drag_started_on_the_panel_never_moves_the_camera() {
        let mut pointer = Pointer::default();
        pointer.button(ElementState::Pressed, MouseButton::Left, false);
        assert_eq!(pointer.moved(PhysicalPosition::new(10.0, 0.0)), None);
        assert_eq!(pointer.buttons, 1, "the shader still sees the button");
    }

    #[test]
    fn a_drag_on_the_image_orbits_by_the_cursor_motion() {
        let mut pointer = Pointer::default();
        pointer.moved(PhysicalPosition::new(100.0, 50.0));
        pointer.button(ElementState::Pressed, MouseButton::Left, true);
        assert_eq!(pointer.moved(PhysicalPosition::new(90.0, 52.0)), Some(Action::Orbit(-10.0, 2.0)));
        pointer.button(ElementState::Released, MouseButton::Left, true);
        assert_eq!(pointer.moved(PhysicalPosition::new(0.0, 0.0)), None);
        assert_eq!(pointer.buttons, 0);
    }

    #[test]
    fn a_left_press_and_release_in_place_is_a_click_and_a_drag_is_not() {
        let mut pointer = Pointer::default();
        pointer.moved(PhysicalPosition::new(100.0, 50.0));
        pointer.button(ElementState::Pressed, MouseButton::Left, true);
        pointer.moved(PhysicalPosition::new(101.0, 51.0));
        assert!(pointer.button(ElementState::Released, MouseButton::Left, true), "a click");
        pointer.button(ElementState::Pressed, MouseButton::Left, true);
        pointer.moved(PhysicalPosition::new(120.0, 51.0));
        assert!(!pointer.button(ElementState::Released, MouseButton::Left, true), "a drag");
        // Pressed on the panel (not ours): never a click on the image.
        pointer.button(ElementState::Pressed, MouseButton::Left, false);
        assert!(!pointer.button(ElementState::Released, MouseButton::Left, true));
    }

    #[test]
    fn right_and_middle_drags_pan() {
        let mut pointer = Pointer::default();
        pointer.button(ElementState::Pressed, MouseButton::Middle, true);
        assert_eq!(pointer.moved(PhysicalPosition::new(3.0, 4.0)), Some(Action::Pan(3.0, 4.0)));
        // Releasing another button does not end it.
        pointer.button(ElementState::Released, MouseButton::Left, true);
        assert!(pointer.moved(PhysicalPosition::new(4.0, 4.0)).is_some());
    }
}
