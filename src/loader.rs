//! Scenes as the program uses them: a scene file parsed as written (src/scene/), then
//! the accuracy knobs it leaves to `auto` decided for its own camera (src/auto.rs).
//! Parsing knows nothing of `auto`'s decisions; this is the one place above both that
//! joins them. The viewer decides again as its camera moves.

use std::path::Path;

use crate::auto::{GeometryFacts, apply};
use crate::scene::{Scene, SceneError};

/// Reads and validates a scene file ([`Scene::load`]) and decides its `auto` knobs.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    Scene::load(path).map(decided)
}

/// Parses a scene from TOML text ([`Scene::from_toml`]) and decides its `auto` knobs.
pub fn from_toml(source: &str, file: &str) -> Result<Scene, SceneError> {
    Scene::from_toml(source, file).map(decided)
}

/// The built-in scene (`examples/scenes/whitted.toml`), its `auto` knobs decided.
pub fn builtin() -> Scene {
    decided(Scene::builtin())
}

/// The lecture's diffuse scene (`examples/scenes/default.toml`), its `auto` knobs
/// decided.
pub fn diffuse() -> Scene {
    decided(Scene::diffuse())
}

/// `scene` with the knobs of `scene.auto` decided for the scene's camera.
fn decided(mut scene: Scene) -> Scene {
    let camera = scene.camera;
    let geometry = GeometryFacts::of(&scene);
    apply(&mut scene, &camera, &geometry);
    scene
}
