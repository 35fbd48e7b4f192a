//! What a frame is, below everything that draws one: the per-frame parameters
//! ([`FrameParams`]), what the fragment stage writes ([`Output`]) and why drawing fails
//! ([`RenderError`]). The GPU renderer (src/renderer.rs) and the f64 reference
//! (src/reference/) both take a frame; neither depends on the other for it.

use crate::camera::{Basis, Camera, CameraError, Film, Lens};
use crate::shader::ShaderError;

/// What the fragment stage writes; a pipeline-overridable constant, so the choice costs
/// nothing at run time. The discriminants are the values of the shader's `OUTPUT` (its
/// `OUTPUT_*` constants; tests/suite/shader_layout.rs checks them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Output {
    /// The shaded image.
    #[default]
    Shaded = 0,
    /// White where the camera ray hits any object, black where it misses.
    HitMask = 1,
    /// The camera ray's hit distance `t` as f32 bits in the four channels; needs an
    /// `Rgba8Unorm` target (see [`crate::gpu::render_distances`]).
    Distance = 2,
    /// White where the hit distance or the shaded colour is NaN or infinite.
    NonFinite = 3,
    /// The shaded image, and the ray inspector's log of one pixel's rays (the built-in
    /// tracer's `INSPECT`, shaders/inspect.wgsl; src/inspect/gpu.rs reads it).
    Inspect = 4,
}

/// Why the renderer could not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The shader failed validation (naga), located in the user's files.
    #[error(transparent)]
    Shader(#[from] ShaderError),
    /// wgpu refused the pipeline, or a renderer was used with the wrong target.
    #[error("shader or pipeline error:\n{0}")]
    Pipeline(String),
    /// The camera is degenerate.
    #[error(transparent)]
    Camera(#[from] CameraError),
    /// An image size of zero or one beyond what the device supports.
    #[error("image size {width}x{height} is not supported: each side must be 1..={max}")]
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The device's largest 2D texture side.
        max: u32,
    },
    /// A scene array does not fit in one storage buffer binding.
    #[error(
        "the scene's {what} take {bytes} bytes, more than this device's storage buffer limit of {limit} bytes"
    )]
    SceneTooLarge {
        /// Which array.
        what: &'static str,
        /// Its size.
        bytes: u64,
        /// The device's limit.
        limit: u64,
    },
    /// Reading the image back from the GPU failed.
    #[error("reading the image back from the GPU failed: {0}")]
    Readback(String),
}

/// Everything that may change from one frame to the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameParams {
    /// The camera's basis, built on the CPU in f64.
    pub basis: Basis,
    /// The camera's film.
    pub film: Film,
    /// The camera's lens, its `focus` resolved to [`Camera::focus_distance`] (always
    /// `Some` from [`FrameParams::new`]; a `None` here is sent as focus 1).
    pub lens: Lens,
    /// Size of the target in pixels; must equal the size of the view rendered into.
    pub resolution: [u32; 2],
    /// Seconds since the start (the viewer's clock can be paused and reset).
    pub time: f32,
    /// Frames drawn since the start.
    pub frame_index: u32,
    /// Mouse position in pixels from the top-left, then normalised to 0..1.
    pub mouse: [f32; 4],
    /// Mouse buttons held: bit 0 left, bit 1 right, bit 2 middle.
    pub mouse_buttons: u32,
    /// Frames already averaged into the previous frame; 0 draws the frame on its own.
    pub accumulated: u32,
    /// Seconds since the previous frame (1/60 unless a clock says otherwise).
    pub time_delta: f32,
    /// The date ([`crate::site::date`]).
    pub date: [f32; 4],
    /// GLSL Sandbox's surface ([`crate::site::Surface::uniform`]).
    pub surface: [f32; 4],
    /// Shadertoy's `iMouse` ([`crate::site::ShadertoyMouse`]).
    pub clicks: [f32; 4],
}

impl FrameParams {
    /// Frame parameters for `camera` at `resolution` at time zero, or why that camera
    /// cannot be used.
    pub fn new(camera: &Camera, resolution: [u32; 2]) -> Result<FrameParams, CameraError> {
        Ok(FrameParams {
            basis: camera.basis()?,
            film: camera.film,
            lens: Lens { aperture: camera.lens.aperture, focus: Some(camera.focus_distance()) },
            resolution,
            time: 0.0,
            frame_index: 0,
            mouse: [0.0; 4],
            mouse_buttons: 0,
            accumulated: 0,
            time_delta: 1.0 / 60.0,
            date: crate::site::date(std::time::SystemTime::now()),
            surface: crate::site::Surface::default().uniform(resolution),
            clicks: [0.0; 4],
        })
    }

    /// The left button pressed at `(x, y)`, pixels from the top-left of the image, on
    /// this frame and held: `frame.mouse` and the buttons for WGSL and GLSL Sandbox,
    /// `iMouse` for Shadertoy (`render --mouse`).
    pub fn press_mouse(&mut self, x: f32, y: f32) {
        let [w, h] = self.resolution.map(|v| v.max(1) as f32);
        self.mouse = [x, y, x / w, y / h];
        self.mouse_buttons = 1;
        let mut clicks = crate::site::ShadertoyMouse::default();
        clicks.press(x / w, y / h);
        self.clicks = clicks.uniform(self.resolution);
    }
}
