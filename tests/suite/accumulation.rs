//! Progressive accumulation in its f32 target: the running mean keeps converging past
//! the 64 frames an 8-bit target could resolve, and it is the mean of the frames.

use raysandbox::accumulation::{ACCUMULATION_FORMAT, render_accumulated, render_over_black};
use raysandbox::accuracy::Accuracy;
use raysandbox::bench::convergence::{convergence, convergence_reference};
use raysandbox::fixtures::REFERENCE_ACCURACY;
use raysandbox::gpu::OFFSCREEN_FORMAT;
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::scene::Scene;

use crate::common::require_gpu;

/// A small view of the built-in scene with square pixels.
fn small_view(size: [u32; 2]) -> (Scene, FrameParams) {
    let mut scene = Scene { accuracy: REFERENCE_ACCURACY, ..raysandbox::loader::diffuse() };
    scene.camera.film.height = scene.camera.film.width * f64::from(size[1]) / f64::from(size[0]);
    let frame = FrameParams::new(&scene.camera, size).expect("the built-in camera is valid");
    (scene, frame)
}

/// Each row's error is below `factor` times the row before it.
fn assert_keeps_falling(rows: &[raysandbox::bench::ConvergenceRow], factor: f64) {
    for pair in rows.windows(2) {
        let (before, after) = (&pair[0], &pair[1]);
        eprintln!(
            "{} frames: {:.5}, {} frames: {:.5}",
            before.frames, before.error, after.frames, after.error
        );
        assert!(
            after.error < factor * before.error,
            "{} frames: error {} is not clearly below {} frames' {}",
            after.frames,
            after.error,
            before.frames,
            before.error
        );
    }
}

/// Against a 1,024-sample f64 reference, the error after 16, 64 and 256 frames falls
/// each time. Sampling noise falls as 1/sqrt(frames), so 4x the frames should halve the
/// error; 0.8 leaves room for the reference's own error and for the noise of measuring
/// on the few hundred edge pixels of a 64x36 image. (In an 8-bit target the 256-frame
/// mean could not improve on the 64-frame one: a frame's 1/256 share is below the step.)
#[test]
fn accumulation_keeps_converging_past_64_frames() {
    let gpu = require_gpu!();
    let (scene, frame) = small_view([64, 36]);
    let truth = convergence_reference(&scene, &frame);
    let rows = convergence(gpu, &scene, &frame, &truth, &[16, 64, 256]).unwrap();
    assert_keeps_falling(&rows, 0.8);
}

/// The same through a thin lens: the running mean keeps converging to the lens
/// reference. (That pixel and lens strata are paired at random, which the right blur
/// needs, is checked on the sampler itself: `reference::tests`.)
#[test]
fn accumulation_through_a_lens_converges_to_the_lens_reference() {
    let gpu = require_gpu!();
    let (mut scene, _) = small_view([64, 36]);
    scene.camera.lens = raysandbox::camera::Lens { aperture: 0.08, focus: None };
    scene.accuracy.lens = true;
    let frame = FrameParams::new(&scene.camera, [64, 36]).unwrap();
    let truth = convergence_reference(&scene, &frame);
    let rows = convergence(gpu, &scene, &frame, &truth, &[16, 64, 256]).unwrap();
    // Measured 0.50 and 0.64 here: the lens reference's own error flattens the curve
    // sooner than the pinhole's (see the report), so the bound is 0.75, not 0.8 of a
    // halving's slack; tied lens strata measured 0.58 and 0.71, which is why the pairing
    // itself is tested on the sampler.
    assert_keeps_falling(&rows, 0.75);
}

/// One accumulated frame is the pixel-centre image (frame 0 is not jittered): the same
/// as a plain render, to the 8-bit rounding of the plain render's target.
#[test]
fn one_accumulated_frame_is_the_plain_image() {
    let gpu = require_gpu!();
    let (scene, frame) = small_view([48, 27]);
    let plain = crate::common::gpu_render(gpu, &scene, frame.resolution, Output::Shaded);
    let progressive = Scene { accuracy: Accuracy { progressive: true, ..scene.accuracy }, ..scene };
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &progressive, Output::Shaded).unwrap();
    assert_eq!(renderer.target_format(), ACCUMULATION_FORMAT, "accumulating renderers draw f32");
    let one = render_accumulated(gpu, &renderer, &frame, 1).unwrap().to_rgba8();
    let worst = plain
        .pixels()
        .zip(one.pixels())
        .flat_map(|(a, b)| (0..3).map(move |c| a.0[c].abs_diff(b.0[c])))
        .max();
    assert!(worst <= Some(1), "largest channel difference {worst:?}");
}

/// A renderer that does not accumulate is refused by `render_accumulated`, and switching
/// accumulation on and off moves the renderer between f32 and its own format.
#[test]
fn accumulation_switches_the_target_format() {
    let gpu = require_gpu!();
    let (scene, frame) = small_view([8, 8]);
    let mut renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded).unwrap();
    assert!(render_accumulated(gpu, &renderer, &frame, 4).is_err());
    renderer.set_accuracy(&gpu.device, Accuracy { progressive: true, ..scene.accuracy }).unwrap();
    assert_eq!(renderer.target_format(), ACCUMULATION_FORMAT);
    assert!(render_accumulated(gpu, &renderer, &frame, 4).is_ok());
    renderer.set_accuracy(&gpu.device, scene.accuracy).unwrap();
    assert_eq!(renderer.target_format(), OFFSCREEN_FORMAT);
}

/// The running mean of frames 0..=n is their mean: frame n enters with weight
/// 1 / (n + 1), so the mean of n + 1 frames, less frame n drawn over black, is n / (n + 1)
/// times the mean of the first n. (Converging is not enough: a mean weighted 1 / (n + 2)
/// converges too; `.ci/mutate-wgsl`'s M27.) f32 rounding of the update costs a few ulps
/// of values below 1: 1e-5 is far below the 1/(n+1) - 1/(n+2) the wrong weight moves.
#[test]
fn the_running_mean_is_the_mean_of_its_frames() {
    let gpu = require_gpu!();
    let (scene, frame) = small_view([24, 16]);
    let progressive =
        Scene { accuracy: Accuracy { samples: 1, progressive: true, ..scene.accuracy }, ..scene };
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &progressive, Output::Shaded).unwrap();
    let means: Vec<_> = (1..=4).map(|n| render_accumulated(gpu, &renderer, &frame, n).unwrap()).collect();
    for n in 1..=3usize {
        let over_black = render_over_black(gpu, &renderer, &frame, n as u32).unwrap();
        let (mean, before) = (&means[n], &means[n - 1]);
        let brightest = over_black.pixels.iter().map(|p| p[0].max(p[1]).max(p[2])).fold(0.0, f32::max);
        assert!(brightest > 0.1, "frame {n} over black is not black: {brightest}");
        let worst = (0..mean.pixels.len())
            .flat_map(|p| (0..3).map(move |c| (p, c)))
            .map(|(p, c)| {
                let expected = n as f64 / (n + 1) as f64 * f64::from(before.pixels[p][c]);
                (f64::from(mean.pixels[p][c]) - f64::from(over_black.pixels[p][c]) - expected).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-5, "frame {n}: the running mean is off its frames' mean by {worst}");
    }
}
