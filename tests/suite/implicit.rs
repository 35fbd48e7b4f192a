use glam::DVec3;
use raysandbox::accuracy::{Accuracy, OffsetMethod, QuadricForm, TorusForm};
use raysandbox::camera::{Camera, Film, Lens};
use raysandbox::compare::{compare, mask_agreement, mask_from_image};
use raysandbox::gpu::{Gpu, render_distances};
use raysandbox::reference;
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::scene::{Scene, Shape};

use crate::common::{example_scene, gpu_render, require_gpu, resolution_for};

/// The scene with these forms; the showcase's blob bracketed, which agrees with the f32
/// CPU mode to f32's last bits (sphere tracing stops anywhere within 1e-5 of the surface,
/// its own test is tests/suite/implicit_functions.rs).
fn with_forms(scene: &Scene, quadric: QuadricForm, torus: TorusForm) -> Scene {
    let implicit = raysandbox::accuracy::ImplicitMethod::Bisection;
    Scene { accuracy: Accuracy { quadric, torus, implicit, ..scene.accuracy }, ..scene.clone() }
}

fn distances(gpu: &Gpu, scene: &Scene, resolution: [u32; 2]) -> Vec<f32> {
    let renderer = Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, scene, Output::Distance)
        .expect("pipeline builds");
    render_distances(gpu, &renderer, &FrameParams::new(&scene.camera, resolution).unwrap()).unwrap()
}

/// The showcase, examples/scenes/implicit.toml, in every form of the quadric and torus
/// knobs: the GPU image against the f64 reference with the same forms, and the GPU's hit
/// mask against the f32 CPU mode's. With the robust forms the GPU stays within the bound
/// every example scene meets (mean error 0.01, 99.9% of the mask: gpu_vs_reference.rs);
/// the closed-form quartic in f32 takes wrong roots on some camera rays (off the f64
/// roots by more than 1e-3 of t), which bracketing never does (the positive control).
#[test]
fn every_shape_form_matches_the_reference_on_the_showcase() {
    let gpu = require_gpu!();
    let showcase = example_scene("implicit");
    let resolution = resolution_for(&showcase, 160);
    let frame = FrameParams::new(&showcase.camera, resolution).unwrap();
    let truth = reference::render(&with_forms(&showcase, QuadricForm::Stable, TorusForm::Bracketed), &frame);
    let mut wrong_roots = Vec::new();
    for quadric in QuadricForm::ALL {
        for torus in TorusForm::ALL {
            let scene = with_forms(&showcase, quadric, torus);
            let cpu = reference::render(&scene, &frame);
            let diff = compare(&cpu.to_rgba8(), &gpu_render(gpu, &scene, resolution, Output::Shaded));
            let mask = mask_from_image(&gpu_render(gpu, &scene, resolution, Output::HitMask));
            let (f32_mask, f32_t) = reference::hits_f32(&scene, &frame);
            let (to_f64, to_f32) = (mask_agreement(&cpu.hit, &mask), mask_agreement(&f32_mask, &mask));
            // The camera rays' distances: the GPU's against the f32 CPU mode's, which runs
            // the same formulas (the GPU may fuse and divide to 2.5 ulp).
            let gpu_t = distances(gpu, &scene, resolution);
            let both: Vec<(f32, f32)> = gpu_t
                .iter()
                .zip(&f32_t)
                .filter(|(g, c)| **g < reference::kernels_f32::NO_HIT && **c < reference::kernels_f32::NO_HIT)
                .map(|(g, c)| (*g, *c))
                .collect();
            let close =
                both.iter().filter(|(g, c)| (g - c).abs() <= 1e-4 * c).count() as f64 / both.len() as f64;
            // Camera rays whose distance is off the f64 roots by more than 1e-3 of itself:
            // a wrong root, not rounding (the robust forms' worst is 3e-5, bench shapes).
            let wrong = gpu_t
                .iter()
                .zip(&truth.t)
                .zip(&truth.hit)
                .filter(|((g, c), h)| **h && (f64::from(**g) - **c).abs() > 1e-3 * **c)
                .count();
            eprintln!(
                "quadric {quadric}, torus {torus}: mean error {:.5}, {:.3}% noticeable; masks: f64 {:.4}%, \
                 f32 mode {:.4}%; t within 1e-4 of the f32 mode's on {:.3}%; {wrong} wrong roots",
                diff.mean,
                100.0 * diff.noticeable_fraction(),
                100.0 * to_f64,
                100.0 * to_f32,
                100.0 * close
            );
            assert!(to_f32 >= 0.999, "{quadric}/{torus}: the f32 CPU mode's hits differ from the GPU's");
            if torus != TorusForm::Closed {
                assert!(close >= 0.999, "{quadric}/{torus}: the GPU's t differ from the f32 mode's");
                assert!(diff.mean < 0.01, "{quadric}/{torus}: mean error {}", diff.mean);
                assert!(to_f64 >= 0.999, "{quadric}/{torus}: masks agree on {:.4}%", 100.0 * to_f64);
            }
            if torus == TorusForm::Bracketed {
                assert_eq!(wrong, 0, "{quadric}/{torus}: wrong roots");
            }
            wrong_roots.push(wrong);
        }
    }
    assert!(wrong_roots.iter().any(|&w| w > 0), "the closed form found every root: the control failed");
}

/// One torus, edge-on, `distance` from the eye along -z, filling about half the view.
fn far_torus(distance: f64, torus: TorusForm) -> Scene {
    let mut scene = example_scene("implicit");
    let major = 2.0;
    let torus_index =
        scene.shapes.iter().position(|s| matches!(s.kind, raysandbox::scene::ShapeKind::Torus { .. }));
    let material = scene.shapes[torus_index.unwrap()].material;
    scene.shapes = vec![Shape {
        kind: raysandbox::scene::ShapeKind::Torus { major, minor: 0.5 },
        center: DVec3::ZERO,
        // The axis up: the camera on the equator plane sees it edge-on.
        axes: raysandbox::scene::shapes::basis_about(DVec3::Y),
        material,
    }];
    scene.lights.truncate(1);
    let film = Film { width: 1.0, height: 0.5, distance: distance / 5.0 };
    scene.camera = Camera {
        from: DVec3::new(0.0, 0.1, distance),
        to: DVec3::ZERO,
        up: DVec3::Y,
        film,
        lens: Lens::default(),
    };
    scene.accuracy = Accuracy { torus, ..scene.accuracy };
    scene
}

/// A torus 1e4 radii away, seen edge-on (docs/design.md §17.3): the closed-form quartic
/// in f32 cancels t⁴ ≈ 1e16 against terms of order 1 and loses most of the torus; the
/// polished form cannot recover a root the closed form never found; the bracketed form,
/// restarted beside the torus, finds every pixel the f64 reference finds, at the
/// distance the reference finds to f32's precision there. Hit distances are finite
/// everywhere.
#[test]
fn a_torus_1e4_away_edge_on_defeats_the_closed_form_and_not_bracketing() {
    let gpu = require_gpu!();
    let resolution = [96, 48];
    let truth = reference::render(
        &far_torus(1.0e4, TorusForm::Bracketed),
        &FrameParams::new(&far_torus(1.0e4, TorusForm::Bracketed).camera, resolution).unwrap(),
    );
    let torus_pixels = truth.hit.iter().filter(|h| **h).count();
    assert!(torus_pixels > 300, "the torus fills part of the view: {torus_pixels} pixels");
    for torus in TorusForm::ALL {
        let scene = far_torus(1.0e4, torus);
        let t = distances(gpu, &scene, resolution);
        assert!(t.iter().all(|t| t.is_finite()), "{torus}: non-finite distances");
        let hits: Vec<bool> = t.iter().map(|&t| t < reference::kernels_f32::NO_HIT).collect();
        let found = hits.iter().zip(&truth.hit).filter(|(g, c)| **g && **c).count();
        let worst = t
            .iter()
            .zip(&truth.t)
            .zip(&truth.hit)
            .filter(|((g, _), h)| **h && **g < reference::kernels_f32::NO_HIT)
            .map(|((g, c), _)| (f64::from(*g) - c).abs())
            .fold(0.0, f64::max);
        eprintln!("torus {torus}: {found} of {torus_pixels} torus pixels found, worst t error {worst:.3e}");
        match torus {
            TorusForm::Bracketed => {
                assert!(mask_agreement(&truth.hit, &hits) >= 0.999, "bracketing lost pixels: {found}");
                // f32's spacing at 1e4 is 9.8e-4; the ray's own rounding adds a few.
                assert!(worst < 1e-2, "bracketing's worst t error {worst}");
            }
            TorusForm::Closed | TorusForm::Polished => {
                assert!(
                    (found as f64) < 0.9 * torus_pixels as f64 || worst > 0.1,
                    "{torus} was expected to fail 1e4 away: {found} of {torus_pixels} found, worst error {worst}"
                );
            }
        }
    }
}

/// A ray along a paraboloid's axis has a = 0 in a t² + b t + c: the textbook formula
/// divides by 2a and the GPU misses the vertex, a hole at the centre of the image; the
/// stable form hits it, as the reference does.
#[test]
fn along_a_paraboloids_axis_the_textbook_form_leaves_a_hole() {
    let gpu = require_gpu!();
    let source = "[camera]\nfrom = [0.0, 0.0, -10.0]\nto = [0.0, 0.0, 0.0]\n\
                  [[quadrics]]\nshape = \"paraboloid\"\nradius = 2.0\nheight = 4.0\n\
                  [[lights]]\ntype = \"directional\"\ndirection = [0.0, 0.0, 1.0]\n";
    let lecture = Scene::from_toml(source, "paraboloid.toml").unwrap();
    let stable = with_forms(&lecture, QuadricForm::Stable, TorusForm::default());
    let resolution = [33, 33];
    let centre = 16 * 33 + 16;
    let mask = |s: &Scene| mask_from_image(&gpu_render(gpu, s, resolution, Output::HitMask));
    let reference_hits =
        reference::render(&lecture, &FrameParams::new(&lecture.camera, resolution).unwrap()).hit;
    assert!(!reference_hits[centre], "the f64 textbook form misses the axis too");
    assert!(!mask(&lecture)[centre], "the textbook form hit along the axis");
    assert!(mask(&stable)[centre], "the stable form missed the vertex");
    assert!(reference::render(&stable, &FrameParams::new(&stable.camera, resolution).unwrap()).hit[centre]);
    // Around the centre both forms see the paraboloid.
    assert!(mask(&lecture)[centre + 1] && mask(&lecture)[centre + 33]);
}

/// An endless plane tilted 45° (y = -z), seen through a long lens at a grazing angle
/// from 100 above it, so that every pixel hits it 5e3 to 2e4 away, lit from above: there
/// f32's spacing of the hit points' coordinates is 5e-4 to 2e-3, so their rounding puts
/// many of them further from the plane than the fixed offset (1e-4) and their shadow rays
/// start below it: the plane shadows itself. With the scale-aware offset (256 ulps of each
/// coordinate) no pixel is wrongly dark. Against the f64 reference with the scale-aware
/// offset. (Seen from 1 above it through a normal lens, the plane shows no acne: nearly
/// every pixel hits it within 300 of the eye, where f32 is fine.)
#[test]
fn a_plane_at_a_grazing_angle_far_from_the_eye_shadows_itself_only_with_the_fixed_offset() {
    let gpu = require_gpu!();
    let scene = grazing_plane_scene();
    let resolution = [128, 72];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let reference = reference::render(
        &Scene { accuracy: Accuracy { offset: OffsetMethod::ScaleAware, ..scene.accuracy }, ..scene.clone() },
        &frame,
    );
    let truth = reference.to_rgba8();
    for offset in OffsetMethod::ALL {
        let variant = Scene { accuracy: Accuracy { offset, ..scene.accuracy }, ..scene.clone() };
        let image = gpu_render(gpu, &variant, resolution, Output::Shaded);
        let mask = mask_from_image(&gpu_render(gpu, &variant, resolution, Output::HitMask));
        // Pixels both see the plane on (near the horizon f32 and f64 may differ on
        // whether a ray reaches it at all), darker on the GPU by more than 20 levels.
        let dark = image
            .pixels()
            .zip(truth.pixels())
            .zip(mask.iter().zip(&reference.hit))
            .filter(|((g, t), (a, b))| **a && **b && i32::from(t.0[1]) - i32::from(g.0[1]) > 20)
            .count();
        eprintln!("offset {offset}: {dark} pixels wrongly dark");
        match offset {
            OffsetMethod::ScaleAware => assert_eq!(dark, 0, "the projected hit point still shadows itself"),
            OffsetMethod::Fixed => {
                assert!(dark > 200, "the fixed offset no longer shows acne: {dark} pixels")
            }
        }
    }
}

fn grazing_plane_scene() -> Scene {
    let source = "background = [0.0, 0.0, 0.0]\n\
                  [camera]\nfrom = [0.0, 70.710678, 70.710678]\nto = [0.0, 7053.3, -7088.7]\n\
                  [film]\nwidth = 0.02667\nheight = 0.015\ndistance = 1.0\n\
                  [[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 1.0]\ncolor = [0.8, 0.8, 0.8]\n\
                  [[lights]]\ntype = \"directional\"\ndirection = [0.2, -1.0, -0.5]\n";
    Scene::from_toml(source, "grazing.toml").unwrap()
}

/// No pixel of any implicit-surface scene here is NaN or infinite, in any quadric or
/// torus form and either offset: neither its colour nor its hit distance (checked on the
/// bits in the shader), nor the reference's.
#[test]
fn no_form_makes_a_nan() {
    let gpu = require_gpu!();
    let scenes = [
        ("showcase", example_scene("implicit"), [64, 36]),
        ("torus at 1e4", raysandbox::fixtures::far_torus_scene(1e4), [48, 24]),
        ("paraboloid", raysandbox::fixtures::paraboloid_scene(), [33, 33]),
        ("grazing plane", grazing_plane_scene(), [64, 36]),
    ];
    for (name, scene, resolution) in scenes {
        for quadric in QuadricForm::ALL {
            for torus in TorusForm::ALL {
                for offset in OffsetMethod::ALL {
                    let variant = Scene {
                        accuracy: Accuracy { quadric, torus, offset, ..scene.accuracy },
                        ..scene.clone()
                    };
                    let flags = mask_from_image(&gpu_render(gpu, &variant, resolution, Output::NonFinite));
                    let bad = flags.iter().filter(|f| **f).count();
                    assert_eq!(bad, 0, "{name}, {}: {bad} pixels NaN or infinite", variant.accuracy);
                    let cpu =
                        reference::render(&variant, &FrameParams::new(&variant.camera, resolution).unwrap());
                    assert!(cpu.color.iter().all(|c| c.is_finite()), "{name}: the reference's colours");
                }
            }
        }
    }
}
