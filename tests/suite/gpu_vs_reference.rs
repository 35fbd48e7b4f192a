use glam::DVec3;
use raysandbox::camera::{Camera, Film};
use raysandbox::compare::{compare, downsample, mask_agreement, mask_from_image};
use raysandbox::reference;
use raysandbox::renderer::{FrameParams, Output};
use raysandbox::scene::{Light, LightKind, Material, Scene, Sphere};

use crate::common::{EXAMPLE_SCENES, example_scene, gpu_render, require_gpu, resolution_for};

/// Every example scene: the GPU image is close to the f64 reference's, and the two agree
/// on which pixels hit something.
///
/// Mean error limit 0.01 (2.5/255 on average): f32 and f64 differ visibly only where a
/// shadow or silhouette edge moves by a pixel, and on a few pixels of the Cramer's-rule
/// cracks (box.toml's back wall), which f32 and f64 open in different places; a sign or
/// formula error in either renderer gives errors of 0.05 and more. The mask limit of
/// 99.9% is the project's stated bar.
#[test]
fn gpu_matches_reference_on_every_example_scene() {
    let gpu = require_gpu!();
    let mut misses = 0;
    for name in EXAMPLE_SCENES {
        let scene = example_scene(name);
        let resolution = resolution_for(&scene, 320);
        let frame = FrameParams::new(&scene.camera, resolution).unwrap();
        let cpu = reference::render(&scene, &frame);

        let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
        let diff = compare(&cpu.to_rgba8(), &shaded);
        let mask = mask_from_image(&gpu_render(gpu, &scene, resolution, Output::HitMask));
        let agreement = mask_agreement(&cpu.hit, &mask);
        eprintln!(
            "{name}: mean error {:.5}, max {}, {:.3}% noticeable; hit mask agreement {:.4}%",
            diff.mean,
            diff.max,
            100.0 * diff.noticeable_fraction(),
            100.0 * agreement
        );
        assert!(diff.mean < 0.01, "{name}: mean image error {} against the f64 reference", diff.mean);
        assert!(agreement >= 0.999, "{name}: hit masks agree on only {:.4}% of pixels", 100.0 * agreement);
        assert!(cpu.hit.iter().any(|h| *h), "{name}: the mask comparison needs hits");
        misses += cpu.hit.iter().filter(|h| !**h).count();
    }
    assert!(misses > 1000, "the mask comparison needs silhouettes against the background");
}

/// A one-sphere scene: the camera on +z looking at the origin, the sphere up and to the
/// right of the view direction (+x, +y).
fn sphere_up_and_right() -> Scene {
    Scene {
        camera_keys: Vec::new(),
        camera: Camera {
            from: DVec3::new(0.0, 0.0, 10.0),
            to: DVec3::ZERO,
            up: DVec3::Y,
            film: Film { width: 1.0, height: 0.75, distance: 1.0 },
            lens: Default::default(),
        },
        accuracy: Default::default(),
        background: DVec3::ZERO,
        ambient: DVec3::splat(0.2),
        materials: vec![Material::diffuse(DVec3::ONE)],
        spheres: vec![Sphere { center: DVec3::new(2.0, 1.5, 0.0), radius: 0.8, material: 0 }],
        triangles: vec![],
        shapes: vec![],
        lights: vec![Light {
            kind: LightKind::Directional { direction: DVec3::new(0.0, 0.0, -1.0) },
            color: DVec3::ONE,
            intensity: 1.0,
        }],
        models: vec![],
        functions: Vec::new(),
        auto: Default::default(),
    }
}

/// Centroid of the `true` pixels of a mask, in pixels from the top-left.
fn centroid(mask: &[bool], width: u32) -> (f64, f64) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for (k, _) in mask.iter().enumerate().filter(|(_, h)| **h) {
        sx += (k as u32 % width) as f64 + 0.5;
        sy += (k as u32 / width) as f64 + 0.5;
        n += 1.0;
    }
    assert!(n > 0.0, "nothing was hit");
    (sx / n, sy / n)
}

/// docs/design.md §1.3: the image is upright and not mirrored. The sphere up and to the right
/// of the view shows in the upper-right quadrant, at the pixel the camera projects its
/// centre to, on the CPU and on the GPU.
#[test]
fn sphere_up_and_right_appears_in_the_upper_right() {
    let scene = sphere_up_and_right();
    let resolution = [160, 120];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let (px, py) = frame.basis.project(&frame.film, scene.spheres[0].center, resolution).unwrap();
    assert!(px > 80.0 && py < 60.0, "projection itself must be upper-right: ({px}, {py})");

    let cpu = reference::render(&scene, &frame);
    let (cx, cy) = centroid(&cpu.hit, resolution[0]);
    assert!(cx > 80.0 && cy < 60.0, "CPU: sphere centroid at ({cx}, {cy}), expected upper-right");
    // A sphere's silhouette under perspective is an ellipse centred slightly outward of
    // the projected centre; 2 px covers that here.
    assert!(
        (cx - px).abs() < 2.0 && (cy - py).abs() < 2.0,
        "CPU centroid ({cx}, {cy}) vs projection ({px}, {py})"
    );

    let gpu = require_gpu!();
    let mask = mask_from_image(&gpu_render(gpu, &scene, resolution, Output::HitMask));
    let (gx, gy) = centroid(&mask, resolution[0]);
    assert!((gx - cx).abs() < 0.5 && (gy - cy).abs() < 0.5, "GPU centroid ({gx}, {gy}) vs CPU ({cx}, {cy})");
}

/// Lecture slide 23: the resolution changes how finely the scene is seen, never what is
/// seen. The default scene at 320x180, averaged down 2x2, matches it rendered at 160x90;
/// so does a portrait film (9:16, 180x320 against 90x160) and a square one.
///
/// Limits: mean 0.01, since the 2x2 average blurs every edge by half a pixel while the
/// coarse image samples it sharply, and hit coverage within 0.5 percentage points.
#[test]
fn resolution_changes_detail_not_content() {
    let gpu = require_gpu!();
    let coverage = |image| {
        let mask = mask_from_image(&image);
        mask.iter().filter(|h| **h).count() as f64 / mask.len() as f64
    };
    for [w, h] in [[320u32, 180u32], [180, 320], [240, 240]] {
        let mut scene = example_scene("default");
        scene.camera.film.height = scene.camera.film.width * f64::from(h) / f64::from(w);
        let fine = gpu_render(gpu, &scene, [w, h], Output::Shaded);
        let coarse = gpu_render(gpu, &scene, [w / 2, h / 2], Output::Shaded);
        let diff = compare(&downsample(&fine, 2), &coarse);
        assert!(diff.mean < 0.01, "{w}x{h}: mean difference {} between resolutions", diff.mean);
        let fine_coverage = coverage(gpu_render(gpu, &scene, [w, h], Output::HitMask));
        let coarse_coverage = coverage(gpu_render(gpu, &scene, [w / 2, h / 2], Output::HitMask));
        assert!(
            (fine_coverage - coarse_coverage).abs() < 0.005,
            "{w}x{h}: hit coverage {fine_coverage} against {coarse_coverage} at half the size"
        );
        assert!(fine_coverage > 0.05 && fine_coverage < 0.95, "{w}x{h}: both hits and misses in view");
    }
}

/// Changing the film's distance changes the field of view as `2 atan(w / 2d)` says: a
/// sphere's apparent width scales with 1/tan(fov/2), on the reference and on the GPU
/// (whose every other render uses distance 1), and the GPU's image at distance 2 is the
/// reference's.
#[test]
fn narrower_field_of_view_magnifies() {
    let mut scene = sphere_up_and_right();
    scene.spheres[0].center = DVec3::ZERO;
    let resolution = [200, 150];
    let width_at = |distance: f64| {
        let mut s = scene.clone();
        s.camera.film.distance = distance;
        let frame = FrameParams::new(&s.camera, resolution).unwrap();
        let cpu = reference::render(&s, &frame);
        let row = resolution[1] as usize / 2;
        let width = |mask: &[bool]| mask[row * 200..(row + 1) * 200].iter().filter(|h| **h).count() as f64;
        let gpu = crate::common::gpu().map(|gpu| {
            let shaded = gpu_render(gpu, &s, resolution, Output::Shaded);
            let diff = compare(&cpu.to_rgba8(), &shaded);
            assert!(diff.mean < 0.01, "distance {distance}: GPU against reference {diff:?}");
            width(&mask_from_image(&gpu_render(gpu, &s, resolution, Output::HitMask)))
        });
        (width(&cpu.hit), gpu)
    };
    let ((w1, g1), (w2, g2)) = (width_at(1.0), width_at(2.0));
    assert!((w2 / w1 - 2.0).abs() < 0.1, "doubling the film distance should double the width: {w1} -> {w2}");
    if let (Some(g1), Some(g2)) = (g1, g2) {
        assert!((g2 / g1 - 2.0).abs() < 0.1, "on the GPU too: {g1} -> {g2}");
    }
}

/// Lambert, checked against its closed form rather than the reference: a sphere seen
/// head-on with a directional light from behind the camera has, at the pixel on the view
/// axis, cos θ = 1, so its colour is albedo × (ambient + radiance). The sphere gives no
/// colour, so its albedo is the documented default grey 0.8. A triangle seen from behind
/// with the light on the camera's side is lit the same way (surfaces are two-sided).
#[test]
fn lambert_default_grey_and_two_sided_surfaces_have_their_closed_form() {
    let gpu = require_gpu!();
    let source = "ambient = [0.05, 0.1, 0.15]\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
                  [[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\n\
                  [[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nintensity = 0.5\n";
    let sphere = raysandbox::loader::from_toml(source, "lambert.toml").unwrap();
    assert_eq!(sphere.materials[0].color, raysandbox::scene::DEFAULT_COLOR);
    // The triangle faces away from the camera ((b - a) x (c - a) points to -z).
    let back = "[[triangles]]\nvertices = [[-2, -2, 0], [0, 2, 0], [2, -2, 0]]\n";
    let triangle = raysandbox::loader::from_toml(
        &source.replace("[[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\n", back),
        "t.toml",
    )
    .unwrap();
    let resolution = [33, 33];
    let centre = 16 * 33 + 16;
    for (what, scene) in [("sphere", sphere), ("back of a triangle", triangle)] {
        let expected = DVec3::splat(0.8) * (DVec3::new(0.05, 0.1, 0.15) + DVec3::splat(0.5));
        let bytes = expected.to_array().map(reference::linear_to_srgb8);
        let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
        assert_eq!(shaded.as_raw()[centre * 4..centre * 4 + 3], bytes, "{what} on the GPU");
        let frame = FrameParams::new(&scene.camera, resolution).unwrap();
        let cpu = reference::render(&scene, &frame);
        assert!((cpu.color[centre] - expected).abs().max_element() < 1e-12, "{what}: {}", cpu.color[centre]);
    }
}

/// With 16 stratified jittered samples per pixel the GPU matches the f64 reference, which
/// samples the same positions (the same PCG hash), and silhouettes become smooth: many
/// more distinct colours than at 1 sample.
#[test]
fn supersampled_render_matches_the_reference() {
    let gpu = require_gpu!();
    let mut scene = example_scene("default");
    scene.accuracy.samples = 16;
    let resolution = [160, 90];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let cpu = reference::render(&scene, &frame);
    let gpu_image = gpu_render(gpu, &scene, resolution, Output::Shaded);
    let diff = compare(&cpu.to_rgba8(), &gpu_image);
    // Same limit and reason as the 1-sample comparison above.
    assert!(diff.mean < 0.01, "mean error {}", diff.mean);
    let distinct =
        |img: &image::RgbaImage| img.pixels().map(|p| p.0).collect::<std::collections::HashSet<_>>().len();
    let single = gpu_render(gpu, &example_scene("default"), resolution, Output::Shaded);
    assert!(distinct(&gpu_image) > distinct(&single), "{} vs {}", distinct(&gpu_image), distinct(&single));
    // A mean can hide a few pixels sampled at other positions; the GPU and the reference
    // sample the same ones, so at most 0.5% of the pixels may differ noticeably (f32
    // against f64 at silhouettes), and one sample of 16 moved changes a pixel by 1/16.
    assert!(diff.noticeable_fraction() < 0.005, "{diff:?}");
}

/// A point light's shadow rays reach all the way to the light: a triangle three quarters
/// of the way from the floor to the light shadows the floor under it (ambient only, the
/// closed form), and the floor beside the shadow is lit. (A mutant that tested only the
/// first half of the way survived every other test: `docs/testing.md`.)
#[test]
fn an_occluder_near_a_point_light_casts_its_shadow() {
    let gpu = require_gpu!();
    let source = "ambient = [0.1, 0.1, 0.1]\n\
                  [camera]\nfrom = [0, 8, 0.001]\nto = [0, 0, 0]\nup = [0, 0, -1]\n\
                  [film]\nwidth = 1.0\nheight = 1.0\ndistance = 1.0\n\
                  [[triangles]]\nvertices = [[-6, 0, -6], [-6, 0, 6], [6, 0, 6]]\n\
                  [[triangles]]\nvertices = [[-6, 0, -6], [6, 0, 6], [6, 0, -6]]\n\
                  [[triangles]]\nvertices = [[-0.5, 3, -0.5], [0.5, 3, -0.5], [0, 3, 0.5]]\ncolor = [0.8, 0.8, 0.8]\n\
                  [[lights]]\ntype = \"point\"\nposition = [0, 4, 0]\nintensity = 16.0\n";
    let scene = raysandbox::loader::from_toml(source, "shadow.toml").unwrap();
    let resolution = [33, 33];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let cpu = reference::render(&scene, &frame);
    let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
    // The camera looks down on the occluder, which hides the floor right under it; its
    // shadow, cast from the light one unit above it, is four times its size. Pixel row
    // 10 sees the floor at z = -1.45, whose ray to the light crosses y = 3 inside the
    // triangle; row 2 sees it at z = -3.39, whose ray passes the triangle by.
    let pixel = |i: u32, j: u32| (j * 33 + i) as usize;
    let (shadowed, lit) = (pixel(16, 10), pixel(16, 2));
    let ambient_only = 0.8 * 0.1;
    assert!((cpu.color[shadowed].x - ambient_only).abs() < 1e-12, "in the shadow: {}", cpu.color[shadowed]);
    assert!(cpu.color[lit].x > ambient_only + 0.1, "beside it: lit {}", cpu.color[lit]);
    let byte = reference::linear_to_srgb8(ambient_only);
    assert_eq!(shaded.as_raw()[shadowed * 4], byte, "the GPU's shadow");
    assert!(shaded.as_raw()[lit * 4] > byte + 20, "the GPU lights the floor beside it");
}
