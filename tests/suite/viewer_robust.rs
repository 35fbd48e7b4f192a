//! The viewer against what nobody here wrote, under Xvfb: a shader that makes naga panic
//! (on load and on a save; the editor's compile as you type takes the same path) is an
//! error and the last image keeps
//! drawing; typed text survives `kill -9`; Ctrl+E gives the text the keyboard and Esc
//! gives it back; the editor lies over the image when beside it the image would be
//! narrow; P saves what the window shows; and the harness fails on a dead viewer. (That
//! the start prints nothing about XDG_RUNTIME_DIR every test checks, in `Viewer::quit`.)

use std::ffi::OsStr;
use std::time::{Duration, Instant};

use image::RgbaImage;
use serde_json::Value;

use crate::common::{gpu, root};
use crate::xvfb::{Viewer, Xvfb, require_tools};

/// A GLSL Sandbox shader of one colour, with no `out` arguments.
fn solid(rgb: &str) -> String {
    format!("// one colour\nvoid main() {{\n  gl_FragColor = vec4({rgb}, 1.0);\n}}\n")
}

fn is_editor(what: &'static str) -> impl Fn(&Value) -> bool {
    move |e| e["event"] == "editor" && e["what"] == what
}

fn pixel(img: &RgbaImage, x: u32, y: u32) -> [u8; 3] {
    let p = img.get_pixel(x, y).0;
    [p[0], p[1], p[2]]
}

/// A working directory holding `s.frag`, a GLSL Sandbox shader of one green.
fn green_shader() -> tempfile::TempDir {
    let work = tempfile::tempdir().unwrap();
    std::fs::write(work.path().join("s.frag"), solid("0.0, 1.0, 0.0")).unwrap();
    work
}

/// naga's own behaviour (`RAYSANDBOX_NAGA_UNPATCHED`) panics in its SPIR-V writer on
/// tests/shaders/glsl/out_arguments.glsl. Saved over a running shader it is a
/// `reload_failed` with the internal error, the green image stays; opened at start, the
/// viewer runs with the error shown; and the process lives on to a clean exit.
#[test]
fn a_naga_panic_never_ends_the_viewer() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = green_shader();
    let dir = work.path();
    let env: [(&str, &OsStr); 1] = [(raysandbox::out_arguments::UNPATCHED_ENV, OsStr::new("1"))];
    // 640 wide: the overlay wraps the long internal error to the image's width and
    // grows up from its bottom edge, leaving the top of the image in view.
    let mut viewer = Viewer::start_with(&x, dir, &["--size", "640x360", "--shader", "s.frag"], &env);
    viewer.press_until(&x, "h", "the panel hidden", |e| {
        e["event"] == "trace" && e["size"].as_array().is_some_and(|s| s[0] == 640)
    });
    let shot = dir.join("shot.png");
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "green", |img| {
        pixel(img, 320, 180) == [0, 255, 0]
    });
    let panics = std::fs::read_to_string(root().join("tests/shaders/glsl/out_arguments.glsl")).unwrap();
    std::fs::write(dir.join("s.glsl"), &panics).unwrap();
    std::fs::rename(dir.join("s.glsl"), dir.join("s.frag")).unwrap();
    let failed = viewer.wait_for(Duration::from_secs(10), "reload_failed", |e| e["event"] == "reload_failed");
    let message = failed["message"].as_str().unwrap();
    assert!(message.contains("internal error in naga while translating the shader to SPIR-V"), "{failed}");
    assert!(failed["line"].is_null(), "naga's panic has no place in the file: {failed}");
    std::thread::sleep(Duration::from_millis(300));
    // Above the error overlay, which takes the bottom of the image.
    assert_eq!(
        pixel(&x.screenshot(&viewer.window, &shot), 320, 20),
        [0, 255, 0],
        "the last good image stays"
    );
    assert!(viewer.process.0.try_wait().unwrap().is_none(), "still running");
    viewer.quit(&x);

    // Opened at start: the built-in scene draws under the error, and quits cleanly.
    // (Its reload_failed comes before the first frame, among the events already seen.)
    let mut viewer = Viewer::start_with(&x, dir, &["--size", "320x180", "--shader", "s.frag"], &env);
    let internal = |e: &Value| {
        e["event"] == "reload_failed"
            && e["message"].as_str().is_some_and(|m| m.contains("internal error in naga"))
    };
    assert_eq!(viewer.count(internal), 1);
    viewer.quit(&x);
}

/// Ctrl+E opens the editor with the keyboard in the text: typing right away edits it
/// (a compile follows) without a click. Esc gives the keyboard back to the view (H
/// hides the panel again, nothing is typed); Ctrl+E then gives it to the text again
/// without closing the editor, and once more closes it.
#[test]
fn ctrl_e_gives_the_text_the_keyboard_and_esc_gives_it_back() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = green_shader();
    let dir = work.path();
    let mut viewer = Viewer::start(&x, dir, &["--size", "900x400", "--shader", "s.frag"]);
    viewer.press_until(&x, "ctrl+e", "the editor opened", is_editor("opened"));
    std::thread::sleep(Duration::from_millis(300));
    x.run("xdotool", &["type", "--delay", "15", "// typed at once"]);
    viewer.wait_for(Duration::from_secs(5), "a compile of the typed text", is_editor("compiled"));

    viewer.key(&x, "Escape");
    std::thread::sleep(Duration::from_millis(300));
    viewer.count(|_| true);
    // The panel hides: the image grows, so a trace of another width follows.
    viewer.key(&x, "h");
    viewer.wait_for(Duration::from_secs(5), "the panel hidden by H", |e| {
        e["event"] == "trace" && e["size"].as_array().is_some_and(|s| s[0].as_u64() > Some(500))
    });
    std::thread::sleep(Duration::from_millis(800));
    assert_eq!(viewer.count(is_editor("compiled")), 0, "h went to the view, not into the text");

    viewer.key(&x, "ctrl+e");
    std::thread::sleep(Duration::from_millis(300));
    x.run("xdotool", &["type", "--delay", "15", " again"]);
    viewer.wait_for(Duration::from_secs(5), "a compile after Ctrl+E", is_editor("compiled"));
    assert_eq!(viewer.count(is_editor("closed")), 0, "Ctrl+E on the view focuses, it does not close");
    let saved = viewer.press_until(&x, "ctrl+s", "saved", is_editor("saved"));
    assert_eq!(saved["ok"], true, "{saved}");
    assert!(std::fs::read_to_string(dir.join("s.frag")).unwrap().contains("typed at once again"));
    viewer.press_until(&x, "ctrl+e", "the editor closed", is_editor("closed"));
    viewer.quit(&x);
}

/// Panel and editor beside the image would leave it less than half of a 640-pixel
/// window: the editor lies over the image, which keeps its size.
#[test]
fn a_narrow_window_puts_the_editor_over_the_image() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = green_shader();
    let dir = work.path();
    let mut viewer = Viewer::start(&x, dir, &["--size", "640x400", "--shader", "s.frag"]);
    let [left, _, width, _] = viewer.image_area();
    let shot = dir.join("shot.png");
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "green", |img| {
        pixel(img, left + width / 2, 200) == [0, 255, 0]
    });
    viewer.press_until(&x, "ctrl+e", "the editor opened", is_editor("opened"));
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(
        viewer.count(|e| e["event"] == "trace" && e["size"][0].as_u64() != Some(u64::from(width))),
        0,
        "the image kept its width"
    );
    // Over the image, translucent: the green shows through, darkened, on the image's
    // right half (the text's pixels aside: the mean of the region).
    let darkened = |img: &RgbaImage| {
        let (mut green, mut n) = (0u64, 0u64);
        for y in 60..380 {
            for x in 340..630 {
                green += u64::from(img.get_pixel(x, y).0[1]);
                n += 1;
            }
        }
        let mean = green / n;
        (40..200).contains(&mean)
    };
    let img =
        x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "the editor over green", darkened);
    // The image's left part is not covered.
    assert_eq!(pixel(&img, left + 5, 390), [0, 255, 0]);
    viewer.press_until(&x, "ctrl+e", "the editor closed", is_editor("closed"));
    viewer.quit(&x);
}

/// Typed text is in the recovery file shortly after it is typed; `kill -9` the viewer,
/// start it again on the same file and the text is back in the editor, unsaved (the
/// file untouched) and drawing; Ctrl+S saves it and removes the recovery file.
#[test]
fn typed_text_survives_kill_9() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    let state = tempfile::tempdir().unwrap();
    let env: [(&str, &OsStr); 1] = [("XDG_STATE_HOME", state.path().as_os_str())];
    let file = dir.join("s.frag");
    std::fs::write(&file, solid("1.0, 0.0, 0.0")).unwrap();
    let args = ["--size", "640x360", "--shader", "s.frag"];
    let mut viewer = Viewer::start_with(&x, dir, &args, &env);
    viewer.press_until(&x, "h", "the panel hidden", |e| {
        e["event"] == "trace" && e["size"].as_array().is_some_and(|s| s[0] == 640)
    });
    viewer.press_until(&x, "ctrl+e", "the editor opened", is_editor("opened"));
    // The keyboard is in the text: select all of it and type a blue shader over it.
    std::thread::sleep(Duration::from_millis(300));
    x.run("xdotool", &["key", "ctrl+a"]);
    let typed = "void main() { gl_FragColor = vec4(0.0, 0.0, 1.0, 1.0); }";
    x.run("xdotool", &["type", "--delay", "15", typed]);
    let recovery = state.path().join("raysandbox/recovery");
    let started = Instant::now();
    let recovered_text = loop {
        let text = std::fs::read_dir(&recovery)
            .into_iter()
            .flatten()
            .filter_map(|e| e.ok().map(|e| e.path()))
            // The recovery file itself, not the temporary it is written through (a kill
            // between its write and its rename leaves the last recovery file as it was).
            .filter(|p| p.to_string_lossy().ends_with(".recovery.json"))
            .filter_map(|p| std::fs::read_to_string(p).ok())
            // All of it: a slow machine may pause mid-typing long enough for a write.
            .find(|t| t.contains(typed));
        if let Some(text) = text {
            break text;
        }
        assert!(started.elapsed() < Duration::from_secs(10), "no recovery file in {}", recovery.display());
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(recovered_text.contains("s.frag"), "it names its file: {recovered_text}");
    viewer.process.0.kill().unwrap();
    let _ = viewer.process.0.wait();
    viewer.kill_because("kill -9 is what this test does");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), solid("1.0, 0.0, 0.0"), "nothing was saved");

    let mut viewer = Viewer::start_with(&x, dir, &args, &env);
    // The editor opens on the recovered text before the first frame (among the events
    // already seen), and compiles it.
    assert_eq!(viewer.count(is_editor("recovered")), 1, "the editor opened on the recovered text at start");
    let shot = dir.join("shot.png");
    let [left, _, _, _] = viewer.image_area();
    // Generous: with the suite's other viewers on two cores, a frame can take seconds.
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(20), "the recovered blue", |img| {
        pixel(img, left + 5, 180) == [0, 0, 255]
    });
    assert_eq!(std::fs::read_to_string(&file).unwrap(), solid("1.0, 0.0, 0.0"), "recovered, not saved");
    let saved = viewer.press_until(&x, "ctrl+s", "saved", is_editor("saved"));
    assert_eq!(saved["ok"], true, "{saved}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), typed);
    assert_eq!(std::fs::read_dir(&recovery).unwrap().count(), 0, "saving removes the recovery file");
    // Back to the view (Esc), then Q: nothing unsaved, so it quits.
    viewer.key(&x, "Escape");
    viewer.quit(&x);
}

/// The harness cannot pass a dead viewer: counting the events of one that was killed
/// fails, where before it counted nothing and "0 errors" passed.
#[test]
fn counting_the_events_of_a_dead_viewer_fails() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = green_shader();
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "160x90", "--shader", "s.frag"]);
    assert_eq!(viewer.count(|e| e["event"] == "reload_failed"), 0, "alive: counting works");
    viewer.process.0.kill().unwrap();
    let _ = viewer.process.0.wait();
    let counted = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| viewer.count(|_| true)));
    assert!(counted.is_err(), "a dead viewer's events were counted");
    viewer.kill_because("the test killed it");
}

/// P saves what the window shows: opaque, also for a shader that returns alpha 0.25.
#[test]
fn p_saves_an_opaque_png_of_a_translucent_shader() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    std::fs::write(
        work.path().join("s.frag"),
        "void main() {\n  gl_FragColor = vec4(0.0, 1.0, 0.0, 0.25);\n}\n",
    )
    .unwrap();
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "320x180", "--shader", "s.frag"]);
    let saved = viewer.press_until(&x, "p", "the PNG", |e| e["event"] == "saved" && e["what"] == "png");
    let png = work.path().join(saved["path"].as_str().unwrap());
    let image = image::open(&png).unwrap().to_rgba8();
    assert!(image.pixels().all(|p| p.0[3] == 255 && p.0[1] == 255), "{:?}", image.get_pixel(0, 0));
    viewer.quit(&x);
}
