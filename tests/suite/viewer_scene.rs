//! Scene reloads in the viewer under Xvfb, as docs/meshes.md promises them: the BVH is
//! kept when a save changes only the camera, a light or a material (neither built on
//! the loader thread nor uploaded again), and built when a vertex moves.

use std::time::Duration;

use serde_json::Value;

use crate::common::gpu;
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
