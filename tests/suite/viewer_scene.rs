//! Scene reloads in the viewer under Xvfb: every kind of save followed, errors kept
//! beside the last good scene, knobs chosen on the command line surviving, OBJ models
//! watched, a file deleted and written back within the grace; and, as docs/meshes.md
//! promises, the BVH kept when a save changes only the camera, a light or a material
//! (neither built on the loader thread nor uploaded again), built when a vertex moves.

use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common::gpu;
use crate::viewer::{corner, error_pixels, is_event, is_reload, shows};
use crate::xvfb::{Viewer, Xvfb, require_tools};

fn scene(light: f64, color: f64, corner: f64, from_z: f64) -> String {
    format!(
        "[camera]\nfrom = [0.0, 0.5, {from_z}]\nto = [0.0, 0.0, 0.0]\n\
         [materials.floor]\ncolor = [{color}, 0.5, 0.5]\n\
         [[meshes]]\nvertices = [[-2.0, 0.0, -2.0], [2.0, 0.0, -2.0], [2.0, 0.0, 2.0], [{corner}, 0.0, 2.0]]\n\
         indices = [[0, 2, 1], [0, 3, 2]]\nmaterial = \"floor\"\n\
         [[spheres]]\ncenter = [0.0, 0.5, 0.0]\nradius = 0.5\n\
         [[lights]]\ntype = \"point\"\nposition = [2.0, 3.0, 2.0]\nintensity = {light}\n"
    )
}

#[test]
fn the_tree_is_kept_unless_the_geometry_changes() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let path = work.path().join("scene.toml");
    std::fs::write(&path, scene(20.0, 0.5, -2.0, 5.0)).unwrap();
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "320x180", "scene.toml"]);
    let reloaded = |viewer: &mut Viewer| -> Value {
        viewer.wait_for(Duration::from_secs(10), "the scene reload", |e| {
            e["event"] == "reloaded" && e["what"] == "scene"
        })
    };
    for (what, text, tree) in [
        ("a light", scene(30.0, 0.5, -2.0, 5.0), "kept"),
        ("a material", scene(30.0, 0.8, -2.0, 5.0), "kept"),
        ("the camera", scene(30.0, 0.8, -2.0, 6.0), "kept"),
        ("a vertex", scene(30.0, 0.8, -1.5, 6.0), "built"),
    ] {
        std::fs::write(&path, text).unwrap();
        let event = reloaded(&mut viewer);
        assert_eq!(event["tree"], tree, "a save that changes {what}: {event}");
    }
    viewer.quit(&x);
}

/// The scene file reloads too: a shader that shows the scene's background follows
/// edits of `background`; a broken scene keeps the old one with the error overlay and a
/// located event, and fixing it restores.
#[test]
fn viewer_reloads_the_scene() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    std::fs::write(
        work.path().join("background.wgsl"),
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    return vec4<f32>(frame.background, 1.0);\n}\n",
    )
    .unwrap();
    let scene = work.path().join("scene.toml");
    let write_scene = |background: &str, radius: &str| {
        std::fs::write(
            &scene,
            format!("background = {background}\n[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n[[spheres]]\ncenter = [0, 0, 0]\nradius = {radius}\n"),
        )
        .unwrap()
    };
    write_scene("[1.0, 0.0, 0.0]", "1.0");
    let mut viewer =
        Viewer::start(&x, work.path(), &["--size", "480x270", "--shader", "background.wgsl", "scene.toml"]);
    let window = viewer.window.clone();
    let shot = work.path().join("shot.png");
    x.wait_for_screen(&window, &shot, Duration::from_secs(10), "red", shows([255, 0, 0]));

    write_scene("[0.0, 1.0, 0.0]", "1.0");
    viewer.wait_for(Duration::from_secs(5), "the scene reload", is_reload("scene"));
    x.wait_for_screen(&window, &shot, Duration::from_secs(2), "green after the edit", shows([0, 255, 0]));

    write_scene("[0.0, 0.0, 1.0]", "-1.0");
    let failed = viewer.wait_for(Duration::from_secs(5), "reload_failed", is_event("reload_failed"));
    assert_eq!((failed["what"].as_str(), failed["line"].as_u64()), (Some("scene"), Some(7)), "{failed}");
    let broken = x.wait_for_screen(&window, &shot, Duration::from_secs(5), "the error overlay", |img| {
        error_pixels(img) > 50
    });
    assert_eq!(corner(&broken), [0, 255, 0], "the previous scene keeps drawing");

    write_scene("[0.0, 0.0, 1.0]", "1.0");
    x.wait_for_screen(&window, &shot, Duration::from_secs(5), "blue, no overlay", |img| {
        corner(img) == [0, 0, 255] && error_pixels(img) == 0
    });
    viewer.quit(&x);
}

/// Knobs given on the command line survive a reload of the scene file, while a knob the
/// user did not set follows the file's edited `[render]` table.
#[test]
fn viewer_keeps_chosen_knobs_when_the_scene_reloads() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let scene = work.path().join("scene.toml");
    let write_scene = |triangle: &str| {
        std::fs::write(
            &scene,
            format!("[render]\nsphere = \"lecture\"\ntriangle = \"{triangle}\"\n[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n[[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\n"),
        )
        .unwrap()
    };
    write_scene("cramer");
    let mut viewer =
        Viewer::start(&x, work.path(), &["--size", "320x180", "--sphere", "stable", "scene.toml"]);
    let accuracy = |e: &Value| (e["accuracy"]["sphere"].clone(), e["accuracy"]["triangle"].clone());
    let first = viewer.wait_for(Duration::from_secs(10), "a trace", is_event("trace"));
    assert_eq!(accuracy(&first), ("stable".into(), "cramer".into()), "{first}");
    write_scene("watertight");
    viewer.wait_for(Duration::from_secs(5), "the scene reload", is_reload("scene"));
    let after = viewer.wait_for(Duration::from_secs(10), "a trace after the reload", is_event("trace"));
    assert_eq!(accuracy(&after), ("stable".into(), "watertight".into()), "{after}");
    viewer.quit(&x);
}

/// Reload semantics docs/editing.md states, through the event stream: a save that leaves the
/// text unchanged rebuilds nothing; an edit of the camera in the file moves the view
/// there (the next trace's focus distance is the new `|from - to|`) after exactly one
/// reload, within a second; deleting the file and recreating it at once (inside the
/// 0.5 s grace) is one reload and no error.
#[test]
fn viewer_follows_scene_saves_as_documented() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let scene = work.path().join("scene.toml");
    let text = |z: f64| {
        format!(
            "[camera]\nfrom = [0, 0, {z}]\nto = [0, 0, 0]\n[[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\n"
        )
    };
    std::fs::write(&scene, text(5.0)).unwrap();
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "320x180", "scene.toml"]);
    let first = viewer.wait_for(Duration::from_secs(10), "a trace", is_event("trace"));
    assert!((first["focus"].as_f64().unwrap() - 5.0).abs() < 1e-9, "{first}");
    let reloads =
        |viewer: &mut Viewer| viewer.count(|e| e["event"] == "reloaded" || e["event"] == "reload_failed");

    std::fs::write(&scene, text(5.0)).unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    assert_eq!(reloads(&mut viewer), 0, "an unchanged save rebuilt the scene");

    let saved = Instant::now();
    std::fs::write(&scene, text(8.0)).unwrap();
    let moved = viewer.wait_for(Duration::from_secs(5), "a trace from the new camera", |e| {
        e["event"] == "trace" && (e["focus"].as_f64().unwrap() - 8.0).abs() < 1e-9
    });
    assert!(
        saved.elapsed() < Duration::from_secs(1),
        "the edited camera drew after {:?}: {moved}",
        saved.elapsed()
    );
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(reloads(&mut viewer), 1, "one save, one reload");

    // Deleted, gone for 200 ms (past the watcher's 30 ms debounce: the viewer sees the
    // file missing), then written back: within the 0.5 s grace, no error.
    std::fs::remove_file(&scene).unwrap();
    std::thread::sleep(Duration::from_millis(200));
    std::fs::write(&scene, text(6.0)).unwrap();
    viewer.wait_for(Duration::from_secs(5), "a trace after the recreation", |e| {
        e["event"] == "trace" && (e["focus"].as_f64().unwrap() - 6.0).abs() < 1e-9
    });
    std::thread::sleep(Duration::from_millis(800));
    assert_eq!(viewer.count(is_event("reload_failed")), 0, "a vanished-and-recreated file is not an error");
    viewer.quit(&x);
}

/// The scene's implicit function is watched with the scene file: saving its WGSL file
/// reloads the scene (and the shader the function is spliced into); a broken function is
/// a `reload_failed` event whose message is at the WGSL file's own line and column, and
/// the previous scene keeps drawing; fixing it reloads again.
#[test]
fn viewer_reloads_the_scene_when_its_implicit_function_is_saved() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let function = work.path().join("f.wgsl");
    let write_function = |radius: &str| {
        std::fs::write(
            &function,
            format!("fn f(p: vec3<f32>) -> f32 {{\n    return length(p) - {radius};\n}}\n"),
        )
        .unwrap();
    };
    write_function("0.5");
    std::fs::write(
        work.path().join("scene.toml"),
        "[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n\n[[implicits]]\nfile = \"f.wgsl\"\n\
         min = [-1, -1, -1]\nmax = [1, 1, 1]\nlipschitz = 1.0\n",
    )
    .unwrap();
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "320x180", "scene.toml"]);
    viewer.wait_for(Duration::from_secs(10), "a trace", is_event("trace"));
    write_function("0.7");
    let reloaded = viewer.wait_for(Duration::from_secs(10), "the scene reload", is_reload("scene"));
    assert!(reloaded["file"].as_str().unwrap().ends_with("scene.toml"), "{reloaded}");
    viewer.wait_for(Duration::from_secs(10), "a trace after the reload", is_event("trace"));
    std::fs::write(&function, "fn f(p: vec3<f32>) -> f32 {\n    return lenght(p) - 0.7;\n}\n").unwrap();
    let failed = viewer.wait_for(Duration::from_secs(5), "reload_failed", is_event("reload_failed"));
    assert_eq!(failed["what"].as_str(), Some("scene"), "{failed}");
    assert!(failed["message"].as_str().unwrap().contains("f.wgsl:2:12: "), "{failed}");
    write_function("0.6");
    viewer.wait_for(Duration::from_secs(10), "the reload after the fix", is_reload("scene"));
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(viewer.count(is_reload("scene")), 0, "one reload per save, not more");
    viewer.quit(&x);
}

/// The scene's OBJ model is watched with the scene file (loaded on the loader thread):
/// saving the model reloads the scene once; a broken model is a `reload_failed` event at
/// the scene file's `obj` line whose message names the model's own line, and the
/// previous scene keeps drawing; fixing the model reloads again.
#[test]
fn viewer_reloads_the_scene_when_its_obj_model_is_saved() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let model = work.path().join("model.obj");
    let write_model = |x: &str| {
        std::fs::write(&model, format!("v -1 -1 0\nv 1 -1 0\nv {x} 1 0\nf 1 2 3\n")).unwrap();
    };
    write_model("0");
    std::fs::write(
        work.path().join("scene.toml"),
        "[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n\n[[meshes]]\nobj = \"model.obj\"\n",
    )
    .unwrap();
    let mut viewer = Viewer::start(&x, work.path(), &["--size", "320x180", "scene.toml"]);
    viewer.wait_for(Duration::from_secs(10), "a trace", is_event("trace"));
    write_model("0.5");
    let reloaded = viewer.wait_for(Duration::from_secs(5), "the scene reload", is_reload("scene"));
    assert!(reloaded["file"].as_str().unwrap().ends_with("scene.toml"), "{reloaded}");
    viewer.wait_for(Duration::from_secs(10), "a trace after the reload", is_event("trace"));
    std::fs::write(&model, "v -1 -1 0\nv 1 -1 0\nv 0 one 0\nf 1 2 3\n").unwrap();
    let failed = viewer.wait_for(Duration::from_secs(5), "reload_failed", is_event("reload_failed"));
    assert_eq!((failed["what"].as_str(), failed["line"].as_u64()), (Some("scene"), Some(6)), "{failed}");
    assert!(failed["message"].as_str().unwrap().contains("model.obj:3: "), "{failed}");
    write_model("-0.5");
    viewer.wait_for(Duration::from_secs(5), "the reload after the fix", is_reload("scene"));
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(viewer.count(is_reload("scene")), 0, "one reload per save, not more");
    viewer.quit(&x);
}
