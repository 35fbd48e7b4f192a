//! The viewer's ray inspector, driven as a user drives it: I turns inspect mode on, a
//! click inspects that pixel (its rays on the GPU beside f64, in a window), the rays are
//! drawn over the image, and I again turns it off, when a click selects again.

use std::time::Duration;

use crate::common::{gpu, root};
use crate::viewer::is_event;
use crate::xvfb::{Viewer, Xvfb, require_tools};

/// Pixels of `image` within `radius` of (x, y) that are the camera ray's yellow.
fn yellow_near(image: &image::RgbaImage, x: u32, y: u32, radius: u32) -> usize {
    let (x0, y0) = (x.saturating_sub(radius), y.saturating_sub(radius));
    let (x1, y1) = ((x + radius).min(image.width() - 1), (y + radius).min(image.height() - 1));
    (y0..=y1)
        .flat_map(|j| (x0..=x1).map(move |i| (i, j)))
        .filter(|&(i, j)| {
            let p = image.get_pixel(i, j).0;
            p[0] > 200 && p[1] > 200 && p[2] < 90
        })
        .count()
}

/// On the showcase: I, then a click on the image's left half (the window opens on the
/// right) gives an `inspected` event
/// for that pixel with the GPU's and f64's trees agreeing, the inspector's window
/// (its checkbox is on screen) and the camera ray's hit point drawn where the click
/// was (yellow there, not before); a shift+click inspects a second pixel and keeps the
/// first; I again ends the mode, and a click selects again.
#[test]
fn viewer_inspects_the_clicked_pixel() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let scene = root().join("examples/scenes/whitted.toml");
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "960x540", scene.to_str().unwrap()]);
    viewer.wait_for(Duration::from_secs(20), "a trace", is_event("trace"));
    // The first key sent may be pressed again (see `press_until`): let it be a PNG's.
    viewer.press_until(&x, "F12", "the PNG", |e| e["event"] == "saved" && e["what"] == "png");
    let [left, top, width, height] = viewer.image_area();
    let (cx, cy) = (left + width / 4, top + height / 2);
    let window = viewer.window.clone();
    let before = x.screenshot(&window, &work.path().join("before.png"));
    let on = viewer.press_until(&x, "i", "inspect mode", is_event("inspect_mode"));
    assert_eq!(on["on"], true);
    x.run("xdotool", &["mousemove", "--window", &window, &cx.to_string(), &cy.to_string(), "click", "1"]);
    let inspected = viewer.wait_for(Duration::from_secs(60), "the inspection", is_event("inspected"));
    assert_eq!(inspected["pixel"], serde_json::json!([width / 4, height / 2]), "{inspected}");
    assert_eq!(inspected["size"], serde_json::json!([width, height]), "{inspected}");
    assert!(
        inspected["rays"].as_u64().unwrap() >= 2,
        "a camera ray and its shadow ray at least: {inspected}"
    );
    assert!(inspected["first_disagreement"].is_null(), "{inspected}");
    viewer.widget("draw the rays over the image", "CheckBox", |w| w["checked"] == true);
    let after = x.wait_for_screen(
        &window,
        &work.path().join("after.png"),
        Duration::from_secs(10),
        "the hit point drawn",
        |shot| yellow_near(shot, cx, cy, 6) >= 4,
    );
    assert!(yellow_near(&after, cx, cy, 6) >= 4, "no hit point drawn at the click");
    assert!(yellow_near(&before, cx, cy, 6) < 4, "the image was yellow there already");
    // Shift+click: a second pixel, with the first kept beside it (the debug pipeline built
    // for the first is reused).
    let cx2 = (cx + 12).to_string();
    let shift_click =
        ["mousemove", "--window", &window, &cx2, &cy.to_string(), "keydown", "shift", "click", "1"];
    x.run("xdotool", &shift_click);
    x.run("xdotool", &["keyup", "shift"]);
    let second = viewer.wait_for(Duration::from_secs(30), "the second inspection", is_event("inspected"));
    assert_eq!(second["pixel"], serde_json::json!([width / 4 + 12, height / 2]), "{second}");
    viewer.widget("the pixel before", "DisclosureTriangle", |_| true);
    let off =
        viewer.press_until(&x, "i", "inspect mode off", |e| e["event"] == "inspect_mode" && e["on"] == false);
    assert_eq!(off["on"], false);
    x.run("xdotool", &["mousemove", "--window", &window, &cx.to_string(), &cy.to_string(), "click", "1"]);
    viewer.wait_for(Duration::from_secs(20), "a selection", is_event("selected"));
    assert_eq!(viewer.count(is_event("inspected")), 0, "the second click inspected too");
    viewer.quit(&x);
}
