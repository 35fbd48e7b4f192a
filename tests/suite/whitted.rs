//! Whitted ray tracing (docs/design.md §7): mirrors, glass, Fresnel, the depth cutoff, and
//! their extremes, on the GPU against the f64 reference and against truths that share no
//! code with either (Snell's critical angle, a mirror's virtual image, an invisible
//! index-matched sphere, the energy bound).

use glam::DVec3;
use image::RgbaImage;
use raysandbox::accuracy::{Accuracy, Fresnel, MAX_DEPTH, OffsetMethod, SphereForm, TriangleForm};
use raysandbox::camera::{Camera, Film, Lens};
use raysandbox::compare::{compare, mask_from_image};
use raysandbox::fixtures::test_scene;
use raysandbox::gpu::{OFFSCREEN_FORMAT, render_image};
use raysandbox::reference::{self, ReferenceImage, kernels_f64};
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::scene::{Light, LightKind, Material, Scene, Sphere, Triangle};

use crate::common::{example_scene, gpu_render, require_gpu, resolution_for};

fn look(from: DVec3, to: DVec3, film: Film) -> Camera {
    Camera { from, to, up: DVec3::Y, film, lens: Lens::default() }
}

fn reference_render(scene: &Scene, resolution: [u32; 2]) -> ReferenceImage {
    reference::render(scene, &FrameParams::new(&scene.camera, resolution).expect("valid camera"))
}

/// The robust variants, so that the tests below see Whitted's optics, not the lecture
/// forms' known failures.
fn robust(depth: u32, fresnel: Fresnel) -> Accuracy {
    Accuracy {
        sphere: SphereForm::Stable,
        triangle: TriangleForm::Watertight,
        offset: OffsetMethod::ScaleAware,
        depth,
        fresnel,
        ..Accuracy::default()
    }
}

/// No pixel of the GPU render is NaN or infinite (checked on the bits in the shader).
fn assert_finite_on_gpu(gpu: &raysandbox::gpu::Gpu, scene: &Scene, resolution: [u32; 2], what: &str) {
    let flags = mask_from_image(&gpu_render(gpu, scene, resolution, Output::NonFinite));
    let bad = flags.iter().filter(|f| **f).count();
    assert_eq!(bad, 0, "{what}: {bad} GPU pixels are NaN or infinite");
}

fn quad(corners: [DVec3; 4], material: u32) -> [Triangle; 2] {
    let tri = |a, b, c| Triangle { vertices: [a, b, c], normals: None, material };
    [tri(corners[0], corners[1], corners[2]), tri(corners[0], corners[2], corners[3])]
}

/// The showcase at depths 0, 1, 2 and 5 against the reference. The limits are those of
/// every example scene (`gpu_matches_reference_on_every_example_scene`): f32 against f64
/// moves a silhouette or a checker edge, seen through glass, by a pixel; a wrong
/// refraction, a wrong Fresnel weight or a lost bounce changes large areas. Each depth
/// must also change the image (a positive control: a depth knob that did nothing would
/// pass the comparison).
#[test]
fn showcase_matches_the_reference_at_depths_0_1_2_and_5() {
    let gpu = require_gpu!();
    let showcase = example_scene("whitted");
    let resolution = resolution_for(&showcase, 240);
    let mut previous: Option<RgbaImage> = None;
    for depth in [0, 1, 2, 5] {
        let scene = Scene { accuracy: Accuracy { depth, ..showcase.accuracy }, ..showcase.clone() };
        let cpu = reference_render(&scene, resolution).to_rgba8();
        let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
        let diff = compare(&cpu, &shaded);
        eprintln!(
            "depth {depth}: mean error {:.5}, max {}, {:.3}% noticeable",
            diff.mean,
            diff.max,
            100.0 * diff.noticeable_fraction()
        );
        assert!(diff.mean < 0.01, "depth {depth}: mean error {} against the reference", diff.mean);
        assert!(diff.noticeable_fraction() < 0.02, "depth {depth}: {:?}", diff);
        if let Some(previous) = &previous {
            let change = compare(previous, &shaded);
            assert!(change.noticeable_fraction() > 0.002, "depth {depth} changes nothing: {change:?}");
        }
        previous = Some(shaded);
    }
}

/// Snell's law, checked against the closed form of the critical angle: inside glass of
/// index 1.5, a ray meets the surface at sin θ = 1/1.5 or more and reflects totally.
#[test]
fn total_internal_reflection_starts_at_the_critical_angle() {
    let ior: f64 = 1.5;
    let critical = (1.0 / ior).asin();
    let n = DVec3::Z;
    for k in 1..90 {
        let theta = f64::from(k).to_radians();
        let d = DVec3::new(theta.sin(), 0.0, -theta.cos());
        let refraction = reference::refract_direction(d, n, ior);
        if theta > critical + 1e-9 {
            assert!(refraction.is_none(), "{k} degrees: beyond the critical angle, refracted");
        } else {
            let r = refraction.unwrap_or_else(|| panic!("{k} degrees: below the critical angle, reflected"));
            // Snell: n1 sin θi = n2 sin θt, the transmitted ray on the far side.
            assert!((ior * theta.sin() - r.direction.x).abs() < 1e-12, "{k} degrees: {r:?}");
            assert!(r.direction.z < 0.0 && (r.direction.length() - 1.0).abs() < 1e-12);
        }
        for fresnel in Fresnel::ALL {
            if let Some(r) = refraction {
                let f = reference::fresnel_reflectance(fresnel, theta.cos(), r.cos_t, ior);
                assert!((0.0..=1.0).contains(&f), "{fresnel} at {k} degrees: {f}");
            }
        }
    }
    // Head-on, both methods give ((n1 - n2) / (n1 + n2))^2 = 0.04, from either side.
    for fresnel in Fresnel::ALL {
        for eta in [ior, 1.0 / ior] {
            let f = reference::fresnel_reflectance(fresnel, 1.0, 1.0, eta);
            assert!((f - 0.04).abs() < 1e-12, "{fresnel}, eta {eta}: {f}");
        }
    }
}

/// The camera inside a glass sphere, near its wall: each camera ray meets the wall from
/// inside at sin θ = p / R (p its distance from the centre). With depth 1, no lights and a
/// white sky, a totally reflected ray gathers nothing (its one bounce hits glass again
/// and is cut off: black), while a refracted one sees (1 - F) of the sky. The image's
/// black region must be exactly where p / R > 1 / ior, on the GPU and in the reference.
/// Pixels within 1% of the critical angle are skipped: F goes to 1 there continuously.
#[test]
fn a_ray_inside_glass_beyond_the_critical_angle_reflects_totally() {
    let gpu = require_gpu!();
    let ior = 1.5;
    // A wide film (112 degrees across), so that the view spans both sides of the angle.
    let camera = look(
        DVec3::new(0.0, 0.0, 0.75),
        DVec3::new(1.0, 0.0, 0.75),
        Film { width: 3.0, height: 1.6875, distance: 1.0 },
    );
    let mut scene =
        test_scene(camera, vec![Sphere { center: DVec3::ZERO, radius: 1.0, material: 0 }], vec![]);
    scene.materials = vec![Material::glass(ior, DVec3::ONE)];
    scene.lights.clear();
    scene.ambient = DVec3::ZERO;
    scene.background = DVec3::ONE;
    let resolution = [96, 54];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    for fresnel in Fresnel::ALL {
        scene.accuracy = robust(1, fresnel);
        let cpu = reference_render(&scene, resolution).to_rgba8();
        let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
        let (mut total, mut refracted) = (0, 0);
        for (k, (c, g)) in cpu.pixels().zip(shaded.pixels()).enumerate() {
            let (i, j) = (k as u32 % resolution[0], k as u32 / resolution[0]);
            let ray = frame.basis.ray_for_pixel(&frame.film, i, j, resolution);
            let p = ray.origin.cross(ray.direction).length();
            let sin = p / 1.0;
            for (who, pixel) in [("reference", c), ("GPU", g)] {
                let black = pixel.0[..3] == [0, 0, 0];
                if sin > 1.01 / ior {
                    assert!(black, "{fresnel}, {who}, pixel ({i}, {j}): sin {sin:.4} is beyond critical");
                } else if sin < 0.99 / ior {
                    assert!(!black, "{fresnel}, {who}, pixel ({i}, {j}): sin {sin:.4} refracts");
                }
            }
            total += usize::from(sin > 1.01 / ior);
            refracted += usize::from(sin < 0.99 / ior);
        }
        assert!(total > 500 && refracted > 500, "both regions in view: {total} total, {refracted} refracted");
    }
}

/// The showcase's pieces without the mirror: a checkered floor, a diffuse sphere behind a
/// glass sphere, a directional light.
fn glass_scene(ior: f64, with_glass: bool) -> Scene {
    let camera = look(DVec3::new(0.0, 1.2, 5.0), DVec3::new(0.0, 0.8, 0.0), Film::default());
    let floor = quad(
        [
            DVec3::new(-10.0, 0.0, -10.0),
            DVec3::new(-10.0, 0.0, 10.0),
            DVec3::new(10.0, 0.0, 10.0),
            DVec3::new(10.0, 0.0, -10.0),
        ],
        0,
    );
    let mut spheres = vec![Sphere { center: DVec3::new(-0.4, 0.7, -1.5), radius: 0.7, material: 1 }];
    if with_glass {
        spheres.push(Sphere { center: DVec3::new(0.3, 0.8, 0.8), radius: 0.8, material: 2 });
    }
    let mut scene = test_scene(camera, spheres, floor.to_vec());
    let mut checkered = Material::diffuse(DVec3::new(0.9, 0.8, 0.2));
    checkered.checker = Some(raysandbox::scene::Checker { color: DVec3::new(0.7, 0.1, 0.1), size: 0.5 });
    scene.materials =
        vec![checkered, Material::diffuse(DVec3::new(0.2, 0.7, 0.3)), Material::glass(ior, DVec3::ONE)];
    scene.background = DVec3::new(0.3, 0.5, 0.8);
    scene
}

/// Whether the point `p` is in the glass sphere's shadow of `scene`'s directional light.
fn in_glass_shadow(scene: &Scene, p: DVec3) -> bool {
    let LightKind::Directional { direction } = scene.lights[0].kind else { unreachable!() };
    let glass = &scene.spheres[1];
    kernels_f64::sphere_stable(p, -direction, glass.center, glass.radius * 1.02, 0.0, reference::NO_HIT)
        < reference::NO_HIT
}

/// Glass of index 1 bends nothing and, with the exact Fresnel equations, reflects
/// nothing: the image equals the scene without the sphere, apart from its (opaque)
/// shadow. Pixels whose camera ray meets the floor or the green sphere inside the glass
/// sphere's shadow (widened by 2% for the f32 edge) are left out. Up to 0.2% of the
/// others may differ noticeably: the refracted ray starts an offset below the surface,
/// which moves an edge seen through the sphere by under a pixel.
///
/// Schlick's approximation is known not to vanish at matched indices ((1 - cos θ)^5 at
/// R0 = 0): the sphere's rim shows a reflection. Measured as a positive control: more
/// pixels differ, and (but for 2%) all of them on the rim, cos θ < 0.7, where Schlick's
/// weight (1 - cos θ)^5 exceeds 0.24% (below that it cannot move a channel by 5/255).
#[test]
fn glass_of_index_one_is_invisible_apart_from_its_shadow() {
    let gpu = require_gpu!();
    let resolution = [160, 90];
    let mut without = glass_scene(1.0, false);
    without.accuracy = robust(5, Fresnel::Exact);
    let frame = FrameParams::new(&without.camera, resolution).unwrap();
    let expected = gpu_render(gpu, &without, resolution, Output::Shaded);
    let mut shadowed = vec![false; (resolution[0] * resolution[1]) as usize];
    let with_glass = glass_scene(1.0, true);
    for (k, s) in shadowed.iter_mut().enumerate() {
        let ray = frame.basis.ray_for_pixel(
            &frame.film,
            k as u32 % resolution[0],
            k as u32 / resolution[0],
            resolution,
        );
        if let Some(t) = reference::hit_distance(&without, &ray) {
            *s = in_glass_shadow(&with_glass, ray.origin + t * ray.direction);
        }
    }
    let shadow_pixels = shadowed.iter().filter(|s| **s).count();
    assert!(shadow_pixels > 200, "the shadow is in view: {shadow_pixels} pixels");
    let glass = &with_glass.spheres[1];
    for fresnel in [Fresnel::Exact, Fresnel::Schlick] {
        let scene = Scene { accuracy: robust(5, fresnel), ..with_glass.clone() };
        let cpu = reference_render(&scene, resolution).to_rgba8();
        let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
        for (who, image) in [("reference", &cpu), ("GPU", &shaded)] {
            let (mut differing, mut off_rim, mut compared) = (0, 0, 0);
            for (k, (a, b)) in image.pixels().zip(expected.pixels()).enumerate() {
                if shadowed[k] {
                    continue;
                }
                compared += 1;
                let d = (0..3).map(|c| a.0[c].abs_diff(b.0[c])).max().unwrap();
                if d > raysandbox::compare::ImageDiff::NOTICEABLE {
                    differing += 1;
                    let (i, j) = (k as u32 % resolution[0], k as u32 / resolution[0]);
                    let ray = frame.basis.ray_for_pixel(&frame.film, i, j, resolution);
                    let t = kernels_f64::sphere_stable(
                        ray.origin,
                        ray.direction,
                        glass.center,
                        glass.radius,
                        0.0,
                        1e30,
                    );
                    let cos = if t < 1e30 {
                        (ray.origin + t * ray.direction - glass.center).normalize().dot(-ray.direction)
                    } else {
                        1.0
                    };
                    off_rim += usize::from(cos >= 0.7);
                }
            }
            let fraction = differing as f64 / compared as f64;
            eprintln!("{fresnel}, {who}: {differing} of {compared} pixels differ, {off_rim} off the rim");
            match fresnel {
                Fresnel::Exact => assert!(fraction < 0.002, "exact, {who}: {differing} pixels differ"),
                Fresnel::Schlick => {
                    assert!(differing > 50, "Schlick, {who}: the rim reflection is missing ({differing})");
                    assert!(
                        off_rim <= differing / 50,
                        "Schlick, {who}: {off_rim} differing pixels off the rim"
                    );
                }
            }
        }
    }
}

/// Mirror world: a mirror at z = 0 filling the view of a camera at z = 5 shows what is
/// behind the camera, mirrored. The truth is the same camera looking at the scene
/// reflected through z = 0 (sphere and light at -z) with no mirror: no code shared with
/// the mirror path. Up to 0.5% of pixels may differ noticeably (the sphere's silhouette,
/// one reflection's f32 rounding); a mirror that flipped x or y, lost its tint or
/// reflected about the wrong normal differs on thousands.
#[test]
fn a_mirror_facing_the_camera_shows_the_scene_behind_it_mirrored() {
    let gpu = require_gpu!();
    let resolution = [128, 72];
    let camera = look(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, Film::default());
    let light = |z: f64| Light {
        kind: LightKind::Point { position: DVec3::new(-2.0, 3.0, z) },
        color: DVec3::ONE,
        intensity: 40.0,
    };
    let red = Sphere { center: DVec3::new(0.8, 0.3, 7.5), radius: 1.0, material: 0 };
    let s = 50.0;
    let mut mirrored = test_scene(
        camera,
        vec![red],
        quad(
            [DVec3::new(-s, -s, 0.0), DVec3::new(s, -s, 0.0), DVec3::new(s, s, 0.0), DVec3::new(-s, s, 0.0)],
            1,
        )
        .to_vec(),
    );
    mirrored.materials = vec![Material::diffuse(DVec3::new(0.9, 0.2, 0.1)), Material::mirror(DVec3::ONE)];
    mirrored.lights = vec![light(3.0)];
    mirrored.accuracy = robust(1, Fresnel::Exact);
    let mut truth = Scene { triangles: vec![], lights: vec![light(-3.0)], ..mirrored.clone() };
    truth.spheres[0].center.z = -red.center.z;
    let expected = gpu_render(gpu, &truth, resolution, Output::Shaded);
    let expected_cpu = reference_render(&truth, resolution).to_rgba8();
    let red_pixels = expected.pixels().filter(|p| u16::from(p.0[0]) > u16::from(p.0[2]) + 50).count();
    assert!(red_pixels > 200, "the reflected sphere is in view: {red_pixels} pixels");
    let gpu_image = gpu_render(gpu, &mirrored, resolution, Output::Shaded);
    let cpu_image = reference_render(&mirrored, resolution).to_rgba8();
    for (who, image, truth) in [("GPU", &gpu_image, &expected), ("reference", &cpu_image, &expected_cpu)] {
        let diff = compare(image, truth);
        eprintln!("{who}: {diff:?}");
        assert!(diff.noticeable_fraction() < 0.005, "{who}: the mirror image differs: {diff:?}");
    }
}

/// Energy: without emission or highlights, tints of at most 1 and Fresnel weights that
/// sum to 1 never add light, so no pixel exceeds the most a diffuse surface can get
/// straight from the lights (albedo ≤ 1 times ambient plus every light head-on) or the
/// sky. Checked on the reference's linear colours and the GPU's 8-bit ones, at depth 16
/// in a scene of mirrors and glass facing each other.
#[test]
fn mirrors_and_glass_never_exceed_direct_light() {
    let gpu = require_gpu!();
    let mut scene = glass_scene(1.5, true);
    scene.spheres.push(Sphere { center: DVec3::new(1.6, 0.9, -0.4), radius: 0.9, material: 3 });
    scene.materials.push(Material::mirror(DVec3::ONE));
    scene.materials[1] = Material::diffuse(DVec3::ONE);
    scene.accuracy = robust(MAX_DEPTH, Fresnel::Exact);
    scene.ambient = DVec3::splat(0.05);
    scene.lights[0].intensity = 0.8;
    let bound = scene.ambient + scene.lights.iter().map(|l| l.color * l.intensity).sum::<DVec3>();
    let bound = bound.max_element().max(scene.background.max_element());
    assert!(bound < 1.0, "the bound {bound} must be below 8-bit white to be tested");
    let resolution = [160, 90];
    let cpu = reference_render(&scene, resolution);
    let brightest = cpu.color.iter().map(|c| c.max_element()).fold(0.0, f64::max);
    assert!(brightest <= bound * (1.0 + 1e-12), "reference pixel {brightest} above the bound {bound}");
    assert!(brightest > 0.9 * bound, "the scene reaches near its bound ({brightest} of {bound})");
    let limit = reference::linear_to_srgb8(bound);
    let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
    let over = shaded.pixels().filter(|p| p.0[..3].iter().any(|c| *c > limit)).count();
    assert_eq!(over, 0, "{over} GPU pixels above the direct-light bound (sRGB {limit})");
}

/// The depth cutoff: a branch at `depth` bounces spawns nothing, so a mirror seen at
/// depth 0 shows only its own emission (the documented colour), and between two facing
/// mirrors the image darkens by one tint per extra bounce until the cutoff's black.
#[test]
fn the_depth_cutoff_leaves_only_emission() {
    let gpu = require_gpu!();
    let camera = look(DVec3::new(0.0, 0.3, 4.0), DVec3::ZERO, Film::default());
    let mut scene =
        test_scene(camera, vec![Sphere { center: DVec3::ZERO, radius: 1.0, material: 0 }], vec![]);
    let mut mirror = Material::mirror(DVec3::ONE);
    mirror.emission = DVec3::new(0.25, 0.0, 0.0);
    scene.materials = vec![mirror];
    let resolution = [64, 36];
    let centre = (resolution[1] / 2 * resolution[0] + resolution[0] / 2) as usize;
    let emission = reference::linear_to_srgb8(0.25);
    scene.accuracy = robust(0, Fresnel::Exact);
    let cpu = reference_render(&scene, resolution);
    assert!(cpu.hit[centre]);
    assert_eq!(cpu.color[centre], DVec3::new(0.25, 0.0, 0.0), "depth 0: the emission alone");
    let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
    assert_eq!(shaded.as_raw()[centre * 4..centre * 4 + 3], [emission, 0, 0]);
    // At depth 1 the same pixel adds the reflected sky (background blue).
    scene.accuracy = robust(1, Fresnel::Exact);
    let cpu = reference_render(&scene, resolution);
    assert_eq!(cpu.color[centre], DVec3::new(0.25, 0.0, 1.0), "depth 1: emission plus the sky");
}

/// Two parallel mirrors facing each other with the camera between them looking along
/// their normal through a gap: depth 16 bounces back and forth without NaN or Inf, and
/// the work stays bounded, one ray per bounce (the reference counts its rays: no more
/// than (depth + 1) per pixel plus one shadow ray per diffuse hit).
#[test]
fn a_mirror_facing_a_mirror_at_depth_16_stays_finite_and_bounded() {
    let gpu = require_gpu!();
    let camera = look(DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.3, 0.1, -1.0), Film::default());
    // Walls wide enough that every camera ray bounces until the cutoff.
    let s = 1.0e3;
    let wall = |z: f64| {
        quad([DVec3::new(-s, -s, z), DVec3::new(s, -s, z), DVec3::new(s, s, z), DVec3::new(-s, s, z)], 0)
    };
    let mut triangles = wall(-2.0).to_vec();
    triangles.extend(wall(2.0));
    let mut scene = test_scene(
        camera,
        vec![Sphere { center: DVec3::new(0.5, -0.3, -1.0), radius: 0.3, material: 1 }],
        triangles,
    );
    scene.materials = vec![Material::mirror(DVec3::splat(0.9)), Material::diffuse(DVec3::new(0.9, 0.9, 0.2))];
    scene.accuracy = robust(MAX_DEPTH, Fresnel::Exact);
    let resolution = [64, 36];
    assert_finite_on_gpu(gpu, &scene, resolution, "facing mirrors");
    let cpu = reference_render(&scene, resolution);
    assert!(cpu.color.iter().all(|c| c.is_finite()));
    let pixels = u64::from(resolution[0] * resolution[1]);
    let bound = pixels * (u64::from(MAX_DEPTH) + 1) * 2;
    assert!(cpu.rays <= bound, "{} rays for {pixels} pixels (bound {bound})", cpu.rays);
    assert!(cpu.rays > pixels * 10, "the mirrors do bounce: {} rays", cpu.rays);
    let diff = compare(&cpu.to_rgba8(), &gpu_render(gpu, &scene, resolution, Output::Shaded));
    assert!(diff.mean < 0.02, "facing mirrors, GPU against reference: {diff:?}");
}

/// Glass casts an opaque shadow (the classic choice, docs/design.md §7.4): the floor
/// straight under a glass sphere in a light from above gets the ambient term only.
#[test]
fn glass_casts_an_opaque_shadow() {
    let gpu = require_gpu!();
    let camera = Camera {
        from: DVec3::new(0.0, 3.0, 0.0),
        to: DVec3::ZERO,
        up: DVec3::NEG_Z,
        film: Film { width: 1.0, height: 1.0, distance: 1.0 },
        lens: Lens::default(),
    };
    let floor = quad(
        [
            DVec3::new(-5.0, 0.0, -5.0),
            DVec3::new(-5.0, 0.0, 5.0),
            DVec3::new(5.0, 0.0, 5.0),
            DVec3::new(5.0, 0.0, -5.0),
        ],
        0,
    );
    // The sphere is out of the camera's view (behind it, above): only its shadow shows.
    let mut scene = test_scene(
        camera,
        vec![Sphere { center: DVec3::new(0.0, 3.5, 0.0), radius: 0.3, material: 1 }],
        floor.to_vec(),
    );
    scene.materials = vec![Material::diffuse(DVec3::ONE), Material::glass(1.5, DVec3::ONE)];
    scene.lights[0].kind = LightKind::Directional { direction: DVec3::NEG_Y };
    scene.accuracy = robust(5, Fresnel::Exact);
    let resolution = [33, 33];
    let centre = (16 * 33 + 16) as usize;
    let cpu = reference_render(&scene, resolution);
    assert_eq!(cpu.color[centre], scene.ambient, "under the glass: ambient only");
    assert!(cpu.color[0].x > scene.ambient.x + 0.5, "outside the shadow: lit");
    let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
    let ambient = reference::linear_to_srgb8(scene.ambient.x);
    assert_eq!(shaded.as_raw()[centre * 4..centre * 4 + 3], [ambient; 3]);
}

/// A glass sphere of radius `radius` framed to fill the view, on a checkered floor under
/// it, offset and scaled with it.
fn scaled_glass_scene(radius: f64) -> Scene {
    let mut scene = glass_scene(1.5, true);
    scene.spheres.remove(0);
    for s in &mut scene.spheres {
        s.center *= radius;
        s.radius *= radius;
        s.material = 2;
    }
    for t in &mut scene.triangles {
        t.vertices = t.vertices.map(|v| v * radius);
    }
    if let Some(checker) = &mut scene.materials[0].checker {
        checker.size *= radius;
    }
    scene.camera.from *= radius;
    scene.camera.to *= radius;
    scene
}

/// A glass sphere of radius 1e-3 and of radius 1e4 (the scene scaled around it): no NaN
/// or Inf, and the GPU image is the reference's within the example scenes' limits (the
/// scale-aware offset, whose ulps follow the scene's scale, starts every secondary ray).
#[test]
fn tiny_and_huge_glass_spheres() {
    let gpu = require_gpu!();
    let resolution = [96, 54];
    for radius in [1e-3, 1e4] {
        let mut scene = scaled_glass_scene(radius);
        scene.accuracy = robust(5, Fresnel::Exact);
        assert_finite_on_gpu(gpu, &scene, resolution, &format!("glass of radius {radius}"));
        let cpu = reference_render(&scene, resolution);
        let shaded = gpu_render(gpu, &scene, resolution, Output::Shaded);
        let diff = compare(&cpu.to_rgba8(), &shaded);
        eprintln!("glass of radius {radius}: {diff:?}");
        assert!(diff.mean < 0.01 && diff.noticeable_fraction() < 0.03, "radius {radius}: {diff:?}");
    }
}

/// Rays grazing a glass sphere's silhouette: a film of 1e-3 of the field framing the
/// limb, so that every ray meets the sphere at cos θ near 0 (or just misses it). The
/// refraction there is at its most ill-conditioned (Fresnel near 1, the refracted ray
/// nearly tangent); nothing may become NaN, and GPU and reference agree.
#[test]
fn rays_grazing_a_glass_silhouette() {
    let gpu = require_gpu!();
    let mut scene = glass_scene(1.5, true);
    let glass = scene.spheres[1];
    let limb = glass.center + DVec3::new(glass.radius, 0.0, 0.0);
    scene.camera =
        look(limb + DVec3::new(0.0, 0.0, 6.0), limb, Film { width: 2e-3, height: 2e-3, distance: 1.0 });
    let resolution = [48, 48];
    for fresnel in Fresnel::ALL {
        scene.accuracy = robust(5, fresnel);
        assert_finite_on_gpu(gpu, &scene, resolution, &format!("grazing glass, {fresnel}"));
        let cpu = reference_render(&scene, resolution);
        assert!(cpu.hit.iter().any(|h| *h) && cpu.hit.iter().any(|h| !*h), "the limb is in view");
        let diff = compare(&cpu.to_rgba8(), &gpu_render(gpu, &scene, resolution, Output::Shaded));
        eprintln!("grazing glass, {fresnel}: {diff:?}");
        assert!(diff.mean < 0.03, "grazing glass, {fresnel}: {diff:?}");
    }
}

/// The viewer's material editor writes materials in place (`Renderer::set_materials`).
/// The image must then be what a renderer built for the edited scene draws, also when the
/// edit brings the first mirror into a diffuse scene, whose pipeline was built without
/// the bounce code (depth 0): it is rebuilt with it, and the mirror reflects.
#[test]
fn a_material_edit_draws_what_a_fresh_renderer_draws() {
    let gpu = require_gpu!();
    let mut scene = raysandbox::loader::diffuse();
    let resolution = [160, 90];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let mut renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded).unwrap();
    let before = render_image(gpu, &renderer, &frame).unwrap();
    let green = scene.spheres[1].material as usize;
    scene.materials[green] = Material::mirror(DVec3::splat(0.9));
    assert!(renderer.set_materials(&gpu.device, &gpu.queue, &scene.materials).unwrap());
    let edited = render_image(gpu, &renderer, &frame).unwrap();
    let fresh = gpu_render(gpu, &scene, resolution, Output::Shaded);
    assert_eq!(edited, fresh, "the edited renderer draws the edited scene");
    let change = compare(&before, &edited);
    assert!(change.noticeable_pixels > 500, "the mirror shows: {change:?}");
    // And it is the reference's image, which follows the reflection: a pipeline left at
    // depth 0 would draw the mirror black (its cutoff colour), thousands of pixels off.
    let reference = reference_render(&scene, resolution).to_rgba8();
    assert!(compare(&reference, &edited).mean < 0.01);
}
