//! The view: the camera as the panel and the mouse edit it, where the image sits in the
//! window, the shader clock, and [`ImageKey`], the one thing that decides whether the
//! traced image is stale.

use super::recording::RecordSettings;
use std::time::Instant;

use raysandbox::accuracy::Accuracy;
use raysandbox::camera::Camera;
use raysandbox::reference;
use raysandbox::scene::Scene;

/// The render scale's range: a quarter of the image area's pixels up to twice as many
/// per side.
pub const RENDER_SCALE_RANGE: std::ops::RangeInclusive<f32> = 0.25..=2.0;

/// Frames averaged at most by progressive accumulation. The running mean is kept in an
/// f32 target, whose 24-bit significand resolves a frame's 1/n share far beyond this.
pub const MAX_ACCUMULATED: u32 = 4096;

/// Radians of orbit per pixel of drag, relative to the image height: dragging the
/// whole height turns the view half way around.
const ORBIT_PER_HEIGHT: f64 = std::f64::consts::PI;

/// Distance factor per scroll line.
const DOLLY_PER_LINE: f64 = 0.9;

/// The camera and the image's settings, as the panel and the mouse edit them.
pub struct ViewState {
    /// The camera being drawn: always valid.
    pub camera: Camera,
    /// What the panel shows and edits; becomes `camera` when it is valid.
    pub draft: Camera,
    /// Why `draft` is not drawn, if it is not.
    pub draft_error: Option<String>,
    /// The camera of the scene file, for "reset".
    pub home: Camera,
    /// Keep the film's aspect equal to the image area's, so pixels stay square.
    pub lock_aspect: bool,
    /// Trace resolution relative to the image area's.
    pub render_scale: f32,
    /// Whether the panel is expanded (H toggles it; dragging its edge closed too).
    pub panel_visible: bool,
    /// Progressive accumulation: keep tracing jittered frames into a running mean while
    /// nothing changes.
    pub accumulate: bool,
    /// The error view is shown (D, or the panel): the heatmap against the f64 reference.
    pub show_error: bool,
    /// Where the image is drawn in the window, in physical pixels: the window less the
    /// panel.
    pub image_area: ImageArea,
    /// Click-to-focus is armed: the next left click on the image sets the focus.
    pub picking_focus: bool,
    /// The record control's format, length and frame rate.
    pub record: RecordSettings,
}

/// A rectangle of the window in physical pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ImageArea {
    /// Left and top edges.
    pub origin: [u32; 2],
    /// Width and height; zero when nothing is left for the image.
    pub size: [u32; 2],
}

impl ImageArea {
    /// Whether the physical-pixel position `(x, y)` lies inside.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let [ox, oy] = self.origin.map(f64::from);
        let [w, h] = self.size.map(f64::from);
        x >= ox && y >= oy && x < ox + w && y < oy + h
    }

    /// Whether there is anything to draw.
    pub fn is_empty(&self) -> bool {
        self.size[0] == 0 || self.size[1] == 0
    }
}

impl ViewState {
    /// The view of `camera`, with the panel shown.
    pub fn new(camera: Camera, accumulate: bool) -> ViewState {
        ViewState {
            camera,
            draft: camera,
            draft_error: None,
            home: camera,
            lock_aspect: true,
            render_scale: 1.0,
            panel_visible: true,
            accumulate,
            show_error: false,
            image_area: ImageArea::default(),
            picking_focus: false,
            record: RecordSettings::default(),
        }
    }

    /// The size the scene is traced at: the image area at the render scale, at least
    /// one pixel, at most `max_side`.
    pub fn trace_size(&self, max_side: u32) -> [u32; 2] {
        let scale = f64::from(self.render_scale);
        self.image_area.size.map(|s| ((f64::from(s) * scale).round() as u32).clamp(1, max_side))
    }

    /// Moves the image area (after a layout); with the aspect lock on the film follows.
    pub fn set_image_area(&mut self, area: ImageArea) {
        self.image_area = area;
        self.apply_aspect_lock();
    }

    /// With the aspect lock on, the film's height follows the image area's aspect.
    pub fn apply_aspect_lock(&mut self) {
        let [w, h] = self.image_area.size;
        if self.lock_aspect && w > 0 && h > 0 {
            let aspect = f64::from(h) / f64::from(w);
            for camera in [&mut self.camera, &mut self.draft] {
                camera.film.height = camera.film.width * aspect;
            }
        }
    }

    /// Applies a change to the drawn camera (mouse, keys) if the result is valid; the
    /// panel follows.
    pub fn change_camera(&mut self, change: impl FnOnce(&mut Camera)) {
        let mut camera = self.camera;
        change(&mut camera);
        if camera != self.camera && camera.basis().is_ok() {
            self.camera = camera;
            self.draft = camera;
            self.draft_error = None;
        }
    }

    /// Orbits by a drag of `(dx, dy)` physical pixels over the image.
    pub fn orbit_by(&mut self, dx: f64, dy: f64) {
        let per_pixel = ORBIT_PER_HEIGHT / f64::from(self.image_area.size[1].max(1));
        // Drag right: the eye moves left, so the scene turns with the cursor.
        self.change_camera(|camera| camera.orbit(-dx * per_pixel, dy * per_pixel));
    }

    /// Pans by a drag of `(dx, dy)` physical pixels: the scene follows the cursor.
    pub fn pan_by(&mut self, dx: f64, dy: f64) {
        let width = f64::from(self.image_area.size[0].max(1));
        self.change_camera(|camera| {
            let units = camera.units_per_pixel_at_target(width);
            // The camera moves the other way.
            camera.pan(-dx * units, dy * units);
        });
    }

    /// Dollies by `lines` of the mouse wheel (positive: towards `to`).
    pub fn dolly_by(&mut self, lines: f64) {
        self.change_camera(|camera| camera.dolly(DOLLY_PER_LINE.powf(lines)));
    }

    /// Focuses the lens on the surface under `(x, y)` (physical pixels from the image
    /// area's corner), found by the f64 reference along the pinhole ray there: the focus
    /// distance is that surface's depth along the view direction. False on a miss.
    pub fn focus_at(&mut self, scene: &Scene, x: f64, y: f64) -> bool {
        let Ok(basis) = self.camera.basis() else {
            return false;
        };
        let ray = basis.ray_through(&self.camera.film, x, y, self.image_area.size.map(|s| s.max(1)));
        let Some(t) = reference::hit_distance(scene, &ray) else {
            return false;
        };
        let depth = t * ray.direction.dot(-basis.w);
        self.change_camera(|camera| camera.lens.focus = Some(depth));
        true
    }

    /// Back to the scene file's camera.
    pub fn reset_camera(&mut self) {
        self.camera = self.home;
        self.draft = self.home;
        self.draft_error = None;
        self.apply_aspect_lock();
    }

    /// A new camera from the scene file: it becomes home, and the view moves there.
    pub fn set_home(&mut self, camera: Camera) {
        self.home = camera;
        self.reset_camera();
    }

    /// After the panel edited the draft (or the aspect lock): draw it if it is valid,
    /// else keep the last good camera and say why.
    pub fn commit_draft(&mut self) {
        self.apply_aspect_lock();
        match self.draft.basis() {
            Ok(_) => {
                self.camera = self.draft;
                self.draft_error = None;
            }
            Err(error) => self.draft_error = Some(error.to_string()),
        }
    }
}

/// Everything the traced image depends on. A trace runs when the key of the frame
/// differs from the key of the last trace (or accumulation is not complete); an equal
/// key means the image on screen is still right. Accumulation restarts when it changes.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageKey {
    pub camera: Camera,
    pub size: [u32; 2],
    pub accuracy: Accuracy,
    pub shader: u64,
    /// Counts scene loads: a reloaded scene is a new image even if it compares equal.
    pub scene: u64,
    pub params: Vec<u8>,
    /// GLSL Sandbox's surface and Shadertoy's iMouse ([`super::site_input::SiteInput::key`]).
    pub site: [u32; 8],
    /// The clock, the mouse and its buttons as f32/u32 bits, for shaders that read them
    /// (else zero): while the clock runs they change every frame, so such a shader
    /// keeps drawing.
    pub inputs: [u32; 6],
}

/// Seconds and frames since the start, for shaders that animate; pausable.
pub struct Clock {
    /// Seconds accumulated before the current run.
    base: f64,
    /// Since when the clock has been running; `None` while paused.
    running_since: Option<Instant>,
    /// Frames traced since the start.
    pub frame: u32,
}

impl Clock {
    /// One frame at 60 Hz: what a single step advances.
    const STEP: f64 = 1.0 / 60.0;

    pub fn new() -> Clock {
        Clock { base: 0.0, running_since: Some(Instant::now()), frame: 0 }
    }

    pub fn seconds(&self) -> f64 {
        self.base + self.running_since.map_or(0.0, |t| t.elapsed().as_secs_f64())
    }

    pub fn running(&self) -> bool {
        self.running_since.is_some()
    }

    pub fn control(&mut self, control: TimeControl) {
        match control {
            TimeControl::PauseResume => match self.running_since.take() {
                Some(since) => self.base += since.elapsed().as_secs_f64(),
                None => self.running_since = Some(Instant::now()),
            },
            TimeControl::Step => {
                if let Some(since) = self.running_since.take() {
                    self.base += since.elapsed().as_secs_f64();
                }
                self.base += Clock::STEP;
            }
            TimeControl::Reset => {
                self.base = 0.0;
                self.frame = 0;
                if self.running_since.is_some() {
                    self.running_since = Some(Instant::now());
                }
            }
        }
    }

    pub fn frame_drawn(&mut self) {
        self.frame = self.frame.wrapping_add(1);
    }
}

/// The time controls, from keys or the panel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeControl {
    PauseResume,
    Step,
    Reset,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view() -> ViewState {
        let mut view = ViewState::new(raysandbox::loader::builtin().camera, false);
        view.set_image_area(ImageArea { origin: [300, 0], size: [660, 540] });
        view
    }

    #[test]
    fn the_film_follows_the_image_area_not_the_window() {
        let view = view();
        let film = view.camera.film;
        assert!((film.height / film.width - 540.0 / 660.0).abs() < 1e-12);
        assert_eq!(view.trace_size(8192), [660, 540]);
    }

    #[test]
    fn the_image_area_contains_only_its_own_pixels() {
        let area = view().image_area;
        assert!(area.contains(300.0, 0.0) && area.contains(959.5, 539.5));
        assert!(!area.contains(299.5, 10.0) && !area.contains(960.0, 10.0));
    }

    #[test]
    fn a_degenerate_draft_is_not_drawn() {
        let mut view = view();
        let good = view.camera;
        view.draft.to = view.draft.from;
        view.commit_draft();
        assert_eq!(view.camera, good);
        assert!(view.draft_error.is_some());
    }

    /// Click-to-focus at the centre of an odd-sized image (its centre pixel lies on the
    /// view axis) focuses on the green sphere's near surface: the depth there, solved in
    /// closed form here, not by the reference that the viewer asks.
    #[test]
    fn clicking_the_image_focuses_on_the_surface_under_the_cursor() {
        let scene = raysandbox::loader::diffuse();
        let mut view = ViewState::new(scene.camera, false);
        view.set_image_area(ImageArea { origin: [0, 0], size: [101, 101] });
        assert!(view.focus_at(&scene, 50.5, 50.5));
        let (o, d) = (view.camera.from, (view.camera.to - view.camera.from).normalize());
        let (center, radius) = (glam::DVec3::new(0.0, 0.9, -0.6), 0.9);
        let f = o - center;
        let b = f.dot(d);
        let t = -b - (b * b - (f.dot(f) - radius * radius)).sqrt();
        let focus = view.camera.lens.focus.expect("the click set a focus");
        assert!((focus - t).abs() < 1e-9, "focus {focus}, surface at {t}");
        // The sky has nothing to focus on: the focus stays.
        assert!(!view.focus_at(&scene, 50.5, 0.5));
        assert_eq!(view.camera.lens.focus, Some(focus));
    }

    #[test]
    fn step_pauses_and_advances_one_frame() {
        let mut clock = Clock::new();
        clock.control(TimeControl::Step);
        let t = clock.seconds();
        assert!(!clock.running());
        clock.control(TimeControl::Step);
        assert!((clock.seconds() - t - Clock::STEP).abs() < 1e-12);
    }
}
