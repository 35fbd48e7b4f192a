use crate::common::{EXAMPLE_SCENES, check_golden, example_scene, gpu_render, require_gpu, resolution_for};
use raysandbox::renderer::Output;

/// Each example scene at 320 pixels wide matches `tests/golden/<scene>.png`.
///
/// The goldens were rendered on lavapipe (Mesa llvmpipe, Vulkan) and inspected by eye
/// before being checked in. Lavapipe reproduces them exactly; the tolerance (mean 0.003,
/// i.e. under 1/255 on average, and at most 0.5% of pixels noticeably different) leaves
/// room for other drivers' f32 rounding, which moves shadow and silhouette edges by a
/// pixel here and there, while any change to shading or geometry exceeds it.
#[test]
fn example_scenes_match_their_goldens() {
    let gpu = require_gpu!();
    for name in EXAMPLE_SCENES {
        let scene = example_scene(name);
        let image = gpu_render(gpu, &scene, resolution_for(&scene, 320), Output::Shaded);
        check_golden(name, &image, 0.003, 0.005);
    }
}
