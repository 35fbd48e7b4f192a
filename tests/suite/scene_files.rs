use raysandbox::camera::CameraError;
use raysandbox::scene::{DEFAULT_SCENE_SOURCE, MaterialKind, SceneError, SceneErrorKind};

use crate::common::{EXAMPLE_SCENES, example_scene, root};

const HEADER: &str = "[camera]\nfrom = [0.0, 0.0, 10.0]\nto = [0.0, 0.0, 0.0]\n";

/// Parses `HEADER` + `body` and returns the error, which must exist.
fn error_of(body: &str) -> SceneError {
    let source = format!("{HEADER}{body}");
    match raysandbox::loader::from_toml(&source, "test.toml") {
        Ok(_) => panic!("expected an error for:\n{source}"),
        Err(e) => e,
    }
}

/// The error's line and column, and a check that its message shows them and the line.
fn located(error: &SceneError) -> (usize, usize) {
    let at = error.location().expect("an error inside the file has a location");
    let message = error.to_string();
    assert!(message.starts_with(&format!("test.toml:{}:{}: ", at.line, at.column)), "{message}");
    assert!(message.contains(&at.source_line), "message shows the source line: {message}");
    assert!(message.contains('^'), "message has a caret: {message}");
    (at.line, at.column)
}

#[test]
fn every_example_scene_parses() {
    for name in EXAMPLE_SCENES {
        let scene = example_scene(name);
        assert!(!scene.is_empty(), "{name} has objects");
    }
}

/// The built-in scene is Whitted's image, as the README says: a glass sphere and a
/// mirror sphere over a checkered floor, the scene of examples/scenes/whitted.toml
/// (embedded, and the same as the file on disk); the diffuse scene is default.toml's.
#[test]
fn builtin_scene_is_whitteds_image() {
    let scene = raysandbox::loader::builtin();
    let kind = |m: u32| scene.materials[m as usize].kind;
    let kinds: Vec<MaterialKind> = scene.spheres.iter().map(|s| kind(s.material)).collect();
    assert!(kinds.contains(&MaterialKind::Glass) && kinds.contains(&MaterialKind::Mirror), "{kinds:?}");
    assert!(scene.materials.iter().any(|m| m.checker.is_some()), "a checkered floor");
    assert_eq!(scene, example_scene("whitted"));
    let shipped = std::fs::read_to_string(root().join("examples/scenes/whitted.toml")).unwrap();
    assert_eq!(shipped, DEFAULT_SCENE_SOURCE, "the embedded text is the file's");
    let diffuse = raysandbox::loader::diffuse();
    assert!(diffuse.materials.iter().all(|m| m.kind == MaterialKind::Diffuse), "no mirrors or glass");
    assert_eq!(diffuse, example_scene("default"));
}

#[test]
fn the_issue_example_is_accepted_with_its_meanings() {
    let source = r#"
background = [0.0, 1.0, 0.0]

[camera]
from = [0.0, 0.0, 10.0]
to   = [0.0, 0.0, 0.0]
up   = [0.0, 1.0, 0.0]

[film]
width = 1.0
height = 0.5625
distance = 1.0

[[spheres]]
center = [0.0, 0.0, 0.0]
radius = 1.0
color = [1.0, 1.0, 1.0]

[[triangles]]
vertices = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]]
normals  = [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]
color = [1.0, 0.5, 0.2]
"#;
    let scene = raysandbox::loader::from_toml(source, "issue.toml").unwrap();
    assert_eq!(scene.background.to_array(), [0.0, 1.0, 0.0]);
    assert_eq!(scene.camera.film.height, 0.5625);
    assert_eq!(scene.spheres[0].radius, 1.0);
    assert_eq!(scene.materials[scene.spheres[0].material as usize].color.to_array(), [1.0, 1.0, 1.0]);
    let triangle = &scene.triangles[0];
    assert_eq!(triangle.vertices[2].to_array(), [0.0, 1.0, 0.0]);
    assert_eq!(triangle.normals.unwrap()[0].to_array(), [0.0, 0.0, 1.0]);
    assert_eq!(scene.materials[triangle.material as usize].color.to_array(), [1.0, 0.5, 0.2]);
}

#[test]
fn mesh_indices_become_triangles() {
    let scene = raysandbox::loader::from_toml(
        &format!(
            "{HEADER}[[meshes]]\nvertices = [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]\nindices = [[0,1,2],[0,2,3]]\n\
             normals = [[0,0,2],[0,0,1],[0,0,1],[0,0,1]]\ncolor = [0.5, 0.5, 0.5]\n"
        ),
        "mesh.toml",
    )
    .unwrap();
    assert_eq!(scene.triangles.len(), 2);
    assert_eq!(scene.triangles[1].vertices[2].to_array(), [0.0, 1.0, 0.0]);
    assert_eq!(scene.triangles[0].normals.unwrap()[0].to_array(), [0.0, 0.0, 1.0], "normals are normalised");
    assert_eq!(scene.triangles[0].material, scene.triangles[1].material);
}

#[test]
fn toml_syntax_error_is_located() {
    // TOML arrays may span lines, so the parser notices the missing `]` at `radius`.
    let e = error_of("[[spheres]]\ncenter = [0, 0, 0\nradius = 1\n");
    assert!(matches!(e.kind(), Some(SceneErrorKind::Parse(_))), "{e}");
    assert_eq!(located(&e), (6, 1));
    let e = error_of("[[spheres]]\ncenter = [0, 0, 0]\nradius = = 1\n");
    assert_eq!(located(&e), (6, 10));
}

#[test]
fn unknown_key_is_located_at_the_key() {
    let e = error_of("[[spheres]]\ncenter = [0, 0, 0]\nradiuss = 1.0\n");
    assert_eq!(located(&e), (6, 1));
    assert!(e.to_string().contains("radiuss"), "{e}");
}

#[test]
fn unknown_top_level_table_is_located() {
    let e = error_of("[[sphere]]\ncenter = [0, 0, 0]\nradius = 1.0\n");
    assert_eq!(located(&e).0, 4);
    assert!(e.to_string().contains("sphere"), "{e}");
}

#[test]
fn missing_field_is_located_at_its_table() {
    let e = error_of("\n[[spheres]]\ncenter = [0, 0, 0]\ncolor = [1, 1, 1]\n");
    let (line, _) = located(&e);
    assert!((5..=7).contains(&line), "points into the sphere's table, got line {line}: {e}");
    assert!(e.to_string().contains("radius"), "{e}");
}

#[test]
fn missing_camera_is_an_error() {
    let e = raysandbox::loader::from_toml("[[spheres]]\ncenter = [0, 0, 0]\nradius = 1\n", "test.toml")
        .unwrap_err();
    assert!(e.to_string().contains("camera"), "{e}");
    located(&e);
}

#[test]
fn wrong_type_is_located() {
    let e = error_of("[[spheres]]\ncenter = [0, 0, 0]\nradius = \"big\"\n");
    assert_eq!(located(&e), (6, 10));
}

#[test]
fn negative_and_zero_radius_are_rejected_at_the_value() {
    for (radius, value) in [("-2.5", -2.5), ("0", 0.0), ("0.0", 0.0)] {
        let e = error_of(&format!("[[spheres]]\ncenter = [0, 0, 0]\nradius = {radius}\n"));
        assert_eq!(e.kind(), Some(&SceneErrorKind::NonPositiveRadius(value)), "{e}");
        assert_eq!(located(&e), (6, 10));
    }
}

#[test]
fn nan_and_infinite_coordinates_are_rejected_at_the_value() {
    for bad in ["nan", "inf", "-inf"] {
        let e = error_of(&format!("[[spheres]]\ncenter = [0.0, {bad}, 0.0]\nradius = 1\n"));
        assert!(matches!(e.kind(), Some(SceneErrorKind::NonFinite { .. })), "{e}");
        assert_eq!(located(&e), (5, 10));
    }
    let e = error_of("[[triangles]]\nvertices = [[0, 0, 0], [1, 0, 0], [0, nan, 0]]\n");
    assert_eq!(located(&e), (5, 35));
    let e = error_of("[[spheres]]\ncenter = [0, 0, 0]\nradius = nan\n");
    assert!(matches!(e.kind(), Some(SceneErrorKind::NonFinite { .. })), "{e}");
}

#[test]
fn coordinates_beyond_f32_are_rejected() {
    let e = error_of("[[spheres]]\ncenter = [1e39, 0, 0]\nradius = 1\n");
    assert!(matches!(e.kind(), Some(SceneErrorKind::OutOfRange { .. })), "{e}");
    assert_eq!(located(&e), (5, 10));
    // The largest f32 fits; the next f64 above it does not.
    let largest = f64::from(f32::MAX);
    let fits = format!("{HEADER}[[spheres]]\ncenter = [{largest:e}, 0, 0]\nradius = 1\n");
    assert!(raysandbox::loader::from_toml(&fits, "s.toml").is_ok(), "{fits}");
    let above = f64::from_bits(largest.to_bits() + 1);
    let e = error_of(&format!("[[spheres]]\ncenter = [{above:e}, 0, 0]\nradius = 1\n"));
    assert!(matches!(e.kind(), Some(SceneErrorKind::OutOfRange { .. })), "{e}");
}

#[test]
fn mesh_index_out_of_range_is_located_at_the_index() {
    let e = error_of(
        "[[meshes]]\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\nindices = [[0, 1, 2], [0, 3, 1]]\n",
    );
    assert_eq!(e.kind(), Some(&SceneErrorKind::IndexOutOfRange { index: 3, vertex_count: 3 }), "{e}");
    assert_eq!(located(&e), (6, 27));
    let e = error_of("[[meshes]]\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\nindices = [[0, -1, 2]]\n");
    assert!(matches!(e.kind(), Some(SceneErrorKind::IndexOutOfRange { index: -1, .. })), "{e}");
}

#[test]
fn mesh_normal_count_must_match() {
    let e = error_of(
        "[[meshes]]\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\nindices = [[0, 1, 2]]\nnormals = [[0, 0, 1]]\n",
    );
    assert!(matches!(e.kind(), Some(SceneErrorKind::NormalCountMismatch { .. })), "{e}");
    assert_eq!(located(&e).0, 7);
}

#[test]
fn unknown_material_and_color_with_material_are_errors() {
    let e = error_of("[[spheres]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"gold\"\n");
    assert!(matches!(e.kind(), Some(SceneErrorKind::UnknownMaterial { .. })), "{e}");
    assert_eq!(located(&e), (7, 12));
    let e = error_of(
        "[materials.gold]\ncolor = [1, 0.8, 0]\n[[spheres]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"gold\"\ncolor = [1, 1, 1]\n",
    );
    assert_eq!(e.kind(), Some(&SceneErrorKind::ColorAndMaterial), "{e}");
}

#[test]
fn negative_color_is_an_error() {
    let e = error_of("[[spheres]]\ncenter = [0, 0, 0]\nradius = 1\ncolor = [1, -0.5, 0]\n");
    assert!(matches!(e.kind(), Some(SceneErrorKind::NegativeColor { .. })), "{e}");
    assert_eq!(located(&e), (7, 9));
}

#[test]
fn light_fields_must_fit_the_light_type() {
    let e = error_of("[[lights]]\ntype = \"point\"\ndirection = [0, -1, 0]\n");
    assert!(matches!(e.kind(), Some(SceneErrorKind::LightFields(_))), "{e}");
    assert_eq!(located(&e).0, 6);
    let e = error_of("[[lights]]\ntype = \"directional\"\n");
    assert!(matches!(e.kind(), Some(SceneErrorKind::LightFields(_))), "{e}");
    let e = error_of("[[lights]]\ntype = \"spot\"\nposition = [0, 1, 0]\n");
    assert!(e.to_string().contains("spot"), "{e}");
    assert_eq!(located(&e).0, 5);
}

#[test]
fn a_light_intensity_may_be_zero_but_not_negative() {
    let light = |intensity: &str| {
        format!("[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nintensity = {intensity}\n")
    };
    let e = error_of(&light("-0.5"));
    assert!(matches!(e.kind(), Some(SceneErrorKind::NegativeColor { what: "light intensity", .. })), "{e}");
    assert_eq!(located(&e), (7, 13));
    let dark = raysandbox::loader::from_toml(&format!("{HEADER}{}", light("0.0")), "test.toml")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(dark.lights[0].intensity, 0.0);
}

#[test]
fn degenerate_cameras_are_load_time_errors() {
    let camera = |from: &str, up: &str| format!("[camera]\nfrom = {from}\nto = [0, 0, 0]\nup = {up}\n");
    let cases = [
        (camera("[0, 0, 0]", "[0, 1, 0]"), 3, "from"),
        (camera("[0, 0, 5]", "[0, 0, 0]"), 4, "zero"),
        (camera("[0, 5, 0]", "[0, 1, 0]"), 4, "parallel"),
        (camera("[0, 5, 0]", "[0, -3, 0]"), 4, "parallel"),
    ];
    for (source, line, word) in cases {
        let e = raysandbox::loader::from_toml(&source, "test.toml").unwrap_err();
        assert!(matches!(e.kind(), Some(SceneErrorKind::Camera(_))), "{e}");
        assert_eq!(located(&e).0, line, "{e}");
        assert!(e.to_string().contains(word), "{e}");
    }
    let e = raysandbox::loader::from_toml(
        &format!("{HEADER}[film]\nwidth = 0\nheight = 1\ndistance = 1\n"),
        "test.toml",
    )
    .unwrap_err();
    assert!(matches!(e.kind(), Some(SceneErrorKind::NotPositive { .. })), "{e}");
    assert_eq!(located(&e), (5, 9));
    assert!(matches!(
        raysandbox::loader::from_toml(&camera("[0, 0, 0]", "[0, 1, 0]"), "t").unwrap_err().kind(),
        Some(SceneErrorKind::Camera(CameraError::FromEqualsTo(_)))
    ));
}

/// `[camera] aperture` must be finite and zero or positive, `focus` finite and positive;
/// each error points at the value (line 4, column 12 for `aperture = `, 9 for `focus = `).
#[test]
fn bad_lens_values_are_located_at_the_value() {
    let cases = [
        ("aperture = -0.5\n", (4, 12), "aperture"),
        ("aperture = nan\n", (4, 12), "aperture"),
        ("aperture = inf\n", (4, 12), "aperture"),
        ("focus = 0.0\n", (4, 9), "focus"),
        ("focus = -2\n", (4, 9), "focus"),
        ("focus = nan\n", (4, 9), "focus"),
        ("focus = -inf\n", (4, 9), "focus"),
    ];
    for (line, at, word) in cases {
        let e = error_of(line);
        assert!(
            matches!(
                e.kind(),
                Some(
                    SceneErrorKind::Negative { .. }
                        | SceneErrorKind::NotPositive { .. }
                        | SceneErrorKind::NonFinite { .. }
                )
            ),
            "{line}: {e}"
        );
        assert_eq!(located(&e), at, "{line}: {e}");
        assert!(e.to_string().contains(word), "{e}");
    }
    // Valid lenses load, and only an aperture compiles the lens code in.
    let lens =
        raysandbox::loader::from_toml(&format!("{HEADER}aperture = 0.05\nfocus = 6.0\n"), "t").unwrap();
    assert_eq!(lens.camera.lens, raysandbox::camera::Lens { aperture: 0.05, focus: Some(6.0) });
    assert!(lens.accuracy.lens);
    let pinhole =
        raysandbox::loader::from_toml(&format!("{HEADER}aperture = 0\nfocus = 6.0\n"), "t").unwrap();
    assert!(!pinhole.accuracy.lens && pinhole.camera.lens.is_pinhole());
    assert_eq!(raysandbox::loader::from_toml(HEADER, "t").unwrap().camera.focus_distance(), 10.0);
}

#[test]
fn unreadable_file_names_the_path() {
    let path = root().join("examples/scenes/does-not-exist.toml");
    let e = raysandbox::loader::load(&path).unwrap_err();
    assert!(matches!(e, SceneError::Read { .. }));
    assert!(e.to_string().contains("does-not-exist.toml"), "{e}");
}

/// A scene path must name a regular file of at most 16 MiB: a directory, a device such as
/// `/dev/zero` (which never ends) and an oversized file are read errors that name the
/// path and say why, at once and without reading the whole thing.
#[test]
fn scene_files_must_be_regular_files_under_the_size_limit() {
    use raysandbox::scene::MAX_SCENE_FILE_BYTES;
    let dir = tempfile::tempdir().unwrap();
    let refused = |path: &std::path::Path, why: &str| {
        let e = raysandbox::loader::load(path).unwrap_err();
        assert!(matches!(e, SceneError::Read { .. }), "{e}");
        let message = e.to_string();
        assert!(message.starts_with(&format!("{}: cannot read scene file: ", path.display())), "{message}");
        assert!(message.contains(why), "{message}");
    };
    refused(dir.path(), "is a directory");
    #[cfg(unix)]
    refused(std::path::Path::new("/dev/zero"), "not a regular file");
    let big = dir.path().join("big.toml");
    // Sparse: the size is what counts, no 16 MiB are written.
    std::fs::File::create(&big).unwrap().set_len(MAX_SCENE_FILE_BYTES + 1).unwrap();
    refused(&big, "16 MiB");
    let just_fits = dir.path().join("fits.toml");
    let mut text = DEFAULT_SCENE_SOURCE.to_string();
    text.push_str(&"#".repeat(MAX_SCENE_FILE_BYTES as usize - text.len()));
    std::fs::write(&just_fits, text).unwrap();
    raysandbox::loader::load(&just_fits).unwrap_or_else(|e| panic!("a file of exactly the limit loads: {e}"));
}

/// No input makes the parser panic: every prefix of the default scene, and copies with
/// single characters replaced by troublesome ones, parse or fail cleanly, and every
/// failure inside the file has a location within it.
#[test]
fn truncated_and_mangled_scenes_never_panic() {
    let source = DEFAULT_SCENE_SOURCE;
    let lines = source.lines().count() + 1;
    let check = |text: &str| {
        if let Err(e) = raysandbox::loader::from_toml(text, "fuzz.toml") {
            let at = e.location().expect("located");
            assert!(at.line >= 1 && at.line <= lines && at.column >= 1, "{e}");
        }
    };
    for end in (0..=source.len()).filter(|i| source.is_char_boundary(*i)) {
        check(&source[..end]);
    }
    let replacements = ['"', '[', ']', '=', '\n', '#', '-', 'é', '\0'];
    for (k, (i, _)) in source.char_indices().enumerate().step_by(7) {
        let r = replacements[k % replacements.len()];
        let mut mangled = source.to_string();
        mangled.replace_range(i..i + source[i..].chars().next().unwrap().len_utf8(), &r.to_string());
        check(&mangled);
    }
}

/// The first TOML block of `doc` after `heading`.
fn toml_block(doc: &str, heading: &str) -> String {
    let text = std::fs::read_to_string(root().join(doc)).unwrap();
    let section = &text[text.find(heading).unwrap_or_else(|| panic!("{doc} has {heading}"))..];
    let start = section.find("```toml\n").expect("with a toml block") + "```toml\n".len();
    section[start..start + section[start..].find("```").unwrap()].to_string()
}

/// The complete example of docs/scene-files.md is a valid scene, and so is the README's
/// short one.
#[test]
fn documented_scene_examples_parse() {
    let block = toml_block("docs/scene-files.md", "# Scene files");
    // As a file at the top of the repository, whose `obj` path then names the example model.
    let scene = raysandbox::loader::from_toml(&block, "README.md").unwrap_or_else(|e| panic!("{e}"));
    let knot = 2 * raysandbox::fixtures::TORUS_KNOT_SIZE.0 * raysandbox::fixtures::TORUS_KNOT_SIZE.1;
    assert_eq!((scene.spheres.len(), scene.triangles.len(), scene.lights.len()), (1, 3 + knot, 2));
    // The README's, as a file beside the example scenes (its model is ../models/knot.obj).
    let block = toml_block("README.md", "**A scene file.**");
    let scene =
        raysandbox::loader::from_toml(&block, "examples/scenes/tour.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((scene.spheres.len(), scene.triangles.len(), scene.lights.len()), (1, knot, 1));
}

#[test]
fn render_table_sets_the_accuracy_knobs() {
    use raysandbox::accuracy::{OffsetMethod, SphereForm, TriangleForm};
    let scene = raysandbox::loader::from_toml(
        &format!("{HEADER}[render]\nsphere = \"stable\"\ntriangle = \"moller-trumbore\"\noffset = \"scale-aware\"\nsamples = 9\n"),
        "test.toml",
    )
    .unwrap();
    let a = scene.accuracy;
    assert_eq!(
        (a.sphere, a.triangle, a.offset, a.samples),
        (SphereForm::Stable, TriangleForm::MollerTrumbore, OffsetMethod::ScaleAware, 9)
    );
    // Without a `[render]` table every knob but samples, depth and Fresnel is `auto`: the
    // header's scene has no objects, so `auto` picks brute force and the lecture's forms.
    let open = raysandbox::loader::from_toml(HEADER, "test.toml").unwrap();
    assert_eq!(open.auto, raysandbox::auto::AutoKnobs::ALL);
    assert_eq!(
        open.accuracy,
        raysandbox::accuracy::Accuracy { accel: raysandbox::accuracy::Accel::None, ..Default::default() }
    );
    let e = error_of("[render]\nsphere = \"round\"\n");
    assert!(e.to_string().contains("or `auto`"), "{e}");

    // At the value, as every knob's refusal is (src/knob_kind.rs).
    let e = error_of("[render]\nsamples = 8\n");
    assert!(e.to_string().contains("samples = 8 is not a square number"), "{e}");
    assert_eq!(located(&e), (5, 11));
    let e = error_of("[render]\ntriangle = \"fast\"\n");
    assert_eq!(located(&e), (5, 12));
    assert!(e.to_string().contains("watertight"), "lists the variants: {e}");
}

/// The Whitted material format as the issue fixes it: every key read with its meaning.
#[test]
fn whitted_materials_are_read_with_their_meanings() {
    use raysandbox::accuracy::Fresnel;
    use raysandbox::scene::MaterialKind;
    let source = format!(
        "{HEADER}[render]\ndepth = 7\nfresnel = \"exact\"\n\
         [materials.floor]\ntype = \"diffuse\"\ncolor = [0.8, 0.8, 0.8]\n\
         checker = {{ color = [0.1, 0.1, 0.1], size = 2.0 }}\nspecular = 0.4\nshininess = 64.0\n\
         emission = [0.5, 0.0, 0.0]\n\
         [materials.chrome]\ntype = \"mirror\"\ncolor = [0.95, 0.95, 0.95]\n\
         [materials.glass]\ntype = \"glass\"\nior = 1.33\n\
         [materials.plain]\ntype = \"diffuse\"\n[materials.bare]\ntype = \"mirror\"\n\
         [[spheres]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"glass\"\n"
    );
    let scene = raysandbox::loader::from_toml(&source, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((scene.accuracy.depth, scene.accuracy.fresnel), (7, Fresnel::Exact));
    let by_name = |n: &str| scene.materials.iter().find(|m| m.name.as_deref() == Some(n)).unwrap();
    let floor = by_name("floor");
    assert_eq!(floor.kind, MaterialKind::Diffuse);
    let checker = floor.checker.expect("a checker");
    assert_eq!((checker.color.x, checker.size), (0.1, 2.0));
    assert_eq!((floor.specular, floor.shininess, floor.emission.x), (0.4, 64.0, 0.5));
    assert_eq!(by_name("chrome").kind, MaterialKind::Mirror);
    let glass = by_name("glass");
    assert_eq!((glass.kind, glass.ior), (MaterialKind::Glass, 1.33));
    assert_eq!(glass.color, glam::DVec3::ONE, "glass without a colour is clear");
    assert_eq!(by_name("bare").color, glam::DVec3::ONE, "a mirror without a colour reflects all");
    assert_eq!(by_name("plain").color, raysandbox::scene::DEFAULT_COLOR, "diffuse without a colour is grey");
    // Without a [render] table: depth 5, Schlick.
    let plain = raysandbox::loader::from_toml(HEADER, "test.toml").unwrap();
    assert_eq!((plain.accuracy.depth, plain.accuracy.fresnel), (5, Fresnel::Schlick));
}

/// Each bad Whitted value is an error at its own line and column.
#[test]
fn bad_material_values_are_located_errors() {
    let cases: [(&str, usize, usize, &str); 9] = [
        ("[materials.m]\ntype = \"metal\"\n", 5, 8, "unknown variant"),
        ("[materials.m]\ntype = \"glass\"\nior = 0.0\n", 6, 7, "ior must be positive"),
        ("[materials.m]\ntype = \"glass\"\nior = nan\n", 6, 7, "ior must be finite"),
        (
            "[materials.m]\nchecker = { color = [0, 0, 0], size = -1.0 }\n",
            5,
            39,
            "checker size must be positive",
        ),
        ("[materials.m]\nshininess = -2.0\n", 5, 13, "shininess must be zero or positive"),
        ("[materials.m]\nemission = [0.0, -1.0, 0.0]\n", 5, 12, "emission components"),
        ("[materials.m]\ncolor = [-0.5, 1.0, 1.0]\n", 5, 9, "material color components"),
        ("[materials.m]\ntype = \"mirror\"\nior = 1.5\n", 6, 7, "`ior` applies to glass"),
        ("[render]\ndepth = 17\n", 5, 9, "depth = 17 is out of range"),
    ];
    for (body, line, column, words) in cases {
        let e = error_of(body);
        assert_eq!(located(&e), (line, column), "{body}: {e}");
        assert!(e.to_string().contains(words), "{body}: {e}");
    }
}

/// A scene file with a UTF-8 byte-order mark (and CRLF) loads, and an error in it is
/// at the column an editor shows, the mark not counted.
#[test]
fn a_byte_order_mark_is_no_character_of_a_scene() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bom.toml");
    let whitted = std::fs::read_to_string(root().join("examples/scenes/whitted.toml")).unwrap();
    std::fs::write(&path, format!("\u{feff}{}", whitted.replace('\n', "\r\n"))).unwrap();
    assert_eq!(raysandbox::loader::load(&path).unwrap_or_else(|e| panic!("{e}")), example_scene("whitted"));
    std::fs::write(&path, "\u{feff}background = [0.1, 0.2]\n").unwrap();
    let error = raysandbox::loader::load(&path).unwrap_err();
    let at = error.location().expect("located");
    assert_eq!((at.line, at.column), (1, 14), "{error}");
}
