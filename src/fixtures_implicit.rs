//! Scenes of the scene's own implicit functions built in code (docs/design.md §17.6),
//! for `bench shapes` and the tests: the showcase's blob and the extremes, each function
//! given as WGSL text (no file on disk).

use std::path::Path;
use std::sync::Arc;

use glam::DVec3;

use crate::camera::{Camera, Film, Lens};
use crate::fixtures::{AccuracyCase, REFERENCE_ACCURACY, test_scene};
use crate::scene::implicit::{ImplicitFunction, function_file_from_text};
use crate::scene::{Scene, Shape, ShapeKind};

/// The showcase's blend of balls and a bar, examples/scenes/blend.wgsl.
pub const BLEND_WGSL: &str = include_str!("../examples/scenes/blend.wgsl");

/// 3 (|p| - 0.5): a ball whose function is three times as steep as its distance.
pub const STEEP_BALL_WGSL: &str = "fn f(p: vec3<f32>) -> f32 { return 3.0 * (length(p) - 0.5); }";

/// A shell of the ball of radius 0.5, 0.004 thick.
pub const THIN_SHELL_WGSL: &str = "fn f(p: vec3<f32>) -> f32 { return abs(length(p) - 0.5) - 0.002; }";

/// A ball of radius 1 centred 1e5 along x.
pub const FAR_BALL_WGSL: &str =
    "fn f(p: vec3<f32>) -> f32 { return length(p - vec3<f32>(100000.0, 0.0, 0.0)) - 1.0; }";

/// A scene of one implicit surface: `function` of `wgsl` (named `name` in messages) in
/// the box `[lo, hi]`, with the bound `lipschitz`, seen from `from` towards `to`, grey
/// under test_scene's light, with the reference's knobs.
pub fn implicit_scene(
    name: &str,
    wgsl: &str,
    function: &str,
    [lo, hi]: [DVec3; 2],
    lipschitz: Option<f64>,
    [from, to]: [DVec3; 2],
) -> Scene {
    let file = function_file_from_text(Path::new(name), name, wgsl.to_string())
        .unwrap_or_else(|e| panic!("the fixture's WGSL is valid: {e}"));
    let camera = Camera { from, to, up: DVec3::Y, film: Film::default(), lens: Lens::default() };
    let mut scene = test_scene(camera, Vec::new(), Vec::new());
    scene.functions = vec![ImplicitFunction { file: Arc::new(file), name: function.to_string() }];
    let half = 0.5 * (hi - lo);
    scene.shapes = vec![Shape {
        kind: ShapeKind::Implicit { function: 0, half, lipschitz },
        center: lo + half,
        axes: [DVec3::X, DVec3::Y, DVec3::Z],
        material: 0,
    }];
    scene.accuracy = REFERENCE_ACCURACY;
    scene
}

/// What `bench shapes` measures the implicit root finders on: the blob (Lipschitz 1),
/// the steep ball with no bound given, the thin shell (Lipschitz 1) and the far ball.
pub fn implicit_cases() -> Vec<AccuracyCase> {
    let ball_box = [DVec3::splat(-0.6), DVec3::splat(0.6)];
    let ball_view = [DVec3::new(0.0, 0.3, 2.0), DVec3::ZERO];
    let far = DVec3::new(1e5, 0.0, 0.0);
    vec![
        AccuracyCase {
            name: "blob",
            scene: implicit_scene(
                "blend.wgsl",
                BLEND_WGSL,
                "blob",
                [DVec3::new(0.6, -0.05, 0.95), DVec3::new(2.2, 1.1, 2.35)],
                Some(1.0),
                [DVec3::new(1.4, 1.2, 4.0), DVec3::new(1.4, 0.5, 1.6)],
            ),
            resolution: [96, 54],
        },
        AccuracyCase {
            name: "ball, 3x steep, no bound",
            scene: implicit_scene("steep.wgsl", STEEP_BALL_WGSL, "f", ball_box, None, ball_view),
            resolution: [96, 54],
        },
        AccuracyCase {
            name: "shell 0.004 thick",
            scene: implicit_scene("shell.wgsl", THIN_SHELL_WGSL, "f", ball_box, Some(1.0), ball_view),
            resolution: [96, 54],
        },
        AccuracyCase {
            name: "ball at 1e5",
            scene: implicit_scene(
                "far.wgsl",
                FAR_BALL_WGSL,
                "f",
                [far - DVec3::splat(1.2), far + DVec3::splat(1.2)],
                Some(1.0),
                [far + DVec3::new(0.0, 0.5, 4.0), far],
            ),
            resolution: [96, 54],
        },
    ]
}
