//! Helpers shared by the test modules: the GPU, scene loading, rendering, golden images.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use image::RgbaImage;
use raysandbox::compare::ImageDiff;
use raysandbox::gpu::{Gpu, OFFSCREEN_FORMAT, render_image};
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::scene::Scene;
use raysandbox::snapshot::{Tolerance, assert_golden};

/// The example scenes every image test covers.
pub const EXAMPLE_SCENES: &[&str] = &["default", "spheres", "box", "focus", "whitted", "meshes"];

/// One device for the whole test binary (creating one per test costs ~100 ms on
/// lavapipe). `None` when there is no adapter and `CI` is unset; panics when `CI` is set,
/// so that a CI machine without a GPU driver fails instead of passing vacuously.
pub fn gpu() -> Option<&'static Gpu> {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::headless().map_err(|e| e.to_string())) {
        Ok(gpu) => Some(gpu),
        Err(error) if std::env::var_os("CI").is_some() => {
            panic!("CI is set, so GPU tests must run, but no GPU is available: {error}")
        }
        Err(error) => {
            eprintln!("skipping GPU test: {error}");
            None
        }
    }
}

/// The GPU, or return from the test (see [`gpu`]).
macro_rules! require_gpu {
    () => {
        match crate::common::gpu() {
            Some(gpu) => gpu,
            None => return,
        }
    };
}
pub(crate) use require_gpu;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Loads `examples/scenes/<name>.toml`.
pub fn example_scene(name: &str) -> Scene {
    let path = root().join("examples/scenes").join(format!("{name}.toml"));
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// A test image size with the film's aspect ratio, `width` pixels wide.
pub fn resolution_for(scene: &Scene, width: u32) -> [u32; 2] {
    let film = scene.camera.film;
    [width, ((f64::from(width) * film.height / film.width).round() as u32).max(1)]
}

/// Renders `scene` from its own camera on the GPU.
pub fn gpu_render(gpu: &Gpu, scene: &Scene, resolution: [u32; 2], output: Output) -> RgbaImage {
    let frame = FrameParams::new(&scene.camera, resolution).expect("valid camera");
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, scene, output).expect("pipeline builds");
    render_image(gpu, &renderer, &frame).expect("render succeeds")
}

/// Compares `actual` with `tests/golden/<name>.png` through the same code as
/// `raysandbox snapshot` (`raysandbox::snapshot::assert_golden`): on failure
/// `<name>.actual.png` and FLIP's heatmap `<name>.diff.png` are written beside the
/// golden; `RAYSANDBOX_BLESS=1` (re)writes it instead, refused under `CI`.
///
/// The goldens are rendered on lavapipe, which reproduces them exactly: in CI on
/// lavapipe (which `.ci/run` pins) no channel may move by more than 1/255, where the
/// tolerance for other drivers (`max_mean`, and `max_noticeable_fraction` of pixels off
/// by more than `ImageDiff::NOTICEABLE`) would let a real change through.
pub fn check_golden(name: &str, actual: &RgbaImage, max_mean: f64, max_noticeable_fraction: f64) {
    let golden = root().join("tests/golden").join(format!("{name}.png"));
    let ci = std::env::var_os("CI").is_some();
    let lavapipe = gpu().is_some_and(|gpu| gpu.adapter.get_info().name.contains("llvmpipe"));
    let tolerance = if ci && lavapipe {
        Tolerance::max_channel(1)
    } else {
        Tolerance {
            mean: Some(max_mean),
            over: Some(ImageDiff::NOTICEABLE),
            fraction: Some(max_noticeable_fraction),
            ..Tolerance::default()
        }
    };
    assert_golden(&golden, actual, &tolerance);
}

/// Reads a PNG as RGBA8.
pub fn load_png(path: &Path) -> RgbaImage {
    image::open(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display())).to_rgba8()
}
