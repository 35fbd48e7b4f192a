//! The mouse as GLSL Sandbox and Shadertoy shaders see it in the window. For a GLSL
//! Sandbox shader a left drag pans its surface, a drag with another button zooms it and
//! a shift-click resets it (the camera orbit does not apply); for a Shadertoy shader the
//! left button drives `iMouse`. Also the time between traces (`iTimeDelta`).

use raysandbox::dialect::Dialect;
use raysandbox::renderer::FrameParams;
use raysandbox::site::{ShadertoyMouse, Surface};

use super::input::Action;

/// The sites' mouse state and clock of the running viewer.
#[derive(Default)]
pub struct SiteInput {
    pub surface: Surface,
    pub clicks: ShadertoyMouse,
    /// Shift is held.
    pub shift: bool,
    /// The clock's seconds at the last trace.
    last_trace: Option<f64>,
}

impl SiteInput {
    /// What a drag action becomes for a shader of `dialect`: `None` when the site's
    /// mouse took it (the surface moved: the image is stale), else the action itself.
    pub fn drag(&mut self, dialect: Dialect, action: Action, image_height: f64) -> Option<Action> {
        match (dialect, action) {
            (Dialect::GlslSandbox, Action::Orbit(dx, dy)) => {
                self.surface.pan(dx as f32, dy as f32, image_height as f32);
                None
            }
            (Dialect::GlslSandbox, Action::Pan(dx, dy)) => {
                self.surface.zoom(dx as f32, dy as f32);
                None
            }
            // A Shadertoy shader has no camera: its mouse is iMouse.
            (Dialect::Shadertoy, Action::Orbit(..) | Action::Pan(..) | Action::Dolly(_)) => None,
            _ => Some(action),
        }
    }

    /// A left press (`pressed`) or release at `(u, v)`, fractions of the image from its
    /// top-left. Returns true when it was the site's (a shift-click resetting GLSL
    /// Sandbox's surface), so that it selects nothing.
    pub fn left_button(&mut self, dialect: Dialect, pressed: bool, on_image: bool, [u, v]: [f64; 2]) -> bool {
        match dialect {
            Dialect::GlslSandbox if pressed && on_image && self.shift => {
                self.surface = Surface::default();
                true
            }
            Dialect::Shadertoy if pressed && on_image => {
                self.clicks.press(u as f32, v as f32);
                true
            }
            Dialect::Shadertoy if !pressed => {
                self.clicks.release();
                true
            }
            _ => false,
        }
    }

    /// The cursor moved to `(u, v)` of the image.
    pub fn moved(&mut self, [u, v]: [f64; 2]) {
        self.clicks.drag(u as f32, v as f32);
    }

    /// Fills the site's inputs of `frame` (its resolution set), `now` the clock's
    /// seconds, and counts the frame as drawn.
    pub fn fill(&mut self, frame: &mut FrameParams, now: f64) {
        frame.surface = self.surface.uniform(frame.resolution);
        frame.clicks = self.clicks.uniform(frame.resolution);
        frame.time_delta = match self.last_trace {
            Some(last) if now > last => (now - last) as f32,
            _ => 1.0 / 60.0,
        };
        self.last_trace = Some(now);
        self.clicks.frame_drawn();
    }

    /// What the image depends on besides the clock and the plain mouse, as bits.
    pub fn key(&self, resolution: [u32; 2]) -> [u32; 8] {
        let s = self.surface.uniform(resolution);
        let c = self.clicks.uniform(resolution);
        [s[0], s[1], s[2], s[3], c[0], c[1], c[2], c[3]].map(f32::to_bits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drags_move_glsl_sandboxs_surface_instead_of_the_camera() {
        let mut site = SiteInput::default();
        assert_eq!(site.drag(Dialect::GlslSandbox, Action::Orbit(10.0, 0.0), 100.0), None);
        assert!(site.surface.center[0] < 0.0, "panned");
        assert_eq!(site.drag(Dialect::GlslSandbox, Action::Pan(10.0, 0.0), 100.0), None);
        assert!(site.surface.height < 1.0, "zoomed");
        site.shift = true;
        assert!(site.left_button(Dialect::GlslSandbox, true, true, [0.5, 0.5]));
        assert_eq!(site.surface, Surface::default(), "shift-click resets");
        // WGSL keeps the camera; Shadertoy has none.
        assert_eq!(site.drag(Dialect::Wgsl, Action::Orbit(1.0, 2.0), 100.0), Some(Action::Orbit(1.0, 2.0)));
        assert_eq!(site.drag(Dialect::Shadertoy, Action::Orbit(1.0, 2.0), 100.0), None);
    }

    #[test]
    fn a_shadertoy_press_is_new_for_one_frame() {
        let mut site = SiteInput::default();
        assert!(site.left_button(Dialect::Shadertoy, true, true, [0.25, 0.5]));
        let mut frame = FrameParams::new(&raysandbox::loader::builtin().camera, [100, 40]).unwrap();
        site.fill(&mut frame, 1.0);
        assert_eq!(frame.clicks, [25.0, 20.0, 25.0, 20.0]);
        site.fill(&mut frame, 1.5);
        assert_eq!(frame.clicks, [25.0, 20.0, 25.0, -20.0]);
        assert_eq!(frame.time_delta, 0.5);
    }
}
