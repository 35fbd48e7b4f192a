use std::path::Path;

use raysandbox::gpu::{OFFSCREEN_FORMAT, render_image};
use raysandbox::renderer::{FrameParams, Output, RenderError, Renderer};
use raysandbox::shader::{ComposedShader, Disk};

use crate::common::{example_scene, require_gpu, root};

fn solid_red(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("red.wgsl");
    std::fs::write(
        &path,
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    return vec4<f32>(1.0, 0.0, 0.0, 1.0);\n}\n",
    )
    .unwrap();
    path
}

/// A broken shader is refused with the file, line and column of the mistake, and the
/// renderer keeps drawing with the shader it had.
#[test]
fn broken_shader_is_refused_and_the_previous_pipeline_keeps_drawing() {
    let gpu = require_gpu!();
    let dir = tempfile::tempdir().unwrap();
    let red = solid_red(dir.path());
    let scene = example_scene("default");
    let shader = ComposedShader::compose(&red, &Disk).unwrap();
    let mut renderer =
        Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded, shader).unwrap();
    let frame = FrameParams::new(&scene.camera, [32, 18]).unwrap();
    let before = render_image(gpu, &renderer, &frame).unwrap();
    assert_eq!(before.get_pixel(5, 5).0, [255, 0, 0, 255]);

    let broken = dir.path().join("broken.wgsl");
    std::fs::write(
        &broken,
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    let c = vec3<f32>(0.0, 1.0, 0.0);\n    return vec4<f32>(c, nope);\n}\n",
    )
    .unwrap();
    let error =
        renderer.set_shader(&gpu.device, ComposedShader::compose(&broken, &Disk).unwrap()).unwrap_err();
    let RenderError::Shader(shader_error) = &error else {
        panic!("expected a located shader error, got {error}")
    };
    let at = shader_error.location().expect("located");
    assert_eq!(at.file, broken.display().to_string());
    assert_eq!((at.line, at.column), (3, 25), "{error}");
    assert!(error.to_string().contains("nope"), "{error}");

    let after = render_image(gpu, &renderer, &frame).unwrap();
    assert_eq!(after, before, "the previous pipeline keeps drawing");
    assert!(renderer.shader().source.contains("1.0, 0.0, 0.0, 1.0"));
}

/// A copy of the built-in ray tracer that lost one of its knobs (`OFFSET_METHOD`
/// renamed) is refused with a located error, instead of drawing with that knob ignored.
#[test]
fn a_shader_missing_one_knob_is_refused() {
    let gpu = require_gpu!();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("raytrace.wgsl");
    std::fs::write(&path, raysandbox::renderer::RAYTRACE_WGSL.replace("OFFSET_METHOD", "OFFSET_KIND"))
        .unwrap();
    // The includes lose it too (shapes.wgsl reads it): one consistent copy.
    for (name, text) in raysandbox::shader::BUILTIN_INCLUDES {
        std::fs::write(dir.path().join(name), text.replace("OFFSET_METHOD", "OFFSET_KIND")).unwrap();
    }
    let shader = ComposedShader::compose(&path, &Disk).unwrap();
    let scene = example_scene("default");
    let Err(error) = Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded, shader)
    else {
        panic!("a shader without OFFSET_METHOD was accepted");
    };
    let RenderError::Shader(shader_error) = &error else { panic!("expected a located error, got {error}") };
    assert_eq!(shader_error.location().expect("located").file, path.display().to_string());
    assert!(error.to_string().contains("`OFFSET_METHOD`"), "{error}");
}

/// Every example shader validates, builds and renders the default scene.
#[test]
fn example_shaders_render() {
    let gpu = require_gpu!();
    let scene = example_scene("spheres");
    let frame = FrameParams::new(&scene.camera, [64, 36]).unwrap();
    let dir = root().join("examples/shaders");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "wgsl") {
            continue;
        }
        let shader = ComposedShader::compose(&path, &Disk).unwrap_or_else(|e| panic!("{e}"));
        let renderer = Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded, shader)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let image = render_image(gpu, &renderer, &frame).unwrap();
        assert_eq!(image.dimensions(), (64, 36));
        // Something is drawn, not one flat colour (which a shader that failed to run, or
        // ran on the wrong inputs, would give). feedback.wgsl headless paints only its
        // brush under the mouse at (0, 0): two colours.
        let colours = image.pixels().map(|p| p.0).collect::<std::collections::HashSet<_>>().len();
        assert!(colours >= 2, "{}: one flat colour", path.display());
        count += 1;
    }
    assert!(count >= 3, "at least three example shaders, found {count}");
}

/// The minimal example's gradient: red grows to the right, green downwards.
#[test]
fn minimal_shader_draws_its_gradient() {
    let gpu = require_gpu!();
    let scene = example_scene("default");
    let shader = ComposedShader::compose(&root().join("examples/shaders/minimal.wgsl"), &Disk).unwrap();
    let renderer =
        Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded, shader).unwrap();
    let image = render_image(gpu, &renderer, &FrameParams::new(&scene.camera, [64, 36]).unwrap()).unwrap();
    let (left, right, bottom) = (image.get_pixel(2, 2).0, image.get_pixel(61, 2).0, image.get_pixel(2, 33).0);
    assert!(right[0] > left[0] + 100, "{left:?} {right:?}");
    assert!(bottom[1] > left[1] + 100, "{left:?} {bottom:?}");
}

/// `raysandbox render --shader` reports a broken shader with its location.
#[test]
fn render_cli_reports_shader_errors_with_their_location() {
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("broken.wgsl");
    std::fs::write(
        &broken,
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    return vec4<f32>(1.0) +;\n}\n",
    )
    .unwrap();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args([
            "render",
            "--shader",
            broken.to_str().unwrap(),
            "--out",
            dir.path().join("x.png").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains(&format!("{}:2:28:", broken.display())), "{stderr}");
}
