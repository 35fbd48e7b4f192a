//! Scene-specialised pipelines (docs/design.md §10): the pipeline built for a scene
//! leaves out what the scene does not use, draws the same image as the generic pipeline
//! with everything compiled in, and is cached, so that going back to a seen feature set
//! or knob setting compiles nothing.

use glam::DVec3;
use raysandbox::accuracy::{Accel, Accuracy, SphereForm, TriangleForm};
use raysandbox::features::Features;
use raysandbox::fixtures::{acne_scene, icosphere_scene, quad_scene};
use raysandbox::gpu::{Gpu, OFFSCREEN_FORMAT, render_image};
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::scene::{Light, LightKind, MaterialKind, Scene};

use crate::common::{EXAMPLE_SCENES, example_scene, require_gpu, resolution_for};

fn render(gpu: &Gpu, renderer: &Renderer, scene: &Scene, width: u32) -> image::RgbaImage {
    let frame = FrameParams::new(&scene.camera, resolution_for(scene, width)).expect("valid camera");
    render_image(gpu, renderer, &frame).expect("render")
}

/// Asserts that `scene`'s specialised pipeline draws exactly the generic pipeline's
/// image, with both brute force and the BVH. Exact: the code left out is code no pixel of
/// the scene runs, and lavapipe compiles the code that stays the same way in both.
fn assert_same_as_generic(gpu: &Gpu, scene: &Scene, what: &str) {
    for accel in [Accel::Bvh, Accel::None] {
        let scene = Scene { accuracy: Accuracy { accel, ..scene.accuracy }, ..scene.clone() };
        let mut renderer =
            Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded).expect("builds");
        assert_eq!(renderer.pipeline_build().features, Features::of(&scene), "{what}: specialised");
        let specialised = render(gpu, &renderer, &scene, 160);
        renderer.set_generic(&gpu.device, true).expect("the generic pipeline builds");
        assert_eq!(renderer.pipeline_build().features, Features::ALL, "{what}: generic");
        let generic = render(gpu, &renderer, &scene, 160);
        let differ = specialised.pixels().zip(generic.pixels()).filter(|(a, b)| a != b).count();
        assert_eq!(differ, 0, "{what} ({accel:?}): {differ} pixels differ, specialised against generic");
    }
}

#[test]
fn specialised_and_generic_pipelines_draw_the_same_image_on_every_example_scene() {
    let gpu = require_gpu!();
    for name in EXAMPLE_SCENES {
        let scene = example_scene(name);
        assert_ne!(Features::of(&scene), Features::ALL, "{name} uses every feature: nothing is specialised");
        assert_same_as_generic(gpu, &scene, name);
    }
}

/// Scenes that leave out what every example scene has: no spheres (a quad, a closed
/// mesh), only a directional light, a checker without highlights, and nothing at all.
#[test]
fn specialised_pipelines_match_the_generic_one_on_scenes_without_spheres_or_point_lights() {
    let gpu = require_gpu!();
    let sun = Light {
        kind: LightKind::Directional { direction: DVec3::new(-0.3, -1.0, -0.5).normalize() },
        color: DVec3::ONE,
        intensity: 1.0,
    };
    let quad = Scene { lights: vec![sun], ..quad_scene() };
    assert!(!Features::of(&quad).spheres && !Features::of(&quad).point_lights);
    assert_same_as_generic(gpu, &quad, "quad under the sun");
    let mesh = icosphere_scene();
    assert!(!Features::of(&mesh).spheres);
    assert_same_as_generic(gpu, &mesh, "icosphere");
    let acne = acne_scene(1.0, DVec3::ZERO);
    assert_same_as_generic(gpu, &acne, "acne scene at the origin");
    let empty = Scene { spheres: vec![], triangles: vec![], ..raysandbox::loader::builtin() };
    assert_same_as_generic(gpu, &empty, "no objects");
}

/// A feature that comes into the scene comes into the pipeline: a material turned to
/// glass in place (the viewer's material editor) draws what a fresh renderer draws.
#[test]
fn a_material_turned_to_glass_brings_refraction_into_the_pipeline() {
    let gpu = require_gpu!();
    let scene = example_scene("spheres");
    let mut glass = scene.clone();
    let index = glass.spheres[0].material as usize;
    glass.materials[index].kind = MaterialKind::Glass;
    assert!(!Features::of(&scene).glass && Features::of(&glass).glass);
    let mut renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded).expect("builds");
    assert!(renderer.set_materials(&gpu.device, &gpu.queue, &glass.materials).expect("builds"));
    assert!(renderer.pipeline_build().features.glass, "the pipeline has glass after the edit");
    let edited = render(gpu, &renderer, &glass, 160);
    let fresh = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &glass, Output::Shaded).expect("builds");
    assert_eq!(edited, render(gpu, &fresh, &glass, 160), "edited in place against a fresh renderer");
    assert_ne!(
        edited,
        render(
            gpu,
            &Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded).unwrap(),
            &scene,
            160
        )
    );
}

/// Going back to a feature set or a knob setting seen before takes the pipeline from the
/// cache; a reload that changes neither builds nothing.
#[test]
fn pipelines_are_cached_per_feature_set_and_knobs() {
    let gpu = require_gpu!();
    let spheres = example_scene("spheres");
    let mut renderer =
        Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &spheres, Output::Shaded).expect("builds");
    assert!(!renderer.pipeline_build().cached, "the first pipeline is built");
    let stable = Accuracy { sphere: SphereForm::Stable, ..spheres.accuracy };
    renderer.set_accuracy(&gpu.device, stable).unwrap();
    assert!(!renderer.pipeline_build().cached, "a new knob setting is built");
    renderer.set_accuracy(&gpu.device, spheres.accuracy).unwrap();
    assert!(renderer.pipeline_build().cached, "back to the first setting: from the cache");
    // A triangle knob changes nothing in a scene without triangles: the same pipeline.
    let watertight = Accuracy { triangle: TriangleForm::Watertight, ..spheres.accuracy };
    let before = renderer.cached_pipelines();
    renderer.set_accuracy(&gpu.device, watertight).unwrap();
    assert_eq!(renderer.cached_pipelines(), before, "a knob the scene has no use for builds nothing");
    // Another scene with other features, then back.
    let mesh = example_scene("meshes");
    renderer.set_scene(&gpu.device, &mesh).unwrap();
    assert!(renderer.pipeline_build().features.triangles);
    renderer.set_scene(&gpu.device, &spheres).unwrap();
    assert!(renderer.pipeline_build().cached, "back to the spheres scene: from the cache");
    assert!(!renderer.pipeline_build().features.triangles);
    // A new shader starts a new cache.
    renderer.set_shader(&gpu.device, raysandbox::shader::ComposedShader::builtin()).unwrap();
    assert_eq!(renderer.cached_pipelines(), 1);
}

/// The names of the functions the driver gets for `scene`: the built-in tracer with the
/// scene's functions, its knobs' and features' constants applied and the code they
/// switch off removed (src/dead_code.rs), as the pipeline is built.
fn functions_built_for(name: &str) -> Vec<String> {
    module_built_for(name).functions.iter().filter_map(|(_, f)| f.name.clone()).collect()
}

/// The module of example scene `name`'s pipeline, as the driver gets it.
fn module_built_for(name: &str) -> naga::Module {
    use raysandbox::pipeline::pipeline_constants;
    let path = crate::common::root().join("examples/scenes").join(format!("{name}.toml"));
    let scene = raysandbox::snapshot::Setup::scene(path).prepare().expect("the scene loads").scene;
    let shader = raysandbox::shader::ComposedShader::builtin().with_scene_functions(&scene.functions);
    let (module, _) = shader.validate().expect("the tracer validates");
    let constants = pipeline_constants(Output::Shaded, scene.accuracy, Features::of(&scene));
    let (pruned, _) = raysandbox::dead_code::specialised(&module, &constants).expect("it prunes");
    pruned
}

/// How many copies of function `name` the entry points hold once every call is inlined,
/// as lavapipe does: the sum over its call sites of their callers' copies.
fn inlined_copies(module: &naga::Module, name: &str) -> usize {
    fn calls(block: &naga::Block, out: &mut Vec<naga::Handle<naga::Function>>) {
        for statement in block.iter() {
            match statement {
                naga::Statement::Call { function, .. } => out.push(*function),
                naga::Statement::Block(b) => calls(b, out),
                naga::Statement::If { accept, reject, .. } => {
                    calls(accept, out);
                    calls(reject, out);
                }
                naga::Statement::Switch { cases, .. } => cases.iter().for_each(|c| calls(&c.body, out)),
                naga::Statement::Loop { body, continuing, .. } => {
                    calls(body, out);
                    calls(continuing, out);
                }
                _ => {}
            }
        }
    }
    fn copies_in(module: &naga::Module, body: &naga::Block, name: &str) -> usize {
        let mut sites = Vec::new();
        calls(body, &mut sites);
        sites
            .iter()
            .map(|&f| {
                let callee = &module.functions[f];
                usize::from(callee.name.as_deref() == Some(name)) + copies_in(module, &callee.body, name)
            })
            .sum()
    }
    module.entry_points.iter().map(|e| copies_in(module, &e.function.body, name)).sum()
}

/// lavapipe inlines every call, so a function called at two places is compiled twice:
/// the showcase's pipeline holds the tracing and shading code once (the camera ray is
/// the ray tree's first branch, docs/design.md §7.1), and the implicit showcase's holds
/// the scene's functions once in each root finder's two copies (the closest hit's and
/// the shadow ray's) and in their refinement, once in the gradient and once in the
/// scale-aware offset's Newton step (§17.6): 6 copies, where they were 38. Before, the
/// showcase's build took half as long again and the implicit showcase's twice as long.
#[test]
fn the_tracer_is_inlined_once_and_the_scene_functions_few_times() {
    let whitted = module_built_for("whitted");
    for once in ["closest_hit", "direct_light", "surface_at", "occluded"] {
        assert_eq!(inlined_copies(&whitted, once), 1, "whitted.toml's pipeline: {once}");
    }
    let implicit = module_built_for("implicit");
    assert_eq!(inlined_copies(&implicit, "intersect_implicit"), 2, "closest hit and shadow ray");
    assert_eq!(inlined_copies(&implicit, "shape_gradient"), 1, "the normal, and the Newton step's");
    assert_eq!(inlined_copies(&implicit, "implicit_value"), 6, "implicit.toml's pipeline");
}

/// A pipeline for spheres only does not carry the code of triangles, shapes and
/// implicit surfaces to the driver, which would inline it all before finding it dead
/// (on lavapipe that was most of the build: docs/benchmarks.md, "Start-up"); a scene
/// with shapes keeps theirs. `specialised_and_generic_pipelines_draw_the_same_image…`
/// shows that what is left draws the same.
#[test]
fn code_the_scene_does_not_run_never_reaches_the_driver() {
    let spheres = functions_built_for("spheres");
    for gone in ["intersect_shape", "intersect_torus_closed", "intersect_triangle", "shape_surface"] {
        assert!(!spheres.iter().any(|f| f == gone), "spheres.toml's pipeline has {gone}: {spheres:?}");
    }
    assert!(spheres.iter().any(|f| f == "intersect_sphere"), "{spheres:?}");
    let shapes = functions_built_for("implicit");
    for kept in ["intersect_shape", "intersect_implicit", "shape_surface"] {
        assert!(shapes.iter().any(|f| f == kept), "implicit.toml's pipeline lacks {kept}: {shapes:?}");
    }
}
