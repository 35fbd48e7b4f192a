//! The BVH (docs/design.md §9) against brute force, on the GPU and in the f64 reference:
//! the same closest hit per pixel on random triangle soups and sphere sets and on
//! degenerate inputs, the extremes (cracks, far spheres, acne) unchanged, a generated
//! 100k-triangle OBJ loaded and rendered, and the tree kept across a reload that moves
//! only the camera.

use std::sync::Arc;

use glam::DVec3;
use raysandbox::accuracy::{Accel, Accuracy};
use raysandbox::camera::{Camera, Film, Lens};
use raysandbox::compare::{compare, mask_from_image};
use raysandbox::fixtures::{
    REFERENCE_ACCURACY, acne_scene, far_sphere_scene, icosphere_scene, test_scene, torus,
};
use raysandbox::gpu::{Gpu, OFFSCREEN_FORMAT, render_distances, render_image};
use raysandbox::reference;
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::scene::{Scene, Sphere, Triangle};

use crate::common::require_gpu;

fn with_accel(scene: &Scene, accel: Accel) -> Scene {
    Scene { accuracy: Accuracy { accel, ..scene.accuracy }, ..scene.clone() }
}

/// The GPU's closest-hit distance of every pixel (f32 bits, `NO_HIT` for a miss).
fn gpu_distances(gpu: &Gpu, scene: &Scene, resolution: [u32; 2]) -> Vec<f32> {
    let renderer = Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, scene, Output::Distance)
        .expect("pipeline builds");
    let frame = FrameParams::new(&scene.camera, resolution).expect("valid camera");
    render_distances(gpu, &renderer, &frame).expect("render")
}

fn gpu_mask(gpu: &Gpu, scene: &Scene, resolution: [u32; 2]) -> Vec<bool> {
    let renderer =
        Renderer::new(&gpu.device, OFFSCREEN_FORMAT, scene, Output::HitMask).expect("pipeline builds");
    let frame = FrameParams::new(&scene.camera, resolution).expect("valid camera");
    mask_from_image(&render_image(gpu, &renderer, &frame).expect("render"))
}

/// Asserts that the BVH and brute force give every pixel the same hit distance, bit for
/// bit, on the GPU and in the f64 reference: both test the same primitives with the same
/// functions; the tree only skips those that cannot be closer. (Two primitives at exactly
/// the same distance could be found in either order; the scenes here have none.)
fn assert_same_hits(gpu: &Gpu, scene: &Scene, resolution: [u32; 2], what: &str) {
    let (bvh, brute) = (with_accel(scene, Accel::Bvh), with_accel(scene, Accel::None));
    let (a, b) = (gpu_distances(gpu, &bvh, resolution), gpu_distances(gpu, &brute, resolution));
    let differ = a.iter().zip(&b).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
    assert_eq!(differ, 0, "{what}: {differ} of {} GPU pixels differ, BVH against brute force", a.len());
    let hits = b.iter().filter(|t| **t < reference::kernels_f32::NO_HIT).count();
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let (c, d) = (reference::render(&bvh, &frame), reference::render(&brute, &frame));
    assert_eq!(c.hit, d.hit, "{what}: reference hit masks, BVH against brute force");
    let differ = c.t.iter().zip(&d.t).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
    assert_eq!(differ, 0, "{what}: {differ} reference distances differ");
    eprintln!("{what}: {hits} of {} pixels hit, the same with and without the BVH", b.len());
}

/// A deterministic generator (SplitMix64), so that a failure can be rerun.
struct Random(u64);

impl Random {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn point(&mut self, scale: f64) -> DVec3 {
        DVec3::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5) * scale
    }
}

fn camera(from: DVec3, to: DVec3) -> Camera {
    Camera { from, to, up: DVec3::Y, film: Film::default(), lens: Lens::default() }
}

fn tri(a: DVec3, b: DVec3, c: DVec3) -> Triangle {
    Triangle { vertices: [a, b, c], normals: None, material: 0 }
}

#[test]
fn random_triangle_soups_and_sphere_sets_hit_the_same_with_the_bvh() {
    let gpu = require_gpu!();
    for seed in [1, 2, 3] {
        let mut r = Random(seed);
        let triangles: Vec<Triangle> = (0..400)
            .map(|_| {
                let centre = r.point(4.0);
                tri(centre + r.point(0.8), centre + r.point(0.8), centre + r.point(0.8))
            })
            .collect();
        let spheres: Vec<Sphere> = (0..60)
            .map(|_| Sphere { center: r.point(4.0), radius: 0.05 + 0.3 * r.next(), material: 0 })
            .collect();
        let eye = DVec3::new(0.5, 1.0, 6.0);
        let mut soup = test_scene(camera(eye, DVec3::ZERO), spheres.clone(), triangles.clone());
        soup.accuracy = REFERENCE_ACCURACY;
        assert_same_hits(gpu, &soup, [96, 54], &format!("soup {seed}, 400 triangles and 60 spheres"));
        // Each knob's intersection forms through the tree, the lecture's too.
        let lecture =
            Scene { accuracy: Accuracy { accel: Accel::Bvh, ..Accuracy::default() }, ..soup.clone() };
        assert_same_hits(gpu, &lecture, [96, 54], &format!("soup {seed}, lecture forms"));
        let spheres_only = test_scene(camera(eye, DVec3::ZERO), spheres, Vec::new());
        assert_same_hits(gpu, &spheres_only, [96, 54], &format!("sphere set {seed}"));
    }
}

#[test]
fn degenerate_inputs_hit_the_same_with_the_bvh() {
    let gpu = require_gpu!();
    let eye = DVec3::new(0.3, 0.4, 3.0);
    let look = camera(eye, DVec3::ZERO);
    let mut r = Random(7);
    let coplanar: Vec<Triangle> = (0..200)
        .map(|_| {
            let p = |r: &mut Random| DVec3::new(r.next() * 2.0 - 1.0, r.next() * 2.0 - 1.0, 0.0);
            tri(p(&mut r), p(&mut r), p(&mut r))
        })
        .collect();
    let one = tri(DVec3::new(-1.0, -1.0, 0.0), DVec3::new(1.0, -1.0, 0.0), DVec3::new(0.0, 1.0, 0.0));
    let zero_area: Vec<Triangle> = (0..50)
        .map(|k| {
            let a = r.point(2.0);
            let d = r.point(1.0);
            // Collinear, or all three corners in one point.
            if k % 2 == 0 { tri(a, a + d, a + 2.0 * d) } else { tri(a, a, a) }
        })
        .chain(std::iter::once(one))
        .collect();
    // Sizes and distances from 1e-3 to 1e6: tiny triangles near the eye, a huge one far
    // behind them.
    let mut spanning: Vec<Triangle> = (0..100)
        .map(|k| {
            let size = 1e-3 * 10f64.powf(f64::from(k % 4));
            let c = DVec3::new(r.next() - 0.5, r.next() - 0.5, 0.0) * 1.5;
            tri(c, c + DVec3::new(size, 0.0, 0.0), c + DVec3::new(0.0, size, 0.0))
        })
        .collect();
    spanning.push(tri(DVec3::new(-1e6, -1e6, -1e6), DVec3::new(1e6, -1e6, -1e6), DVec3::new(0.0, 1e6, -1e6)));
    let cases: [(&str, Vec<Triangle>); 6] = [
        ("all triangles coplanar", coplanar),
        ("all triangles identical", vec![one; 300]),
        ("one triangle", vec![one]),
        ("no objects", Vec::new()),
        ("zero-area triangles", zero_area),
        ("coordinates from 1e-3 to 1e6", spanning),
    ];
    for (what, triangles) in cases {
        let mut scene = test_scene(look, Vec::new(), triangles);
        scene.accuracy = REFERENCE_ACCURACY;
        assert_same_hits(gpu, &scene, [96, 54], what);
    }
}

/// The extremes suite's scenes give the same hit masks through the tree: no new cracks
/// in the closed icosphere with the watertight test, the same silhouette of far spheres,
/// and (shaded) the same acne-free image with scale-aware offsets.
#[test]
fn the_extremes_are_the_same_through_the_bvh() {
    let gpu = require_gpu!();
    let resolution = [128, 128];
    let mut cases = vec![("closed icosphere, watertight", icosphere_scene())];
    cases.extend([1e3, 1e4].map(|d| ("far sphere, stable form", far_sphere_scene(d))));
    for (what, scene) in cases {
        let scene = Scene { accuracy: REFERENCE_ACCURACY, ..scene };
        let (bvh, brute) = (with_accel(&scene, Accel::Bvh), with_accel(&scene, Accel::None));
        assert_eq!(gpu_mask(gpu, &bvh, resolution), gpu_mask(gpu, &brute, resolution), "{what}");
    }
    let cracks = gpu_mask(
        gpu,
        &with_accel(&Scene { accuracy: REFERENCE_ACCURACY, ..icosphere_scene() }, Accel::Bvh),
        resolution,
    );
    let inside = |i: usize| {
        let (x, y) = ((i % 128) as f64 - 64.0, (i / 128) as f64 - 64.0);
        x * x + y * y < 40.0 * 40.0
    };
    let holes = cracks.iter().enumerate().filter(|(i, hit)| inside(*i) && !**hit).count();
    assert_eq!(holes, 0, "the icosphere, watertight through the BVH, has {holes} cracked pixels");
    for (scale, origin) in [(1e4, DVec3::splat(1e5)), (1.0, DVec3::ZERO)] {
        let scene = Scene { accuracy: REFERENCE_ACCURACY, ..acne_scene(scale, origin) };
        let render = |s: &Scene| {
            let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, s, Output::Shaded).unwrap();
            render_image(gpu, &renderer, &FrameParams::new(&s.camera, resolution).unwrap()).unwrap()
        };
        let diff =
            compare(&render(&with_accel(&scene, Accel::Bvh)), &render(&with_accel(&scene, Accel::None)));
        assert_eq!(diff.noticeable_pixels, 0, "acne scene at scale {scale}: {diff:?}");
    }
}

/// Planes, quadrics, tori and implicits with a box are primitives of the tree; the
/// endless floor stays outside it (src/bvh.rs). On the implicit showcase with forty more
/// bounded shapes of every kind, turned every way: the same hit distances bit for bit
/// (GPU and reference), and the same shaded image, so shadow rays and Whitted's bounces
/// find the shapes in the tree too.
#[test]
fn shapes_with_a_box_hit_and_shadow_the_same_through_the_bvh() {
    use raysandbox::scene::shapes::basis_about;
    use raysandbox::scene::{NamedQuadric, PlaneBound, Shape, ShapeKind};
    let gpu = require_gpu!();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes/implicit.toml");
    let mut scene = raysandbox::loader::load(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
    let mut r = Random(11);
    let materials = scene.materials.len() as f64;
    for k in 0..40 {
        let size = 0.15 + 0.3 * r.next();
        let kind = match k % 5 {
            0 => ShapeKind::Torus { major: size, minor: 0.3 * size },
            1 => ShapeKind::Plane { bound: PlaneBound::Disc { radius: size } },
            2 => ShapeKind::Plane { bound: PlaneBound::Rectangle { half: [size, 0.5 * size] } },
            3 => NamedQuadric::Cone { radius: size, height: 2.0 * size }.surface(),
            _ => NamedQuadric::Ellipsoid { radii: [size, 0.7 * size, 0.4 * size] }.surface(),
        };
        scene.shapes.push(Shape {
            kind,
            center: DVec3::new(0.0, 1.3, -1.0) + r.point(1.0) * DVec3::new(7.0, 2.5, 4.0),
            axes: basis_about(r.point(2.0).normalize()),
            material: (r.next() * materials) as u32,
        });
    }
    let tree = raysandbox::bvh::Bvh::of(&scene);
    assert_eq!(tree.free_shapes, [0], "only the endless floor stays outside the tree");
    assert_eq!(tree.primitives.len(), scene.shapes.len() - 1);
    assert_same_hits(gpu, &scene, [48, 27], "the implicit showcase and forty shapes");
    let shaded = |s: &Scene| {
        let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, s, Output::Shaded).unwrap();
        render_image(gpu, &renderer, &FrameParams::new(&s.camera, [96, 54]).unwrap()).unwrap()
    };
    let (bvh, brute) = (shaded(&with_accel(&scene, Accel::Bvh)), shaded(&with_accel(&scene, Accel::None)));
    let diff = compare(&bvh, &brute);
    assert_eq!(diff.noticeable_pixels, 0, "shaded, BVH against brute force: {diff:?}");
}

/// A torus of 100,000 triangles, written as an OBJ file and loaded through a scene
/// file, renders on the GPU through the BVH as the f64 reference does through the same
/// tree (small image: the CI machine has 2 cores).
#[test]
fn a_generated_100k_triangle_obj_loads_and_renders() {
    let gpu = require_gpu!();
    let dir = tempfile::tempdir().unwrap();
    let triangles = torus(100_000, 0);
    let mut obj = String::with_capacity(triangles.len() * 90);
    for (k, t) in triangles.iter().enumerate() {
        for v in t.vertices {
            obj.push_str(&format!("v {} {} {}\n", v.x, v.y, v.z));
        }
        obj.push_str(&format!("f {} {} {}\n", 3 * k + 1, 3 * k + 2, 3 * k + 3));
    }
    std::fs::write(dir.path().join("torus.obj"), obj).unwrap();
    let toml = "[camera]\nfrom = [0.0, 2.2, 2.6]\nto = [0.0, 0.0, 0.0]\n\n[render]\ntriangle = \"watertight\"\n\
                sphere = \"stable\"\noffset = \"scale-aware\"\n\n[[meshes]]\nobj = \"torus.obj\"\ncolor = [0.8, 0.6, 0.3]\n\n\
                [[lights]]\ntype = \"point\"\nposition = [2.0, 4.0, 3.0]\nintensity = 25.0\n";
    let path = dir.path().join("torus.toml");
    std::fs::write(&path, toml).unwrap();
    let scene = raysandbox::loader::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.triangles.len(), 100_000);
    assert_eq!(scene.accuracy.accel, Accel::Bvh, "the BVH is the default");
    assert_eq!(scene.models, vec![dir.path().join("torus.obj")]);
    let resolution = [96, 54];
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded).unwrap();
    assert!(renderer.bvh().depth <= raysandbox::bvh::MAX_TREE_DEPTH);
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let gpu_image = render_image(gpu, &renderer, &frame).unwrap();
    let cpu = reference::render(&scene, &frame);
    let diff = compare(&cpu.to_rgba8(), &gpu_image);
    // The limits of every example scene (gpu_vs_reference.rs): f32 against f64 moves a
    // silhouette or a shadow edge by a pixel.
    assert!(diff.mean < 0.01, "100k torus, GPU against reference: {diff:?}");
    let hits = cpu.hit.iter().filter(|h| **h).count();
    assert!(hits > resolution[0] as usize * resolution[1] as usize / 10, "the torus is in view: {hits} hits");
}

/// A reload that moves only the camera (or changes a light or a material) keeps the
/// tree; one that moves a triangle builds a new one.
#[test]
fn the_tree_is_rebuilt_only_when_the_geometry_changes() {
    let gpu = require_gpu!();
    let scene = Scene { accuracy: REFERENCE_ACCURACY, ..icosphere_scene() };
    let mut renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded).unwrap();
    let first = renderer.bvh().clone();
    let mut moved = scene.clone();
    moved.camera.from += DVec3::new(0.5, 0.0, 0.0);
    moved.lights[0].intensity = 2.0;
    moved.materials[0].color = DVec3::new(0.2, 0.9, 0.2);
    renderer.set_scene(&gpu.device, &moved).unwrap();
    assert!(Arc::ptr_eq(&first, renderer.bvh()), "camera, light and material edits keep the tree");
    let mut reshaped = moved.clone();
    reshaped.triangles[0].vertices[0] *= 1.5;
    renderer.set_scene(&gpu.device, &reshaped).unwrap();
    assert!(!Arc::ptr_eq(&first, renderer.bvh()), "a moved vertex builds a new tree");
    assert_eq!(renderer.bvh().primitives.len(), reshaped.triangles.len());
}

/// The BVH checked against brute force on the GPU alone, not against the reference's
/// walk of the same tree: every pixel's hit distance bit for bit, on a 60k-triangle
/// torus that fills the view and on a soup of 3,000 triangles packed into a small cube,
/// whose boxes overlap everywhere (the tree can prune little, and a wrong pruning shows).
///
/// 60k, not 100k: on lavapipe brute force itself is wrong past about 65,536 objects.
/// llvmpipe ends a shader invocation's loops after 65,535 iterations in all, silently
/// (splitting the loop into blocks of 4,096 changed nothing, so the cap is not per
/// loop): with 100k triangles brute force missed 275 of 1,296 pixels the tree hit,
/// with 66k 7, with 60k none. The BVH visits a few hundred nodes a ray and is not
/// affected; docs/meshes.md says so for `--accel none`.
#[test]
fn the_gpus_tree_finds_what_brute_force_on_the_gpu_finds() {
    let gpu = require_gpu!();
    let same = |scene: &Scene, resolution: [u32; 2], what: &str| {
        let (bvh, brute) = (with_accel(scene, Accel::Bvh), with_accel(scene, Accel::None));
        let (a, b) = (gpu_distances(gpu, &bvh, resolution), gpu_distances(gpu, &brute, resolution));
        let hits = b.iter().filter(|t| **t < reference::kernels_f32::NO_HIT).count();
        assert!(hits > a.len() / 4, "{what}: the geometry is in view ({hits} of {} pixels hit)", a.len());
        let differ = a.iter().zip(&b).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
        assert_eq!(
            differ,
            0,
            "{what}: {differ} of {} pixels differ, BVH against brute force on the GPU",
            a.len()
        );
    };
    let mut torus = test_scene(camera(DVec3::new(0.0, 1.6, 1.9), DVec3::ZERO), Vec::new(), torus(60_000, 0));
    torus.accuracy = REFERENCE_ACCURACY;
    same(&torus, [48, 27], "60k-triangle torus");
    let mut random = Random(7);
    let soup: Vec<Triangle> = (0..3_000)
        .map(|_| {
            let centre = random.point(1.0);
            tri(centre + random.point(0.6), centre + random.point(0.6), centre + random.point(0.6))
        })
        .collect();
    let mut packed = test_scene(camera(DVec3::new(0.3, 0.4, 2.5), DVec3::ZERO), Vec::new(), soup);
    packed.accuracy = REFERENCE_ACCURACY;
    same(&packed, [64, 36], "3,000 overlapping triangles");
}
