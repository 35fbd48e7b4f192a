//! Helpers shared by the test modules: the GPU, scene loading, rendering, golden images.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use image::RgbaImage;
use raysandbox::compare::{compare, difference_image};
use raysandbox::gpu::{Gpu, OFFSCREEN_FORMAT, render_image};
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::scene::Scene;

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

/// Compares `actual` with `tests/golden/<name>.png`. With `RAYSANDBOX_BLESS=1` the golden
/// is (re)written instead. On failure `<name>-actual.png` and `<name>-difference.png` are
/// written next to the golden, and the test panics with the numbers.
pub fn check_golden(name: &str, actual: &RgbaImage, max_mean: f64, max_noticeable_fraction: f64) {
    let dir = root().join("tests/golden");
    let golden_path = dir.join(format!("{name}.png"));
    let ci = std::env::var_os("CI").is_some();
    if std::env::var_os("RAYSANDBOX_BLESS").is_some() {
        // A golden is checked in only after a person has looked at it: never from CI.
        assert!(!ci, "RAYSANDBOX_BLESS is refused under CI: bless goldens locally and look at them");
        actual.save(&golden_path).expect("write golden");
        eprintln!("blessed {}", golden_path.display());
        return;
    }
    let golden = load_png(&golden_path);
    let fail = |why: String| -> ! {
        let actual_path = dir.join(format!("{name}-actual.png"));
        actual.save(&actual_path).expect("write actual");
        if golden.dimensions() == actual.dimensions() {
            difference_image(&golden, actual)
                .save(dir.join(format!("{name}-difference.png")))
                .expect("write diff");
        }
        panic!("{name}: {why}; wrote {} (RAYSANDBOX_BLESS=1 regenerates the golden)", actual_path.display());
    };
    if golden.dimensions() != actual.dimensions() {
        fail(format!("size {:?} differs from the golden's {:?}", actual.dimensions(), golden.dimensions()));
    }
    let diff = compare(&golden, actual);
    // The goldens are rendered on lavapipe, which reproduces them exactly: in CI on
    // lavapipe (which `.ci/run` pins) no channel may move by more than 1/255, where the
    // tolerance below, meant for other drivers, would let a real change through.
    let lavapipe = gpu().is_some_and(|gpu| gpu.adapter.get_info().name.contains("llvmpipe"));
    if ci && lavapipe && diff.max > 1 {
        fail(format!(
            "a channel differs by {}/255 on lavapipe, which reproduces its goldens exactly",
            diff.max
        ));
    }
    if diff.mean > max_mean || diff.noticeable_fraction() > max_noticeable_fraction {
        fail(format!(
            "mean error {:.5} (limit {max_mean}), {:.3}% noticeably different pixels (limit {:.3}%)",
            diff.mean,
            100.0 * diff.noticeable_fraction(),
            100.0 * max_noticeable_fraction
        ));
    }
}

/// Reads a PNG as RGBA8.
pub fn load_png(path: &Path) -> RgbaImage {
    image::open(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display())).to_rgba8()
}
