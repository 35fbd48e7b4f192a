//! `auto` in the real viewer (Xvfb, the event stream): dollying away from a sphere past
//! the lecture form's threshold switches it to the stable form, with an `auto` event and
//! the next trace built with it; the reset view switches it back.

use std::time::Duration;

use serde_json::Value;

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
    viewer.press_until(&x, "q", "the exit event", |e| e["event"] == "exit");
}
