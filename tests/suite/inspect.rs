//! The ray inspector (src/inspect/): the GPU's own tree of one pixel against the f64
//! reference's, where the accuracy report says they part, the debug pipeline's image,
//! and `inspect --json`.

use std::process::Command;

use raysandbox::accuracy::{Accuracy, SphereForm, TriangleForm};
use raysandbox::fixtures::{far_sphere_scene, quad_scene};
use raysandbox::frame::{FrameParams, Output};
use raysandbox::gpu::Gpu;
use raysandbox::inspect::{Inspection, gpu::gpu_inspect, relative_difference};
use raysandbox::scene::Scene;

use raysandbox::compare::mask_from_image;

use crate::common::{example_scene, gpu_render, require_gpu, resolution_for};

fn inspect(gpu: &Gpu, scene: &Scene, resolution: [u32; 2], pixel: [u32; 2]) -> Inspection {
    let frame = FrameParams::new(&scene.camera, resolution).expect("valid camera");
    Inspection::of(gpu, scene, &frame, pixel).unwrap_or_else(|e| panic!("{e}"))
}

fn on_lavapipe(gpu: &Gpu) -> bool {
    gpu.adapter.get_info().name.contains("llvmpipe")
}

fn with(scene: &Scene, accuracy: Accuracy) -> Scene {
    Scene { accuracy, ..scene.clone() }
}

/// The largest relative difference of any quantity but the offset between the two
/// columns of `inspection`, and the largest absolute difference of the offsets.
fn largest_differences(inspection: &Inspection) -> (f64, f64) {
    let (mut relative, mut offset) = (0.0f64, 0.0f64);
    for (a, b) in inspection.gpu.iter().zip(&inspection.f64) {
        let theirs = b.quantities();
        for (name, mine) in a.quantities() {
            let Some((_, reference)) = theirs.iter().find(|(n, _)| *n == name) else {
                panic!("{name} is in the GPU's column only");
            };
            if name == "offset" {
                offset = offset.max(mine.iter().zip(reference).fold(0.0, |m, (x, y)| m.max((x - y).abs())));
            } else {
                relative = relative.max(relative_difference(&mine, reference));
            }
        }
    }
    (relative, offset)
}

/// On the showcase (mirrors, glass, shadows, the checker) and the meshes scene (the
/// BVH), every pixel of a grid has the same tree on the GPU as in f64: the same rays,
/// from the same parents, hitting the same objects, and every quantity within 1e-3
/// relative. The bound: f32 keeps about 7 digits, and a glass path of five bounces
/// loses two or three of them (the largest measured is 2.8e-4, printed). The offsets
/// are differences of nearly equal f32 numbers, so they are held absolutely: within
/// 1e-5, a tenth of the fixed offset. The scale-aware offset (meshes.toml) moves a
/// coordinate by 256 ulps of its own precision, f32's on the GPU and f64's in the
/// reference, so its two columns differ by the method itself and are not compared.
#[test]
fn the_gpus_tree_is_the_f64_tree_on_the_showcase_and_meshes() {
    let gpu = require_gpu!();
    let deepest = check_trees(gpu, "whitted", &example_scene("whitted"), [5, 4], 1e-3);
    assert!(deepest >= 2, "the grid never met a bounce: {deepest}");
    check_trees(gpu, "meshes", &example_scene("meshes"), [5, 4], 1e-3);
}

/// The same on the thin lens (focus.toml: sample 0's lens position, 64 samples a
/// pixel), the planes, quadrics, tori and implicit function of implicit.toml, and the
/// showcase with the lecture's knobs (its sphere formula, Cramer's rule, the fixed
/// offset) and the exact Fresnel equations. implicit.toml is held to 1e-2: its glass
/// ellipsoid reflects rays inside at grazing angles, where a normal's f32 error of 1e-4
/// turns into 1.1e-3 three bounces on (measured at pixel 32,9).
#[test]
fn the_gpus_tree_is_the_f64_tree_through_the_lens_shapes_and_every_knob() {
    let gpu = require_gpu!();
    check_trees(gpu, "focus", &example_scene("focus"), [3, 2], 1e-3);
    check_trees(gpu, "implicit", &example_scene("implicit"), [3, 2], 1e-2);
    let textbook = Accuracy {
        sphere: SphereForm::Lecture,
        triangle: TriangleForm::Cramer,
        offset: raysandbox::accuracy::OffsetMethod::Fixed,
        fresnel: raysandbox::accuracy::Fresnel::Exact,
        ..example_scene("whitted").accuracy
    };
    check_trees(gpu, "whitted, textbook knobs", &with(&example_scene("whitted"), textbook), [3, 3], 1e-3);
}

/// Inspects a `grid` of pixels of `scene` at 64 pixels wide and holds each tree to
/// f64's, every quantity within `bound` relative (the offsets as above); returns the
/// deepest bounce met.
fn check_trees(gpu: &Gpu, name: &str, scene: &Scene, [columns, rows]: [u32; 2], bound: f64) -> u32 {
    let resolution = resolution_for(scene, 64);
    let mut deepest = 0;
    for j in 0..rows {
        for i in 0..columns {
            let pixel =
                [resolution[0] * (2 * i + 1) / (2 * columns), resolution[1] * (2 * j + 1) / (2 * rows)];
            let inspection = inspect(gpu, scene, resolution, pixel);
            assert_eq!(inspection.first_disagreement, None, "{name} {pixel:?}: the trees part");
            assert_eq!(inspection.gpu.len(), inspection.f64.len());
            assert!(!inspection.gpu.is_empty() && inspection.dropped == 0);
            let (relative, mut offset) = largest_differences(&inspection);
            if scene.accuracy.offset == raysandbox::accuracy::OffsetMethod::ScaleAware {
                offset = 0.0;
            }
            eprintln!(
                "{name} {pixel:?}: {} rays, {relative:.2e} relative, offsets {offset:.1e}",
                inspection.gpu.len()
            );
            assert!(
                relative < bound,
                "{name} {pixel:?}: {relative:e}\n{}",
                raysandbox::inspect::text::inspection_text(&inspection)
            );
            assert!(offset < 1e-5, "{name} {pixel:?}: offsets differ by {offset:e}");
            deepest = deepest.max(inspection.gpu.iter().map(|r| r.depth).max().unwrap_or(0));
            // The f32 CPU mode's camera ray (the pinhole's: not through a lens): the
            // GPU's hit or miss, and its t and direction to within a few f32 ulps
            // (lavapipe rounds as the CPU does but may order or fuse operations
            // otherwise).
            if scene.camera.lens.aperture > 0.0 {
                continue;
            }
            let (camera, f32_cpu) = (&inspection.gpu[0], &inspection.f32_cpu);
            assert_eq!(f32_cpu.hit, camera.hit != "nothing", "{name} {pixel:?}");
            assert!(relative_difference(&f32_cpu.direction, &camera.direction) < 1e-6, "{name} {pixel:?}");
            if f32_cpu.hit {
                assert!(relative_difference(&[f32_cpu.t], &[camera.t]) < 1e-5, "{name} {pixel:?}");
            }
        }
    }
    deepest
}

/// The debug pipeline draws the image the normal one does, byte for byte: inspecting
/// changes nothing.
#[test]
fn inspecting_changes_nothing_in_the_image() {
    let gpu = require_gpu!();
    for name in ["whitted", "meshes", "implicit"] {
        let scene = example_scene(name);
        let resolution = resolution_for(&scene, 48);
        let frame = FrameParams::new(&scene.camera, resolution).unwrap();
        let normal = gpu_render(gpu, &scene, resolution, Output::Shaded);
        let inspected = gpu_inspect(gpu, &scene, &frame, [resolution[0] / 2, resolution[1] / 2]).unwrap();
        assert!(inspected.header.count > 0, "{name}: nothing was logged");
        assert!(normal == inspected.image, "{name}: the debug pipeline's image differs");
    }
}

/// A pixel where the first `Some` of `gpu_hits` and `reference_hits` differ.
fn first_differing(gpu_hits: &[bool], reference_hits: &[bool], width: u32) -> [u32; 2] {
    let k =
        gpu_hits.iter().zip(reference_hits).position(|(a, b)| a != b).expect("the masks differ somewhere");
    [k as u32 % width, k as u32 / width]
}

/// Cramer's crack (docs/accuracy.md): on the quad's shared diagonal Cramer's strict
/// inequalities decide hit or miss by the rounding of the determinants, so at some of
/// its pixels the GPU's f32 and f64 disagree (a crack in one, a hit in the other). At
/// such a pixel the inspector marks the camera ray, the first, as where they part; with
/// the watertight form the same pixel agrees.
#[test]
fn cramers_crack_is_the_first_disagreement_at_its_pixel() {
    let gpu = require_gpu!();
    let resolution = [101, 101];
    let cramer = with(&quad_scene(), Accuracy { triangle: TriangleForm::Cramer, ..Accuracy::default() });
    let frame = FrameParams::new(&cramer.camera, resolution).unwrap();
    let gpu_hits = mask_from_image(&gpu_render(gpu, &cramer, resolution, Output::HitMask));
    let reference_hits = raysandbox::reference::render(&cramer, &frame).hit;
    let pixel = first_differing(&gpu_hits, &reference_hits, resolution[0]);
    let inspection = inspect(gpu, &cramer, resolution, pixel);
    assert_eq!(inspection.first_disagreement, Some(0), "{pixel:?}");
    let mut hits = [inspection.gpu[0].hit.as_str(), inspection.f64[0].hit.as_str()];
    hits.sort();
    assert!(hits[0] == "nothing" && hits[1].starts_with("triangle"), "{hits:?}");
    // The f32 CPU mode meets the same crack or hit as the GPU: the disagreement is f32's
    // (on lavapipe, whose f32 rounds as the CPU's; another driver may fuse operations).
    if on_lavapipe(gpu) {
        assert_eq!(inspection.f32_cpu.hit, inspection.gpu[0].hit != "nothing", "{pixel:?}");
    }
    let watertight = with(&cramer, Accuracy { triangle: TriangleForm::Watertight, ..Accuracy::default() });
    assert_eq!(inspect(gpu, &watertight, resolution, pixel).first_disagreement, None);
}

/// The far sphere with the lecture form (docs/accuracy.md: wrong on half the image at
/// 1e4): at a pixel where the GPU's hit mask and f64's differ, the camera ray is the
/// first disagreement, and the f64 column shows the discriminant the GPU's f32 lost;
/// the stable form agrees there.
#[test]
fn the_far_spheres_lecture_form_disagrees_where_the_mask_does() {
    let gpu = require_gpu!();
    let resolution = [128, 128];
    let lecture =
        with(&far_sphere_scene(1e4), Accuracy { sphere: SphereForm::Lecture, ..Accuracy::default() });
    let frame = FrameParams::new(&lecture.camera, resolution).unwrap();
    let gpu_hits = mask_from_image(&gpu_render(gpu, &lecture, resolution, Output::HitMask));
    let reference_hits = raysandbox::reference::render(&lecture, &frame).hit;
    let pixel = first_differing(&gpu_hits, &reference_hits, resolution[0]);
    let inspection = inspect(gpu, &lecture, resolution, pixel);
    assert_eq!(inspection.first_disagreement, Some(0), "{pixel:?}");
    let (on_gpu, in_f64) = (&inspection.gpu[0], &inspection.f64[0]);
    assert_ne!(on_gpu.hit, in_f64.hit);
    if on_lavapipe(gpu) {
        assert_eq!(
            inspection.f32_cpu.hit,
            on_gpu.hit != "nothing",
            "the f32 CPU mode meets what the GPU met"
        );
    }
    let discriminant = on_gpu.discriminant.or(in_f64.discriminant).expect("one column hit the sphere");
    assert!(discriminant > 0.0, "the column that hits has a positive discriminant: {discriminant}");
    let stable = with(&lecture, Accuracy { sphere: SphereForm::Stable, ..Accuracy::default() });
    assert_eq!(inspect(gpu, &stable, resolution, pixel).first_disagreement, None);
}

/// `inspect --json` on a closed form: a unit sphere at the origin seen from (0, 0, 5)
/// through the centre of a 3x3 image. The camera ray goes straight down -z, so both
/// columns hold t = 4, the hit point (0, 0, 1) and its normal, the lecture's
/// discriminant b² - 4ac = 100 - 96 = 4, and the film position (0, 0, 1), exactly.
#[test]
fn inspect_json_holds_the_closed_form() {
    let _gpu = require_gpu!();
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("sphere.toml");
    std::fs::write(
        &scene,
        "background = [0.0, 0.0, 0.0]\n[camera]\nfrom = [0.0, 0.0, 5.0]\nto = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n\
         [film]\nwidth = 0.3\nheight = 0.3\ndistance = 1.0\n[render]\nsphere = \"lecture\"\n\
         [[spheres]]\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\ncolor = [0.5, 0.5, 0.5]\n",
    )
    .unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args([
            "inspect",
            scene.to_str().unwrap(),
            "--pixel",
            "1,1",
            "--width",
            "3",
            "--height",
            "3",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON on stdout");
    for column in ["gpu", "f64"] {
        let camera = &json[column][0];
        assert_eq!(camera["kind"], "camera", "{column}");
        assert_eq!(camera["hit"], "sphere 0", "{column}");
        assert_eq!(camera["t"], 4.0, "{column}");
        assert_eq!(camera["position"], serde_json::json!([0.0, 0.0, 1.0]), "{column}");
        assert_eq!(camera["geometric_normal"], serde_json::json!([0.0, 0.0, 1.0]), "{column}");
        assert_eq!(camera["discriminant"], 4.0, "{column}");
        assert_eq!(camera["direction"], serde_json::json!([0.0, 0.0, -1.0]), "{column}");
    }
    assert_eq!(json["f32_cpu"]["t"], 4.0);
    assert_eq!(json["f32_cpu"]["hit"], true);
    for film in ["film_gpu", "film_f64"] {
        assert_eq!(json[film], serde_json::json!([0.0, 0.0, 1.0]), "{film}");
    }
    assert_eq!(json["first_disagreement"], serde_json::Value::Null);
}

/// Where `p` lands on the image `[w, h]` of `scene`'s camera (the inverse of
/// `camera_ray`).
fn pixel_of(scene: &Scene, p: glam::DVec3, [w, h]: [u32; 2]) -> [u32; 2] {
    let b = scene.camera.basis().unwrap();
    let film = scene.camera.film;
    let d = p - b.e;
    let depth = -d.dot(b.w);
    let (x, y) = (d.dot(b.u) * film.distance / depth, d.dot(b.v) * film.distance / depth);
    [((0.5 + x / film.width) * f64::from(w)) as u32, ((0.5 - y / film.height) * f64::from(h)) as u32]
}

/// A camera ray that hits implicit.toml's own distance function carries how the GPU's
/// root finder found it, traced or bracketed: at least two evaluations, and a last
/// interval that holds the hit and is narrow beside it (sphere tracing's last two
/// points, the refined bracket). The f64 column and the rays that hit anything else
/// carry none.
#[test]
fn an_implicit_hit_shows_its_root_finders_evaluations_and_last_interval() {
    use raysandbox::accuracy::ImplicitMethod;
    use raysandbox::scene::ShapeKind;
    let gpu = require_gpu!();
    let scene = example_scene("implicit");
    let resolution = resolution_for(&scene, 64);
    let index = scene.shapes.iter().position(|s| matches!(s.kind, ShapeKind::Implicit { .. })).unwrap();
    let pixel = pixel_of(&scene, scene.shapes[index].center, resolution);
    let name = format!("shape {index}");
    // Sphere tracing and bracketing: the two ways the methods end (their debug pipelines
    // take lavapipe 10-20 s each to compile cold, so not all four).
    for method in [ImplicitMethod::SphereTrace, ImplicitMethod::Bisection] {
        let variant = with(&scene, Accuracy { implicit: method, ..scene.accuracy });
        let inspection = inspect(gpu, &variant, resolution, pixel);
        let camera = &inspection.gpu[0];
        assert_eq!(camera.hit, name, "{method:?}: the implicit's centre {pixel:?} shows another shape");
        let search = camera.implicit.unwrap_or_else(|| panic!("{method:?}: no root finder's record"));
        let [a, b] = search.interval;
        eprintln!("{method:?}: {} evaluations, ({a}, {b}), t {}", search.steps, camera.t);
        assert!(search.steps >= 2, "{method:?}: {search:?}");
        assert!(a <= camera.t && camera.t <= b && b - a < 1e-3 * b, "{method:?}: {search:?}, t {}", camera.t);
        assert!(inspection.f64[0].implicit.is_none());
        for ray in inspection.gpu.iter().filter(|r| r.hit != name) {
            assert!(
                ray.implicit.is_none(),
                "{method:?}: a ray that hit {} has a root finder's record",
                ray.hit
            );
        }
    }
}
