//! Multipass shaders on the GPU (src/multipass/): buffers frame by frame against a CPU
//! computation, Shadertoy's pass order, channels' filter, wrap and vflip pixel for
//! pixel, cubemaps, the keyboard texture, resize, missing files, and `render`.

use std::path::{Path, PathBuf};

use image::{Rgba, RgbaImage};
use raysandbox::frame::FrameParams;
use raysandbox::gpu::Gpu;
use raysandbox::keyboard::Keyboard;
use raysandbox::multipass::runner::PassGraph;
use raysandbox::passes::PassKind;

use crate::common::{gpu, root};

/// The graph of the multipass shader at `manifest`, built.
fn graph_of(gpu: &Gpu, manifest: &Path) -> PassGraph {
    let opened = raysandbox::multipass::open(manifest).unwrap_or_else(|e| panic!("{e}"));
    let passes = raysandbox::multipass::compose(&opened.graph).unwrap_or_else(|e| panic!("{e}"));
    PassGraph::new(gpu, passes).unwrap_or_else(|e| panic!("{e}"))
}

/// Frame `k` at `size`: `iFrame` k, 1/60 s apart.
fn frame(size: [u32; 2], k: u32) -> FrameParams {
    let scene = raysandbox::loader::builtin();
    let first = FrameParams::new(&scene.camera, size).expect("the built-in camera is valid");
    raysandbox::gpu::sequence_frame(&first, k)
}

/// Draws one frame of `graph` into a throwaway target.
fn draw(gpu: &Gpu, graph: &mut PassGraph, frame: &FrameParams, keyboard: &Keyboard) {
    let target = raysandbox::gpu::Offscreen::with_format(
        &gpu.device,
        frame.resolution,
        raysandbox::pipeline::DISPLAY_ENCODED_FORMAT,
    )
    .unwrap();
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    graph.encode(gpu, &mut encoder, target.view(), frame, keyboard, None);
    gpu.queue.submit([encoder.finish()]);
}

/// Buffer `kind`'s latest texels, rows as stored (row 0 at the bottom of the picture).
fn texels(gpu: &Gpu, graph: &PassGraph, kind: PassKind) -> Vec<[f32; 4]> {
    graph.read_buffer(gpu, kind).unwrap_or_else(|e| panic!("{e}")).pixels
}

/// tests/shaders/multipass/order: A adds (1, n, x, 0) to itself every frame; B reads A
/// (this frame's, A runs first) and C (the frame before's, C runs after B). Frame by
/// frame against the sums on the CPU, exactly: every value is a small integer or a
/// half-integer multiple, which f32 holds.
#[test]
fn buffers_read_this_frame_before_them_and_the_last_frame_after_them() {
    let Some(gpu) = gpu() else { return };
    let mut graph = graph_of(gpu, &root().join("tests/shaders/multipass/order/passes.toml"));
    assert_eq!(graph.buffer_format(), wgpu::TextureFormat::Rgba32Float, "lavapipe filters f32");
    assert!(graph.warnings().is_empty(), "{:?}", graph.warnings());
    let size = [6, 3];
    for n in 0..6u32 {
        draw(gpu, &mut graph, &frame(size, n), &Keyboard::default());
        let frames = (n + 1) as f32;
        let a = texels(gpu, &graph, PassKind::BufferA);
        for (i, texel) in a.iter().enumerate() {
            let x = (i % size[0] as usize) as f32 + 0.5;
            let sum_of_frames = (0..=n).sum::<u32>() as f32;
            assert_eq!(*texel, [frames, sum_of_frames, frames * x, 0.0], "A after frame {n}, texel {i}");
        }
        let b = texels(gpu, &graph, PassKind::BufferB);
        let c_before = if n == 0 { 0.0 } else { 100.0 + (n - 1) as f32 };
        assert!(
            b.iter().all(|t| *t == [frames, c_before, size[0] as f32, 0.0]),
            "B after frame {n}: {:?}",
            b[0]
        );
    }
}

/// A new size clears every buffer: A starts its sum again.
#[test]
fn a_new_size_clears_the_buffers() {
    let Some(gpu) = gpu() else { return };
    let mut graph = graph_of(gpu, &root().join("tests/shaders/multipass/order/passes.toml"));
    for n in 0..3 {
        draw(gpu, &mut graph, &frame([6, 3], n), &Keyboard::default());
    }
    assert_eq!(texels(gpu, &graph, PassKind::BufferA)[0][0], 3.0);
    draw(gpu, &mut graph, &frame([4, 4], 0), &Keyboard::default());
    let a = texels(gpu, &graph, PassKind::BufferA);
    assert_eq!(a.len(), 16);
    assert!(a.iter().all(|t| t[0] == 1.0), "{:?}", a[0]);
    assert_eq!(graph.frames(), 1);
    graph.reset();
    draw(gpu, &mut graph, &frame([4, 4], 0), &Keyboard::default());
    assert!(texels(gpu, &graph, PassKind::BufferA).iter().all(|t| t[0] == 1.0), "reset clears too");
}

/// A directory with a manifest of one Buffer A (`buffer`) reading `channel0`, an Image
/// pass that shows it, and the files `files`.
fn shader_dir(channel0: &str, buffer: &str, files: &[(&str, &RgbaImage)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let manifest = format!(
        "[buffer_a]\nfile = \"a.glsl\"\nchannel0 = {channel0}\n\n[image]\nfile = \"image.glsl\"\nchannel0 = \"buffer_a\"\n"
    );
    std::fs::write(dir.path().join("passes.toml"), manifest).unwrap();
    std::fs::write(dir.path().join("a.glsl"), buffer).unwrap();
    std::fs::write(
        dir.path().join("image.glsl"),
        "void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0); }\n",
    )
    .unwrap();
    for (name, image) in files {
        image.save(dir.path().join(name)).unwrap();
    }
    dir
}

/// A 4x2 texture of distinct colours: texel (x, y) is (60x + 10, 100y + 20, 7, 255), row
/// 0 the file's top row.
fn four_by_two() -> RgbaImage {
    RgbaImage::from_fn(4, 2, |x, y| Rgba([60 * x as u8 + 10, 100 * y as u8 + 20, 7, 255]))
}

/// Samples `uv(p)` of the texture with `sampler` into an 8x4 Buffer A, and returns it.
fn sample(gpu: &Gpu, sampler: &str, uv: &str) -> Vec<[f32; 4]> {
    let buffer = format!("void mainImage(out vec4 c, in vec2 p) {{ c = texture(iChannel0, {uv}); }}\n");
    let channel = format!("{{ texture = \"t.png\", {sampler} }}");
    let dir = shader_dir(&channel, &buffer, &[("t.png", &four_by_two())]);
    let mut graph = graph_of(gpu, &dir.path().join("passes.toml"));
    assert!(graph.warnings().is_empty(), "{:?}", graph.warnings());
    draw(gpu, &mut graph, &frame([8, 4], 0), &Keyboard::default());
    texels(gpu, &graph, PassKind::BufferA)
}

fn bytes(texel: [f32; 4]) -> [u8; 4] {
    texel.map(|v| (v * 255.0).round() as u8)
}

/// Nearest, repeat and vflip pixel for pixel: an 8x4 buffer over twice the texture's
/// uv range shows it twice across and twice up, upright (vflip) or upside down.
#[test]
fn nearest_repeat_and_vflip_pick_each_texel_as_shadertoy_does() {
    let Some(gpu) = gpu() else { return };
    let texture = four_by_two();
    for vflip in [true, false] {
        let got = sample(
            gpu,
            &format!("filter = \"nearest\", wrap = \"repeat\", vflip = {vflip}"),
            "2.0 * p / iResolution.xy",
        );
        for (i, texel) in got.iter().enumerate() {
            let (x, row) = ((i % 8) as u32, (i / 8) as u32);
            // Buffer row `row` (from the bottom) samples texture row `row % 2` as stored;
            // vflip stores the file's bottom row first.
            let stored = row % 2;
            let file_row = if vflip { 1 - stored } else { stored };
            let want = texture.get_pixel(x % 4, file_row).0;
            assert_eq!(bytes(*texel), want, "vflip {vflip}, buffer texel ({x}, {row})");
        }
    }
}

/// Clamp holds the edge texel past the texture's side; linear filtering halfway between
/// two texel centres is their mean.
#[test]
fn clamp_holds_the_edge_and_linear_blends_neighbours() {
    let Some(gpu) = gpu() else { return };
    let texture = four_by_two();
    // u from -0.5 to 1.5 across the buffer: the first two and last two columns clamp.
    let got = sample(
        gpu,
        "filter = \"nearest\", wrap = \"clamp\", vflip = false",
        "vec2(2.0 * p.x / iResolution.x - 0.5, 0.25)",
    );
    let columns: Vec<u8> = got[..8].iter().map(|t| bytes(*t)[0]).collect();
    let red = |x: u32| texture.get_pixel(x, 0).0[0];
    assert_eq!(columns, [red(0), red(0), red(0), red(1), red(2), red(3), red(3), red(3)]);
    // Linear at u = 0.25 (between texel 0 and 1's centres at 0.125 and 0.375), v at the
    // first row's centre.
    let got = sample(gpu, "filter = \"linear\", wrap = \"clamp\", vflip = false", "vec2(0.25, 0.25)");
    let mean = (f32::from(red(0)) + f32::from(red(1))) / 2.0 / 255.0;
    // Filtering weights are fixed point on GPUs (Vulkan asks for 4 bits of sub-texel
    // precision at least): halfway is exact in any of them.
    assert!((got[0][0] - mean).abs() < 1e-6, "{} against {mean}", got[0][0]);
    // Mipmap reads the mean of the whole texture far away (a level of 1x1).
    let got = sample(gpu, "filter = \"mipmap\", wrap = \"repeat\", vflip = false", "vec2(0.5), 20.0");
    let mean_red = (0..4).map(|x| f32::from(red(x))).sum::<f32>() / 4.0 / 255.0;
    assert!((got[0][0] - mean_red).abs() < 2.0 / 255.0, "{} against {mean_red}", got[0][0]);
}

/// A cubemap of six flat faces: a direction along each axis reads its face.
#[test]
fn a_cubemap_direction_reads_its_face() {
    let Some(gpu) = gpu() else { return };
    let names = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"];
    let faces: Vec<RgbaImage> =
        (0..6u8).map(|k| RgbaImage::from_pixel(2, 2, Rgba([40 * k + 10, 0, 0, 255]))).collect();
    let files: Vec<(&str, &RgbaImage)> = names.iter().copied().zip(faces.iter()).collect();
    let buffer = "const vec3 axes[6] = vec3[6](vec3(1, 0, 0), vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, -1, 0), vec3(0, 0, 1), vec3(0, 0, -1));\n\
        void mainImage(out vec4 c, in vec2 p) { c = texture(iChannel0, axes[int(p.x)]); }\n";
    let channel = format!("{{ cubemap = {names:?} }}");
    let dir = shader_dir(&channel, buffer, &files);
    let mut graph = graph_of(gpu, &dir.path().join("passes.toml"));
    draw(gpu, &mut graph, &frame([6, 1], 0), &Keyboard::default());
    let got: Vec<u8> = texels(gpu, &graph, PassKind::BufferA).iter().map(|t| bytes(*t)[0]).collect();
    assert_eq!(got, [10, 50, 90, 130, 170, 210]);
}

/// The keyboard texture's three rows for a key held, pressed this frame, and toggled.
#[test]
fn the_keyboard_channel_has_down_pressed_and_toggled_rows() {
    let Some(gpu) = gpu() else { return };
    // Texel (x, 0) of the buffer: row 0, 1, 2 of key 65 (A) and of key 66 (B).
    let buffer = "void mainImage(out vec4 c, in vec2 p) {\n\
        int key = 65 + int(p.x) / 3;\n\
        c = vec4(texelFetch(iChannel0, ivec2(key, int(p.x) % 3), 0).x);\n}\n";
    let dir = shader_dir("\"keyboard\"", buffer, &[]);
    let mut graph = graph_of(gpu, &dir.path().join("passes.toml"));
    let mut keyboard = Keyboard::default();
    keyboard.key_down(65);
    draw(gpu, &mut graph, &frame([6, 1], 0), &keyboard);
    let row = |graph: &PassGraph| -> Vec<f32> {
        texels(gpu, graph, PassKind::BufferA).iter().map(|t| t[0]).collect()
    };
    assert_eq!(row(&graph), [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    keyboard.frame_done();
    keyboard.key_up(65);
    keyboard.key_down(66);
    draw(gpu, &mut graph, &frame([6, 1], 1), &keyboard);
    assert_eq!(row(&graph), [0.0, 0.0, 1.0, 1.0, 1.0, 1.0]);
}

/// A texture that is not there reads as the placeholder, with a warning naming it.
#[test]
fn a_missing_texture_is_a_placeholder_and_a_warning() {
    let Some(gpu) = gpu() else { return };
    let buffer = "void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(0), 0); }\n";
    let dir = shader_dir("{ texture = \"gone.png\" }", buffer, &[]);
    let mut graph = graph_of(gpu, &dir.path().join("passes.toml"));
    let warnings = graph.warnings().join("\n");
    assert!(warnings.starts_with("Buffer A, iChannel0: ") && warnings.contains("gone.png"), "{warnings}");
    assert!(warnings.contains("placeholder"), "{warnings}");
    draw(gpu, &mut graph, &frame([2, 2], 0), &Keyboard::default());
    let texel = bytes(texels(gpu, &graph, PassKind::BufferA)[0]);
    assert!(texel == [255, 0, 255, 255] || texel == [0, 0, 0, 255], "{texel:?}");
}

/// An error in Common is located in the Common file, named by the pass it broke.
#[test]
fn an_error_in_common_names_the_common_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("passes.toml"),
        "common = \"common.glsl\"\n[image]\nfile = \"image.glsl\"\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("common.glsl"), "// shared\nfloat f() { return undefined_name; }\n")
        .unwrap();
    std::fs::write(
        dir.path().join("image.glsl"),
        "void mainImage(out vec4 c, in vec2 p) { c = vec4(f()); }\n",
    )
    .unwrap();
    let opened = raysandbox::multipass::open(&dir.path().join("passes.toml")).unwrap();
    let error = raysandbox::multipass::check(&opened.graph).unwrap_err();
    let at = error.location().unwrap_or_else(|| panic!("{error}"));
    assert!(at.file.ends_with("common.glsl") && at.line == 2, "{error}");
    assert!(error.to_string().starts_with("Image: "), "{error}");
}

/// `render --frames N` of a multipass shader is the graph's frame N drawn here.
#[test]
fn render_frames_draws_the_graph_as_the_library_does() {
    let Some(gpu) = gpu() else { return };
    let manifest = root().join("tests/shaders/multipass/order/passes.toml");
    let dir = tempfile::tempdir().unwrap();
    let out: PathBuf = dir.path().join("order.png");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args(["render", "--shader"])
        .arg(&manifest)
        .args(["--frames", "4", "--width", "6", "--height", "3", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let mut graph = graph_of(gpu, &manifest);
    let image =
        raysandbox::multipass::runner::render_sequence(gpu, &mut graph, &frame([6, 3], 0), 4).unwrap();
    let written = image::open(&out).unwrap().to_rgba8();
    assert_eq!(written, {
        let mut i = image;
        raysandbox::snapshot::make_opaque(&mut i);
        i
    });
    // Four frames: A's count 4 in red, C's 102 less 100 in green.
    assert_eq!(&written.get_pixel(0, 0).0[..2], &[4, 2]);
}

/// tests/shaders/multipass/order as Shadertoy exports it: the API's `{"Shader": ...}`
/// with string output ids, or the older top-level form with numbers and `filepath`.
fn order_as_json(api: bool) -> String {
    let dir = root().join("tests/shaders/multipass/order");
    let code = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    let ids = if api {
        ["4dXGR8", "XsXGR8", "4sXGR8"].map(serde_json::Value::from)
    } else {
        [257, 258, 259].map(serde_json::Value::from)
    };
    let buffer = |id: &serde_json::Value, k: usize, filter: &str| {
        let src = if api { "src" } else { "filepath" };
        serde_json::json!({ "id": id, src: format!("/media/previz/buffer0{k}.png"), "ctype": "buffer",
            "channel": 0, "sampler": { "filter": filter, "wrap": "clamp", "vflip": "false" } })
    };
    let mut b_inputs = vec![buffer(&ids[0], 0, "linear")];
    let mut c_input = buffer(&ids[2], 2, "nearest");
    c_input["channel"] = 1.into();
    b_inputs.push(c_input);
    let passes = serde_json::json!([
        { "name": "Common", "type": "common", "code": code("common.glsl"), "inputs": [], "outputs": [] },
        { "name": "Buffer A", "type": "buffer", "code": code("buffer_a.glsl"),
          "inputs": [buffer(&ids[0], 0, "linear")], "outputs": [{ "id": ids[0], "channel": 0 }] },
        { "name": "Buffer B", "type": "buffer", "code": code("buffer_b.glsl"),
          "inputs": b_inputs, "outputs": [{ "id": ids[1], "channel": 0 }] },
        { "name": "Buffer C", "type": "buffer", "code": code("buffer_c.glsl"),
          "inputs": [], "outputs": [{ "id": ids[2], "channel": 0 }] },
        { "name": "Image", "type": "image", "code": code("image.glsl"),
          "inputs": [buffer(&ids[1], 1, "linear")], "outputs": [] },
    ]);
    let shader = serde_json::json!({ "ver": "0.1", "info": { "name": "order" }, "renderpass": passes });
    if api { serde_json::json!({ "Shader": shader }).to_string() } else { shader.to_string() }
}

/// Both JSON forms draw what the manifest draws, opened directly and after `raysandbox
/// import`, whose files then render the same again.
#[test]
fn both_json_forms_and_their_import_draw_what_the_manifest_draws() {
    let Some(gpu) = gpu() else { return };
    let render = |path: &Path| {
        let mut graph = graph_of(gpu, path);
        raysandbox::multipass::runner::render_sequence(gpu, &mut graph, &frame([6, 3], 0), 5).unwrap()
    };
    let want = render(&root().join("tests/shaders/multipass/order/passes.toml"));
    assert_eq!(&want.get_pixel(0, 0).0[..2], &[5, 3]);
    for api in [true, false] {
        let dir = tempfile::tempdir().unwrap();
        let json = dir.path().join("order.json");
        std::fs::write(&json, order_as_json(api)).unwrap();
        assert_eq!(render(&json), want, "the {} form", if api { "API" } else { "older" });
        let imported = dir.path().join("imported");
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_raysandbox"))
            .arg("import")
            .args([&json, &imported])
            .status()
            .unwrap();
        assert!(status.success());
        assert_eq!(render(&imported.join("passes.toml")), want, "imported from the {api} form");
    }
}

/// A WGSL pass reads channel 0 as the prelude's `previous_frame` and declares the
/// others at `@group(1) @binding(2k)`, `2k + 1`; `pixel` is Shadertoy's fragCoord, and
/// what it returns is stored as returned.
#[test]
fn a_wgsl_pass_reads_its_channels_through_the_prelude() {
    let Some(gpu) = gpu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let manifest = "[buffer_a]\nfile = \"a.wgsl\"\nchannel0 = \"buffer_a\"\n\
        channel1 = { texture = \"t.png\", filter = \"nearest\", vflip = false }\n\n\
        [image]\nfile = \"image.glsl\"\nchannel0 = \"buffer_a\"\n";
    std::fs::write(dir.path().join("passes.toml"), manifest).unwrap();
    std::fs::write(
        dir.path().join("a.wgsl"),
        "@group(1) @binding(2) var channel1: texture_2d<f32>;\n\
         @group(1) @binding(3) var channel1_sampler: sampler;\n\
         fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n\
         \x20   let before = textureLoad(previous_frame, vec2<i32>(pixel), 0);\n\
         \x20   let texel = textureSampleLevel(channel1, channel1_sampler, pixel / vec2<f32>(4.0, 2.0), 0.0);\n\
         \x20   return vec4<f32>(texel.rgb, before.a + 1.0);\n\
         }\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("image.glsl"),
        "void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0); }\n",
    )
    .unwrap();
    four_by_two().save(dir.path().join("t.png")).unwrap();
    let mut graph = graph_of(gpu, &dir.path().join("passes.toml"));
    for n in 0..3 {
        draw(gpu, &mut graph, &frame([4, 2], n), &Keyboard::default());
    }
    let got = texels(gpu, &graph, PassKind::BufferA);
    let texture = four_by_two();
    for (i, texel) in got.iter().enumerate() {
        let (x, y) = ((i % 4) as u32, (i / 4) as u32);
        let want = texture.get_pixel(x, y).0;
        assert_eq!(bytes(*texel)[..3], want[..3], "texel ({x}, {y})");
        assert_eq!(texel[3], 3.0, "three frames fed back through previous_frame");
    }
}

/// `bench passes` times the whole frame and every pass alone, and writes its report.
#[test]
fn bench_passes_reports_the_frame_and_each_pass_alone() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let manifest = root().join("tests/shaders/multipass/order/passes.toml");
    let result = std::process::Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args(["bench", "passes", "--frames", "2", "--width", "16", "--height", "9", "--shader"])
        .arg(&manifest)
        .arg("--report")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let report = std::fs::read_to_string(dir.path().join("passes.md")).unwrap();
    for row in ["| the whole frame |", "| Buffer A alone |", "| Buffer C alone |", "| Image alone |"] {
        assert!(report.contains(row), "{row} in:\n{report}");
    }
    assert!(report.contains("4 passes at 16x9") && report.contains("The graph's own cost: "), "{report}");
    let not_multipass = std::process::Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args(["bench", "passes", "--shader"])
        .arg(root().join("examples/scenes/box.toml"))
        .output()
        .unwrap();
    assert_eq!(not_multipass.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&not_multipass.stderr).contains("times a multipass shader"));
}

/// A buffer read with the `mipmap` filter gets its mipmaps every frame: a checker of
/// single texels reads as its mean at the top level, and as itself at level 0.
#[test]
fn a_buffer_read_with_mipmap_has_its_mean_at_the_top_level() {
    let Some(gpu) = gpu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let manifest = "[buffer_a]\nfile = \"a.glsl\"\n\n[buffer_b]\nfile = \"b.glsl\"\n\
        channel0 = { buffer = \"buffer_a\", filter = \"mipmap\" }\n\n\
        [image]\nfile = \"image.glsl\"\nchannel0 = \"buffer_b\"\n";
    std::fs::write(dir.path().join("passes.toml"), manifest).unwrap();
    std::fs::write(
        dir.path().join("a.glsl"),
        "void mainImage(out vec4 c, in vec2 p) { ivec2 i = ivec2(p); c = vec4(float((i.x + i.y) % 2), 1.0, 0.0, 1.0); }\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("b.glsl"),
        "void mainImage(out vec4 c, in vec2 p) {\n\
         \x20   vec2 uv = p / iResolution.xy;\n\
         \x20   c = vec4(textureLod(iChannel0, uv, 20.0).x, textureLod(iChannel0, uv, 0.0).x, 0.0, 1.0);\n}\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("image.glsl"),
        "void mainImage(out vec4 c, in vec2 p) { c = texelFetch(iChannel0, ivec2(p), 0); }\n",
    )
    .unwrap();
    let mut graph = graph_of(gpu, &dir.path().join("passes.toml"));
    draw(gpu, &mut graph, &frame([8, 4], 0), &Keyboard::default());
    let b = texels(gpu, &graph, PassKind::BufferB);
    for (i, texel) in b.iter().enumerate() {
        let (x, y) = (i % 8, i / 8);
        assert_eq!(texel[0], 0.5, "the 1x1 level at ({x}, {y})");
        assert_eq!(texel[1], ((x + y) % 2) as f32, "level 0 at ({x}, {y})");
    }
}
