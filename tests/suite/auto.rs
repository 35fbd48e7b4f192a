//! `auto` (src/auto.rs): its thresholds where the sweeps put them, the documented
//! variant for the documented scenes, the switch as the camera moves away, and explicit
//! choices winning over it.

use glam::DVec3;
use raysandbox::accuracy::{Accel, Knob, Knobs, OffsetMethod, SphereForm, TriangleForm};
use raysandbox::auto::{AutoKnobs, GeometryFacts, LECTURE_SPHERE_MAX_RATIO, apply, apply_knobs, decide};
use raysandbox::bench::sweeps::{
    Sweep, implicit_sweep, offset_sweep, quadric_sweep, sphere_sweep, torus_sweep, triangle_sweep,
};
use raysandbox::fixtures::{acne_scene, far_sphere_scene, icosphere_scene};
use raysandbox::scene::Scene;

use crate::common::{example_scene, require_gpu};

/// Each threshold of src/auto.rs against a sweep run now on the GPU: every sweep point
/// on the fast variant's side of it within the budget, and an over-budget point within a
/// factor of 10 past it (so the threshold is not far too cautious). A threshold that a
/// driver change or a shader edit moves fails here, not silently in users' images.
#[test]
fn auto_thresholds_are_where_the_sweeps_put_them() {
    let gpu = require_gpu!();
    for sweep in [sphere_sweep(gpu).unwrap(), offset_sweep(gpu).unwrap(), triangle_sweep(gpu).unwrap()] {
        assert_threshold_holds(&sweep);
    }
}

/// The same for the quadric, torus and implicit thresholds.
#[test]
fn auto_thresholds_for_shapes_are_where_the_sweeps_put_them() {
    let gpu = require_gpu!();
    for sweep in [quadric_sweep(gpu).unwrap(), torus_sweep(gpu).unwrap(), implicit_sweep(gpu).unwrap()] {
        assert_threshold_holds(&sweep);
    }
}

fn assert_threshold_holds(sweep: &Sweep) {
    let points: Vec<String> =
        sweep.points.iter().map(|p| format!("{:.2e}: {:.3}%", p.x, p.error * 100.0)).collect();
    eprintln!("{} ({}): {}", sweep.name, sweep.variant, points.join(", "));
    sweep.threshold_holds(10.0).unwrap_or_else(|e| panic!("{e}"));
}

/// The shapes' picks: a torus near the eye keeps the closed form and one farther than
/// the threshold gets the bracketed solver; a quadric near the eye keeps the textbook
/// form, an endless one (no box) gets the stable form; the ball's distance function
/// near the eye is sphere traced and far from it bracketed; an endless plane is seen to
/// the horizon, so the offset is scale-aware. `check`'s reasons name the shape.
#[test]
fn auto_picks_each_shapes_form_by_its_distance_in_sizes() {
    use raysandbox::accuracy::{ImplicitMethod, QuadricForm, TorusForm};
    use raysandbox::auto::CLOSED_TORUS_MAX_RATIO;
    use raysandbox::fixtures::{far_torus_scene, paraboloid_scene};
    use raysandbox::scene::{NamedQuadric, PlaneBound, Shape, ShapeKind, shapes::basis_about};
    // far_torus_scene's torus has outer radius 2.5.
    assert_eq!(auto_of(far_torus_scene(2.5 * 3.0)).torus, TorusForm::Closed);
    let far = Scene { auto: AutoKnobs::ALL, ..far_torus_scene(2.5 * 2.0 * CLOSED_TORUS_MAX_RATIO) };
    let (accuracy, decisions) = decide(&far, &far.camera, far.accuracy, far.auto, &GeometryFacts::of(&far));
    assert_eq!(accuracy.torus, TorusForm::Bracketed);
    let torus = decisions.iter().find(|d| d.knob == "torus").unwrap();
    assert!(torus.reason.starts_with("shape 0 is 8.0e0 outer radii"), "{torus}");
    assert_eq!(auto_of(paraboloid_scene()).quadric, QuadricForm::Lecture);
    let mut endless = paraboloid_scene();
    endless.shapes[0].kind = NamedQuadric::Cylinder { radius: 1.0, height: None }.surface();
    assert_eq!(auto_of(endless).quadric, QuadricForm::Stable);
    let ball = |distance: f64| {
        raysandbox::fixtures_implicit::implicit_scene(
            "ball",
            "fn f(p: vec3<f32>) -> f32 { return length(p) - 1.0; }",
            "f",
            [DVec3::splat(-1.1), DVec3::splat(1.1)],
            Some(1.0),
            [DVec3::new(0.0, 0.0, distance), DVec3::ZERO],
        )
    };
    assert_eq!(auto_of(ball(5.0)).implicit, ImplicitMethod::OverRelaxed);
    assert_eq!(auto_of(ball(50.0)).implicit, ImplicitMethod::Bisection);
    let mut floor = far_sphere_scene(5.0);
    assert_eq!(auto_of(floor.clone()).offset, OffsetMethod::Fixed);
    floor.shapes.push(Shape {
        kind: ShapeKind::Plane { bound: PlaneBound::Unbounded },
        center: DVec3::new(0.0, -2.0, 0.0),
        axes: basis_about(DVec3::Y),
        material: 0,
    });
    assert_eq!(auto_of(floor).offset, OffsetMethod::ScaleAware);
}

fn auto_of(mut scene: Scene) -> raysandbox::accuracy::Accuracy {
    scene.auto = AutoKnobs::ALL;
    let geometry = GeometryFacts::of(&scene);
    let camera = scene.camera;
    apply(&mut scene, &camera, &geometry);
    scene.accuracy
}

/// The documented picks: near the origin the lecture's forms (and brute force for a
/// handful of objects); a sphere at 1e4 the stable form; a closed mesh, whose edges are
/// all shared, Möller–Trumbore and the BVH; the acne scene at 1e5 the scale-aware offset.
#[test]
fn auto_picks_the_documented_variant_for_each_scene() {
    let near = auto_of(far_sphere_scene(5.0));
    assert_eq!(
        (near.sphere, near.offset, near.accel),
        (SphereForm::Lecture, OffsetMethod::Fixed, Accel::None)
    );
    assert_eq!(auto_of(far_sphere_scene(1e4)).sphere, SphereForm::Stable);
    let mesh = auto_of(icosphere_scene());
    assert_eq!((mesh.triangle, mesh.accel), (TriangleForm::MollerTrumbore, Accel::Bvh));
    let acne = auto_of(acne_scene(1e4, DVec3::new(1e5, 0.0, 0.0)));
    assert_eq!(acne.offset, OffsetMethod::ScaleAware);
    // The example scenes: every knob of default.toml is auto, meshes.toml sets its own.
    let default = example_scene("default");
    assert_eq!(default.auto, AutoKnobs::ALL);
    assert_eq!(default.accuracy.triangle, TriangleForm::MollerTrumbore, "the floor quad shares an edge");
    // meshes.toml chooses every knob but the sphere form (and the quadric, torus and
    // implicit forms, which it has no use for).
    let meshes = example_scene("meshes");
    assert_eq!(meshes.auto, AutoKnobs::of(&[Knob::Sphere, Knob::Quadric, Knob::Torus, Knob::Implicit]));
    assert_eq!(meshes.accuracy.triangle, TriangleForm::Watertight, "the file's choice");
    // The showcase's blob gives its Lipschitz bound: over-relaxed sphere tracing.
    let showcase = example_scene("implicit");
    assert_eq!(showcase.accuracy.implicit, raysandbox::accuracy::ImplicitMethod::OverRelaxed);
}

/// Orbiting away from a sphere (here: backing off along the view axis) switches it to
/// the stable form past the threshold, and back on the way in.
#[test]
fn auto_switches_as_the_camera_moves_away() {
    let scene = Scene { auto: AutoKnobs::ALL, ..far_sphere_scene(10.0) };
    let geometry = GeometryFacts::of(&scene);
    let mut seen = Vec::new();
    for distance in [10.0, 100.0, 1e3, 1e4, 1e3, 10.0] {
        let camera =
            raysandbox::camera::Camera { from: DVec3::new(0.0, 0.0, distance - 10.0), ..scene.camera };
        let (accuracy, decisions) = decide(&scene, &camera, scene.accuracy, scene.auto, &geometry);
        if distance > LECTURE_SPHERE_MAX_RATIO {
            assert!(decisions[0].reason.contains(&format!("{:.1e} radii", distance)), "{}", decisions[0]);
        }
        seen.push(accuracy.sphere);
    }
    use SphereForm::{Lecture, Stable};
    assert_eq!(seen, [Lecture, Lecture, Stable, Stable, Stable, Lecture]);
}

/// A variant in the file, or on the command line, is kept whatever the scene; `auto` on
/// the command line takes a knob back from the file.
#[test]
fn explicit_choices_win_over_auto() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("far.toml");
    let source = "[camera]\nfrom = [0.0, 0.0, 0.0]\nto = [0.0, 0.0, -1.0]\nup = [0.0, 1.0, 0.0]\n\
                  [render]\nsphere = \"lecture\"\ntriangle = \"auto\"\n\
                  [[spheres]]\ncenter = [0.0, 0.0, -10000.0]\nradius = 1.0\n";
    std::fs::write(&path, source).unwrap();
    let mut scene = raysandbox::loader::load(&path).unwrap();
    assert_eq!(scene.accuracy.sphere, SphereForm::Lecture, "the file's lecture stays at 1e4 radii");
    assert_eq!(scene.auto, AutoKnobs::ALL.without(Knob::Sphere));
    let geometry = GeometryFacts::of(&scene);
    let back_to_auto = Knobs { auto: AutoKnobs::of(&[Knob::Sphere]), ..Knobs::default() };
    apply_knobs(&mut scene, &back_to_auto, &geometry);
    assert_eq!(scene.accuracy.sphere, SphereForm::Stable, "--sphere auto decides again");
    let chosen = Knobs { sphere: Some(SphereForm::Lecture), ..Knobs::default() };
    apply_knobs(&mut scene, &chosen, &geometry);
    assert_eq!(scene.accuracy.sphere, SphereForm::Lecture, "--sphere lecture wins");
    assert!(!scene.auto.has(Knob::Sphere));
}
