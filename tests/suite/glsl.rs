//! GLSL Sandbox and Shadertoy shaders (examples/shaders/glsl/, written for these tests)
//! on the GPU, checked pixel by pixel against what the sites would show: GL's
//! bottom-left origin, the mouse, the clock, the back buffer, `surfacePosition`, moved
//! file-scope initialisers; errors located in the user's file.

use std::path::Path;

use image::RgbaImage;
use raysandbox::dialect::Dialect;
use raysandbox::gpu::{OFFSCREEN_FORMAT, render_sequence};
use raysandbox::renderer::{FrameParams, Output, Renderer};
use raysandbox::shader::{ComposedShader, Disk, ShaderError};

use crate::common::{Stored, check_golden, require_gpu, root};

/// How a test drives a shader: the clock, a held mouse, the frames drawn.
#[derive(Clone, Copy)]
struct Run {
    size: [u32; 2],
    time: f32,
    /// Pixels from the top-left.
    mouse: Option<[f32; 2]>,
    frames: u32,
}

const RUN: Run = Run { size: [64, 36], time: 0.0, mouse: None, frames: 1 };

/// The GPU, in a helper of a test that began with `require_gpu!()`.
fn the_gpu() -> &'static raysandbox::gpu::Gpu {
    crate::common::gpu().expect("the test checked for a GPU")
}

fn render_file(path: &Path, run: Run) -> RgbaImage {
    let gpu = the_gpu();
    let scene = raysandbox::loader::builtin();
    let shader = ComposedShader::compose(path, &Disk).unwrap_or_else(|e| panic!("{e}"));
    let renderer = Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded, shader)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut frame = FrameParams::new(&scene.camera, run.size).unwrap();
    frame.time = run.time;
    if let Some([x, y]) = run.mouse {
        frame.press_mouse(x, y);
    }
    render_sequence(gpu, &renderer, &frame, run.frames).unwrap()
}

fn render(example: &str, run: Run) -> RgbaImage {
    render_file(&root().join("examples/shaders/glsl").join(example), run)
}

fn rgb(image: &RgbaImage, x: u32, y: u32) -> [u8; 3] {
    let p = image.get_pixel(x, y).0;
    [p[0], p[1], p[2]]
}

/// `gl_FragCoord` counts from the bottom-left: red grows to the right, green upwards,
/// and the PNG's top row is the top of the picture.
#[test]
fn glsl_sandbox_gradient_has_gls_bottom_left_origin() {
    require_gpu!();
    let image = render("gradient.frag", RUN);
    let [w, h] = RUN.size;
    for (x, y, p) in image.enumerate_pixels() {
        let red = (x as f32 + 0.5) / w as f32;
        let green = (h as f32 - y as f32 - 0.5) / h as f32;
        for (got, want) in [(p[0], red), (p[1], green)] {
            assert!((f32::from(got) - want * 255.0).abs() <= 1.0, "({x}, {y}): {p:?} against {red} {green}");
        }
    }
}

/// The mouse puts a white pixel under itself, in both dialects: GLSL Sandbox's `mouse`
/// (normalised, y up) and Shadertoy's `iMouse` (pixels, y up).
#[test]
fn the_mouse_is_where_the_user_pointed_in_both_dialects() {
    require_gpu!();
    for example in ["mouse.frag", "shadertoy_mouse.glsl"] {
        // The centre of pixel (40, 20) from the top-left.
        let image = render(example, Run { size: [64, 36], mouse: Some([40.5, 20.5]), ..RUN });
        let white: Vec<(u32, u32)> =
            image.enumerate_pixels().filter(|(_, _, p)| p[0] == 255).map(|(x, y, _)| (x, y)).collect();
        assert_eq!(white, [(40, 20)], "{example}");
    }
}

/// The back buffer: (1,1,1)/255 after the first frame, 2/255 after the second, white
/// after 300 frames (it saturates at 255), through `texture2D(backBuffer, ...)` and
/// Shadertoy's `texture(iChannel0, ...)`; `iFrame` counts.
#[test]
fn the_back_buffer_feeds_each_frame_the_one_before() {
    require_gpu!();
    for (frames, want) in [(1, 1), (2, 2), (300, 255)] {
        let image = render("feedback.frag", Run { frames, ..RUN });
        assert!(
            image.pixels().all(|p| p.0 == [want, want, want, 255]),
            "{frames} frames: {:?}",
            image.get_pixel(0, 0)
        );
    }
    let image = render("shadertoy_feedback.glsl", Run { frames: 3, ..RUN });
    assert!(
        image.pixels().all(|p| p.0 == [3, 3, 3, 2]),
        "iFrame 2 on the third frame: {:?}",
        image.get_pixel(0, 0)
    );
}

/// `time` is the clock: pure blue at 3.5 s only. `--frames` steps it by 1/60 s a frame.
#[test]
fn the_clock_is_the_sites_time_in_seconds() {
    require_gpu!();
    let at = |time: f32, frames: u32| rgb(&render("clock.frag", Run { time, frames, ..RUN }), 3, 3);
    assert_eq!(at(3.5, 1), [0, 0, 255]);
    assert_eq!(at(3.4, 1), [255, 0, 0]);
    // Frames at 3.5 - 2/60, -1/60, 3.5: the last is blue.
    assert_eq!(at(3.5 - 2.0 / 60.0, 3), [0, 0, 255]);
}

/// `surfacePosition` spans [-aspect/2, aspect/2] x [-0.5, 0.5], y up: the checker of
/// squares 0.25 wide, pixel for pixel.
#[test]
fn surface_position_spans_the_sites_default_surface() {
    require_gpu!();
    let run = Run { size: [96, 48], ..RUN };
    let image = render("surface.frag", run);
    let [w, h] = run.size.map(|v| v as f64);
    let mut checked = 0;
    for (x, y, p) in image.enumerate_pixels() {
        let sx = ((x as f64 + 0.5) / w - 0.5) * (w / h);
        let sy = ((h - y as f64 - 0.5) / h - 0.5) * 1.0;
        let (cx, cy) = (sx * 4.0, sy * 4.0);
        // Skip samples within rounding of a cell edge.
        if (cx - cx.round()).abs() < 1e-3 || (cy - cy.round()).abs() < 1e-3 {
            continue;
        }
        let white = (cx.floor() + cy.floor()).rem_euclid(2.0) == 1.0;
        assert_eq!(p[0], if white { 255 } else { 0 }, "({x}, {y})");
        checked += 1;
    }
    assert!(checked > 4000, "{checked} pixels checked");
}

/// File-scope initialisers that read uniforms run before `main` (naga alone would read
/// them as 0), and `1.0 / 0.0` is infinity.
#[test]
fn file_scope_initialisers_run_before_main() {
    require_gpu!();
    let image = render("globals.frag", Run { size: [160, 90], ..RUN });
    // width / 1000, (height / 2) / 1000, FAR > 1e30.
    assert_eq!(rgb(&image, 10, 10), [41, 11, 255]);
}

/// The two ray tracers (GLSL Sandbox's with spheres and a plane, Shadertoy's ray
/// marcher) against goldens looked at when checked in. Exact on lavapipe, on any CPU
/// (GLSL stores its colours as written); elsewhere the tolerance is the example
/// scenes' (tests/suite/golden.rs).
#[test]
fn glsl_ray_tracers_match_their_goldens() {
    require_gpu!();
    let run = Run { size: [240, 135], time: 1.0, ..RUN };
    check_golden("glsl-raytracer", Stored::Unorm, &render("raytracer.frag", run), 0.003, 0.005);
    check_golden("shadertoy-raymarch", Stored::Unorm, &render("raymarch.glsl", run), 0.003, 0.005);
}

fn compose_error(name: &str, text: &str) -> ShaderError {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    let gpu = the_gpu();
    match ComposedShader::compose(&path, &Disk) {
        Err(e) => e,
        Ok(shader) => {
            let scene = raysandbox::loader::builtin();
            match Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded, shader) {
                Err(raysandbox::renderer::RenderError::Shader(e)) => e,
                Err(e) => panic!("not a shader error: {e}"),
                Ok(_) => panic!("{name} built"),
            }
        }
    }
}

fn at(error: &ShaderError) -> (usize, usize, usize) {
    let location = error.location().unwrap_or_else(|| panic!("not located: {error}"));
    (location.line, location.column, location.width)
}

/// An error anywhere maps to the user's line and column: after lines the rewrite
/// blanked, on a line whose columns it shifted (`texture2D` renamed before the error),
/// in a moved initialiser, and in Shadertoy code.
#[test]
fn glsl_errors_are_located_in_the_users_file() {
    require_gpu!();
    let sandbox = "#ifdef GL_ES\nprecision mediump float;\n#endif\nuniform vec2 resolution;\nuniform sampler2D backbuffer;\n\
                   void main() {\n\tvec4 c = texture2D(backbuffer, vec2(0.5)) + nope;\n\tgl_FragColor = c;\n}\n";
    let error = compose_error("a.frag", sandbox);
    assert_eq!(at(&error), (7, 46, 4), "{error}");
    assert!(error.to_string().contains("a.frag:7:46"), "{error}");
    assert!(
        error.to_string().contains("\tvec4 c = texture2D(backbuffer"),
        "the user's line, not the rewrite: {error}"
    );

    let moved = "uniform vec2 resolution;\nfloat w = resolution.x * missing;\nvoid main() { gl_FragColor = vec4(w); }\n";
    let error = compose_error("b.frag", moved);
    assert_eq!(at(&error).0, 2, "{error}");
    assert_eq!(at(&error).1, 26, "{error}");

    let toy = "void mainImage(out vec4 fragColor, in vec2 fragCoord) {\n    fragColor = vec4(fragCoord / iResolution.xy, 0.0 1.0);\n}\n";
    let error = compose_error("c.glsl", toy);
    assert_eq!(at(&error).0, 2, "{error}");
    assert_eq!(at(&error).1, 54, "{error}");
}

/// What the sites do not give is a located error, never a panic.
#[test]
fn unsupported_glsl_is_a_located_error() {
    require_gpu!();
    let error =
        compose_error("u.frag", "uniform float audio;\nvoid main() { gl_FragColor = vec4(audio); }\n");
    assert_eq!(at(&error), (1, 15, 5), "{error}");
    assert!(error.to_string().contains("`uniform float audio`"), "{error}");
    let error =
        compose_error("v.frag", "varying vec2 uv;\nvoid main() { gl_FragColor = vec4(uv, 0.0, 1.0); }\n");
    assert_eq!(at(&error), (1, 14, 2), "{error}");
    let error =
        compose_error("t.frag", "uniform vec3 resolution;\nvoid main() { gl_FragColor = vec4(1.0); }\n");
    assert!(error.to_string().contains("vec2"), "{error}");
    // Multiple render targets are not there: naga says so, at the name.
    let error = compose_error("m.frag", "void main() {\n  gl_FragData[0] = vec4(1.0);\n}\n");
    assert_eq!(at(&error).0, 2, "{error}");
    // A constant-evaluation error naga gives no position for: reported without one.
    let error = compose_error(
        "c.frag",
        "const float a[2] = float[2](1.0, 2.0);\nconst float b = a[3];\nvoid main() { gl_FragColor = vec4(b); }\n",
    );
    assert!(matches!(error, ShaderError::Unplaced { .. }), "{error}");
    assert!(error.to_string().contains("c.frag") && error.to_string().contains("no position"), "{error}");
    // A validation error names the user's `main`, not the rewrite's.
    let error = compose_error(
        "i.frag",
        "void main() {\n  float x[2];\n  x[5] = 1.0;\n  gl_FragColor = vec4(x[0]);\n}\n",
    );
    assert!(error.to_string().contains("'main'") && !error.to_string().contains("rs_"), "{error}");
    // Neither site's entry point.
    let error = compose_error("n.frag", "float f(float x) { return x; }\n");
    assert_eq!(at(&error).0, 1, "{error}");
}

/// A file that defines both entry points runs by its `main`, as GLSL Sandbox runs it;
/// `--dialect` overrides the guess and runs it as the one named.
#[test]
fn the_dialect_can_be_given() {
    require_gpu!();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("both.glsl");
    let text = "void mainImage(out vec4 c, in vec2 p) { c = vec4(0.0, 1.0, 0.0, 1.0); }\n\
                void main() { gl_FragColor = vec4(1.0, 0.0, 0.0, 1.0); }\n";
    std::fs::write(&path, text).unwrap();
    let gpu = the_gpu();
    let scene = raysandbox::loader::builtin();
    for (dialect, want) in [
        (None, [255, 0, 0]),
        (Some(Dialect::GlslSandbox), [255, 0, 0]),
        (Some(Dialect::Shadertoy), [0, 255, 0]),
    ] {
        let shader = ComposedShader::compose_as(&path, &Disk, dialect).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(shader.dialect, dialect.unwrap_or(Dialect::GlslSandbox));
        let renderer =
            Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded, shader).unwrap();
        let frame = FrameParams::new(&scene.camera, [8, 8]).unwrap();
        let image = render_sequence(gpu, &renderer, &frame, 1).unwrap();
        assert_eq!(rgb(&image, 4, 4), want, "{dialect:?}");
    }
}

/// The same headless controls drive WGSL shaders: `frame.time` and `frame.mouse`.
#[test]
fn time_and_mouse_drive_wgsl_shaders_too() {
    require_gpu!();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.wgsl");
    std::fs::write(
        &path,
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    let here = all(floor(pixel) == floor(frame.mouse.xy));\n    \
         return vec4<f32>(select(0.0, 1.0, here), frame.time / 10.0, 0.0, 1.0);\n}\n",
    )
    .unwrap();
    let image = render_file(&path, Run { size: [16, 16], time: 5.0, mouse: Some([3.5, 12.5]), ..RUN });
    assert_eq!(image.get_pixel(3, 12).0[0], 255);
    assert_eq!(image.get_pixel(4, 12).0[0], 0);
    // 0.5 in linear light, sRGB-encoded by the WGSL target: 187.5, which drivers may
    // round either way.
    let green = image.get_pixel(0, 0).0[1];
    assert!((187..=188).contains(&green), "{green}");
}

/// The back buffer as the site samples it: nearest texel (a sample 0.3 texel right of a
/// centre reads that texel, not a blend), clamped to the edge on both axes.
#[test]
fn the_back_buffer_is_nearest_and_clamped_to_the_edge() {
    require_gpu!();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sample.frag");
    std::fs::write(
        &path,
        "uniform float time;\nuniform vec2 resolution;\nuniform sampler2D bb;\nvoid main() {\n\
         \tvec2 p = gl_FragCoord.xy;\n\
         \tif (time < 0.001) { gl_FragColor = vec4(floor(p) / 255.0, 0.0, 1.0); return; }\n\
         \tfloat near = texture2D(bb, (p + vec2(0.3, 0.0)) / resolution).r;\n\
         \tfloat right = texture2D(bb, vec2(p.x + 1000.0, p.y) / resolution).r;\n\
         \tfloat below = texture2D(bb, vec2(p.x, -5.0) / resolution).g;\n\
         \tgl_FragColor = vec4(near, right, below, 1.0);\n}\n",
    )
    .unwrap();
    let run = Run { size: [40, 20], frames: 2, ..RUN };
    let image = render_file(&path, run);
    for (x, y, p) in image.enumerate_pixels() {
        assert_eq!([p[0], p[1], p[2]], [x as u8, 39, 0], "({x}, {y})");
    }
}
