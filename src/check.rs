//! `raysandbox check SCENE.toml`: what the scene's pipeline will contain, and for each
//! accuracy knob its variant, where it came from, and the fact of the scene that bears
//! on it: for a knob left to `auto` the reason it was picked (src/auto.rs), for a chosen
//! one the same fact, so that a choice that costs accuracy shows. One line per item.

use crate::accuracy::Accuracy;
use crate::auto::Decision;
use crate::features::Features;
use crate::scene::Scene;

/// Where a knob's value came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// Decided by `auto`.
    Auto,
    /// The file's `[render]` table.
    File,
    /// The command line, over the file.
    CommandLine,
}

impl Source {
    fn name(self) -> &'static str {
        match self {
            Source::Auto => "auto",
            Source::File => "set in the file",
            Source::CommandLine => "set on the command line",
        }
    }
}

/// The report for `scene` (its knobs applied) from `decisions` (one per knob, from
/// [`crate::auto::apply_knobs`]); `chosen_on_command_line(knob)` says which knobs the
/// command line set.
pub fn check_lines(
    scene: &Scene,
    decisions: &[Decision],
    chosen_on_command_line: impl Fn(&str) -> bool,
) -> Vec<String> {
    let features = Features::of(scene);
    let built = features.built_accuracy(scene.accuracy);
    let mut lines = vec![objects_line(scene), shader_line(features, built)];
    for d in decisions {
        let source = if d.automatic {
            Source::Auto
        } else if chosen_on_command_line(d.knob) {
            Source::CommandLine
        } else {
            Source::File
        };
        lines.push(format!("{}: {} ({}) — {}", d.knob, d.variant, source.name(), d.reason));
    }
    if !scene.functions.is_empty() {
        lines.push(functions_line(scene));
    }
    lines
}

/// The scene's own implicit functions, and whether the f64 reference can evaluate them.
fn functions_line(scene: &Scene) -> String {
    let names: Vec<String> =
        scene.functions.iter().map(|f| format!("{} ({})", f.name, f.file.name)).collect();
    let reference = match crate::reference::reference_support(scene) {
        Ok(()) => "the f64 reference evaluates them".to_string(),
        Err(reason) => format!("the f64 reference cannot: {reason}"),
    };
    format!("implicit functions: {} — {reference}", names.join(", "))
}

fn objects_line(scene: &Scene) -> String {
    format!(
        "objects: {} spheres, {} triangles, {} materials, {} lights",
        scene.spheres.len(),
        scene.triangles.len(),
        scene.materials.len(),
        scene.lights.len()
    )
}

fn shader_line(features: Features, built: Accuracy) -> String {
    format!("shader: {}; {} spp", features.describe(built), built.samples)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::auto::{AutoKnobs, GeometryFacts};
    use crate::fixtures::far_sphere_scene;

    #[test]
    fn each_knob_names_its_source() {
        let mut scene = far_sphere_scene(1e4);
        scene.auto = AutoKnobs::of(&[crate::accuracy::Knob::Sphere]);
        let geometry = GeometryFacts::of(&scene);
        let camera = scene.camera;
        let decisions = crate::auto::apply(&mut scene, &camera, &geometry);
        let lines = check_lines(&scene, &decisions, |knob| knob == "accel");
        assert!(lines[1].starts_with("shader: spheres, directional lights; BVH; no bounces"), "{lines:?}");
        assert!(lines[2].starts_with("sphere: stable (auto) — sphere 0 is 1.0e4 radii"), "{lines:?}");
        assert!(lines[3].starts_with("triangle: cramer (set in the file) — no triangles"), "{lines:?}");
        assert!(lines[5].starts_with("accel: bvh (set on the command line)"), "{lines:?}");
        assert_eq!(lines[0], "objects: 1 spheres, 0 triangles, 1 materials, 1 lights");
        assert!(lines[1].ends_with("; 1 spp"), "{lines:?}");
        assert_eq!(lines.len(), 2 + decisions.len());
        assert!(!lines.iter().any(|l| l.starts_with("implicit functions")), "{lines:?}");
        // Nothing chosen on the command line: a chosen knob is the file's.
        let lines = check_lines(&scene, &decisions, |_| false);
        assert!(lines[5].starts_with("accel: bvh (set in the file)"), "{lines:?}");
    }

    #[test]
    fn implicit_functions_say_whether_the_reference_evaluates_them() {
        let mut scene = crate::fixtures_implicit::implicit_cases().remove(0).scene;
        let lines = check_lines(&scene, &[], |_| false);
        assert_eq!(
            lines.last().unwrap(),
            "implicit functions: blob (blend.wgsl) — the f64 reference evaluates them"
        );
        let unsupported = "fn f(p: vec3<f32>) -> f32 { return f32(countOneBits(u32(p.x))); }";
        let file = crate::scene::implicit::function_file_from_text(
            std::path::Path::new("bits.wgsl"),
            "bits.wgsl",
            unsupported.to_string(),
        )
        .unwrap();
        scene.functions[0] =
            crate::scene::implicit::ImplicitFunction { file: std::sync::Arc::new(file), name: "f".into() };
        let lines = check_lines(&scene, &[], |_| false);
        assert!(
            lines.last().unwrap().contains("cannot: bits.wgsl: `f` uses the built-in `countOneBits`"),
            "{lines:?}"
        );
    }
}
