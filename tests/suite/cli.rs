use std::path::Path;
use std::process::{Command, Output};

use crate::common::{gpu, load_png, root};

fn raysandbox(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raysandbox")).args(args).output().expect("the binary runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// `raysandbox render` writes a PNG of the asked size showing the default scene: sky at
/// the top, an object in the middle, and the same bytes on a second run.
#[test]
fn render_writes_the_default_scene_as_png() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("default.png");
    let out_str = out.to_str().unwrap();
    let result = raysandbox(&["render", "--out", out_str, "--width", "96", "--height", "54"]);
    assert!(result.status.success(), "render failed: {}", stderr(&result));
    let image = load_png(&out);
    assert_eq!(image.dimensions(), (96, 54));
    // Top row: the background [0.30, 0.45, 0.70], sRGB-encoded.
    let sky = image.get_pixel(48, 0).0;
    assert!(sky[2] > sky[1] && sky[1] > sky[0] && sky[2] > 200, "sky pixel {sky:?}");
    // The centre: the green sphere.
    let centre = image.get_pixel(48, 24).0;
    assert!(centre[1] > centre[0] + 40 && centre[1] > centre[2] + 40, "centre pixel {centre:?}");

    let again = dir.path().join("again.png");
    let result = raysandbox(&["render", "--out", again.to_str().unwrap(), "--width", "96", "--height", "54"]);
    assert!(result.status.success());
    assert_eq!(load_png(&again), image, "rendering is deterministic");
}

/// A headless render reaches for no display server. Run where there is none (no
/// `DISPLAY`, `WAYLAND_DISPLAY` or `XDG_RUNTIME_DIR`), it prints its own line and nothing
/// else: no "XDG_RUNTIME_DIR is invalid" from libwayland, reached through Mesa's Vulkan
/// device-select layer when the instance enables the window-system extensions.
#[test]
fn headless_render_prints_nothing_but_its_own_line() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("quiet.png");
    let result = Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args(["render", "--out", out.to_str().unwrap(), "--width", "32"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("RUST_LOG")
        .output()
        .expect("the binary runs");
    assert!(result.status.success(), "{}", stderr(&result));
    assert_eq!(stderr(&result), format!("wrote {} (32x18)\n", out.display()));
}

/// Without --height the height follows the film's aspect ratio (16:9 in default.toml).
#[test]
fn render_derives_the_height_from_the_film() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ref.png");
    let result = raysandbox(&["render", "--reference", "--out", out.to_str().unwrap(), "--width", "64"]);
    assert!(result.status.success(), "{}", stderr(&result));
    assert_eq!(load_png(&out).dimensions(), (64, 36));
}

#[test]
fn bad_arguments_give_clear_errors() {
    let zero = raysandbox(&["render", "--out", "x.png", "--width", "0"]);
    assert_eq!(zero.status.code(), Some(2), "clap's usage error code");
    assert!(stderr(&zero).contains("--width"), "{}", stderr(&zero));

    let no_out = raysandbox(&["render"]);
    assert_eq!(no_out.status.code(), Some(2));
    assert!(stderr(&no_out).contains("--out"), "{}", stderr(&no_out));

    let jpeg = raysandbox(&["render", "--out", "picture.jpg"]);
    assert_eq!(jpeg.status.code(), Some(1));
    assert!(stderr(&jpeg).contains(".png"), "{}", stderr(&jpeg));
    assert!(!Path::new("picture.jpg").exists());
}

#[test]
fn scene_errors_reach_the_user_with_their_location() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("broken.toml");
    std::fs::write(
        &scene,
        "[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n\n[[spheres]]\ncenter = [0, 0, 0]\nradius = -1\n",
    )
    .unwrap();
    let out = dir.path().join("never.png");
    let result = raysandbox(&["render", "--scene", scene.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(1));
    let message = stderr(&result);
    assert!(message.contains("broken.toml:7:10: sphere radius must be positive"), "{message}");
    assert!(!out.exists(), "no image for a broken scene");

    let missing = raysandbox(&["render", "--scene", "no/such/scene.toml", "--out", out.to_str().unwrap()]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(stderr(&missing).contains("no/such/scene.toml"), "{}", stderr(&missing));
}

/// A file that cannot be read is reported with its path and the cause, once: the
/// library's errors put the cause in their message and do not also expose it as a
/// source, which the `{:#}` of `main` would print a second time.
#[test]
fn unreadable_files_are_reported_with_their_cause_once() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nonexist.toml");
    let missing = missing.to_str().unwrap();
    let out = dir.path().join("never.png");
    let out = out.to_str().unwrap();
    let cases: [(&[&str], String); 3] = [
        (&[missing], format!("error: {missing}: cannot read scene file: ")),
        (
            &["render", "--scene", missing, "--out", out],
            format!("error: {missing}: cannot read scene file: "),
        ),
        (&["render", "--shader", missing, "--out", out], format!("error: {missing}: cannot read shader: ")),
    ];
    for (args, expected) in cases {
        let result = raysandbox(args);
        assert_eq!(result.status.code(), Some(1), "{args:?}");
        let message = stderr(&result);
        assert!(message.contains(&expected), "{args:?}: {message}");
        // ENOENT's text differs between systems; its number does not.
        assert_eq!(message.matches("(os error 2)").count(), 1, "{args:?}: the cause once: {message}");
    }
}

/// The examples directory holds the scenes the README promises.
#[test]
fn example_scene_files_exist() {
    for name in crate::common::EXAMPLE_SCENES {
        assert!(root().join("examples/scenes").join(format!("{name}.toml")).exists(), "{name}");
    }
}
