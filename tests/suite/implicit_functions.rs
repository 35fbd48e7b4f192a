//! The scene's own implicit functions (`[[implicits]]`, docs/design.md §17.6) on the GPU
//! against the f64 reference, which interprets the same WGSL: every root finder on a
//! blended distance function, and each extreme with its positive control.

use raysandbox::accuracy::{Accuracy, GradientStep, ImplicitMethod, OffsetMethod};
use raysandbox::compare::{compare, mask_agreement, mask_from_image};
use raysandbox::gpu::{Gpu, render_distances};
use raysandbox::reference;
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::scene::Scene;

use crate::common::{gpu_render, require_gpu};

/// The showcase's blob, examples/scenes/blend.wgsl.
const BLEND: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes/blend.wgsl");

/// A scene of one implicit (the entry's keys `implicit`, the function in `wgsl`) seen
/// from `from` towards `to`, lit from above, loaded from a temporary directory.
fn implicit_scene(wgsl: &str, implicit: &str, from: [f64; 3], to: [f64; 3]) -> Scene {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("f.wgsl"), wgsl).unwrap();
    let source = format!(
        "background = [0.1, 0.1, 0.1]\nambient = [0.1, 0.1, 0.1]\n\
         [camera]\nfrom = {from:?}\nto = {to:?}\n\
         [film]\nwidth = 1.0\nheight = 0.5625\ndistance = 1.0\n\
         [[implicits]]\nfile = \"f.wgsl\"\ncolor = [0.8, 0.6, 0.3]\n{implicit}\n\
         [[lights]]\ntype = \"directional\"\ndirection = [-0.3, -1.0, -0.4]\n"
    );
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, source).unwrap();
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn blob_scene() -> Scene {
    let wgsl = std::fs::read_to_string(BLEND).unwrap();
    implicit_scene(
        &wgsl,
        "function = \"blob\"\nmin = [0.6, -0.05, 0.95]\nmax = [2.2, 1.1, 2.35]\nlipschitz = 1.0",
        [1.4, 1.2, 4.0],
        [1.4, 0.5, 1.6],
    )
}

fn with(scene: &Scene, implicit: ImplicitMethod, steps: u32) -> Scene {
    Scene { accuracy: Accuracy { implicit, steps, ..scene.accuracy }, ..scene.clone() }
}

fn distances(gpu: &Gpu, scene: &Scene, resolution: [u32; 2]) -> Vec<f32> {
    let renderer = Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, scene, Output::Distance)
        .expect("pipeline builds");
    render_distances(gpu, &renderer, &FrameParams::new(&scene.camera, resolution).unwrap()).unwrap()
}

/// Pixels the reference sees the surface on and the GPU does not.
fn holes(gpu: &Gpu, scene: &Scene, truth: &reference::ReferenceImage, resolution: [u32; 2]) -> usize {
    let mask = mask_from_image(&gpu_render(gpu, scene, resolution, Output::HitMask));
    truth.hit.iter().zip(&mask).filter(|(t, g)| **t && !**g).count()
}

/// Each case `bench shapes` measures the root finders on is in view, and its function
/// runs in the interpreter.
#[test]
fn every_bench_case_is_in_view_and_interpretable() {
    for case in raysandbox::fixtures_implicit::implicit_cases() {
        assert_eq!(reference::reference_support(&case.scene), Ok(()), "{}", case.name);
        let frame = FrameParams::new(&case.scene.camera, [24, 14]).unwrap();
        let hits = reference::render(&case.scene, &frame).hit.iter().filter(|h| **h).count();
        assert!(hits > 20, "{}: {hits} of 336 pixels see the surface", case.name);
    }
}

/// Every root finder on the blob (balls and a bar in a smooth union, Lipschitz 1):
/// the GPU's hits against the f64 reference's, pixel for pixel, and the camera rays'
/// distances against the f64 roots.
#[test]
fn every_root_finder_finds_the_blob_where_the_reference_does() {
    let gpu = require_gpu!();
    let scene = blob_scene();
    let resolution = [96, 54];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let truth = reference::render(&scene, &frame);
    let surface = truth.hit.iter().filter(|h| **h).count();
    assert!(surface > 1000, "the blob fills a good part of the view: {surface} pixels");
    for method in ImplicitMethod::ALL {
        let variant = with(&scene, method, 128);
        let image = gpu_render(gpu, &variant, resolution, Output::Shaded);
        let mask = mask_from_image(&gpu_render(gpu, &variant, resolution, Output::HitMask));
        let agreement = mask_agreement(&truth.hit, &mask);
        let (f32_mask, _) = reference::hits_f32(&variant, &frame);
        let to_f32 = mask_agreement(&f32_mask, &mask);
        let diff = compare(&truth.to_rgba8(), &image);
        let gpu_t = distances(gpu, &variant, resolution);
        let worst = gpu_t
            .iter()
            .zip(&truth.t)
            .zip(&truth.hit)
            .filter(|((g, _), h)| **h && **g < reference::kernels_f32::NO_HIT)
            .map(|((g, t), _)| (f64::from(*g) - t).abs() / t)
            .fold(0.0, f64::max);
        eprintln!(
            "{method}: masks agree on {:.3}% (the f32 CPU mode's {:.3}%), mean error {:.5}, worst t error \
             {worst:.2e} of t",
            100.0 * agreement,
            100.0 * to_f32,
            diff.mean
        );
        // The f32 CPU mode runs the same root finder: its hits are the GPU's.
        assert!(to_f32 >= 0.999, "{method}: the f32 CPU mode's hits agree on {:.3}%", 100.0 * to_f32);
        // Silhouette pixels may differ: a ray that grazes the surface within f32's
        // rounding hits or misses by chance (54 of 5184 pixels are 1%).
        assert!(agreement >= 0.99, "{method}: masks agree on {:.3}%", 100.0 * agreement);
        assert!(diff.mean < 0.01, "{method}: mean error {}", diff.mean);
        // Sphere tracing stops within 1e-5 (t + box) of the surface, the brackets at
        // f32's last bit: along a ray at 70° to the normal that is under 1e-4 of t.
        assert!(worst < 1e-3, "{method}: a camera ray's distance is off by {worst:.2e} of t");
    }
}

/// A distance function written the way such functions are written elsewhere: a struct,
/// a constant array indexed in a loop, a rotation by a `mat2x2`, `transpose`, a box, a
/// capsule and a smooth minimum. The interpreter evaluates all of it (`check` says so),
/// and the reference's image is the GPU's.
#[test]
fn a_function_with_structs_arrays_and_matrices_draws_as_the_reference_does() {
    let gpu = require_gpu!();
    let scene = implicit_scene(
        INDEPENDENT_WGSL,
        "function = \"scene\"\nmin = [-1.2, -0.6, -1.2]\nmax = [1.2, 0.8, 1.2]\nlipschitz = 1.0",
        [0.0, 1.0, 3.0],
        [0.0, 0.0, 0.0],
    );
    reference::reference_support(&scene).unwrap_or_else(|e| panic!("the interpreter refuses it: {e}"));
    let resolution = [64, 36];
    let truth = reference::render(&scene, &FrameParams::new(&scene.camera, resolution).unwrap());
    let surface = truth.hit.iter().filter(|h| **h).count();
    assert!(surface > 300, "the function is in view: {surface} pixels");
    let mask = mask_from_image(&gpu_render(gpu, &scene, resolution, Output::HitMask));
    let agreement = mask_agreement(&truth.hit, &mask);
    let diff = compare(&truth.to_rgba8(), &gpu_render(gpu, &scene, resolution, Output::Shaded));
    eprintln!("masks agree on {:.3}%, mean error {:.5}", 100.0 * agreement, diff.mean);
    // As for the blob: a grazing ray's hit or miss is f32's chance at the silhouette.
    assert!(agreement >= 0.99, "masks agree on {:.3}%", 100.0 * agreement);
    assert!(diff.mean < 0.01, "mean error {}", diff.mean);
}

/// What the test above draws.
const INDEPENDENT_WGSL: &str = r#"// Boxes, capsules, rotations, arrays, structs, loops.
struct Blob { c: vec3<f32>, r: f32 }

const CENTRES = array<vec3<f32>, 3>(vec3<f32>(-0.6, 0.0, 0.0), vec3<f32>(0.0, 0.3, 0.0), vec3<f32>(0.6, 0.0, 0.0));

fn sd_box(p: vec3<f32>, b: vec3<f32>) -> f32 {
    let q = abs(p) - b;
    return length(max(q, vec3<f32>(0.0))) + min(max(q.x, max(q.y, q.z)), 0.0);
}

fn sd_capsule(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, r: f32) -> f32 {
    let pa = p - a;
    let ba = b - a;
    let h = clamp(dot(pa, ba) / dot(ba, ba), 0.0, 1.0);
    return length(pa - ba * h) - r;
}

fn rot(a: f32) -> mat2x2<f32> {
    let c = cos(a);
    let s = sin(a);
    return mat2x2<f32>(c, -s, s, c);
}

fn smin(a: f32, b: f32, k: f32) -> f32 {
    let h = clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
    return mix(b, a, h) - k * h * (1.0 - h);
}

fn scene(p_in: vec3<f32>) -> f32 {
    var p = p_in;
    let xz = rot(0.4) * p.xz;
    p = vec3<f32>(xz.x, p.y, xz.y);
    var d = sd_box(p, vec3<f32>(0.4, 0.2, 0.3)) - 0.05;
    for (var i = 0; i < 3; i++) {
        let b = Blob(CENTRES[i], 0.25);
        d = smin(d, length(p - b.c) - b.r, 0.15);
    }
    d = min(d, sd_capsule(p, vec3<f32>(-0.8, -0.3, 0.0), vec3<f32>(0.8, -0.3, 0.0), 0.08));
    let m = transpose(mat3x3<f32>(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)) * p;
    d = max(d, -(length(m - vec3<f32>(0.0, 0.5, 0.0)) - 0.1));
    let f = fract(p.x * 2.0) + sign(p.y) * step(0.0, p.z) * 0.0 + select(0.0, 0.0, p.x > 0.0);
    return d + 0.0 * f + 0.0 * atan2(p.y, p.x) + 0.0 * pow(abs(p.x), 1.5) + 0.0 * smoothstep(0.0, 1.0, p.y);
}
"#;

/// Grazing rays near a silhouette pass close to the surface for a long way, where
/// sphere tracing's steps shrink to the distance: with few steps they run out before
/// the ray gets past, and the silhouette is drawn wrong (276 pixels at 16 steps, 1 at
/// 128). Over-relaxation does not help here: each step it takes too far is retaken
/// (313 at 16 steps). Bracketing's fixed steps do not shrink, and bisection settles each
/// crossing (10 at 16 steps).
#[test]
fn grazing_rays_exhaust_sphere_tracing_first() {
    let gpu = require_gpu!();
    let scene = blob_scene();
    let resolution = [96, 54];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let truth = reference::render(&scene, &frame);
    let wrong = |method: ImplicitMethod, steps: u32| {
        let mask =
            mask_from_image(&gpu_render(gpu, &with(&scene, method, steps), resolution, Output::HitMask));
        truth.hit.iter().zip(&mask).filter(|(t, g)| t != g).count()
    };
    let few: Vec<usize> = ImplicitMethod::ALL.iter().map(|&m| wrong(m, 16)).collect();
    let enough: Vec<usize> = ImplicitMethod::ALL.iter().map(|&m| wrong(m, 128)).collect();
    eprintln!("pixels wrong ({:?}): at 16 steps {few:?}, at 128 steps {enough:?}", ImplicitMethod::ALL);
    let [sphere, over, bisection, falsi] = few.try_into().unwrap();
    assert!(sphere > 100 && over > 100, "sphere tracing no longer runs out of steps at silhouettes");
    assert!(bisection < 30 && falsi < 30, "bracketing at 16 steps: {bisection}, {falsi} pixels wrong");
    // A ray that grazes within f32's rounding of the surface hits or misses by chance.
    assert!(enough.iter().all(|&n| n <= 3), "at 128 steps: {enough:?} pixels wrong");
}

/// 3 (|p| - 0.5): a ball whose function grows three times as fast as the distance. Plain
/// sphere tracing, which takes 1 when the scene gives no bound, steps up to three times
/// too far and jumps clean through the ball near its rim: holes (84 pixels; 274
/// over-relaxed). With `lipschitz = 3` its steps are safe, and bracketing needs no
/// bound at all.
#[test]
fn plain_sphere_tracing_holes_a_function_steeper_than_it_assumes() {
    let gpu = require_gpu!();
    let wgsl = "fn f(p: vec3<f32>) -> f32 { return 3.0 * (length(p) - 0.5); }";
    let bound = "min = [-0.6, -0.6, -0.6]\nmax = [0.6, 0.6, 0.6]";
    let unbounded = implicit_scene(wgsl, bound, [0.0, 0.3, 2.0], [0.0, 0.0, 0.0]);
    let bounded =
        implicit_scene(wgsl, &format!("{bound}\nlipschitz = 3.0"), [0.0, 0.3, 2.0], [0.0, 0.0, 0.0]);
    let resolution = [96, 54];
    let truth = reference::render(&bounded, &FrameParams::new(&bounded.camera, resolution).unwrap());
    let count = |scene: &Scene, method| holes(gpu, &with(scene, method, 128), &truth, resolution);
    let plain = count(&unbounded, ImplicitMethod::SphereTrace);
    let over = count(&unbounded, ImplicitMethod::OverRelaxed);
    let safe = count(&bounded, ImplicitMethod::SphereTrace);
    let bracketed = count(&unbounded, ImplicitMethod::Bisection);
    eprintln!("holes: no bound {plain} (over-relaxed {over}), lipschitz 3 {safe}, bisection {bracketed}");
    assert!(plain > 20 && over > 20, "sphere tracing with the wrong bound no longer leaves holes");
    assert_eq!((safe, bracketed), (0, 0), "with the bound, or bracketed, the ball has holes");
}

/// |(|p| - 0.5)| - 0.002: a shell 0.004 thick. Bracketing's 32 steps across the box
/// (0.0375 each at most) land on either side of it and see no sign change: the shell is
/// missed on 1238 pixels. Sphere tracing, with the bound 1 a distance has, walks up to
/// it (72 pixels missed, grazing rays out of steps). With 1024 steps both find it all.
#[test]
fn bracketing_misses_a_shell_thinner_than_its_step() {
    let gpu = require_gpu!();
    let wgsl = "fn f(p: vec3<f32>) -> f32 { return abs(length(p) - 0.5) - 0.002; }";
    let scene = implicit_scene(
        wgsl,
        "min = [-0.6, -0.6, -0.6]\nmax = [0.6, 0.6, 0.6]\nlipschitz = 1.0",
        [0.0, 0.3, 2.0],
        [0.0, 0.0, 0.0],
    );
    let resolution = [96, 54];
    let truth = reference::render(&scene, &FrameParams::new(&scene.camera, resolution).unwrap());
    let count = |method, steps| holes(gpu, &with(&scene, method, steps), &truth, resolution);
    let (bisection, sphere) = (count(ImplicitMethod::Bisection, 32), count(ImplicitMethod::SphereTrace, 32));
    eprintln!("32 steps: bisection {bisection}, sphere-trace {sphere} holes");
    assert!(bisection > 10 * sphere.max(1), "bracketing no longer misses the thin shell");
    for method in ImplicitMethod::ALL {
        assert_eq!(count(method, 1024), 0, "{method} at 1024 steps misses the shell");
    }
}

/// A ball of radius 1 centred 1e5 from the origin, where f32's spacing is 7.8e-3: the
/// fixed difference step (1e-3) is under half an ulp there, p ± h rounds to p and the
/// gradient is 0 (the normal then faces the ray); the scale-aware step (128 ulps of the
/// coordinate) keeps the shading. (At 1e4 the fixed step is one ulp and happens to
/// work: mean error 0.0005 against 0.0003.)
#[test]
fn the_scale_aware_gradient_step_keeps_a_far_surface_smooth() {
    let gpu = require_gpu!();
    let wgsl = "fn f(p: vec3<f32>) -> f32 { return length(p - vec3<f32>(100000.0, 0.0, 0.0)) - 1.0; }";
    let scene = implicit_scene(
        wgsl,
        "min = [99998.8, -1.2, -1.2]\nmax = [100001.2, 1.2, 1.2]\nlipschitz = 1.0",
        [100000.0, 0.5, 4.0],
        [100000.0, 0.0, 0.0],
    );
    let resolution = [96, 54];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let truth = reference::render(&scene, &frame).to_rgba8();
    let error = |gradient| {
        let variant = Scene {
            accuracy: Accuracy { gradient, offset: OffsetMethod::ScaleAware, ..scene.accuracy },
            ..scene.clone()
        };
        compare(&truth, &gpu_render(gpu, &variant, resolution, Output::Shaded)).mean
    };
    let (fixed, scale_aware) = (error(GradientStep::Fixed), error(GradientStep::ScaleAware));
    eprintln!("mean error: fixed step {fixed:.4}, scale-aware {scale_aware:.4}");
    // 0.026 and 0.0025 measured; the bound every example scene meets is 0.01.
    assert!(fixed > 0.01, "the fixed step no longer fails 1e5 away: mean error {fixed}");
    assert!(scale_aware < 0.005, "the scale-aware step: mean error {scale_aware}");
}

/// No pixel is NaN or infinite, in any root finder, gradient step or offset, on the
/// scenes above.
#[test]
fn no_root_finder_makes_a_nan() {
    let gpu = require_gpu!();
    let shell = implicit_scene(
        "fn f(p: vec3<f32>) -> f32 { return abs(length(p) - 0.5) - 0.002; }",
        "min = [-0.6, -0.6, -0.6]\nmax = [0.6, 0.6, 0.6]",
        [0.0, 0.3, 2.0],
        [0.0, 0.0, 0.0],
    );
    for (name, scene) in [("blob", blob_scene()), ("shell", shell)] {
        for implicit in ImplicitMethod::ALL {
            for gradient in GradientStep::ALL {
                for offset in OffsetMethod::ALL {
                    let variant = Scene {
                        accuracy: Accuracy { implicit, gradient, offset, ..scene.accuracy },
                        ..scene.clone()
                    };
                    let flags = mask_from_image(&gpu_render(gpu, &variant, [48, 27], Output::NonFinite));
                    let bad = flags.iter().filter(|f| **f).count();
                    assert_eq!(bad, 0, "{name}, {}: {bad} pixels NaN or infinite", variant.accuracy);
                }
            }
        }
    }
}

/// A function file that compiles alone but clashes with the ray tracer (it defines the
/// tracer's `trace`) is an error at its own line when the renderer splices it in, and
/// the scene drawing before stays.
#[test]
fn a_function_that_clashes_with_the_tracer_is_located_and_the_last_scene_stays() {
    let gpu = require_gpu!();
    let good = blob_scene();
    let clash = implicit_scene(
        "// clashes\nfn trace(x: f32) -> f32 { return x; }\nfn f(p: vec3<f32>) -> f32 { return trace(length(p) - 0.5); }",
        "min = [-0.6, -0.6, -0.6]\nmax = [0.6, 0.6, 0.6]",
        [0.0, 0.3, 2.0],
        [0.0, 0.0, 0.0],
    );
    let mut renderer =
        Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, &good, Output::Shaded).unwrap();
    let error = renderer.set_scene(&gpu.device, &clash).expect_err("the clash compiled").to_string();
    assert!(error.contains("f.wgsl:2:"), "{error}");
    assert!(renderer.shader().source.contains("fn blob("), "the blob's shader was replaced");
    // What a reload of the tracer's files compares with is the tracer as composed, not
    // the tracer with the scene's functions (else every save would rebuild).
    let builtin = raysandbox::shader::ComposedShader::builtin();
    assert_eq!(renderer.base_shader().content_hash(), builtin.content_hash());
    assert_ne!(renderer.shader().content_hash(), builtin.content_hash());
}

/// The knobs `epsilon` and `omega` reach the shader: sphere tracing that stops within
/// 1e-2 (t + box) of the blob is off the f64 roots by more than one that stops within
/// 1e-6; over-relaxation by 1.9 jumps through the steep ball (no bound) on more pixels
/// than by 1.1.
#[test]
fn epsilon_and_omega_change_what_sphere_tracing_finds() {
    let gpu = require_gpu!();
    let resolution = [48, 27];
    let blob = blob_scene();
    let frame = FrameParams::new(&blob.camera, resolution).unwrap();
    let truth = reference::render(&blob, &frame);
    let worst = |epsilon: u32| {
        let scene = Scene {
            accuracy: Accuracy {
                implicit: ImplicitMethod::SphereTrace,
                steps: 512,
                epsilon,
                ..blob.accuracy
            },
            ..blob.clone()
        };
        distances(gpu, &scene, resolution)
            .iter()
            .zip(&truth.t)
            .zip(&truth.hit)
            .filter(|((g, _), h)| **h && **g < reference::kernels_f32::NO_HIT)
            .map(|((g, t), _)| (f64::from(*g) - t).abs() / t)
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (worst(2), worst(6));
    eprintln!("worst t error: epsilon 1e-2 {coarse:.2e}, 1e-6 {fine:.2e}");
    assert!(coarse > 3.0 * fine, "epsilon changes nothing: {coarse:.2e} against {fine:.2e}");
    let wgsl = "fn f(p: vec3<f32>) -> f32 { return 3.0 * (length(p) - 0.5); }";
    let steep =
        implicit_scene(wgsl, "min = [-0.6, -0.6, -0.6]\nmax = [0.6, 0.6, 0.6]", [0.0, 0.3, 2.0], [0.0; 3]);
    let truth = reference::render(&steep, &FrameParams::new(&steep.camera, resolution).unwrap());
    let count = |omega: u32| {
        let scene = Scene {
            accuracy: Accuracy { implicit: ImplicitMethod::OverRelaxed, omega, ..steep.accuracy },
            ..steep.clone()
        };
        holes(gpu, &scene, &truth, resolution)
    };
    let (gentle, bold) = (count(11), count(19));
    eprintln!("holes of the steep ball: omega 1.1 {gentle}, 1.9 {bold}");
    assert!(bold > gentle, "omega changes nothing: {bold} against {gentle} holes");
}
