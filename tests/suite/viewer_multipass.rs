//! Multipass shaders in the real viewer under Xvfb: frame N is headless frame N, the
//! keyboard channel under xdotool, and each file reloading on its own with its errors
//! located and the last good pass drawing.

use std::path::Path;
use std::time::Duration;

use image::RgbaImage;

use crate::common::{gpu, root};
use crate::viewer_editor::{compiled, is_editor, select};
use crate::xvfb::{Viewer, Xvfb, require_tools};

/// Copies tests/shaders/multipass/`name` into `dir`.
fn copy_fixture(dir: &Path, name: &str) {
    let from = root().join("tests/shaders/multipass").join(name);
    for entry in std::fs::read_dir(&from).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), dir.join(entry.file_name())).unwrap();
    }
}

/// The image area's pixel at `(x, y)`.
fn at(img: &RgbaImage, area: [u32; 4], x: u32, y: u32) -> [u8; 3] {
    let p = img.get_pixel(area[0] + x, area[1] + y).0;
    [p[0], p[1], p[2]]
}

/// tests/shaders/multipass/order counts frames in red (A) and shows iFrame of the frame
/// before in green (C). After the panel is hidden (a new size: buffers cleared, `iFrame`
/// from 0) and the clock paused, the window shows frame N of that size; `render
/// --frames N` at the size draws the same image, pixel for pixel.
#[test]
fn the_viewers_frame_n_is_the_headless_frame_n() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    copy_fixture(dir, "order");
    let mut viewer = Viewer::start(&x, dir, &["--size", "320x180", "passes.toml"]);
    let full = |e: &serde_json::Value| e["event"] == "trace" && e["size"] == serde_json::json!([320, 180]);
    viewer.press_until(&x, "h", "a trace of the whole window", full);
    viewer.key(&x, "space");
    let shot = dir.join("shot.png");
    let img = x.wait_for_still(&viewer.window, &shot, Duration::from_secs(10));
    let frames = 1 + viewer.count(full);
    let area = [0, 0, 320, 180];
    let shown = at(&img, area, 5, 5);
    assert_eq!(u32::from(shown[0]), frames as u32, "red counts the frames of this size: {shown:?}");
    assert!(frames >= 3, "the viewer drew {frames} frames before the pause");
    assert_eq!(u32::from(shown[1]), frames as u32 - 2, "green is iFrame of the frame before, from 0");
    let out = dir.join("headless.png");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args(["render", "--shader", "passes.toml", "--width", "320", "--height", "180", "--out"])
        .arg(&out)
        .args(["--frames", &frames.to_string()])
        .current_dir(dir)
        .status()
        .unwrap();
    assert!(status.success());
    let headless = image::open(&out).unwrap().to_rgba8();
    let window = image::imageops::crop_imm(&img, 0, 0, 320, 180).to_image();
    let differing = window.pixels().zip(headless.pixels()).filter(|(a, b)| a.0[..3] != b.0[..3]).count();
    assert_eq!(differing, 0, "pixels that differ between the window's frame {frames} and the headless one");
    viewer.quit(&x);
}

/// tests/shaders/multipass/keys shows key A's rows: down (red), the frames on which it
/// was new (green, a quarter each) and the toggle (blue). Keys go to the shader, not to
/// the viewer: Q does not quit while the shader reads the keyboard; Escape does.
#[test]
fn the_keyboard_channel_follows_xdotool() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    copy_fixture(dir, "keys");
    let mut viewer = Viewer::start(&x, dir, &["--size", "320x180", "passes.toml"]);
    let area = viewer.image_area();
    let shot = dir.join("shot.png");
    let shows = |x: &Xvfb, viewer: &Viewer, what: &str, want: [u8; 3]| {
        x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(10), what, |img| {
            at(img, area, 10, 10) == want
        });
    };
    x.run("xdotool", &["windowfocus", "--sync", &viewer.window]);
    x.run("xdotool", &["keydown", "a"]);
    shows(&x, &viewer, "A down, new once, toggled on", [255, 64, 255]);
    x.run("xdotool", &["keyup", "a"]);
    shows(&x, &viewer, "A up, toggled on", [0, 64, 255]);
    x.run("xdotool", &["key", "a"]);
    shows(&x, &viewer, "A new twice, toggled off", [0, 128, 0]);
    x.run("xdotool", &["key", "q"]);
    // Q went to the shader, not to the viewer: it still runs (counting the events of a
    // viewer that has exited fails) and takes the next key.
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(viewer.count(|e| e["event"] == "exit"), 0, "Q went to the shader, not to the viewer");
    x.run("xdotool", &["key", "a"]);
    shows(&x, &viewer, "A new three times, toggled on, after Q", [0, 191, 255]);
    viewer.press_until(&x, "Escape", "the exit event", |e| e["event"] == "exit");
    assert!(viewer.wait_exit(Duration::from_secs(10)), "Escape quits with success");
}

/// A broken save of one buffer is located in that file and keeps its last good
/// version drawing; fixed, it reloads alone. A broken Common names Common's line.
#[test]
fn each_pass_reloads_on_its_own_and_a_broken_one_keeps_drawing() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    copy_fixture(dir, "order");
    let mut viewer = Viewer::start(&x, dir, &["--size", "320x180", "passes.toml"]);
    let area = viewer.image_area();
    let shot = dir.join("shot.png");
    let good = std::fs::read_to_string(dir.join("buffer_c.glsl")).unwrap();
    std::fs::write(
        dir.join("buffer_c.glsl"),
        good.replace("100.0 + float(iFrame)", "100.0 + float(iFrame) +"),
    )
    .unwrap();
    let failed = viewer.wait_for(Duration::from_secs(10), "reload_failed", |e| e["event"] == "reload_failed");
    assert!(failed["file"].as_str().is_some_and(|f| f.ends_with("buffer_c.glsl")), "{failed}");
    assert_eq!(failed["line"].as_u64(), Some(3), "{failed}");
    assert!(failed["message"].as_str().unwrap().starts_with("Buffer C: "), "{failed}");
    // Still drawing: A's count (red) goes on rising.
    let red = |img: &RgbaImage| at(img, area, 5, 5)[0];
    let before = red(&x.screenshot(&viewer.window, &shot));
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(10), "frames after the error", |img| {
        red(img) != before
    });
    // Fixed so that C shows 50 more: green jumps by 50.
    std::fs::write(dir.join("buffer_c.glsl"), good.replace("100.0 + float(iFrame)", "50.0 + float(iFrame)"))
        .unwrap();
    let reloaded = viewer.wait_for(Duration::from_secs(10), "reloaded", |e| e["event"] == "reloaded");
    assert!(reloaded["file"].as_str().is_some_and(|f| f.ends_with("buffer_c.glsl")), "{reloaded}");
    std::fs::write(
        dir.join("common.glsl"),
        "vec4 here(int channel, vec2 fragCoord) {\n    return undefined;\n}\n",
    )
    .unwrap();
    let failed =
        viewer.wait_for(Duration::from_secs(10), "Common's error", |e| e["event"] == "reload_failed");
    assert!(failed["file"].as_str().is_some_and(|f| f.ends_with("common.glsl")), "{failed}");
    assert_eq!(failed["line"].as_u64(), Some(2), "{failed}");
    viewer.quit(&x);
}

/// The editor has a tab per pass and Common, Image first; a tab's text compiles as it
/// is typed, into its pass alone, and nothing is saved; its error is at its line.
#[test]
fn the_editor_has_a_tab_per_pass_that_compiles_as_you_type() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    copy_fixture(dir, "order");
    let mut viewer = Viewer::start(&x, dir, &["--size", "960x400", "passes.toml"]);
    let area = viewer.image_area();
    let opened = viewer.press_until(&x, "ctrl+e", "the editor opened", is_editor("opened"));
    assert!(opened["file"].as_str().is_some_and(|f| f.ends_with("image.glsl")), "{opened}");
    let tabs: Vec<String> = ["Image", "Common", "Buffer A", "Buffer B", "Buffer C"]
        .iter()
        .map(|t| viewer.widget(t, "Button", |_| true)["label"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(tabs.len(), 5);
    let tab = viewer.widget("Buffer C", "Button", |_| true);
    viewer.click(&x, &tab, 0.5);
    let shown = viewer.wait_for(Duration::from_secs(5), "the Buffer C tab", is_editor("tab"));
    assert!(shown["file"].as_str().is_some_and(|f| f.ends_with("buffer_c.glsl")), "{shown}");
    // Red counts frames, green is C's value of the frame before less 100: green is red
    // less 2 until C adds 10 more.
    let shot = dir.join("shot.png");
    let gap = |img: &RgbaImage| {
        let [r, g, _] = at(img, area, area[2] / 4, area[3] / 2);
        i32::from(r) - i32::from(g)
    };
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(10), "green two below red", |img| {
        gap(img) == 2
    });
    select(&x, &mut viewer, "100.0");
    x.run("xdotool", &["type", "--delay", "15", "110.0"]);
    viewer.wait_for(Duration::from_secs(10), "compiled", compiled(true));
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(10), "green eight above red", |img| {
        gap(img) == -8
    });
    let on_disk = std::fs::read_to_string(dir.join("buffer_c.glsl")).unwrap();
    assert!(on_disk.contains("100.0 + float(iFrame)"), "nothing saved: {on_disk}");
    select(&x, &mut viewer, "110.0");
    x.run("xdotool", &["type", "--delay", "15", "nope"]);
    let failed = viewer.wait_for(Duration::from_secs(10), "a failed compile", compiled(false));
    assert!(failed["file"].as_str().is_some_and(|f| f.ends_with("buffer_c.glsl")), "{failed}");
    assert_eq!(failed["line"].as_u64(), Some(3), "{failed}");
    viewer.kill_because("the editor holds unsaved text: quitting would ask");
}

/// A multipass shader with a broken pass at the start shows its error over the
/// built-in scene; fixing the pass's file builds the graph, which then draws.
#[test]
fn a_pass_broken_at_the_start_draws_once_its_file_is_fixed() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    copy_fixture(dir, "order");
    let good = std::fs::read_to_string(dir.join("buffer_b.glsl")).unwrap();
    std::fs::write(dir.join("buffer_b.glsl"), good.replace("fragColor = ", "fragColor = nope + ")).unwrap();
    let mut viewer = Viewer::start(&x, dir, &["--size", "320x180", "passes.toml"]);
    // The error came before the first frame (the events it was among are kept).
    let in_buffer_b = |e: &serde_json::Value| {
        e["event"] == "reload_failed" && e["file"].as_str().is_some_and(|f| f.ends_with("buffer_b.glsl"))
    };
    assert_eq!(viewer.count(in_buffer_b), 1, "the start's error, in buffer_b.glsl");
    std::fs::write(dir.join("buffer_b.glsl"), &good).unwrap();
    let reloaded = viewer.wait_for(Duration::from_secs(10), "the graph built", |e| e["event"] == "reloaded");
    assert_eq!(reloaded["what"], "passes", "{reloaded}");
    // The graph draws, not the built-in scene: red counts frames, green is two behind,
    // blue is the left edge's x.
    let area = viewer.image_area();
    let shot = dir.join("shot.png");
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(10), "the graph's image", |img| {
        let [r, g, b] = at(img, area, 5, 5);
        r > 2 && r == g + 2 && b < 10
    });
    viewer.quit(&x);
}
