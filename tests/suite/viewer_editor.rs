//! The in-window editor (Ctrl+E) under Xvfb, driven by xdotool and read through the
//! event stream: compile as you type without saving, an error at its line with the old
//! image kept, undo, shortcuts inert while typing, Ctrl+S byte for byte (CRLF kept), a
//! change on disk under unsaved edits losing nothing, and quitting with them asking.

use std::path::Path;
use std::time::Duration;

use image::RgbaImage;
use serde_json::Value;

use crate::common::gpu;
use crate::xvfb::{Viewer, Xvfb, require_tools};

/// A GLSL Sandbox shader of one colour, with CRLF line endings and no final newline.
fn shader(rgb: &str) -> String {
    format!("// one colour\r\nvoid main() {{\r\n  gl_FragColor = vec4({rgb}, 1.0);\r\n}}")
}

pub(crate) fn is_editor(what: &'static str) -> impl Fn(&Value) -> bool {
    move |e| e["event"] == "editor" && e["what"] == what
}

/// A compile that succeeded (`ok`) or failed. Waiting for the one wanted skips the
/// compiles of text half typed, which a slow machine can pause long enough to make.
pub(crate) fn compiled(ok: bool) -> impl Fn(&Value) -> bool {
    move |e| is_editor("compiled")(e) && e["ok"] == ok
}

/// The colour at the image area's centre (the window is 640 wide: the panel is hidden,
/// the editor takes the right part, the image the left).
fn image_colour(img: &RgbaImage) -> [u8; 3] {
    let p = img.get_pixel(60, 180).0;
    [p[0], p[1], p[2]]
}

/// Types `text` into the window with the editor's find bar: Ctrl+F, the text, Enter
/// (which selects the next match in the editor and gives it the keyboard).
pub(crate) fn select(x: &Xvfb, viewer: &mut Viewer, text: &str) {
    viewer.key(x, "ctrl+f");
    std::thread::sleep(Duration::from_millis(300));
    x.run("xdotool", &["type", "--delay", "15", text]);
    std::thread::sleep(Duration::from_millis(300));
    x.run("xdotool", &["key", "Return"]);
    std::thread::sleep(Duration::from_millis(300));
}

fn type_text(x: &Xvfb, text: &str) {
    x.run("xdotool", &["type", "--delay", "15", text]);
}

#[test]
fn the_editor_compiles_as_you_type_saves_and_never_loses_an_edit() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    let file = dir.join("one.frag");
    std::fs::write(&file, shader("1.0, 0.0, 0.0")).unwrap();
    // A pause of 800 ms instead of 500: the option is honoured (checked below).
    let mut viewer =
        Viewer::start(&x, dir, &["--size", "640x360", "--shader", "one.frag", "--compile-pause", "800"]);
    // The panel hidden: the image is the whole 640-pixel width.
    viewer.press_until(&x, "h", "the panel hidden", |e| {
        e["event"] == "trace" && e["size"].as_array().is_some_and(|s| s[0] == 640)
    });
    let opened = viewer.press_until(&x, "ctrl+e", "the editor opened", is_editor("opened"));
    assert_eq!(opened["file"], "one.frag");
    let shot = dir.join("shot.png");
    let shows = |rgb: [u8; 3]| move |img: &RgbaImage| image_colour(img) == rgb;
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "red", shows([255, 0, 0]));

    // A change typed into the constant shows without saving.
    select(&x, &mut viewer, "1.0, 0.0, 0.0");
    type_text(&x, "0.0, 1.0, 0.0");
    let typed = std::time::Instant::now();
    viewer.wait_for(Duration::from_secs(5), "compiled", compiled(true));
    // Not before the pause has passed since the last keystroke. `type` returns just
    // after the X server has the last key, which the viewer may read a moment before
    // `typed` is taken (799.9 ms was seen once on two busy cores): 50 ms of slack, which
    // still tells the 800 ms asked for from the default 500.
    assert!(typed.elapsed() >= Duration::from_millis(750), "compiled {:?} after typing", typed.elapsed());
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "green", shows([0, 255, 0]));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), shader("1.0, 0.0, 0.0"), "nothing saved yet");

    // An error: the old image stays, the error is at its line; fixing it compiles.
    select(&x, &mut viewer, "vec4(");
    type_text(&x, "vec4(nope + ");
    let failed = viewer.wait_for(Duration::from_secs(5), "a failed compile", compiled(false));
    assert_eq!((failed["ok"].as_bool(), failed["line"].as_u64()), (Some(false), Some(3)), "{failed}");
    assert!(failed["file"].as_str().unwrap().ends_with("one.frag"), "{failed}");
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(image_colour(&x.screenshot(&viewer.window, &shot)), [0, 255, 0], "the last good shader draws");
    select(&x, &mut viewer, "nope + ");
    x.run("xdotool", &["key", "BackSpace"]);
    viewer.wait_for(Duration::from_secs(5), "the fixed compile", compiled(true));

    // Undo: an error typed and undone before the pause ends compiles clean. (egui's
    // undo points are states that stood for a second.)
    std::thread::sleep(Duration::from_millis(1300));
    type_text(&x, "bad");
    x.run("xdotool", &["key", "ctrl+z"]);
    // Without undo the text would keep the error: no compile would succeed.
    viewer.wait_for(Duration::from_secs(5), "a clean compile after undo", compiled(true));

    // The viewer's keys do nothing while the editor has the keyboard: q, h, r, d, p,
    // t, n typed into the comment.
    select(&x, &mut viewer, "one colour");
    type_text(&x, "the quick drawn path");
    viewer.wait_for(Duration::from_secs(5), "the comment compiled", compiled(true));
    assert_eq!(
        viewer.count(|e| e["event"] == "exit" || e["event"] == "saved"),
        0,
        "no key reached the viewer"
    );

    // Ctrl+S writes the text, byte for byte, in the file's CRLF line endings.
    let saved = viewer.press_until(&x, "ctrl+s", "saved", is_editor("saved"));
    assert_eq!(saved["ok"], true, "{saved}");
    let expected = shader("0.0, 1.0, 0.0").replace("one colour", "the quick drawn path");
    assert_eq!(std::fs::read(&file).unwrap(), expected.as_bytes());

    // Unsaved edits, then the file changes on disk: the user is asked; the disk keeps
    // its text, the editor (and the image) keep the user's.
    select(&x, &mut viewer, "0.0, 1.0, 0.0");
    type_text(&x, "0.0, 0.0, 1.0");
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "blue", shows([0, 0, 255]));
    sed(dir, "s/0.0, 1.0, 0.0/1.0, 1.0, 0.0/", "one.frag");
    viewer.wait_for(Duration::from_secs(5), "the conflict", is_editor("conflict"));
    std::thread::sleep(Duration::from_millis(500));
    let sedded = expected.replace("0.0, 1.0, 0.0", "1.0, 1.0, 0.0");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), sedded, "the disk's text stays");
    assert_eq!(
        image_colour(&x.screenshot(&viewer.window, &shot)),
        [0, 0, 255],
        "the user's text still draws"
    );

    // Quitting with unsaved edits asks instead of quitting.
    x.run("xdotool", &["mousemove", "--window", &viewer.window, "60", "300"]);
    std::thread::sleep(Duration::from_millis(200));
    x.run("xdotool", &["click", "1"]);
    let asked = viewer.press_until(&x, "q", "the quit question", is_editor("quit_asked"));
    assert!(asked["file"].as_str().unwrap().ends_with("one.frag"), "{asked}");
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(viewer.count(|e| e["event"] == "exit"), 0, "it asked, it did not quit");
    assert!(viewer.process.0.try_wait().unwrap().is_none(), "still running");
    viewer.kill_because("it is asking what to do with the unsaved edits: the state under test");
}

fn sed(dir: &Path, script: &str, file: &str) {
    let status =
        std::process::Command::new("sed").args(["-i", script, file]).current_dir(dir).status().unwrap();
    assert!(status.success());
}

/// `bench editor`: frames where only the editor's text changes (and idle ones) trace
/// nothing; a pause after a keystroke brings the new shader's pixels. Counts, not
/// timings (those are in docs/benchmarks.md).
#[test]
fn typing_in_the_editor_traces_nothing_until_the_pause() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args(["bench", "editor", "--width", "480", "--height", "270"])
        .env("DISPLAY", &x.display)
        .output()
        .expect("the benchmark runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}{}", String::from_utf8_lossy(&output.stderr));
    let summary: Value = stdout
        .lines()
        .find_map(|l| serde_json::from_str::<Value>(l).ok().filter(|v| v.get("editor_bench").is_some()))
        .unwrap_or_else(|| panic!("no summary line: {stdout}"));
    let bench = &summary["editor_bench"];
    assert_eq!(
        (bench["idle_traces"].as_u64(), bench["typing_traces"].as_u64()),
        (Some(0), Some(0)),
        "{stdout}"
    );
    // The new pixels come after the 500 ms pause, not before.
    assert!(bench["pause_to_pixels_ms"].as_f64().unwrap() >= 500.0, "{stdout}");
}

/// The unsaved-changes question's button labelled `label`, as the `widgets` event
/// places it once the question stands still (its first frame is egui's measuring pass).
fn answer(viewer: &mut Viewer, label: &str) -> serde_json::Value {
    viewer.widget(label, "Button", |_| true);
    std::thread::sleep(Duration::from_millis(300));
    viewer.count(|_| false); // takes the events since, the latest widgets among them
    viewer.widget(label, "Button", |_| true)
}

/// Opens the editor on `one.frag`, types a line at its end (compiled, not saved), gives
/// the keyboard back to the view and presses Q: the unsaved-changes question.
fn ask_to_quit(x: &Xvfb, dir: &Path, state: &Path) -> Viewer {
    let env = [("XDG_STATE_HOME", state.as_os_str())];
    let mut viewer = Viewer::start_with(x, dir, &["--size", "640x360", "--shader", "one.frag"], &env);
    viewer.press_until(x, "h", "the panel hidden", |e| {
        e["event"] == "trace" && e["size"].as_array().is_some_and(|s| s[0] == 640)
    });
    viewer.press_until(x, "ctrl+e", "the editor opened", is_editor("opened"));
    // The text takes the keyboard in the frame after the one that opened the editor:
    // keys sent before it land on the view (seen once in CI: "//" lost, the rest typed).
    std::thread::sleep(Duration::from_millis(300));
    type_text(x, "// edited");
    viewer.wait_for(Duration::from_secs(5), "compiled", compiled(true));
    viewer.key(x, "Escape");
    std::thread::sleep(Duration::from_millis(300));
    viewer.press_until(x, "q", "the quit question", is_editor("quit_asked"));
    viewer
}

/// Quitting with unsaved edits: "cancel" keeps the viewer and the edit, "quit without
/// saving" exits, leaves the file as it was and drops the edit's recovery copy (the
/// next viewer, on the same state directory, opens the file's text), "save and quit"
/// writes the edit and exits; both exits with success.
#[test]
fn the_quit_question_cancels_quits_or_saves_and_quits() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    let file = dir.join("one.frag");
    let original = "void main() {\n  gl_FragColor = vec4(0.0, 0.0, 1.0, 1.0);\n}\n";
    std::fs::write(&file, original).unwrap();
    let state = tempfile::tempdir().unwrap();

    let mut viewer = ask_to_quit(&x, dir, state.path());
    let quit = answer(&mut viewer, "quit without saving");
    let cancel = answer(&mut viewer, "cancel");
    viewer.click(&x, &cancel, 0.5);
    viewer.wait_for(Duration::from_secs(5), "the question gone", |e| {
        e["event"] == "widgets"
            && e["widgets"].as_array().is_some_and(|ws| ws.iter().all(|w| w["label"] != "cancel"))
    });
    assert!(viewer.process.0.try_wait().unwrap().is_none(), "cancel: still running");
    assert_eq!(viewer.count(|e| e["event"] == "exit"), 0, "cancel: no exit");
    // Asked again, the edit still unsaved: quit without saving.
    viewer.press_until(&x, "q", "the quit question again", is_editor("quit_asked"));
    let again = answer(&mut viewer, "quit without saving");
    assert_eq!(again["rect"], quit["rect"], "the same question in the same place");
    viewer.click(&x, &again, 0.5);
    assert!(viewer.wait_exit(Duration::from_secs(10)), "quit without saving exits with success");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), original, "quit without saving: the file as it was");

    // Had the recovery copy stayed, this viewer would open the edited text and type a
    // second line after it.
    let mut viewer = ask_to_quit(&x, dir, state.path());
    let save_and_quit = answer(&mut viewer, "save and quit");
    viewer.click(&x, &save_and_quit, 0.5);
    assert!(viewer.wait_exit(Duration::from_secs(10)), "save and quit exits with success");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), format!("{original}// edited"), "saved, then quit");
}
