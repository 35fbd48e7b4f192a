//! The thin-lens camera (docs/design.md §1.8) against optics, against the pinhole, and
//! the GPU against the f64 reference.

use glam::DVec3;
use image::RgbaImage;
use raysandbox::camera::{Camera, Film, Lens};
use raysandbox::compare::{compare, mask_agreement, mask_from_image};
use raysandbox::reference;
use raysandbox::renderer::{FrameParams, Output};
use raysandbox::scene::{Material, Scene, Sphere};

use crate::common::{gpu_render, require_gpu};

/// A white sphere on black lit only by ambient 1: every pixel it covers is 1.0, so the
/// image is its coverage. The camera on +z looks at the origin through a 1 x 1 film at
/// distance 2 (28° field of view).
fn bright_sphere(center: DVec3, radius: f64, lens: Lens, samples: u32) -> Scene {
    let camera = Camera {
        from: DVec3::new(0.0, 0.0, 10.0),
        to: DVec3::ZERO,
        up: DVec3::Y,
        film: Film { width: 1.0, height: 1.0, distance: 2.0 },
        lens,
    };
    let mut scene = Scene {
        camera,
        camera_keys: Vec::new(),
        accuracy: Default::default(),
        background: DVec3::ZERO,
        ambient: DVec3::ONE,
        materials: vec![Material::diffuse(DVec3::ONE)],
        spheres: vec![Sphere { center, radius, material: 0 }],
        triangles: vec![],
        shapes: vec![],
        lights: vec![],
        models: vec![],
        functions: Vec::new(),
        auto: Default::default(),
    };
    scene.accuracy.samples = samples;
    scene.accuracy.lens = !lens.is_pinhole();
    scene
}

/// sRGB byte back to linear.
fn linear(byte: u8) -> f64 {
    let c = f64::from(byte) / 255.0;
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// The diameter, in pixels, of a uniform disc whose per-axis second moment about the
/// centroid is that of `weights` once the sphere's own disc (radius `sphere_px`) and the
/// pixel's box filter (variance 1/12) are taken out: for a convolution, variances add,
/// and a uniform disc of radius R has per-axis variance R²/4.
fn blur_diameter(weights: &[f64], width: u32, sphere_px: f64) -> f64 {
    let (mut sum, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (k, w) in weights.iter().enumerate() {
        let (x, y) = ((k as u32 % width) as f64 + 0.5, (k as u32 / width) as f64 + 0.5);
        sum += w;
        sx += w * x;
        sy += w * y;
    }
    let (cx, cy) = (sx / sum, sy / sum);
    let mut second = 0.0;
    for (k, w) in weights.iter().enumerate() {
        let (x, y) = ((k as u32 % width) as f64 + 0.5, (k as u32 / width) as f64 + 0.5);
        second += w * ((x - cx).powi(2) + (y - cy).powi(2)) / 2.0;
    }
    let variance = second / sum - sphere_px * sphere_px / 4.0 - 1.0 / 12.0;
    4.0 * variance.sqrt()
}

/// The circle of confusion of §1.8 in closed form: a point at depth `z` is seen through
/// lens points `l` (|l| ≤ aperture) along rays through film points `x` with
/// `x = l · distance · (focus - z) / (z · focus)`, so its image is a disc of diameter
/// `2 · aperture · distance · |z - focus| / (z · focus)` on the film, here in pixels.
///
/// A sphere of radius 0.05 at depth 5 (in front of the focus plane at 10) and one of
/// radius 0.2 at depth 20 (behind it), 256 stratified samples per pixel: the measured
/// disc (second moment, see `blur_diameter`) matches within 1 pixel, on the reference
/// and on the GPU. The sphere's own image radius `r · distance / sqrt(z² - r²)` is
/// taken out; its depth extent (±r) changes the blur by under 1%.
#[test]
fn circle_of_confusion_matches_the_thin_lens_formula() {
    let res = [128u32, 128];
    let (aperture, focus, distance) = (0.5, 10.0, 2.0);
    let px_per_unit = f64::from(res[0]) / 1.0;
    let gpu = crate::common::gpu();
    for (depth, radius) in [(5.0, 0.05), (20.0, 0.2)] {
        let scene = bright_sphere(
            DVec3::new(0.0, 0.0, 10.0 - depth),
            radius,
            Lens { aperture, focus: Some(focus) },
            256,
        );
        let expected = 2.0 * aperture * distance * (depth - focus).abs() / (depth * focus) * px_per_unit;
        let sphere_px = radius * distance / (depth * depth - radius * radius).sqrt() * px_per_unit;
        let frame = FrameParams::new(&scene.camera, res).unwrap();
        let cpu = reference::render(&scene, &frame);
        let cpu_weights: Vec<f64> = cpu.color.iter().map(|c| c.x).collect();
        let measured = blur_diameter(&cpu_weights, res[0], sphere_px);
        eprintln!("depth {depth}: circle of confusion {expected:.3} px, reference {measured:.3} px");
        assert!((measured - expected).abs() < 1.0, "reference: {measured} px vs {expected} px");
        if let Some(gpu) = gpu {
            let image = gpu_render(gpu, &scene, res, Output::Shaded);
            let weights: Vec<f64> = image.pixels().map(|p| linear(p[0])).collect();
            let measured = blur_diameter(&weights, res[0], sphere_px);
            eprintln!("depth {depth}: GPU {measured:.3} px");
            assert!((measured - expected).abs() < 1.0, "GPU: {measured} px vs {expected} px");
        }
    }
}

/// A scene for comparing with the pinhole: spheres at depths 6..14 under the default
/// light, `samples` per pixel.
fn row_of_spheres(lens: Lens, samples: u32) -> Scene {
    let mut scene = raysandbox::fixtures::test_scene(
        Camera {
            from: DVec3::new(0.0, 0.0, 10.0),
            to: DVec3::ZERO,
            up: DVec3::Y,
            film: Film { width: 1.0, height: 0.75, distance: 1.0 },
            lens,
        },
        (0..5)
            .map(|k| Sphere {
                center: DVec3::new(-2.0 + k as f64, 0.3 * k as f64 - 0.6, 4.0 - 2.0 * k as f64),
                radius: 0.45,
                material: 0,
            })
            .collect(),
        vec![],
    );
    scene.accuracy.samples = samples;
    scene.accuracy.lens = !lens.is_pinhole();
    scene
}

fn shaded(gpu: &raysandbox::gpu::Gpu, scene: &Scene) -> RgbaImage {
    gpu_render(gpu, scene, [160, 120], Output::Shaded)
}

/// On the plane in focus the lens changes nothing: a flat disc of triangles exactly at
/// the focus depth, rendered with the pinhole and with a wide lens (radius 0.3) at 16
/// samples per pixel, differs only by f32 rounding (every lens ray meets the plane at the
/// pinhole ray's point, ± ulps). Bound: mean 0.002 (half an 8-bit level) and no pixel
/// differing by more than 1/16 of full scale plus rounding (one of 16 samples flipping
/// at an edge), i.e. 20/255. On lavapipe both are 0. Moving the focus 30% off the plane
/// blurs the square's edges (over 100 pixels differ noticeably, some by over 100/255).
#[test]
fn the_focus_plane_is_as_sharp_as_the_pinhole() {
    let gpu = require_gpu!();
    let mut plane = row_of_spheres(Lens::default(), 16);
    plane.spheres.clear();
    // An upright square in the plane z = 0 (depth 10), tilted in the image.
    let corners = [[-1.5, -1.0], [1.2, -1.3], [1.5, 1.1], [-1.1, 1.4]].map(|[x, y]| DVec3::new(x, y, 0.0));
    for [a, b, c] in [[0, 1, 2], [0, 2, 3]] {
        plane.triangles.push(raysandbox::scene::Triangle {
            vertices: [corners[a], corners[b], corners[c]],
            normals: None,
            material: 0,
        });
    }
    let pinhole = shaded(gpu, &plane);
    let mut lens = plane.clone();
    lens.camera.lens = Lens { aperture: 0.3, focus: Some(10.0) };
    lens.accuracy.lens = true;
    let diff = compare(&shaded(gpu, &lens), &pinhole);
    eprintln!("in focus: mean {:.5}, max {}", diff.mean, diff.max);
    assert!(diff.mean < 0.002 && diff.max <= 20, "in focus: {diff:?}");
    lens.camera.lens.focus = Some(7.0);
    let blurred = compare(&shaded(gpu, &lens), &pinhole);
    eprintln!("off focus: mean {:.5}, max {}", blurred.mean, blurred.max);
    assert!(
        blurred.max > 100 && blurred.noticeable_pixels > 100,
        "off focus must blur the edges: {blurred:?}"
    );
}

/// Aperture → 0 is the pinhole: at 1e-6 the lens image (compiled with THIN_LENS, 4
/// samples) equals the pinhole image within 8-bit rounding, max 1 level, except at most
/// 0.1% of pixels where a silhouette moved by the 1e-6 shift (f32 ulps at the eye).
/// Larger apertures converge to it monotonically.
#[test]
fn a_vanishing_aperture_converges_to_the_pinhole() {
    let gpu = require_gpu!();
    let pinhole = shaded(gpu, &row_of_spheres(Lens::default(), 4));
    let mut previous = f64::INFINITY;
    for aperture in [1e-1, 1e-2, 1e-4, 1e-6] {
        let image = shaded(gpu, &row_of_spheres(Lens { aperture, focus: Some(7.0) }, 4));
        let diff = compare(&image, &pinhole);
        eprintln!("aperture {aperture:e}: mean {:.6}, max {}", diff.mean, diff.max);
        assert!(diff.mean <= previous, "aperture {aperture}: {diff:?} not below {previous}");
        previous = diff.mean;
        if aperture == 1e-6 {
            let off = image
                .pixels()
                .zip(pinhole.pixels())
                .filter(|(a, b)| a.0.iter().zip(b.0.iter()).any(|(x, y)| x.abs_diff(*y) > 1));
            let off = off.count();
            assert!(off as f64 <= 0.001 * (160.0 * 120.0), "{off} pixels off by more than 1 level");
        }
    }
}

/// The GPU against the f64 reference with a lens: same lens samples (the PCG hash), so
/// the images differ by f32 rounding only. Limits as in `gpu_vs_reference.rs`: mean
/// 0.01, hit masks (sample 0's lens ray at the pixel centre) agree on 99.9%.
#[test]
fn gpu_matches_reference_with_a_lens() {
    let gpu = require_gpu!();
    for samples in [1, 9] {
        let scene = row_of_spheres(Lens { aperture: 0.2, focus: Some(8.0) }, samples);
        let resolution = [160, 120];
        let frame = FrameParams::new(&scene.camera, resolution).unwrap();
        let cpu = reference::render(&scene, &frame);
        let diff = compare(&cpu.to_rgba8(), &gpu_render(gpu, &scene, resolution, Output::Shaded));
        let mask = mask_from_image(&gpu_render(gpu, &scene, resolution, Output::HitMask));
        let agreement = mask_agreement(&cpu.hit, &mask);
        eprintln!("{samples} spp: mean {:.5}, max {}, mask {:.4}%", diff.mean, diff.max, 100.0 * agreement);
        assert!(diff.mean < 0.01, "{samples} spp: {diff:?}");
        assert!(agreement >= 0.999, "{samples} spp: masks agree on {agreement}");
    }
}

/// A camera 1e6 from the origin with a lens: no NaN or infinity in the GPU's colour or
/// hit distance (the non-finite output, which traces sample 0's lens ray), and the
/// reference stays finite too.
#[test]
fn a_far_camera_with_a_lens_stays_finite() {
    let gpu = require_gpu!();
    let mut scene = row_of_spheres(Lens { aperture: 0.2, focus: Some(8.0) }, 4);
    let offset = DVec3::splat(1e6);
    scene.camera.from += offset;
    scene.camera.to += offset;
    for s in &mut scene.spheres {
        s.center += offset;
    }
    let flags = mask_from_image(&gpu_render(gpu, &scene, [160, 120], Output::NonFinite));
    assert_eq!(flags.iter().filter(|f| **f).count(), 0, "GPU pixels NaN or infinite");
    let frame = FrameParams::new(&scene.camera, [160, 120]).unwrap();
    let cpu = reference::render(&scene, &frame);
    assert!(cpu.color.iter().all(|c| c.is_finite()) && cpu.t.iter().all(|t| t.is_finite()));
    assert!(cpu.hit.iter().any(|h| *h), "the far spheres are in view");
}
