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
pub const EXAMPLE_SCENES: &[&str] = &["default", "spheres", "box", "focus", "whitted", "meshes", "implicit"];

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
            skip(&format!("no GPU adapter ({error})"));
            None
        }
    }
}

/// Reports the running test as skipped, for `why`: a line on the real standard error
/// (not the test's captured output, which a passing test never shows), once per test,
/// with the count so far, so that a run's last such line is its number of skips. Only
/// outside CI: under `CI` the callers fail instead.
pub fn skip(why: &str) {
    use std::io::Write as _;
    static SKIPPED: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let name = std::thread::current().name().unwrap_or("a test").to_string();
    let mut skipped = SKIPPED.lock().unwrap_or_else(|e| e.into_inner());
    if skipped.contains(&name) {
        return;
    }
    skipped.push(name.clone());
    let _ = writeln!(std::io::stderr(), "SKIPPED {name}: {why} ({} skipped so far)", skipped.len());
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
    raysandbox::loader::load(&path).unwrap_or_else(|e| panic!("{e}"))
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

/// How a golden's image was stored, which decides what lavapipe on another CPU may
/// change in it (measured on the goldens themselves, docs/headless.md, "Determinism and adapters").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stored {
    /// An sRGB-encoded target (WGSL, the ray tracer): llvmpipe's encoding at the 8-bit
    /// store rounds differently on different CPUs, by one level, on up to 8.3% of the
    /// pixels of the goldens here (one AMD EPYC against the machine that made them; the
    /// same machine with SSE2, SSE4.1, AVX and 128-bit vectors forced differs by one
    /// level on at most 0.007%).
    Srgb,
    /// GLSL's 8-bit target, values stored as written: byte for byte the same on every
    /// CPU and instruction set measured.
    Unorm,
}

/// A [`Stored::Srgb`] golden's tolerance on lavapipe: see [`check_golden`].
pub const SRGB_ON_LAVAPIPE: Tolerance =
    Tolerance { flip: None, max_channel: Some(1), mean: None, over: Some(0), fraction: Some(0.2) };

/// Compares `actual` with `tests/golden/<name>.png` through the same code as
/// `raysandbox snapshot` (`raysandbox::snapshot::assert_golden`): on failure
/// `<name>.actual.png` and FLIP's heatmap `<name>.diff.png` are written beside the
/// golden; `RAYSANDBOX_BLESS=1` (re)writes it instead, refused under `CI`.
///
/// The goldens are rendered on lavapipe. In CI on lavapipe (which `.ci/run` pins), a
/// [`Stored::Unorm`] golden must match exactly, and in a [`Stored::Srgb`] one a channel
/// may move by one level on at most a fifth of the pixels: more than twice the 8.3%
/// measured across CPUs, and less than a one-level change of a large surface (the
/// floor of every example scene covers more than a fifth) or any two-level change.
/// Elsewhere the tolerance for other drivers (`max_mean`, and `max_noticeable_fraction`
/// of pixels off by more than `ImageDiff::NOTICEABLE`) applies.
pub fn check_golden(
    name: &str,
    stored: Stored,
    actual: &RgbaImage,
    max_mean: f64,
    max_noticeable_fraction: f64,
) {
    let golden = root().join("tests/golden").join(format!("{name}.png"));
    let ci = std::env::var_os("CI").is_some();
    let lavapipe = gpu().is_some_and(|gpu| gpu.adapter.get_info().name.contains("llvmpipe"));
    let tolerance = match (ci && lavapipe, stored) {
        (true, Stored::Unorm) => Tolerance::EXACT,
        (true, Stored::Srgb) => SRGB_ON_LAVAPIPE,
        (false, _) => Tolerance {
            mean: Some(max_mean),
            over: Some(ImageDiff::NOTICEABLE),
            fraction: Some(max_noticeable_fraction),
            ..Tolerance::default()
        },
    };
    assert_golden(&golden, actual, &tolerance);
}

/// Reads a PNG as RGBA8.
pub fn load_png(path: &Path) -> RgbaImage {
    image::open(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display())).to_rgba8()
}
