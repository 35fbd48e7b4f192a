use crate::common::{
    EXAMPLE_SCENES, SRGB_ON_LAVAPIPE, Stored, check_golden, example_scene, gpu_render, require_gpu,
    resolution_for,
};
use raysandbox::renderer::Output;

/// Each example scene at 320 pixels wide matches `tests/golden/<scene>.png`.
///
/// The goldens were rendered on lavapipe (Mesa llvmpipe, Vulkan) and inspected by eye
/// before being checked in. On lavapipe in CI a channel may move by one level on at most
/// a fifth of the pixels (CPUs round the sRGB store differently: `Stored::Srgb`);
/// elsewhere the tolerance (mean 0.003,
/// i.e. under 1/255 on average, and at most 0.5% of pixels noticeably different) leaves
/// room for other drivers' f32 rounding, which moves shadow and silhouette edges by a
/// pixel here and there, while any change to shading or geometry exceeds it.
#[test]
fn example_scenes_match_their_goldens() {
    let gpu = require_gpu!();
    for name in EXAMPLE_SCENES {
        let scene = example_scene(name);
        let image = gpu_render(gpu, &scene, resolution_for(&scene, 320), Output::Shaded);
        check_golden(name, Stored::Srgb, &image, 0.003, 0.005);
    }
}

/// The lavapipe tolerance still catches a one-level shading change where it matters:
/// the floor of default.toml 0.67% brighter (0.75 to 0.755) moves a third of the pixels
/// by one level, and fails; the golden itself passes.
#[test]
fn a_one_level_change_of_the_floor_fails_the_golden() {
    let gpu = require_gpu!();
    let dir = tempfile::tempdir().unwrap();
    let golden = dir.path().join("default.png");
    std::fs::copy(crate::common::root().join("tests/golden/default.png"), &golden).unwrap();
    let mut scene = example_scene("default");
    let size = resolution_for(&scene, 320);
    let same = gpu_render(gpu, &scene, size, Output::Shaded);
    let check = |image| raysandbox::snapshot::check(&golden, image, &SRGB_ON_LAVAPIPE);
    assert!(matches!(check(&same), raysandbox::snapshot::Outcome::Pass(_)), "the golden passes");
    let floor = scene.materials.iter().position(|m| m.name.as_deref() == Some("floor")).expect("a floor");
    scene.materials[floor].color = scene.materials[floor].color * (0.755 / 0.75);
    let brighter = gpu_render(gpu, &scene, size, Output::Shaded);
    match check(&brighter) {
        raysandbox::snapshot::Outcome::Fail { metrics: Some(m), .. } => {
            assert_eq!(m.max_channel, 1, "a one-level change: {m:?}");
        }
        other => panic!("a brighter floor passed: {other:?}"),
    }
}
