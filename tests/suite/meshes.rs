//! `[[meshes]] obj = "..."` in scene files: models placed by scale, rotate and translate,
//! coloured by the scene or the `.mtl`, and every error located both in the scene file
//! (the `obj` key's line) and in the OBJ (its path and line).

use std::path::Path;

use glam::DVec3;
use raysandbox::scene::{DEFAULT_COLOR, Scene, SceneError, SceneErrorKind};

const CAMERA: &str = "[camera]\nfrom = [0.0, 0.0, 10.0]\nto = [0.0, 0.0, 0.0]\n\n";

/// A unit square given as one quad face with one normal, coloured by a red `.mtl`.
const QUAD_OBJ: &str =
    "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nusemtl red\nf 1//1 2//1 3//1 4//1\n";

fn scene_in(dir: &Path, body: &str) -> Result<Scene, SceneError> {
    std::fs::write(dir.join("quad.obj"), QUAD_OBJ).unwrap();
    std::fs::write(dir.join("quad.mtl"), "newmtl red\nKd 0.9 0.1 0.1\n").unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, format!("{CAMERA}{body}")).unwrap();
    raysandbox::loader::load(&path)
}

/// Writes `obj_text` as `obj_name` and a scene of one mesh of it (plus `extra` keys)
/// in `dir`, and loads the scene.
fn obj_scene(dir: &Path, obj_name: &str, obj_text: &str, extra: &str) -> Result<Scene, SceneError> {
    std::fs::write(dir.join(obj_name), obj_text).unwrap();
    let path = dir.join("one-mesh.toml");
    std::fs::write(&path, format!("{CAMERA}[[meshes]]\nobj = \"{obj_name}\"\n{extra}")).unwrap();
    raysandbox::loader::load(&path)
}

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12
}

#[test]
fn an_obj_mesh_is_scaled_then_rotated_then_translated() {
    let dir = tempfile::tempdir().unwrap();
    let body = "[[meshes]]\nobj = \"quad.obj\"\nscale = [2.0, 3.0, 1.0]\nrotate = [0.0, 0.0, 90.0]\ntranslate = [10.0, 0.0, 0.0]\n";
    let scene = scene_in(dir.path(), body).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.triangles.len(), 2, "the quad is two triangles");
    assert_eq!(scene.models, vec![dir.path().join("quad.obj")]);
    // (1, 1, 0) scales to (2, 3, 0), turns 90 degrees about z to (-3, 2, 0), moves to (7, 2, 0).
    let corners: Vec<DVec3> = scene.triangles.iter().flat_map(|t| t.vertices).collect();
    assert!(corners.iter().any(|&p| close(p, DVec3::new(7.0, 2.0, 0.0))), "{corners:?}");
    assert!(
        corners.iter().any(|&p| close(p, DVec3::new(10.0, 2.0, 0.0))),
        "(1, 0, 0) -> (10, 2, 0): {corners:?}"
    );
    // The normal (0, 0, 1) stays (0, 0, 1) under a rotation about z and any x/y scale.
    let normals = scene.triangles[0].normals.expect("the file gives normals");
    assert!(normals.iter().all(|&n| close(n, DVec3::Z)), "{normals:?}");
    // No `color` or `material`: the .mtl's Kd.
    let material = &scene.materials[scene.triangles[0].material as usize];
    assert_eq!(material.color, DVec3::new(0.9, 0.1, 0.1));
}

#[test]
fn normals_follow_a_non_uniform_scale_by_the_inverse_transpose() {
    let dir = tempfile::tempdir().unwrap();
    let slope = "v 0 0 0\nv 1 0 0\nv 0 1 1\nvn 0 -0.70710678 0.70710678\nf 1//1 2//1 3//1\n";
    let scene = obj_scene(dir.path(), "slope.obj", slope, "scale = [1.0, 1.0, 2.0]\n")
        .unwrap_or_else(|e| panic!("{e}"));
    let t = scene.triangles[0];
    let geometric = (t.vertices[1] - t.vertices[0]).cross(t.vertices[2] - t.vertices[0]).normalize();
    let shading = t.normals.unwrap()[0];
    assert!(close(shading, geometric), "shading {shading} against the scaled surface's normal {geometric}");
}

#[test]
fn the_scene_colour_wins_over_the_mtl_and_grey_is_the_last_resort() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_in(dir.path(), "[[meshes]]\nobj = \"quad.obj\"\ncolor = [0.1, 0.2, 0.3]\n").unwrap();
    assert_eq!(scene.materials[scene.triangles[0].material as usize].color, DVec3::new(0.1, 0.2, 0.3));
    let named = scene_in(
        dir.path(),
        "[materials.steel]\ntype = \"mirror\"\n\n[[meshes]]\nobj = \"quad.obj\"\nmaterial = \"steel\"\n",
    )
    .unwrap();
    assert_eq!(named.materials[named.triangles[1].material as usize].name.as_deref(), Some("steel"));
    // A missing .mtl is no error: the faces take the default grey.
    let bare_obj = "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n";
    let bare = obj_scene(dir.path(), "bare.obj", bare_obj, "").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(bare.materials[bare.triangles[0].material as usize].color, DEFAULT_COLOR);
    assert!(bare.triangles[0].normals.is_none(), "no normals in the file: flat shading");
}

/// A `.mtl` colour below zero is refused, at the scene's `obj` key.
#[test]
fn a_negative_kd_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("neg.mtl"), "newmtl neg\nKd 0.5 -0.25 0.5\n").unwrap();
    let neg = "mtllib neg.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl neg\nf 1 2 3\n";
    let e = obj_scene(dir.path(), "neg.obj", neg, "").unwrap_err();
    assert!(e.to_string().contains("model Kd colour"), "{e}");
    assert!(
        matches!(e.kind(), Some(SceneErrorKind::NegativeColor { value, .. }) if *value == -0.25),
        "{e:?}"
    );
    assert_eq!(e.location().unwrap().line, 6, "{e}");
}

/// The scene file's line and column of the `obj` key, and the OBJ's own path and line.
#[test]
fn obj_errors_name_the_scene_line_and_the_obj_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("broken.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 zero\nf 1 2 3\n").unwrap();
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, format!("{CAMERA}[[meshes]]\nobj = \"broken.obj\"\n")).unwrap();
    let e = raysandbox::loader::load(&path).unwrap_err();
    let at = e.location().expect("located in the scene file");
    assert_eq!((at.line, at.column), (6, 7), "{e}");
    let message = e.to_string();
    let obj = dir.path().join("broken.obj");
    assert!(message.contains(&format!("{}:3: ", obj.display())), "the OBJ's path and line: {message}");
    assert!(matches!(e.kind(), Some(SceneErrorKind::Obj(o)) if o.line == Some(3)), "{e:?}");

    std::fs::write(&path, format!("{CAMERA}[[meshes]]\nobj = \"missing.obj\"\n")).unwrap();
    let e = raysandbox::loader::load(&path).unwrap_err();
    assert_eq!(e.location().unwrap().line, 6, "{e}");
    assert!(e.to_string().contains("missing.obj: cannot read model"), "{e}");
}

#[test]
fn a_mesh_gives_obj_or_inline_triangles_and_a_usable_scale() {
    let dir = tempfile::tempdir().unwrap();
    let both = "[[meshes]]\nobj = \"quad.obj\"\nvertices = [[0.0, 0.0, 0.0]]\nindices = []\n";
    let e = scene_in(dir.path(), both).unwrap_err();
    assert_eq!(e.location().unwrap().line, 6, "{e}");
    assert!(e.to_string().contains("either `obj` or inline"), "{e}");
    // Any inline key with `obj` is both: indices alone, normals alone.
    for inline_key in ["indices = [[0, 1, 2]]\n", "normals = [[0.0, 0.0, 1.0]]\n"] {
        let e = scene_in(dir.path(), &format!("[[meshes]]\nobj = \"quad.obj\"\n{inline_key}")).unwrap_err();
        assert!(e.to_string().contains("either `obj` or inline"), "{inline_key}: {e}");
    }
    // Neither, or half of an inline mesh (vertices without indices would be no triangles
    // at all; indices without vertices, indices into nothing).
    let neither = "[[meshes]]\ncolor = [1.0, 1.0, 1.0]\n";
    let vertices_only = "[[meshes]]\nvertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\n";
    let indices_only = "[[meshes]]\nindices = [[0, 1, 2]]\n";
    for half in [neither, vertices_only, indices_only] {
        let e = scene_in(dir.path(), half).unwrap_err();
        assert!(e.to_string().contains("a mesh needs"), "{half}: {e}");
        assert_eq!(e.location().unwrap().line, 5, "at the mesh's table: {e}");
    }
    let flat = "[[meshes]]\nobj = \"quad.obj\"\nscale = [1.0, 0.0, 1.0]\n";
    let e = scene_in(dir.path(), flat).unwrap_err();
    assert_eq!(e.location().unwrap().line, 7, "{e}");
    // Inline meshes take the placement too.
    let inline = "[[meshes]]\nvertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\nindices = [[0, 1, 2]]\ntranslate = [0.0, 0.0, -5.0]\n";
    let scene = scene_in(dir.path(), inline).unwrap();
    assert_eq!(scene.triangles[0].vertices[1], DVec3::new(1.0, 0.0, -5.0));
}

/// The checked-in example model is what raysandbox generates (examples/models/README.md).
#[test]
fn the_example_knot_is_the_generated_one() {
    let dir = crate::common::root().join("examples/models");
    let (segments, sides) = raysandbox::fixtures::TORUS_KNOT_SIZE;
    let obj = std::fs::read_to_string(dir.join("knot.obj")).unwrap();
    assert!(
        obj == raysandbox::fixtures::torus_knot_obj(segments, sides),
        "run `cargo run --example make_models`"
    );
    assert_eq!(std::fs::read_to_string(dir.join("knot.mtl")).unwrap(), raysandbox::fixtures::TORUS_KNOT_MTL);
    assert!(obj.len() < 1 << 20, "under 1 MB: {} bytes", obj.len());
}
