//! Numerical stability at the extremes (docs/design.md §8.5, with §3 and §4), on the GPU in f32 against the f64
//! reference: far and huge spheres, grazing rays, shared triangle edges and vertices,
//! tiny and degenerate triangles, degenerate and far cameras, extreme films and image
//! sizes, cracks in a closed mesh and shadow acne. Every render here is also checked for
//! NaN and Inf (on the float bits, in the shader).
//!
//! Where a variant is allowed to fail, the test prints by how much (`cargo test --
//! --nocapture extremes`), and `raysandbox bench accuracy` reports the same numbers.

use glam::DVec3;
use image::RgbaImage;
use raysandbox::accuracy::{Accuracy, OffsetMethod, SphereForm, TriangleForm};
use raysandbox::camera::{Camera, Film, Lens};
use raysandbox::compare::{compare, mask_from_image};
use raysandbox::fixtures::{
    REFERENCE_ACCURACY, acne_scene, far_sphere_scene, icosphere_scene, quad_scene, test_scene,
};
use raysandbox::gpu::{Gpu, OFFSCREEN_FORMAT, render_distances, render_image};
use raysandbox::reference;
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::scene::{Scene, Sphere, Triangle};

use crate::common::require_gpu;

fn camera(from: DVec3, to: DVec3, film: Film) -> Camera {
    Camera { from, to, up: DVec3::Y, film, lens: Lens::default() }
}

use test_scene as scene;

fn with(scene: &Scene, accuracy: Accuracy) -> Scene {
    Scene { accuracy, ..scene.clone() }
}

fn render(gpu: &Gpu, scene: &Scene, resolution: [u32; 2], output: Output) -> RgbaImage {
    let format = if output == Output::Distance { wgpu::TextureFormat::Rgba8Unorm } else { OFFSCREEN_FORMAT };
    let renderer = Renderer::new(&gpu.device, format, scene, output).expect("pipeline builds");
    let frame = FrameParams::new(&scene.camera, resolution).expect("valid camera");
    render_image(gpu, &renderer, &frame).expect("render")
}

/// The GPU hit mask of `scene`, after checking that its render is free of NaN and Inf.
fn gpu_mask(gpu: &Gpu, scene: &Scene, resolution: [u32; 2]) -> Vec<bool> {
    assert_finite(gpu, scene, resolution);
    mask_from_image(&render(gpu, scene, resolution, Output::HitMask))
}

/// Every pixel's hit distance and shaded colour are finite (checked on the bits in the
/// shader), and so is the f64 reference's.
fn assert_finite(gpu: &Gpu, scene: &Scene, resolution: [u32; 2]) {
    let flags = mask_from_image(&render(gpu, scene, resolution, Output::NonFinite));
    let bad = flags.iter().filter(|f| **f).count();
    assert_eq!(bad, 0, "{bad} GPU pixels are NaN or infinite ({})", scene.accuracy);
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let cpu = reference::render(scene, &frame);
    assert!(cpu.color.iter().all(|c| c.is_finite()) && cpu.t.iter().all(|t| t.is_finite()), "reference NaN");
    let distances = {
        let renderer =
            Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, scene, Output::Distance).unwrap();
        render_distances(gpu, &renderer, &frame).unwrap()
    };
    assert!(distances.iter().all(|t| t.is_finite()), "GPU distances NaN or infinite");
}

fn reference_mask(scene: &Scene, resolution: [u32; 2]) -> Vec<bool> {
    reference::render(scene, &FrameParams::new(&scene.camera, resolution).unwrap()).hit
}

/// Pixels within `radius` pixels of a change in `mask`: the silhouette band.
fn band(mask: &[bool], [w, h]: [u32; 2], radius: i32) -> Vec<bool> {
    let (w, h) = (w as i32, h as i32);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let here = mask[(y * w + x) as usize];
            (-radius..=radius).any(|dy| {
                (-radius..=radius).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    nx >= 0 && ny >= 0 && nx < w && ny < h && mask[(ny * w + nx) as usize] != here
                })
            })
        })
        .collect()
}

fn disagreement(a: &[bool], b: &[bool], within: &[bool]) -> (usize, usize) {
    let n = within.iter().filter(|x| **x).count();
    let wrong = a.iter().zip(b).zip(within).filter(|((x, y), w)| **w && x != y).count();
    (wrong, n)
}

/// The yardstick's knobs, also what "stable" means in these tests.
const STABLE: Accuracy = REFERENCE_ACCURACY;

/// Whether the adapter is lavapipe (Mesa llvmpipe), on which the figures of docs/accuracy.md were
/// measured and which reproduces them exactly, run after run: there the tests below
/// assert those figures to the pixel; on other drivers f32 rounding (fused multiply-adds,
/// division) moves the failures of the lecture's forms, and they assert the failure with
/// a tolerance instead.
fn on_lavapipe(gpu: &Gpu) -> bool {
    gpu.adapter.get_info().name.contains("llvmpipe")
}

/// A radius-1 sphere at distance 1e3, 1e4 and 1e5, framed to fill most of the image:
/// the stable form gets hit/miss right on >= 99.9% of the silhouette band's pixels; the
/// lecture form is allowed to fail, and the test prints by how much.
#[test]
fn far_sphere_silhouette_is_stable_with_the_stable_form() {
    let gpu = require_gpu!();
    let resolution = [128, 128];
    for distance in [1e3, 1e4, 1e5] {
        let s = far_sphere_scene(distance);
        let truth = reference_mask(&with(&s, STABLE), resolution);
        let silhouette = band(&truth, resolution, 2);
        for form in SphereForm::ALL {
            let variant = with(&s, Accuracy { sphere: form, ..Accuracy::default() });
            let mask = gpu_mask(gpu, &variant, resolution);
            let (wrong, n) = disagreement(&mask, &truth, &silhouette);
            let (wrong_all, _) = disagreement(&mask, &truth, &vec![true; mask.len()]);
            eprintln!(
                "sphere at {distance:e}, {form}: {wrong}/{n} band pixels wrong, {wrong_all} in the image"
            );
            if form == SphereForm::Stable {
                assert!(n > 500, "the band is substantial");
                assert!(
                    (wrong as f64) <= 0.001 * n as f64,
                    "stable form at {distance:e}: {wrong} of {n} wrong"
                );
            } else if distance >= 1e4 {
                // The positive control (without it the stable form's 0 proves nothing),
                // and docs/accuracy.md's figure: the lecture form is wrong on 54% of the image
                // at 1e4 (8,920 of 16,384 pixels on lavapipe). Elsewhere: 40-70%, the
                // cancellation being f32's whatever the driver.
                let share = wrong_all as f64 / mask.len() as f64;
                if on_lavapipe(gpu) {
                    assert_eq!(wrong_all, 8920, "lecture form at {distance:e}");
                }
                assert!((0.4..0.7).contains(&share), "lecture form at {distance:e}: {share:.3} of the image");
            }
        }
    }
}

/// The camera 1 unit above a radius-1e4 ground sphere, looking at the horizon: grazing
/// rays. The stable form agrees with f64 on >= 99.9% of all pixels; nothing is NaN.
#[test]
fn grazing_rays_over_a_huge_ground_sphere() {
    let gpu = require_gpu!();
    let resolution = [160, 90];
    let s = scene(
        camera(DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 0.9, -100.0), Film::default()),
        vec![Sphere { center: DVec3::new(0.0, -1e4, 0.0), radius: 1e4, material: 0 }],
        vec![],
    );
    let truth = reference_mask(&with(&s, STABLE), resolution);
    assert!(truth.iter().any(|h| *h) && truth.iter().any(|h| !*h), "horizon in view");
    for form in SphereForm::ALL {
        let mask = gpu_mask(gpu, &with(&s, Accuracy { sphere: form, ..Accuracy::default() }), resolution);
        let (wrong, n) = disagreement(&mask, &truth, &vec![true; mask.len()]);
        eprintln!("grazing, {form}: {wrong}/{n} pixels wrong");
        if form == SphereForm::Stable {
            assert!((wrong as f64) <= 0.001 * n as f64, "{wrong} of {n}");
        }
    }
}

/// A camera inside a sphere sees its far side everywhere, at the right distance.
#[test]
fn ray_origin_inside_a_sphere_hits_the_far_side() {
    let gpu = require_gpu!();
    let s = scene(
        camera(DVec3::ZERO, DVec3::new(0.0, 0.0, -1.0), Film::default()),
        vec![Sphere { center: DVec3::ZERO, radius: 5.0, material: 0 }],
        vec![],
    );
    for form in SphereForm::ALL {
        let variant = with(&s, Accuracy { sphere: form, ..Accuracy::default() });
        assert!(gpu_mask(gpu, &variant, [32, 18]).iter().all(|h| *h), "{form}: every pixel hits");
        let renderer =
            Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, &variant, Output::Distance).unwrap();
        let t =
            render_distances(gpu, &renderer, &FrameParams::new(&variant.camera, [32, 18]).unwrap()).unwrap();
        assert!(t.iter().all(|t| (t - 5.0).abs() < 1e-4), "{form}: t = 5 everywhere");
    }
}

/// An exactly tangent ray is a clean miss, not a NaN, in every form (CPU, where the ray
/// can be placed exactly).
#[test]
fn tangent_ray_is_a_clean_miss() {
    let sphere = Sphere { center: DVec3::ZERO, radius: 1.0, material: 0 };
    let ray =
        raysandbox::camera::Ray { origin: DVec3::new(1.0, 0.0, 5.0), direction: DVec3::new(0.0, 0.0, -1.0) };
    for form in SphereForm::ALL {
        let t = reference::intersect_sphere(form, &ray, &sphere, 0.0, reference::NO_HIT);
        assert_eq!(t, reference::NO_HIT, "{form}");
    }
}

/// Counts pixels where the ray slips through geometry that covers the whole view (the
/// background shows), per triangle form. Watertight: zero.
fn count_cracks(gpu: &Gpu, s: &Scene, resolution: [u32; 2]) -> Vec<(TriangleForm, usize)> {
    TriangleForm::ALL
        .iter()
        .map(|&form| {
            let mask =
                gpu_mask(gpu, &with(s, Accuracy { triangle: form, ..Accuracy::default() }), resolution);
            (form, mask.iter().filter(|h| !**h).count())
        })
        .collect()
}

/// A unit quad whose shared diagonal runs through pixel centres (the camera looks at its
/// centre head-on), and a fan of 7 triangles around one vertex at the image centre:
/// with watertight, no pixel sees through.
#[test]
fn shared_edges_and_vertices_have_no_cracks_when_watertight() {
    let gpu = require_gpu!();
    let resolution = [101, 101];
    let quad_scene = quad_scene();
    let cam = quad_scene.camera;
    let tri = |a: DVec3, b: DVec3, c: DVec3| Triangle { vertices: [a, b, c], normals: None, material: 0 };
    let fan_triangles: Vec<Triangle> = (0..7)
        .map(|k| {
            let angle = |k: usize| std::f64::consts::TAU * k as f64 / 7.0 + 0.1;
            let rim = |k: usize| DVec3::new(3.0 * angle(k).cos(), 3.0 * angle(k).sin(), 0.0);
            tri(DVec3::ZERO, rim(k), rim(k + 1))
        })
        .collect();
    let fan_scene = scene(cam, vec![], fan_triangles);
    for (name, s) in [("quad diagonal", &quad_scene), ("fan of 7", &fan_scene)] {
        let counts = count_cracks(gpu, s, resolution);
        eprintln!("{name}: background pixels per form {counts:?}");
        let watertight = counts.iter().find(|(f, _)| *f == TriangleForm::Watertight).unwrap().1;
        assert_eq!(watertight, 0, "{name}: watertight lets rays through");
        if name == "quad diagonal" {
            // The positive control and docs/accuracy.md's figure: Cramer's strict inequalities
            // open the diagonal, 78 of its 101 pixels on lavapipe; which ones crack
            // follows the f32 rounding of the determinants, so elsewhere at least 20.
            let cramer = counts[0].1;
            if on_lavapipe(gpu) {
                assert_eq!(cramer, 78, "Cramer's cracks on the quad diagonal");
            }
            assert!(cramer >= 20, "Cramer's rule no longer cracks the shared diagonal: {cramer}");
        }
    }
}

/// A closed icosphere of 5120 triangles in front of a contrasting background: pixels
/// where the background shows through the surface, per triangle form. Watertight: 0.
#[test]
fn closed_mesh_has_no_cracks_when_watertight() {
    let gpu = require_gpu!();
    let resolution = [96, 96];
    let s = icosphere_scene();
    assert_eq!(s.triangles.len(), 5120);
    // Inside the silhouette, shrunk by 2 px so that the rim's true misses do not count.
    let truth = reference_mask(&with(&s, STABLE), resolution);
    let rim = band(&truth, resolution, 2);
    let inside: Vec<bool> = truth.iter().zip(&rim).map(|(t, r)| *t && !*r).collect();
    assert!(inside.iter().filter(|x| **x).count() > 2000);
    for form in TriangleForm::ALL {
        let mask = gpu_mask(gpu, &with(&s, Accuracy { triangle: form, ..Accuracy::default() }), resolution);
        let cracks = mask.iter().zip(&inside).filter(|(m, i)| **i && !**m).count();
        eprintln!("icosphere, {form}: {cracks} background pixels inside the silhouette");
        if form == TriangleForm::Watertight {
            assert_eq!(cracks, 0);
        }
    }
}

/// A ground of two triangles 2e4 across, seen from 1 unit above it, watertight: |det|
/// is ~1e7, where the former pre-division bound `t_max * det` overflowed f32 for
/// `t_max = NO_HIT` (design.md §2.1). Their shared edge runs under the camera, along a
/// pixel column. The GPU hits every pixel the f64 reference hits (away from the
/// horizon), at the f32 CPU mode's distances, and nothing is NaN or infinite.
#[test]
fn large_triangles_are_hit_when_watertight() {
    let gpu = require_gpu!();
    let resolution = [97, 55];
    let tri = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| Triangle {
        vertices: [DVec3::from_array(a), DVec3::from_array(b), DVec3::from_array(c)],
        normals: None,
        material: 0,
    };
    let (near, far, side) = ([0.0, 0.0, 1e4], [0.0, 0.0, -1e4], 1e4);
    let s = scene(
        camera(DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 0.0, -5.0), Film::default()),
        vec![],
        vec![tri(near, far, [-side, 0.0, 0.0]), tri(far, near, [side, 0.0, 0.0])],
    );
    let variant = with(&s, Accuracy { triangle: TriangleForm::Watertight, ..Accuracy::default() });
    let truth = reference_mask(&with(&s, STABLE), resolution);
    let horizon = band(&truth, resolution, 2);
    let mask = gpu_mask(gpu, &variant, resolution);
    let inside: Vec<bool> = truth.iter().zip(&horizon).map(|(t, h)| *t && !*h).collect();
    let (wrong, n) = disagreement(&mask, &truth, &inside);
    eprintln!("large watertight triangles: {wrong}/{n} ground pixels missed");
    assert!(n > 2000 && truth.iter().any(|t| !*t), "ground and sky in view");
    assert_eq!(wrong, 0, "the GPU misses ground the reference hits");

    let frame = FrameParams::new(&variant.camera, resolution).unwrap();
    let renderer =
        Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, &variant, Output::Distance).unwrap();
    let gpu_t = render_distances(gpu, &renderer, &frame).unwrap();
    let (_, cpu_t) = reference::hits_f32(&variant, &frame);
    let f64_t = reference::render(&variant, &frame).t;
    // t is a weighted mean of the sheared vertices' z, of size `side`: its f32 error is a
    // few ulps of `side`, not of t (about 1.4e-3 at t = 5 here, on either CPU or GPU).
    let tolerance = |t: f64| 8.0 * f64::from(f32::EPSILON) * side + 1e-6 * t;
    for k in (0..inside.len()).filter(|k| inside[*k]) {
        let (g, c, r) = (f64::from(gpu_t[k]), f64::from(cpu_t[k]), f64_t[k]);
        assert!((g - c).abs() <= tolerance(r), "pixel {k}: GPU t = {g}, f32 CPU t = {c}");
        assert!((g - r).abs() <= tolerance(r), "pixel {k}: GPU t = {g}, f64 t = {r}");
    }
}

/// Triangles with edges of 1e-4 seen from close by, rays grazing a triangle at 1e-6 rad,
/// and degenerate (collinear, zero-area) triangles: no NaN anywhere, degenerate triangles
/// never hit, and watertight and Cramer see the small triangle where f64 does (Möller–
/// Trumbore's absolute epsilon drops it: printed, allowed).
#[test]
fn tiny_grazing_and_degenerate_triangles() {
    let gpu = require_gpu!();
    let resolution = [64, 64];
    let tri = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| Triangle {
        vertices: [DVec3::from_array(a), DVec3::from_array(b), DVec3::from_array(c)],
        normals: None,
        material: 0,
    };
    let small = 1e-4;
    let tiny = scene(
        camera(DVec3::new(0.0, 0.0, 4e-4), DVec3::ZERO, Film::default()),
        vec![],
        vec![tri([-small, -small, 0.0], [small, -small, 0.0], [0.0, small, 0.0])],
    );
    let truth = reference_mask(&tiny, resolution);
    let hits = truth.iter().filter(|h| **h).count();
    assert!(hits > 200, "the small triangle fills part of the view: {hits}");
    for form in TriangleForm::ALL {
        let mask =
            gpu_mask(gpu, &with(&tiny, Accuracy { triangle: form, ..Accuracy::default() }), resolution);
        let (wrong, n) = disagreement(&mask, &truth, &vec![true; mask.len()]);
        eprintln!("1e-4 triangle, {form}: {wrong}/{n} pixels disagree with f64");
        if form != TriangleForm::MollerTrumbore {
            assert!((wrong as f64) < 0.01 * hits as f64, "{form}: {wrong} wrong");
        } else {
            // docs/accuracy.md's figure (896 of 4,096): the determinant of a triangle with 1e-4
            // edges is below Moller-Trumbore's absolute 1e-6, so every one of its pixels
            // is dropped, on any driver.
            assert_eq!(wrong, hits, "Moller-Trumbore drops the whole 1e-4 triangle");
        }
    }

    // Rays grazing a triangle at 1e-6 rad: the plane is almost edge-on to the camera.
    let angle: f64 = 1e-6;
    let grazing = scene(
        camera(DVec3::new(0.0, 10.0 * angle.sin(), 10.0), DVec3::ZERO, Film::default()),
        vec![],
        vec![tri([-1.0, 0.0, -1.0], [1.0, 0.0, -1.0], [0.0, 0.0, 1.0])],
    );
    for form in TriangleForm::ALL {
        assert_finite(gpu, &with(&grazing, Accuracy { triangle: form, ..Accuracy::default() }), resolution);
    }

    let degenerate = scene(
        camera(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, Film::default()),
        vec![],
        vec![
            tri([-1.0, -1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 0.0]),
            tri([0.2, 0.3, 0.0], [0.2, 0.3, 0.0], [0.2, 0.3, 0.0]),
            tri([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ],
    );
    for form in TriangleForm::ALL {
        let mask =
            gpu_mask(gpu, &with(&degenerate, Accuracy { triangle: form, ..Accuracy::default() }), resolution);
        assert!(mask.iter().all(|h| !*h), "{form}: a degenerate triangle was hit");
    }
}

/// Cameras at the edge: `up` within 1e-7 rad of the view direction, 1e6 from the origin,
/// films 1e-6 and 1e6 wide, and images of 1x1 and 4096x16: all render, without NaN, and
/// agree with f64 on all but 1% of the pixels (none, below 100 pixels). Each case sees
/// both hits and misses, or all hits, so that neither a black nor a white image passes:
/// the 1e6-wide film looks almost sideways (the pixel next to the centre is 89.99 degrees
/// off the axis), so its camera stands inside a sphere that every ray meets.
/// (`up` parallel to the view, `from == to` and a zero `up` are load-time errors: see
/// the camera unit tests.)
#[test]
fn extreme_cameras_films_and_image_sizes_render_finite_images() {
    let gpu = require_gpu!();
    let base = scene(
        camera(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, Film::default()),
        vec![Sphere { center: DVec3::ZERO, radius: 1.0, material: 0 }],
        vec![],
    );
    let mut near_pole = base.clone();
    near_pole.camera.from = DVec3::new(0.0, 5.0, 0.0);
    near_pole.camera.up = DVec3::new(0.0, 1e-7f64.cos(), -1e-7f64.sin());
    let mut far = base.clone();
    let offset = DVec3::splat(1e6);
    far.camera.from += offset;
    far.camera.to += offset;
    far.spheres[0].center += offset;
    let mut narrow = base.clone();
    narrow.camera.film = Film { width: 1e-6, height: 1e-6, distance: 1.0 };
    let mut wide = base.clone();
    wide.camera.film = Film { width: 1e6, height: 5e5, distance: 1.0 };
    wide.spheres.push(Sphere { center: wide.camera.from, radius: 3.0, material: 0 });
    let cases: [(&str, &Scene, [u32; 2]); 6] = [
        ("up 1e-7 rad from the view", &near_pole, [64, 36]),
        ("camera 1e6 from the origin", &far, [64, 36]),
        ("film 1e-6 wide", &narrow, [64, 64]),
        ("film 1e6 wide", &wide, [64, 32]),
        ("1x1 image", &base, [1, 1]),
        ("4096x16 image", &base, [4096, 16]),
    ];
    for (name, s, resolution) in cases {
        for accuracy in [Accuracy::default(), STABLE] {
            assert_finite(gpu, &with(s, accuracy), resolution);
        }
        let mask = gpu_mask(gpu, &with(s, STABLE), resolution);
        let truth = reference_mask(&with(s, STABLE), resolution);
        let (wrong, n) = disagreement(&mask, &truth, &vec![true; mask.len()]);
        eprintln!("{name}: {wrong}/{n} pixels disagree with f64");
        assert!(truth.iter().any(|h| *h), "{name}: the view must hit something");
        // The narrow film sees only the sphere, the wide one only the sphere around it.
        if n > 1 && !name.starts_with("film") {
            assert!(truth.iter().any(|h| !*h), "{name}: the view must miss somewhere too");
        }
        assert!(wrong <= n / 100, "{name}: {wrong} of {n} disagree");
    }
}

/// Luminance of an sRGB pixel, 0..255.
fn luminance(p: [u8; 4]) -> f64 {
    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
}

/// Pixels the f64 reference shows lit (as are all its neighbours, so no shadow edge is
/// counted) but the GPU shows darker by more than 20/255: wrong self-shadowing.
fn acne_pixels(gpu_image: &RgbaImage, reference_image: &RgbaImage, lit_threshold: f64) -> usize {
    let (w, h) = gpu_image.dimensions();
    let mut count = 0;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let lit = |x: u32, y: u32| luminance(reference_image.get_pixel(x, y).0) > lit_threshold;
            let all_lit = (0..3).all(|dy| (0..3).all(|dx| lit(x + dx - 1, y + dy - 1)));
            let darker =
                luminance(reference_image.get_pixel(x, y).0) - luminance(gpu_image.get_pixel(x, y).0);
            if all_lit && darker > 20.0 {
                count += 1;
            }
        }
    }
    count
}

/// A sphere on a ground plane near the origin at scale 1, and the same scene scaled by
/// 1e4 and moved 1e5 from the origin: wrongly self-shadowed pixels per offset method.
/// Scale-aware: 0 in both.
#[test]
fn scale_aware_offsets_have_no_shadow_acne() {
    let gpu = require_gpu!();
    let resolution = [128, 72];
    let build = acne_scene;
    for (name, s) in [
        ("scale 1 at the origin", build(1.0, DVec3::ZERO)),
        ("scale 1e4 at 1e5", build(1e4, DVec3::splat(1e5))),
    ] {
        for offset in OffsetMethod::ALL {
            let accuracy = Accuracy { offset, ..REFERENCE_ACCURACY };
            let variant = with(&s, accuracy);
            let gpu_image = render(gpu, &variant, resolution, Output::Shaded);
            // The yardstick: f64 with the scale-aware offset, which f64 makes exact here.
            let truth =
                reference::render(&with(&s, STABLE), &FrameParams::new(&s.camera, resolution).unwrap())
                    .to_rgba8();
            let acne = acne_pixels(&gpu_image, &truth, 60.0);
            eprintln!("{name}, {offset}: {acne} wrongly self-shadowed pixels");
            assert_finite(gpu, &variant, resolution);
            if offset == OffsetMethod::ScaleAware {
                assert_eq!(acne, 0, "{name}: scale-aware offsets still shadow themselves");
            } else if name.starts_with("scale 1e4") {
                // The positive control and docs/accuracy.md's "over a thousand pixels" (1,014
                // on lavapipe): at 1e5 the f32 spacing (0.008) dwarfs the fixed 1e-4.
                if on_lavapipe(gpu) {
                    assert_eq!(acne, 1014, "{name}: fixed offsets' acne");
                }
                assert!(acne > 500, "{name}: fixed offsets no longer show acne ({acne} pixels)");
            } else {
                assert_eq!(acne, 0, "{name}: the fixed offset is right at scale 1 near the origin");
            }
        }
    }
}

/// The f64 reference honours the offset method as the shader does. f64 needs no offset
/// trick at the scales where f32 does, so the reference's acne shows where f64's own ulp
/// outgrows the fixed epsilon: the acne scene at scale 1e4 moved 1e13 from the origin
/// (f64's ulp there is 2e-3, twenty times the epsilon). Fixed offsets shadow the lit
/// surfaces there, scale-aware offsets do not; the yardstick is the same scene at the
/// origin, where both are exact. CPU only.
#[test]
fn reference_honours_the_offset_method() {
    let resolution = [128, 72];
    let at_origin = acne_scene(1e4, DVec3::ZERO);
    let truth =
        reference::render(&at_origin, &FrameParams::new(&at_origin.camera, resolution).unwrap()).to_rgba8();
    let far = acne_scene(1e4, DVec3::splat(1e13));
    for offset in OffsetMethod::ALL {
        let variant = with(&far, Accuracy { offset, ..REFERENCE_ACCURACY });
        let image =
            reference::render(&variant, &FrameParams::new(&variant.camera, resolution).unwrap()).to_rgba8();
        let acne = acne_pixels(&image, &truth, 60.0);
        eprintln!("reference, scale 1e4 at 1e13, {offset}: {acne} wrongly self-shadowed pixels");
        match offset {
            OffsetMethod::Fixed => assert!(acne > 100, "the fixed epsilon is below f64's ulp: {acne}"),
            OffsetMethod::ScaleAware => assert_eq!(acne, 0, "scale-aware offsets in f64"),
        }
    }
}

/// Per offset method, the GPU and the f64 reference draw the same image of a scene
/// smaller than the fixed epsilon (the acne scene at scale 1e-4: the fixed offset lifts
/// the floor's shadow rays halfway up the sphere, so its shadow shrinks), and the two
/// methods draw visibly different images. Agreement within 1e-3 mean error (measured:
/// about 6e-5, shadow-edge pixels); the methods differ by about 1.4e-2.
#[test]
fn gpu_and_reference_agree_per_offset_method() {
    let gpu = require_gpu!();
    let resolution = [128, 72];
    let s = acne_scene(1e-4, DVec3::ZERO);
    let mut references = Vec::new();
    for offset in OffsetMethod::ALL {
        let variant = with(&s, Accuracy { offset, ..REFERENCE_ACCURACY });
        let frame = FrameParams::new(&variant.camera, resolution).unwrap();
        let cpu = reference::render(&variant, &frame).to_rgba8();
        let error = compare(&cpu, &render(gpu, &variant, resolution, Output::Shaded)).mean;
        eprintln!("scale 1e-4, {offset}: GPU against reference, mean error {error:.2e}");
        assert!(error < 1e-3, "{offset}: GPU and reference differ by {error}");
        references.push(cpu);
    }
    let between = compare(&references[0], &references[1]).mean;
    eprintln!("scale 1e-4: fixed against scale-aware, mean difference {between:.2e}");
    assert!(between > 5e-3, "the offset methods should differ here: {between}");
}

/// The f32 CPU mode tells f32 effects from GPU effects: at distance 1e4 the lecture
/// form fails on the GPU and fails about as much in exactly rounded f32 on the CPU (so
/// the failure is f32's, not the GPU's), and the stable form succeeds in both.
#[test]
fn f32_cpu_mode_reproduces_the_gpus_f32_behaviour() {
    let gpu = require_gpu!();
    let resolution = [128, 128];
    let s = far_sphere_scene(1e4);
    let truth = reference_mask(&with(&s, STABLE), resolution);
    let silhouette = band(&truth, resolution, 2);
    let all = vec![true; truth.len()];
    for form in SphereForm::ALL {
        let variant = with(&s, Accuracy { sphere: form, ..Accuracy::default() });
        let gpu_wrong = disagreement(&gpu_mask(gpu, &variant, resolution), &truth, &all).0;
        let (cpu32, _) =
            reference::hits_f32(&variant, &FrameParams::new(&variant.camera, resolution).unwrap());
        let cpu_wrong = disagreement(&cpu32, &truth, &all).0;
        let band_size = silhouette.iter().filter(|b| **b).count();
        eprintln!(
            "sphere at 1e4, {form}: GPU {gpu_wrong}, f32 CPU {cpu_wrong} pixels wrong (band {band_size})"
        );
        match form {
            SphereForm::Lecture => {
                assert!(cpu_wrong > band_size / 4 && gpu_wrong > band_size / 4, "both fail");
                if on_lavapipe(gpu) {
                    // docs/accuracy.md's "pixel for pixel": lavapipe's f32 is exactly rounded
                    // and unfused here, as the CPU's is.
                    assert_eq!(gpu_mask(gpu, &variant, resolution), cpu32, "GPU and f32 CPU masks");
                } else {
                    // A driver that fuses multiply-adds rounds differently: the same
                    // failure, not the same pixels.
                    let (lo, hi) = (cpu_wrong.min(gpu_wrong) as f64, cpu_wrong.max(gpu_wrong) as f64);
                    assert!(
                        lo > 0.5 * hi,
                        "the f32 CPU mode fails as the GPU does: {cpu_wrong} vs {gpu_wrong}"
                    );
                }
            }
            SphereForm::Stable => {
                assert!(
                    cpu_wrong as f64 <= 0.001 * band_size as f64
                        && gpu_wrong as f64 <= 0.001 * band_size as f64
                );
            }
        }
    }
}

/// The NaN/Inf flag's positive control: without it, every "no NaN" above could come from
/// a flag that never fires. A copy of the built-in shader whose misses return a NaN and
/// an Inf, made from their bits (`bitcast` of a runtime `u32`, which no compiler can
/// assume finite), must be flagged on exactly the missed pixels, on any driver.
///
/// Measured while writing this: a NaN made by arithmetic, `background / (a - a)` of a
/// uniform `a`, is *not* flagged on lavapipe. Its compiler assumes floats are finite
/// (as WGSL allows) and folds the division's result away before the bit test sees it,
/// so the flag proves that no NaN reached a colour, not that none was computed
/// (docs/design.md §2.5).
#[test]
fn the_non_finite_flag_fires_on_nan_and_inf() {
    let gpu = require_gpu!();
    let source = raysandbox::shader::RAYTRACE_WGSL;
    let miss = "    if hit.kind == HIT_NONE {\n        inspect_contribution(record, frame.background);\n        \
                return frame.background;\n    }";
    assert!(source.contains(miss), "the built-in trace's miss has moved: update this test");
    let poison =
        "bitcast<f32>(0x7fc00000u | frame.frame_index), bitcast<f32>(0x7f800000u | frame.frame_index)";
    let poisoned = source.replace(
        miss,
        &format!("    if hit.kind == HIT_NONE {{\n        return vec3<f32>({poison}, 0.0);\n    }}"),
    );
    let shader = raysandbox::shader::ComposedShader::compose(
        std::path::Path::new("raytrace.wgsl"),
        &raysandbox::shader::BuiltinFiles(&poisoned),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let s = far_sphere_scene(10.0);
    let resolution = [64, 64];
    let renderer =
        Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &s, Output::NonFinite, shader).unwrap();
    let frame = FrameParams::new(&s.camera, resolution).unwrap();
    let flags = mask_from_image(&render_image(gpu, &renderer, &frame).unwrap());
    let hits = reference_mask(&with(&s, STABLE), resolution);
    let misses = hits.iter().filter(|h| !**h).count();
    assert!(misses > 1000 && misses < hits.len() - 1000, "both hits and misses in view: {misses} misses");
    // The silhouette's f32-against-f64 pixels may go either way.
    let wrong = flags.iter().zip(&hits).filter(|(f, h)| **f == **h).count();
    assert!(wrong <= 64, "{wrong} pixels flagged where they should not be, or not where they should");
}
