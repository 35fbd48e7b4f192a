//! `auto` and the error view in the real viewer (Xvfb, the event stream): dollying away
//! from a sphere past the lecture form's threshold switches it to the stable form, with an
//! `auto` event and the next trace built with it, and the reset view switches it back;
//! the error view's numbers are those of `compare` on the same GPU and reference images.

use std::time::Duration;

use serde_json::Value;

use raysandbox::error_view::error_map;
use raysandbox::gpu::{OFFSCREEN_FORMAT, render_image};
use raysandbox::renderer::{FrameParams, Output, Renderer};

use crate::common::gpu;
use crate::xvfb::{Viewer, Xvfb, require_tools};

/// A radius-1 sphere 120 radii in front of the eye (the threshold is 150), framed to fill
/// most of the image.
const FAR_SPHERE: &str = "[camera]\nfrom = [0.0, 0.0, 120.0]\nto = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n\
[film]\nwidth = 0.03\nheight = 0.016875\ndistance = 1.0\n\
[[spheres]]\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n\
[[lights]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n";

fn traced_with(sphere: &'static str) -> impl Fn(&Value) -> bool {
    move |e| e["event"] == "trace" && e["accuracy"]["sphere"] == sphere
}

#[test]
fn auto_switches_the_sphere_form_as_the_viewer_dollies_away() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let scene = work.path().join("far.toml");
    std::fs::write(&scene, FAR_SPHERE).unwrap();
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "480x270", scene.to_str().unwrap()]);
    viewer.wait_for(Duration::from_secs(10), "a lecture-form trace at 120 radii", traced_with("lecture"));
    let [left, top, width, height] = viewer.image_area();
    let (cx, cy) = ((left + width / 2).to_string(), (top + height / 2).to_string());
    let window = viewer.window.clone();
    // Four wheel lines away: 120 / 0.9^4 = 183 radii.
    x.run("xdotool", &["mousemove", "--window", &window, &cx, &cy, "click", "--repeat", "4", "5"]);
    let switched = viewer.wait_for(Duration::from_secs(20), "the auto event", |e| {
        e["event"] == "auto" && e["knob"] == "sphere"
    });
    assert_eq!(switched["variant"], "stable", "{switched}");
    assert!(switched["reason"].as_str().unwrap().contains("radii from the eye"), "{switched}");
    viewer.wait_for(Duration::from_secs(20), "a stable-form trace", traced_with("stable"));
    // Back home: the lecture form again.
    viewer.press_until(&x, "r", "a lecture-form trace after the reset", traced_with("lecture"));
    viewer.quit(&x);
}

/// The sphere at 1e3 radii with the lecture form chosen: rings of wrong shading and a
/// wrong silhouette, which the error view counts as `compare` does.
const LECTURE_AT_1E3: &str = "[camera]\nfrom = [0.0, 0.0, 1000.0]\nto = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n\
[film]\nwidth = 0.003\nheight = 0.0016875\ndistance = 1.0\n[render]\nsphere = \"lecture\"\n\
[[spheres]]\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n\
[[lights]]\ntype = \"directional\"\ndirection = [-0.3, -1.0, -0.5]\n";

#[test]
fn the_error_views_numbers_are_compares_on_the_same_images() {
    let Some(gpu) = gpu() else { return };
    if !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let path = work.path().join("lecture.toml");
    std::fs::write(&path, LECTURE_AT_1E3).unwrap();
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "480x270", path.to_str().unwrap()]);
    viewer.wait_for(Duration::from_secs(10), "a trace", |e| e["event"] == "trace");
    let shown = viewer.press_until(&x, "d", "the error view's numbers", |e| e["event"] == "error_view");
    // The same view rendered here: the viewer's camera is the file's, its film height
    // locked to the image's aspect (the panel's default).
    let mut scene = raysandbox::loader::load(&path).unwrap();
    let size = [shown["size"][0].as_u64().unwrap() as u32, shown["size"][1].as_u64().unwrap() as u32];
    scene.camera.film.height = scene.camera.film.width * f64::from(size[1]) / f64::from(size[0]);
    let frame = FrameParams::new(&scene.camera, size).unwrap();
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded).unwrap();
    let image = render_image(gpu, &renderer, &frame).unwrap();
    let reference = raysandbox::reference::render(&scene, &frame);
    let (f32_hits, _) = raysandbox::reference::hits_f32(&scene, &frame);
    let map = error_map(&image, &reference.to_rgba8(), &f32_hits, &reference.hit, size[1]);
    assert_eq!(map.diff, raysandbox::compare::compare(&image, &reference.to_rgba8()));
    assert_eq!(shown["noticeable_pixels"].as_u64().unwrap() as usize, map.diff.noticeable_pixels, "{shown}");
    assert_eq!(shown["hit_miss"].as_u64().unwrap() as usize, map.hit_miss, "{shown}");
    assert_eq!(shown["max"].as_u64().unwrap(), u64::from(map.diff.max), "{shown}");
    assert!((shown["mean"].as_f64().unwrap() - map.diff.mean).abs() < 1e-12, "{shown}");
    assert!(
        map.hit_miss > 0 && map.diff.noticeable_pixels > 1000,
        "the lecture form at 1e3 is visibly wrong: {shown}"
    );
    // And against the same numbers worked out here, apart from `compare`: the largest
    // channel difference, the mean over RGB, the pixels off by more than NOTICEABLE, and
    // the hit masks that disagree.
    let truth = reference.to_rgba8();
    let (mut max, mut sum, mut noticeable) = (0u8, 0u64, 0usize);
    for (a, b) in image.pixels().zip(truth.pixels()) {
        let d = (0..3).map(|c| a.0[c].abs_diff(b.0[c]));
        let largest = d.clone().max().unwrap();
        max = max.max(largest);
        sum += d.map(u64::from).sum::<u64>();
        noticeable += usize::from(largest > raysandbox::compare::ImageDiff::NOTICEABLE);
    }
    let mean = sum as f64 / (3.0 * 255.0 * f64::from(size[0] * size[1]));
    let disagree = f32_hits.iter().zip(&reference.hit).filter(|(a, b)| a != b).count();
    assert_eq!(shown["max"].as_u64().unwrap(), u64::from(max), "{shown}");
    assert!((shown["mean"].as_f64().unwrap() - mean).abs() < 1e-9, "{shown}: {mean}");
    assert_eq!(shown["noticeable_pixels"].as_u64().unwrap() as usize, noticeable, "{shown}");
    assert_eq!(shown["hit_miss"].as_u64().unwrap() as usize, disagree, "{shown}");
    viewer.quit(&x);
}
