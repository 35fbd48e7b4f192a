//! What one snapshot renders: a shader (any dialect), a scene, or a shader over a scene,
//! at a size, a clock, a mouse and accuracy knobs, headless. `raysandbox render` and
//! `raysandbox snapshot` both draw through [`Setup::render`].

use std::path::PathBuf;

use image::RgbaImage;

use crate::accuracy::Knobs;
use crate::dialect::Dialect;
use crate::gpu::{Gpu, OFFSCREEN_FORMAT, render_sequence};
use crate::renderer::{FrameParams, Output, RenderError, Renderer};
use crate::scene::{Scene, SceneError};
use crate::shader::{ComposedShader, Disk, ShaderError};

/// A headless render.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// The shader; the built-in ray tracer when `None`.
    pub shader: Option<PathBuf>,
    /// The shader's dialect; detected when `None`.
    pub dialect: Option<Dialect>,
    /// The scene; the built-in one when `None`.
    pub scene: Option<PathBuf>,
    /// Width and height; a missing one follows the film's aspect ratio (640 wide when
    /// both are missing).
    pub width: Option<u32>,
    pub height: Option<u32>,
    /// The clock, in seconds, at the first frame.
    pub time: f32,
    /// Frames drawn, 1/60 s apart, each reading the one before; the last is the image.
    pub frames: u32,
    /// The left button held at these pixels from the top-left, from the first frame on.
    pub mouse: Option<[f32; 2]>,
    /// Accuracy knobs over the scene's.
    pub knobs: Knobs,
    /// Keep the alpha the shader returned; otherwise the image is opaque, as both sites
    /// and the window show it (a Shadertoy shader whose `mainImage` never sets alpha
    /// returns 0 there, and a PNG with alpha 0 looks empty in every image viewer).
    pub alpha: bool,
}

impl Default for Setup {
    fn default() -> Setup {
        Setup {
            shader: None,
            dialect: None,
            scene: None,
            width: None,
            height: None,
            time: 0.0,
            frames: 1,
            mouse: None,
            knobs: Knobs::default(),
            alpha: false,
        }
    }
}

/// Why a setup cannot render.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Shader(#[from] ShaderError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error("the scene's camera cannot be used: {0}")]
    Camera(#[from] crate::camera::CameraError),
    #[error(transparent)]
    Graph(#[from] crate::multipass::GraphError),
}

/// What is drawn: the scene, the shader and the first frame's parameters.
pub struct Prepared {
    pub scene: Scene,
    /// `None`: the built-in ray tracer (or a multipass shader's `passes`).
    pub shader: Option<ComposedShader>,
    /// A multipass shader's passes, composed (src/multipass/), in place of `shader`.
    pub passes: Option<Vec<crate::multipass::ComposedPass>>,
    /// What of a multipass shader reads black or was left out, one line each.
    pub warnings: Vec<String>,
    pub frame: FrameParams,
    /// The knobs `auto` decided, for reports.
    pub decisions: Vec<crate::auto::Decision>,
    /// The shader's parameter block ([`crate::params::ParamsLayout::bytes`]) for
    /// `record`; `None`: its declared defaults.
    pub params: Option<Vec<u8>>,
}

impl Setup {
    /// A shader's setup.
    pub fn shader(path: impl Into<PathBuf>) -> Setup {
        Setup { shader: Some(path.into()), ..Setup::default() }
    }

    /// A scene's setup.
    pub fn scene(path: impl Into<PathBuf>) -> Setup {
        Setup { scene: Some(path.into()), ..Setup::default() }
    }

    /// This setup at `width` x `height`.
    pub fn size(self, width: u32, height: u32) -> Setup {
        Setup { width: Some(width), height: Some(height), ..self }
    }

    /// This setup at time `time`.
    pub fn at(self, time: f32) -> Setup {
        Setup { time, ..self }
    }

    /// This setup after `frames` frames.
    pub fn frames(self, frames: u32) -> Setup {
        Setup { frames, ..self }
    }

    /// Reads and composes what the setup names (no GPU needed): errors come before
    /// any GPU work.
    pub fn prepare(&self) -> Result<Prepared, SetupError> {
        let mut scene = match &self.scene {
            Some(path) => crate::loader::load(path)?,
            None => crate::loader::builtin(),
        };
        // On a camera path, the camera of the first frame's time.
        if !scene.camera_keys.is_empty() {
            scene.camera = crate::camera::keys::camera_at(&scene.camera_keys, f64::from(self.time));
        }
        let geometry = crate::auto::GeometryFacts::of(&scene);
        let decisions = crate::auto::apply_knobs(&mut scene, &self.knobs, &geometry);
        let (mut shader, mut passes, mut warnings) = (None, None, Vec::new());
        match &self.shader {
            Some(path) if crate::multipass::is_multipass(path) => {
                let opened = crate::multipass::open(path)?;
                passes = Some(crate::multipass::compose(&opened.graph)?);
                warnings = opened.warnings;
            }
            Some(path) => shader = Some(ComposedShader::compose_as(path, &Disk, self.dialect)?),
            None => {}
        }
        let mut frame = FrameParams::new(&scene.camera, self.resolution(&scene))?;
        frame.time = self.time;
        if let Some([x, y]) = self.mouse {
            frame.press_mouse(x, y);
        }
        Ok(Prepared { scene, shader, passes, warnings, frame, decisions, params: None })
    }

    /// The image size for `scene`.
    pub fn resolution(&self, scene: &Scene) -> [u32; 2] {
        let aspect = scene.camera.film.width / scene.camera.film.height;
        let derive = |side: u32, ratio: f64| ((f64::from(side) * ratio).round() as u32).max(1);
        match (self.width, self.height) {
            (Some(w), Some(h)) => [w, h],
            (Some(w), None) => [w, derive(w, 1.0 / aspect)],
            (None, Some(h)) => [derive(h, aspect), h],
            (None, None) => [640, derive(640, 1.0 / aspect)],
        }
    }

    /// Renders on `gpu`: [`Setup::frames`] frames, the last read back.
    pub fn render(&self, gpu: &Gpu) -> Result<RgbaImage, SetupError> {
        self.prepare()?.render_frames(gpu, self.frames, self.alpha)
    }
}

impl Prepared {
    /// Draws `frames` frames (at least one) and reads back the last, opaque unless
    /// `alpha` ([`Setup::alpha`]).
    pub fn render_frames(self, gpu: &Gpu, frames: u32, alpha: bool) -> Result<RgbaImage, SetupError> {
        if let Some(passes) = self.passes {
            let mut graph = crate::multipass::runner::PassGraph::new(gpu, passes)?;
            for warning in self.warnings.iter().chain(graph.warnings()) {
                log::warn!("{warning}");
            }
            let mut image = crate::multipass::runner::render_sequence(gpu, &mut graph, &self.frame, frames)?;
            if !alpha {
                make_opaque(&mut image);
            }
            return Ok(image);
        }
        let shader = self.shader.unwrap_or_else(ComposedShader::builtin);
        let renderer =
            Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &self.scene, Output::Shaded, shader)?;
        let mut image = render_sequence(gpu, &renderer, &self.frame, frames)?;
        if !alpha {
            make_opaque(&mut image);
        }
        Ok(image)
    }
}

/// Sets every pixel's alpha to 255: the image as the window shows it.
pub fn make_opaque(image: &mut RgbaImage) {
    for pixel in image.pixels_mut() {
        pixel.0[3] = 255;
    }
}
