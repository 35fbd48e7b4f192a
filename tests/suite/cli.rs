use std::process::{Command, Output};

use crate::common::{gpu, load_png, root};

fn raysandbox(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raysandbox")).args(args).output().expect("the binary runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// `raysandbox render` writes a PNG of the asked size showing the built-in scene (the
/// Whitted image): sky at the top, the checkered floor at the bottom, and the same bytes
/// on a second run.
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
    // Top row: the background [0.22, 0.42, 0.80], sRGB-encoded.
    let sky = image.get_pixel(2, 0).0;
    assert!(sky[2] > sky[1] && sky[1] > sky[0] && sky[2] > 200, "sky pixel {sky:?}");
    // The bottom row: red and yellow squares, both far more red than blue.
    for x in [2, 30, 60, 93] {
        let floor = image.get_pixel(x, 53).0;
        assert!(floor[0] > floor[2] + 100, "floor pixel {floor:?} at x = {x}");
    }
    let reds = (0..96).filter(|&x| image.get_pixel(x, 53).0[1] < 100).count();
    assert!(reds > 5 && reds < 90, "both colours of the checker on the bottom row: {reds} red of 96");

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

/// Without --height the height follows the film's aspect ratio (16:9 in whitted.toml).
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
    // Outputs in a directory of the test's own: a binary that wrongly writes one must not
    // leave it where the next run looks (seen: a mutant's picture.jpg in the working
    // directory failed every later run of this test).
    let dir = tempfile::tempdir().unwrap();
    let x = dir.path().join("x.png");
    let picture = dir.path().join("picture.jpg");
    let zero = raysandbox(&["render", "--out", x.to_str().unwrap(), "--width", "0"]);
    assert_eq!(zero.status.code(), Some(2), "clap's usage error code");
    assert!(stderr(&zero).contains("--width"), "{}", stderr(&zero));

    let no_out = raysandbox(&["render"]);
    assert_eq!(no_out.status.code(), Some(2));
    assert!(stderr(&no_out).contains("--out"), "{}", stderr(&no_out));

    let jpeg = raysandbox(&["render", "--out", picture.to_str().unwrap()]);
    assert_eq!(jpeg.status.code(), Some(1));
    assert!(stderr(&jpeg).contains(".png"), "{}", stderr(&jpeg));
    assert!(!picture.exists());
    assert!(!x.exists(), "a zero width writes nothing");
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

/// The examples directory holds the scenes the documentation promises.
#[test]
fn example_scene_files_exist() {
    for name in crate::common::EXAMPLE_SCENES {
        assert!(root().join("examples/scenes").join(format!("{name}.toml")).exists(), "{name}");
    }
}

/// `--depth` and `--fresnel` reach the render: the Whitted scene at depth 0 draws its
/// mirror and glass spheres without their reflections (a different image from depth 5),
/// `--fresnel exact` changes the glass, and a depth beyond 16 is refused by name.
#[test]
fn render_takes_depth_and_fresnel_from_the_command_line() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("examples/scenes/whitted.toml");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["render", "--scene", scene.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend(["--width", "96"]);
        args.extend(extra);
        let result = raysandbox(&args);
        assert!(result.status.success(), "{name}: {}", stderr(&result));
        load_png(&out)
    };
    let file = render("file.png", &[]);
    let depth5 = render("depth5.png", &["--depth", "5"]);
    assert_eq!(file, depth5, "the file's depth is 5");
    let depth0 = render("depth0.png", &["--depth", "0"]);
    let exact = render("exact.png", &["--fresnel", "exact"]);
    let changed =
        |a: &image::RgbaImage, b: &image::RgbaImage| raysandbox::compare::compare(a, b).noticeable_pixels;
    assert!(changed(&file, &depth0) > 200, "depth 0 loses the reflections");
    assert!(changed(&file, &exact) > 0, "exact Fresnel weights differ from Schlick's");
    let refused =
        raysandbox(&["render", "--out", dir.path().join("x.png").to_str().unwrap(), "--depth", "17"]);
    assert!(!refused.status.success());
    assert!(stderr(&refused).contains("--depth"), "{}", stderr(&refused));
}

/// `raysandbox check` on every example scene: valid, the shader line lists exactly what
/// the scene uses, one line per knob with where it came from (auto or the file; the
/// command line over both, `auto` included).
#[test]
fn check_reports_every_example_scene() {
    use raysandbox::features::Features;
    for name in crate::common::EXAMPLE_SCENES {
        let path = root().join(format!("examples/scenes/{name}.toml"));
        let output = raysandbox(&["check", path.to_str().unwrap()]);
        assert!(output.status.success(), "{name}: {}", stderr(&output));
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(stdout.lines().next().unwrap().ends_with(": valid"), "{name}: {stdout}");
        let features = Features::of(&crate::common::example_scene(name));
        let shader = stdout.lines().find(|l| l.starts_with("shader: ")).expect("a shader line");
        assert!(shader.starts_with(&format!("shader: {};", features.names().join(", "))), "{name}: {shader}");
        for knob in ["sphere", "triangle", "offset", "accel"] {
            let line = stdout.lines().find(|l| l.starts_with(&format!("{knob}: "))).expect("a line per knob");
            assert!(line.contains("(auto)") || line.contains("(set in the file)"), "{name}: {line}");
        }
    }
    // meshes.toml sets its triangle form; the command line wins over the file.
    let meshes = root().join("examples/scenes/meshes.toml");
    let output = raysandbox(&["check", meshes.to_str().unwrap(), "--triangle", "cramer"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("triangle: cramer (set on the command line)"), "{stdout}");
    assert!(stdout.contains("shared edges (Cramer's rule cracks along them)"), "{stdout}");
    let output = raysandbox(&["check", meshes.to_str().unwrap(), "--sphere", "auto", "--accel", "none"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("sphere: lecture (auto)") && stdout.contains("accel: none (set on the command line)"),
        "{stdout}"
    );
    let output = raysandbox(&["check", meshes.to_str().unwrap(), "--sphere", "round"]);
    assert!(
        !output.status.success() && stderr(&output).contains("expected auto, lecture, stable"),
        "{}",
        stderr(&output)
    );
}

/// A broken scene is the same located error as everywhere else, and a failure exit.
#[test]
fn check_locates_a_broken_scene() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.toml");
    std::fs::write(&path, "[camera]\nfrom = [0.0, 1.0]\n").unwrap();
    let output = raysandbox(&["check", path.to_str().unwrap()]);
    assert!(!output.status.success());
    let message = stderr(&output);
    assert!(message.contains("broken.toml:2:"), "{message}");
}

/// `render` runs GLSL as users give it: the dialect from the file, `--frames` feeding the
/// back buffer, `--mouse` per dialect, `--dialect` overriding; a GLSL error is located
/// and no image is written; a malformed `--mouse` is a usage error.
#[test]
fn render_runs_glsl_shaders_with_time_frames_and_mouse() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let glsl = root().join("examples/shaders/glsl");
    let out = dir.path().join("out.png");
    let run = |args: &[&str]| {
        let mut all = vec!["render", "--out", out.to_str().unwrap(), "--width", "32", "--height", "16"];
        all.extend_from_slice(args);
        raysandbox(&all)
    };
    let feedback = glsl.join("feedback.frag");
    let result = run(&["--shader", feedback.to_str().unwrap(), "--frames", "3"]);
    assert!(result.status.success(), "{}", stderr(&result));
    assert!(!stderr(&result).contains("aspect"), "no film warning for GLSL: {}", stderr(&result));
    assert_eq!(load_png(&out).get_pixel(5, 5).0, [3, 3, 3, 255]);

    let mouse = glsl.join("shadertoy_mouse.glsl");
    let result = run(&["--shader", mouse.to_str().unwrap(), "--mouse", "7.5,3.5"]);
    assert!(result.status.success(), "{}", stderr(&result));
    let image = load_png(&out);
    assert_eq!(image.get_pixel(7, 3).0, [255, 255, 255, 255]);
    assert_eq!(image.pixels().filter(|p| p.0[0] == 255).count(), 1);

    // A GLSL Sandbox shader saved as .txt runs when told its dialect.
    let txt = dir.path().join("clock.txt");
    std::fs::copy(glsl.join("clock.frag"), &txt).unwrap();
    let result = run(&["--shader", txt.to_str().unwrap(), "--dialect", "glslsandbox", "--time", "3.5"]);
    assert!(result.status.success(), "{}", stderr(&result));
    assert_eq!(load_png(&out).get_pixel(1, 1).0, [0, 0, 255, 255]);

    let broken = dir.path().join("broken.frag");
    std::fs::write(&broken, "void main() {\n  gl_FragColor = vec4(1.0) * ;\n}\n").unwrap();
    std::fs::remove_file(&out).unwrap();
    let result = run(&["--shader", broken.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(1));
    assert!(stderr(&result).contains("broken.frag:2:"), "{}", stderr(&result));
    assert!(!out.exists(), "no image for a broken shader");

    let bad = run(&["--shader", feedback.to_str().unwrap(), "--mouse", "3"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("X,Y"), "{}", stderr(&bad));
}

/// PNGs people can see: a Shadertoy shader that never sets alpha, and shaders of every
/// dialect that return alpha below 1, are written opaque, as the window and both sites
/// show them; `--alpha` keeps what the shader returned, and so does a snapshot case's
/// `alpha = true`.
#[test]
fn pngs_are_opaque_unless_alpha_is_asked_for() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shaders = [
        (
            "unset.glsl",
            "void mainImage(out vec4 c, in vec2 p) {\n    c.rgb = vec3(0.0, 1.0, 0.0);\n}\n",
            None,
        ),
        (
            "quarter.glsl",
            "void mainImage(out vec4 c, in vec2 p) {\n    c = vec4(0.0, 1.0, 0.0, 0.25);\n}\n",
            Some(64),
        ),
        ("quarter.frag", "void main() {\n    gl_FragColor = vec4(0.0, 1.0, 0.0, 0.25);\n}\n", Some(64)),
        (
            "half.wgsl",
            "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    return vec4<f32>(0.0, 1.0, 0.0, 0.5);\n}\n",
            Some(128),
        ),
    ];
    for (name, text, kept) in shaders {
        let shader = dir.path().join(name);
        std::fs::write(&shader, text).unwrap();
        let out = dir.path().join("out.png");
        let args = ["render", "--width", "8", "--height", "4", "--shader", shader.to_str().unwrap()];
        let opaque = raysandbox(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
        assert!(opaque.status.success(), "{name}: {}", stderr(&opaque));
        let image = load_png(&out);
        assert!(
            image.pixels().all(|p| p.0[3] == 255 && p.0[1] == 255),
            "{name}: {:?}",
            image.get_pixel(0, 0)
        );
        let Some(kept) = kept else { continue };
        let with_alpha = raysandbox(&[&args[..], &["--alpha", "--out", out.to_str().unwrap()]].concat());
        assert!(with_alpha.status.success(), "{name}: {}", stderr(&with_alpha));
        let alpha = load_png(&out).get_pixel(3, 2).0[3];
        assert!(alpha.abs_diff(kept) <= 1, "{name}: --alpha kept {alpha}, the shader returned {kept}/255");
    }
    // snapshot: a blessed golden is what `render` writes, opaque unless the case keeps alpha.
    std::fs::write(
        dir.path().join("snapshots.toml"),
        "[[case]]\nname = \"opaque\"\nshader = \"quarter.glsl\"\nsize = [8, 4]\n\n\
         [[case]]\nname = \"kept\"\nshader = \"quarter.glsl\"\nsize = [8, 4]\nalpha = true\n",
    )
    .unwrap();
    let run = raysandbox(&["snapshot", dir.path().to_str().unwrap(), "--bless"]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert_eq!(load_png(&dir.path().join("golden/opaque.png")).get_pixel(0, 0).0[3], 255);
    assert_eq!(load_png(&dir.path().join("golden/kept.png")).get_pixel(0, 0).0[3], 64);
}

/// `raysandbox import` writes a Shadertoy export's tabs and a manifest naming them, and
/// refuses to write over any of them on a second run; a broken export is a located
/// error that writes nothing.
#[test]
fn import_writes_an_exports_tabs_and_never_overwrites_them() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("shader.json");
    std::fs::write(
        &json,
        r##"{"Shader": {"info": {"name": "t"}, "renderpass": [
            {"inputs": [{"id": 257, "ctype": "buffer", "channel": 0}], "outputs": [{"id": 37}],
             "code": "void mainImage(out vec4 c, in vec2 p) { c = texture(iChannel0, p / iResolution.xy); }",
             "name": "Image", "type": "image"},
            {"inputs": [], "outputs": [{"id": 257}], "code": "// buffer a\n", "name": "Buffer A", "type": "buffer"},
            {"inputs": [], "outputs": [], "code": "#define K 2.0\n", "name": "Common", "type": "common"}]}}"##,
    )
    .unwrap();
    let out = dir.path().join("out");
    let result = raysandbox(&["import", json.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(0), "{}", stderr(&result));
    assert!(stderr(&result).contains("and the 3 tabs it names"), "{}", stderr(&result));
    assert_eq!(std::fs::read_to_string(out.join("buffer_a.glsl")).unwrap(), "// buffer a\n");
    assert_eq!(std::fs::read_to_string(out.join("common.glsl")).unwrap(), "#define K 2.0\n");
    let manifest = std::fs::read_to_string(out.join("passes.toml")).unwrap();
    assert!(manifest.contains("[image]\nfile = \"image.glsl\"\nchannel0 = \"buffer_a\"\n"), "{manifest}");
    let graph =
        raysandbox::passes::manifest::load(&out.join("passes.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(graph.passes.len(), 2);

    std::fs::write(out.join("image.glsl"), "// my edit\n").unwrap();
    let again = raysandbox(&["import", json.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(1));
    assert!(stderr(&again).contains("not overwriting"), "{}", stderr(&again));
    assert_eq!(std::fs::read_to_string(out.join("image.glsl")).unwrap(), "// my edit\n", "the edit is kept");

    std::fs::write(&json, "{\"Shader\": [\n}").unwrap();
    let broken = raysandbox(&["import", json.to_str().unwrap(), dir.path().join("other").to_str().unwrap()]);
    assert_eq!(broken.status.code(), Some(1));
    assert!(stderr(&broken).contains("shader.json:2:1: "), "{}", stderr(&broken));
    assert!(!dir.path().join("other").exists());
}

/// `raysandbox bench` without a benchmark's name measures the GPU renderer against the
/// CPU reference and prints both rows and their ratio (a tiny image, one frame each:
/// what is checked is that it runs and reports, not its times).
#[test]
fn bench_reports_the_gpu_against_the_reference() {
    if gpu().is_none() {
        return;
    }
    let result =
        raysandbox(&["bench", "--frames", "1", "--cpu-frames", "1", "--width", "16", "--height", "9"]);
    assert_eq!(result.status.code(), Some(0), "{}", stderr(&result));
    let out = String::from_utf8_lossy(&result.stdout);
    assert!(out.contains("| GPU: ") && out.contains("| CPU reference, f64"), "{out}");
    assert!(out.contains("x faster than the CPU reference."), "{out}");
}
