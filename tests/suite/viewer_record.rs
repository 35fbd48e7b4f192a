//! The viewer's camera path and record control, driven as a user drives them: K adds
//! keys at the view, L plays the path on the clock, V records the view offline into a
//! video that decodes to the path's frames, and the window keeps drawing meanwhile.

use std::time::Duration;

use serde_json::Value;

use crate::common::{gpu, root};
use crate::viewer::is_event;
use crate::xvfb::{Viewer, Xvfb, require_tools};

/// Pixels that are clearly red.
fn red_pixels(image: &image::RgbaImage) -> usize {
    image.pixels().filter(|p| p.0[0] > 120 && p.0[1] < 60 && p.0[2] < 60).count()
}

/// A key at the file's view, a key after dollying in, then L: the traces follow the path
/// from the first key's distance towards the second's. V then records the path's two
/// seconds at 30 fps: the video has 60 frames at the image area's (even) size, the red
/// sphere small in the first (key 1) and large in the last (key 2).
#[test]
fn viewer_plays_and_records_a_camera_path() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let scene = root().join("tests/scenes/orbit.toml");
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "480x270", scene.to_str().unwrap()]);
    let focus = |e: &Value| e["focus"].as_f64().unwrap();
    let home = focus(&viewer.wait_for(Duration::from_secs(10), "a trace", is_event("trace")));
    // The first key sent may be pressed again (see `press_until`): let it be a PNG's.
    viewer.press_until(&x, "F12", "the PNG", |e| e["event"] == "saved" && e["what"] == "png");
    let first = viewer.press_until(&x, "k", "the first key", is_event("camera_key"));
    assert_eq!((first["keys"].as_u64(), first["time"].as_f64()), (Some(1), Some(0.0)));
    let [left, top, width, height] = viewer.image_area();
    let (cx, cy) = ((left + width / 2).to_string(), (top + height / 2).to_string());
    let window = viewer.window.clone();
    for _ in 0..3 {
        x.run("xdotool", &["mousemove", "--window", &window, &cx, &cy, "click", "4"]);
    }
    let near = focus(&viewer.wait_for(Duration::from_secs(10), "a dollied trace", |e| {
        e["event"] == "trace" && focus(e) < home * 0.8
    }));
    let second = viewer.press_until(&x, "k", "the second key", is_event("camera_key"));
    assert_eq!((second["keys"].as_u64(), second["time"].as_f64()), (Some(2), Some(2.0)));
    let playing = viewer.press_until(&x, "l", "the path playing", is_event("path"));
    assert_eq!(playing["playing"], true);
    // From the first key (the clock starts again at 0) on towards the second.
    viewer.wait_for(Duration::from_secs(20), "a trace at the first key", |e| {
        e["event"] == "trace" && (focus(e) - home).abs() < 1e-3 * home
    });
    viewer.wait_for(Duration::from_secs(20), "a trace on the way", |e| {
        e["event"] == "trace" && focus(e) < home - 0.05 * (home - near) && focus(e) > near
    });
    let started = viewer.press_until(&x, "v", "the recording", is_event("recording"));
    assert_eq!(started["frames"], 60, "the path's 2 s at 30 fps: {started}");
    // The window goes on drawing while the worker records.
    viewer.wait_for(Duration::from_secs(30), "a frame while recording", is_event("frame"));
    let saved = viewer.wait_for(Duration::from_secs(300), "the recording saved", |e| {
        e["event"] == "saved" && e["what"] == "recording"
    });
    let video =
        raysandbox::record::video_decode::decode_mp4(&work.path().join(saved["path"].as_str().unwrap()))
            .expect("the recording decodes");
    assert_eq!(video.frames.len(), 60);
    let size = [started["size"][0].as_u64().unwrap() as u32, started["size"][1].as_u64().unwrap() as u32];
    assert_eq!(video.size, size);
    assert!(size.iter().all(|s| s % 2 == 0), "{size:?}");
    let (small, large) = (red_pixels(&video.frames[0]), red_pixels(&video.frames[59]));
    assert!(small > 20 && large > small * 3 / 2, "the path dollies in: {small} -> {large} red pixels");
    viewer.quit(&x);
}
