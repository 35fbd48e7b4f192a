//! `raysandbox record`, run as a user runs it: its frames are `render`'s at their
//! times (and after as many frames, for back buffers and passes), the GIF decodes to
//! the frames it was given, a broken shader writes nothing, and Ctrl+C leaves a valid
//! file.

use std::path::Path;
use std::process::{Command, Output};

use crate::common::{gpu, load_png, root};

fn raysandbox(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raysandbox")).args(args).output().expect("the binary runs")
}

fn succeeded(output: &Output, what: &str) {
    assert!(output.status.success(), "{what} failed: {}", String::from_utf8_lossy(&output.stderr));
}

fn frame(dir: &Path, k: u32) -> image::RgbaImage {
    load_png(&dir.join(format!("frame_{k:05}.png")))
}

/// `render --out PATH --width 48 --height 27` plus `extra`, read back.
fn render(dir: &Path, name: &str, extra: &[&str]) -> image::RgbaImage {
    let out = dir.join(name);
    let mut args = vec!["render", "--out", out.to_str().unwrap(), "--width", "48", "--height", "27"];
    args.extend_from_slice(extra);
    succeeded(&raysandbox(&args), "render");
    load_png(&out)
}

/// Frame k of a recording at 2 fps from 2.5 s is drawn at 2.5 + k / 2: clock.frag is
/// blue at exactly 3.5 s and red otherwise, so frame 2 alone is blue, and every frame is
/// `render --time` at its time byte for byte (the built-in scene's too).
#[test]
fn each_frame_is_what_render_draws_at_its_time() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shader = root().join("examples/shaders/glsl/clock.frag");
    let shader = shader.to_str().unwrap();
    let out = dir.path().join("clock");
    let args = ["--width", "48", "--height", "27", "--fps", "2", "--frames", "4", "--start", "2.5"];
    let mut record = vec!["record", "--shader", shader, "--out", out.to_str().unwrap()];
    record.extend_from_slice(&args);
    succeeded(&raysandbox(&record), "record");
    for k in 0..4u32 {
        let time = format!("{}", 2.5 + f64::from(k) / 2.0);
        let rendered = render(dir.path(), &format!("clock{k}.png"), &["--shader", shader, "--time", &time]);
        let recorded = frame(&out, k);
        assert_eq!(recorded, rendered, "frame {k} against render --time {time}");
        let blue = recorded.get_pixel(0, 0).0[2] == 255;
        assert_eq!(blue, k == 2, "frame {k} is drawn at {time} s");
    }
    assert!(!out.join("frame_00004.png").exists(), "four frames, not five");
    let scene = dir.path().join("scene");
    let mut record = vec!["record", "--out", scene.to_str().unwrap(), "--fps", "10", "--frames", "2"];
    record.extend_from_slice(&args[..4]);
    succeeded(&raysandbox(&record), "record of the built-in scene");
    assert_eq!(frame(&scene, 1), render(dir.path(), "scene1.png", &["--time", "0.1"]));
}

/// At 60 fps a back-buffer shader's frame k is `render --frames k+1` (each frame adds
/// 1/255 to the last), and so is a multipass shader's.
#[test]
fn back_buffers_and_passes_carry_over_from_frame_to_frame() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (name, shader) in [
        ("feedback", "examples/shaders/glsl/feedback.frag"),
        ("glow", "examples/shaders/multipass/glow/passes.toml"),
    ] {
        let shader = root().join(shader);
        let shader = shader.to_str().unwrap();
        let out = dir.path().join(name);
        let size = ["--width", "48", "--height", "27"];
        let mut record = vec!["record", "--shader", shader, "--out", out.to_str().unwrap(), "--fps", "60"];
        record.extend_from_slice(&["--frames", "5"]);
        record.extend_from_slice(&size);
        succeeded(&raysandbox(&record), "record");
        for k in [0u32, 4] {
            let frames = (k + 1).to_string();
            let rendered =
                render(dir.path(), &format!("{name}{k}.png"), &["--shader", shader, "--frames", &frames]);
            assert_eq!(frame(&out, k), rendered, "{name}: frame {k} against render --frames {frames}");
        }
        if name == "feedback" {
            assert_eq!(frame(&out, 4).get_pixel(3, 3).0[0], 5, "five frames of 1/255 each");
        }
    }
}

/// The GIF holds every frame at the asked size and delay, and its first and last frames
/// are the PNG sequence's within the palette's loss.
#[test]
fn the_gif_decodes_to_its_frames() {
    use image::AnimationDecoder;
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (gif, pngs) = (dir.path().join("out.gif"), dir.path().join("pngs"));
    let args = ["--width", "64", "--height", "36", "--fps", "20", "--frames", "6"];
    for out in [&gif, &pngs] {
        let mut record = vec!["record", "--out", out.to_str().unwrap()];
        record.extend_from_slice(&args);
        succeeded(&raysandbox(&record), "record");
    }
    let file = std::io::BufReader::new(std::fs::File::open(&gif).unwrap());
    let frames = image::codecs::gif::GifDecoder::new(file).unwrap().into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 6);
    let total: u32 = frames.iter().map(|f| f.delay().numer_denom_ms().0 / f.delay().numer_denom_ms().1).sum();
    assert_eq!(total, 300, "six frames of 1/20 s");
    for (k, decoded) in [(0usize, &frames[0]), (5, &frames[5])] {
        let (gif_frame, png) = (decoded.buffer(), frame(&pngs, k as u32));
        assert_eq!(gif_frame.dimensions(), (64, 36));
        let diff = raysandbox::compare::compare(&png, gif_frame);
        // 256 colours for the built-in scene's sky, floor and glass: NeuQuant's palette
        // moves a colour by a few levels on average (measured 0.004 here); a wrong frame
        // or a shifted image differs by far more.
        assert!(diff.mean < 0.02, "frame {k}: GIF against PNG {diff:?}");
    }
}

/// The MP4 holds every frame at the asked size and frame rate, and its first and last
/// frames are the PNG sequence's within H.264's loss.
#[test]
fn the_video_decodes_to_its_frames() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (mp4, pngs) = (dir.path().join("out.mp4"), dir.path().join("pngs"));
    let shader = root().join("examples/shaders/glsl/raymarch.glsl");
    let args = ["--width", "128", "--height", "72", "--fps", "4", "--frames", "7"];
    for out in [&mp4, &pngs] {
        let mut record = vec!["record", "--shader", shader.to_str().unwrap(), "--out", out.to_str().unwrap()];
        record.extend_from_slice(&args);
        succeeded(&raysandbox(&record), "record");
    }
    let video = raysandbox::record::video_decode::decode_mp4(&mp4).unwrap();
    assert_eq!(video.size, [128, 72]);
    assert_eq!(video.frames.len(), 7);
    let ticks: u32 = video.durations.iter().sum();
    assert_eq!(f64::from(ticks) / f64::from(video.timescale), 7.0 / 4.0, "seven frames of 1/4 s");
    let (first, last) = (frame(&pngs, 0), frame(&pngs, 6));
    assert!(raysandbox::compare::compare(&first, &last).mean > 0.01, "the shader moves: the frames differ");
    for (k, png) in [(0usize, first), (6, last)] {
        let decoded = &video.frames[k];
        assert_eq!(decoded.dimensions(), (128, 72));
        let diff = raysandbox::compare::compare(&png, decoded);
        // H.264 in 4:2:0 at 0.25 bits a pixel: colour is kept at half resolution and
        // blocks are quantised, which moves a pixel by about a level on average
        // (measured 0.0046 and 0.0055 here) and by up to a quarter at sharp colour
        // edges; the other end's frame differs by 0.019.
        assert!(diff.mean < 0.01, "frame {k}: video against PNG {diff:?}");
    }
}

/// A shader that does not compile is a located error, and nothing is written.
#[test]
fn a_broken_shader_writes_no_frame() {
    let dir = tempfile::tempdir().unwrap();
    let shader = dir.path().join("broken.frag");
    std::fs::write(&shader, "void main() {\n  gl_FragColor = vec4(nope, 1.0);\n}\n").unwrap();
    let out = dir.path().join("frames");
    let result =
        raysandbox(&["record", "--shader", shader.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("broken.frag:2:"), "the error names the file and line: {stderr}");
    assert!(!out.exists(), "no folder, no frame");
    let webm = raysandbox(&["record", "--out", dir.path().join("x.webm").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&webm.stderr).contains("--pipe"), "an unknown format names --pipe");
    let odd = dir.path().join("odd.mp4");
    let odd_size = raysandbox(&["record", "--out", odd.to_str().unwrap(), "--width", "33", "--height", "18"]);
    let stderr = String::from_utf8_lossy(&odd_size.stderr);
    assert!(!odd_size.status.success() && stderr.contains("33x18"), "H.264 needs even sides: {stderr}");
    assert!(!odd.exists(), "no video file for a size it cannot hold");
}

/// Ctrl+C (SIGINT) in the middle of a long recording: the frames drawn so far are
/// written, the GIF and the MP4 are complete (they decode), and the exit status says it
/// was cut short.
#[test]
fn ctrl_c_leaves_a_valid_gif_and_video() {
    use image::AnimationDecoder;
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("long.gif");
    interrupt_recording(&gif, &["--width", "32", "--height", "18"]);
    let file = std::io::BufReader::new(std::fs::File::open(&gif).unwrap());
    let frames = image::codecs::gif::GifDecoder::new(file).unwrap().into_frames().collect_frames();
    let frames = frames.expect("the cut-short GIF decodes");
    assert!(!frames.is_empty() && frames.len() < 100_000, "{} frames", frames.len());
    // A moving shader, so that every frame adds bytes to the file.
    let mp4 = dir.path().join("long.mp4");
    let shader = root().join("examples/shaders/glsl/raymarch.glsl");
    interrupt_recording(&mp4, &["--width", "64", "--height", "36", "--shader", shader.to_str().unwrap()]);
    let video = raysandbox::record::video_decode::decode_mp4(&mp4).expect("the cut-short MP4 decodes");
    assert!(!video.frames.is_empty() && video.frames.len() < 100_000, "{} frames", video.frames.len());
    assert_eq!(video.frames.len(), video.durations.len(), "every sample decodes to a frame");
}

/// Starts a recording of 100,000 frames into `out`, sends it SIGINT once 4 KiB have
/// reached the file, and checks that it stopped as cancelled.
fn interrupt_recording(out: &Path, extra: &[&str]) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args(["record", "--out", out.to_str().unwrap(), "--fps", "30", "--frames", "100000"])
        .args(extra)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while std::fs::metadata(out).map_or(0, |m| m.len()) < 4096 {
        assert!(started.elapsed().as_secs() < 120, "no frames in {} after two minutes", out.display());
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{} cut short by Ctrl+C", out.display());
}

/// `--orbit 360` over four frames turns the camera about `to`: frame 2 (half a turn) is
/// the scene seen from the opposite side, as `render` draws it from there.
#[test]
fn the_orbit_turns_the_camera_about_its_target() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = |from: &str| {
        format!(
            "[camera]\nfrom = {from}\nto = [0.0, 1.0, 0.0]\n\
             [[spheres]]\ncenter = [1.0, 1.0, 0.0]\nradius = 0.6\ncolor = [0.9, 0.1, 0.1]\n\
             [[spheres]]\ncenter = [-1.0, 1.2, 0.5]\nradius = 0.4\ncolor = [0.1, 0.2, 0.9]\n\
             [[lights]]\ntype = \"directional\"\ndirection = [-0.3, -1.0, -0.2]\n"
        )
    };
    let (front, back) = (dir.path().join("front.toml"), dir.path().join("back.toml"));
    std::fs::write(&front, scene("[0.0, 1.0, 5.0]")).unwrap();
    std::fs::write(&back, scene("[0.0, 1.0, -5.0]")).unwrap();
    let out = dir.path().join("turn");
    let record = [
        "record",
        "--scene",
        front.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--orbit",
        "360",
        "--frames",
        "4",
        "--width",
        "48",
        "--height",
        "27",
    ];
    succeeded(&raysandbox(&record), "record --orbit");
    let behind = render(dir.path(), "back.png", &["--scene", back.to_str().unwrap()]);
    let ahead = render(dir.path(), "front.png", &["--scene", front.to_str().unwrap()]);
    assert_eq!(frame(&out, 0), ahead, "frame 0 is the scene's own view");
    let half = raysandbox::compare::compare(&frame(&out, 2), &behind);
    // The turned eye is (0, 1, -5) to within f64's rounding of cos and sin of π.
    assert!(half.noticeable_pixels == 0, "half a turn against the view from behind: {half:?}");
    let moved = raysandbox::compare::compare(&frame(&out, 2), &ahead);
    assert!(moved.noticeable_pixels > 50, "half a turn shows another side: {moved:?}");
}

/// A camera path in the scene file: frame k of a recording is `render --time k/fps` on
/// the path byte for byte, and at a key's time the camera is the key's (a render of the
/// scene with that camera and no keys).
#[test]
fn a_camera_path_is_followed_frame_by_frame() {
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let objects = "[[spheres]]\ncenter = [1.0, 1.0, 0.0]\nradius = 0.6\ncolor = [0.9, 0.1, 0.1]\n\
                   [[spheres]]\ncenter = [-1.0, 1.2, 0.5]\nradius = 0.4\ncolor = [0.1, 0.2, 0.9]\n\
                   [[lights]]\ntype = \"directional\"\ndirection = [-0.3, -1.0, -0.2]\n";
    let path = format!(
        "[camera]\nfrom = [0.0, 1.0, 5.0]\nto = [0.0, 1.0, 0.0]\n\
         [[camera.keys]]\ntime = 0.0\n\
         [[camera.keys]]\ntime = 0.5\nfrom = [4.0, 2.0, 3.0]\n\
         [[camera.keys]]\ntime = 1.0\nfrom = [5.0, 1.0, 0.0]\nto = [0.0, 0.8, 0.0]\ndistance = 1.5\n{objects}"
    );
    let at_key = format!("[camera]\nfrom = [4.0, 2.0, 3.0]\nto = [0.0, 1.0, 0.0]\n{objects}");
    let (keyed, still) = (dir.path().join("path.toml"), dir.path().join("key.toml"));
    std::fs::write(&keyed, path).unwrap();
    std::fs::write(&still, at_key).unwrap();
    let out = dir.path().join("path");
    let record = [
        "record",
        "--scene",
        keyed.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--fps",
        "4",
        "--frames",
        "5",
        "--width",
        "48",
        "--height",
        "27",
    ];
    succeeded(&raysandbox(&record), "record along the path");
    for k in [1u32, 3] {
        let time = format!("{}", f64::from(k) / 4.0);
        let rendered = render(
            dir.path(),
            &format!("path{k}.png"),
            &["--scene", keyed.to_str().unwrap(), "--time", &time],
        );
        assert_eq!(frame(&out, k), rendered, "frame {k} against render --time {time}");
    }
    let key = render(dir.path(), "key.png", &["--scene", still.to_str().unwrap()]);
    assert_eq!(frame(&out, 2), key, "at 0.5 s the camera is the second key's");
    let moved = raysandbox::compare::compare(&frame(&out, 1), &frame(&out, 2));
    assert!(moved.noticeable_pixels > 20, "the camera moves between keys: {moved:?}");
}
