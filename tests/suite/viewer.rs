//! The real viewer binary in a real X server (Xvfb), driven with xdotool and seen
//! through ImageMagick screenshots, as a user would drive and see it.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use image::RgbaImage;

use crate::common::{gpu, load_png, root};

/// Kills the child process when dropped, so a failing test leaves nothing running.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn have(tool: &str) -> bool {
    Command::new("sh").args(["-c", &format!("command -v {tool}")]).output().is_ok_and(|o| o.status.success())
}

/// The tools, or skip (or fail under CI, which installs them).
fn require_tools() -> bool {
    let missing: Vec<&str> = ["Xvfb", "xdotool", "import", "vim"].into_iter().filter(|t| !have(t)).collect();
    if missing.is_empty() {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI is set but {missing:?} are missing (apt-get install xvfb xdotool imagemagick vim)"
    );
    eprintln!("skipping viewer test: {missing:?} not installed");
    false
}

/// Starts Xvfb on a free display and returns it with its name (":N").
fn start_xvfb() -> (Killed, String) {
    let mut child = Command::new("Xvfb")
        .args(["-displayfd", "1", "-screen", "0", "800x600x24", "-nolisten", "tcp"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("Xvfb starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).expect("Xvfb prints its display");
    let display = format!(":{}", line.trim());
    (Killed(child), display)
}

fn run(display: &str, program: &str, args: &[&str]) -> String {
    let output = Command::new(program).args(args).env("DISPLAY", display).output().expect("tool runs");
    assert!(output.status.success(), "{program} {args:?}: {}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn screenshot(display: &str, window: &str, path: &Path) -> RgbaImage {
    run(display, "import", &["-window", window, &format!("PNG24:{}", path.display())]);
    load_png(path)
}

/// Centroid x and pixel count of the pixels that are clearly `channel` (0 red, 2 blue).
fn blob(image: &RgbaImage, channel: usize) -> (f64, usize) {
    let (mut sum, mut n) = (0.0, 0);
    for (x, _, p) in image.enumerate_pixels() {
        let c = p.0;
        let others = (0..3).filter(|k| *k != channel).map(|k| c[k]).max().unwrap();
        if c[channel] > 60 && others < 30 {
            sum += f64::from(x);
            n += 1;
        }
    }
    (if n > 0 { sum / n as f64 } else { f64::NAN }, n)
}

/// Polls until `condition` holds on a fresh screenshot, or panics after `timeout`.
fn wait_for_screen(
    display: &str,
    window: &str,
    path: &Path,
    timeout: Duration,
    what: &str,
    condition: impl Fn(&RgbaImage) -> bool,
) -> RgbaImage {
    let start = Instant::now();
    loop {
        let image = screenshot(display, window, path);
        if condition(&image) {
            return image;
        }
        assert!(
            start.elapsed() < timeout,
            "timed out waiting for: {what} (last screenshot {})",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Start the viewer on a scene with a red sphere left of centre and a blue one right of
/// it; hide the panel with H; drag left, which orbits the eye to the right, so the red
/// sphere moves right (towards the centre) and the blue one comes closer and grows;
/// press P and check the PNG it writes shows the same view; resize the window; press Esc
/// and check the exit code. (The drag's direction shows in the sizes: orbiting the other
/// way would bring the red sphere closer instead.)
#[test]
fn viewer_orbits_saves_png_and_exits_cleanly() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let (_xvfb, display) = start_xvfb();
    let work = tempfile::tempdir().unwrap();
    let scene: PathBuf = root().join("tests/scenes/orbit.toml");
    let (mut viewer, window, _lines) =
        start_viewer(&display, work.path(), &["--size", "480x270", scene.to_str().unwrap()]);
    run(&display, "xdotool", &["windowfocus", "--sync", &window]);
    let shots = work.path();
    // H hides the panel: then nothing but the two spheres on black, no grey pixels. A key
    // sent before the window took focus is lost, so press again if nothing happens.
    let panel_pixels = |img: &RgbaImage| {
        img.pixels()
            .filter(|p| p.0[0] > 15 && p.0[0].abs_diff(p.0[1]) < 8 && p.0[1].abs_diff(p.0[2]) < 8)
            .count()
    };
    let hidden = |img: &RgbaImage| panel_pixels(img) < 20 && blob(img, 0).1 > 100;
    // egui lays a window out invisibly in its first pass, then shows it.
    wait_for_screen(
        &display,
        &window,
        &shots.join("panel.png"),
        Duration::from_secs(10),
        "the panel",
        |img| panel_pixels(img) > 1000,
    );
    let start = Instant::now();
    let mut pressed: Option<Instant> = None;
    let before = loop {
        let shot = screenshot(&display, &window, &shots.join("before.png"));
        if hidden(&shot) {
            break shot;
        }
        assert!(start.elapsed() < Duration::from_secs(20), "H did not hide the panel");
        if pressed.is_none_or(|at| at.elapsed() > Duration::from_secs(2)) {
            run(&display, "xdotool", &["key", "h"]);
            pressed = Some(Instant::now());
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert_eq!(before.dimensions(), (480, 270));
    let (red_x, red_n) = blob(&before, 0);
    let (_, blue_n) = blob(&before, 2);
    assert!(red_x < 200.0, "the red sphere starts left of centre: x = {red_x}");

    // Drag left by 60 px in steps, as a hand would.
    let mut args: Vec<String> =
        ["mousemove", "--window", &window, "300", "135", "mousedown", "1"].map(String::from).to_vec();
    for x in [285, 270, 255, 240] {
        args.extend(["mousemove", "--window", &window, &x.to_string(), "135"].map(String::from));
    }
    args.extend(["mouseup", "1"].map(String::from));
    run(&display, "xdotool", &args.iter().map(String::as_str).collect::<Vec<_>>());

    let after = wait_for_screen(
        &display,
        &window,
        &shots.join("after.png"),
        Duration::from_secs(10),
        "the view to change",
        |img| (blob(img, 0).0 - red_x).abs() > 3.0,
    );
    let (red_x_after, red_n_after) = blob(&after, 0);
    let (_, blue_n_after) = blob(&after, 2);
    assert!(red_x_after > red_x + 10.0, "the red sphere moves right: {red_x} -> {red_x_after}");
    assert!(red_n_after < red_n, "the red sphere moves away: {red_n} -> {red_n_after} px");
    assert!(blue_n_after > blue_n, "the blue sphere comes closer: {blue_n} -> {blue_n_after} px");

    run(&display, "xdotool", &["key", "p"]);
    let png = work.path().join("raysandbox-1.png");
    let start = Instant::now();
    while !png.exists() {
        assert!(start.elapsed() < Duration::from_secs(20), "P did not write {}", png.display());
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(300)); // let the write finish
    let saved = load_png(&png);
    assert_eq!(saved.dimensions(), (480, 270), "the PNG has the window's full resolution");
    let (saved_red_x, _) = blob(&saved, 0);
    assert!(
        (saved_red_x - red_x_after).abs() < 2.0,
        "the PNG shows the current view: {saved_red_x} vs {red_x_after}"
    );

    // Resizing re-creates the trace target and keeps drawing (the film follows the new
    // aspect, so both spheres stay in view).
    run(&display, "xdotool", &["windowsize", "--sync", &window, "320", "240"]);
    let resized = wait_for_screen(
        &display,
        &window,
        &shots.join("resized.png"),
        Duration::from_secs(10),
        "a redraw at 320x240",
        |img| img.dimensions() == (320, 240) && blob(img, 0).1 > 50 && blob(img, 2).1 > 50,
    );
    assert_eq!(resized.dimensions(), (320, 240));

    run(&display, "xdotool", &["key", "Escape"]);
    let start = Instant::now();
    let status = loop {
        if let Some(status) = viewer.0.try_wait().unwrap() {
            break status;
        }
        assert!(start.elapsed() < Duration::from_secs(10), "Esc did not close the viewer");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "clean exit code, got {status}");
}

/// Starts the viewer with `args` in `cwd` on `display`, waits for its first frame and
/// returns it with its window id and the log lines that follow.
fn start_viewer(display: &str, cwd: &Path, args: &[&str]) -> (Killed, String, mpsc::Receiver<String>) {
    let mut viewer = Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .args(args)
        .current_dir(cwd)
        .env("DISPLAY", display)
        .env("RUST_LOG", "raysandbox=info")
        .stderr(Stdio::piped())
        .spawn()
        .expect("viewer starts");
    let stderr = viewer.stderr.take().unwrap();
    let viewer = Killed(viewer);
    let (lines_tx, lines) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            eprintln!("viewer: {line}");
            let _ = lines_tx.send(line);
        }
    });
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let line = lines
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
            .expect("the viewer presents a first frame");
        if line.contains("first frame presented") {
            break;
        }
    }
    let window = run(display, "xdotool", &["search", "--sync", "--name", "^raysandbox"]);
    (viewer, window.lines().next().expect("the window exists").to_string(), lines)
}

/// Log lines received so far that contain `needle`.
fn count_lines(lines: &mpsc::Receiver<String>, needle: &str) -> usize {
    lines.try_iter().filter(|l| l.contains(needle)).count()
}

/// A shader that fills the image with one colour.
fn solid(rgb: [f32; 3]) -> String {
    format!(
        "// one colour\nfn main_image(pixel: vec2<f32>) -> vec4<f32> {{\n    return vec4<f32>({:.1}, {:.1}, {:.1}, 1.0);\n}}\n",
        rgb[0], rgb[1], rgb[2]
    )
}

/// Pixels of the error overlay's text colour (255, 120, 100).
fn error_pixels(img: &RgbaImage) -> usize {
    img.pixels()
        .filter(|p| p.0[0] > 200 && (90..150).contains(&p.0[1]) && (70..130).contains(&p.0[2]))
        .count()
}

/// Edit the running shader the ways editors save: vim (`vim -es`), `sed -i` (a temp
/// file renamed over the original), truncate-and-write, and delete-then-recreate. After
/// each save the window shows the new colour within 1 s. A broken save leaves the old
/// image with the error overlay; fixing it restores rendering and removes the overlay.
#[test]
fn viewer_reloads_the_shader_on_every_kind_of_save() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let (_xvfb, display) = start_xvfb();
    let work = tempfile::tempdir().unwrap();
    let shader = work.path().join("solid.wgsl");
    std::fs::write(&shader, solid([1.0, 0.0, 0.0])).unwrap();
    let (mut viewer, window, lines) =
        start_viewer(&display, work.path(), &["--size", "480x270", "--shader", "solid.wgsl"]);
    let shot = work.path().join("shot.png");
    // The top-right corner is clear of the panel (top-left) and the error overlay
    // (bottom-left).
    let corner = |img: &RgbaImage| img.get_pixel(460, 20).0;
    let is = |rgb: [u8; 3]| move |img: &RgbaImage| corner(img)[..3] == rgb;
    wait_for_screen(&display, &window, &shot, Duration::from_secs(10), "red", is([255, 0, 0]));

    let saves: [(&str, [u8; 3], Box<dyn Fn()>); 4] = [
        (
            "vim",
            [0, 255, 0],
            Box::new(|| {
                let status = Command::new("vim")
                    .args([
                        "-es",
                        "-u",
                        "NONE",
                        "-c",
                        "%s/1.0, 0.0, 0.0/0.0, 1.0, 0.0/",
                        "-c",
                        "wq",
                        "solid.wgsl",
                    ])
                    .current_dir(work.path())
                    .status()
                    .unwrap();
                assert!(status.success(), "vim failed");
            }),
        ),
        (
            "sed -i",
            [0, 0, 255],
            Box::new(|| {
                let status = Command::new("sed")
                    .args(["-i", "s/0.0, 1.0, 0.0/0.0, 0.0, 1.0/", "solid.wgsl"])
                    .current_dir(work.path())
                    .status()
                    .unwrap();
                assert!(status.success(), "sed failed");
            }),
        ),
        (
            "truncate and write",
            [255, 255, 0],
            Box::new(|| std::fs::write(&shader, solid([1.0, 1.0, 0.0])).unwrap()),
        ),
        (
            "delete and recreate",
            [0, 255, 255],
            Box::new(|| {
                std::fs::remove_file(&shader).unwrap();
                std::thread::sleep(Duration::from_millis(100));
                std::fs::write(&shader, solid([0.0, 1.0, 1.0])).unwrap();
            }),
        ),
    ];
    for (how, rgb, save) in &saves {
        let saved = Instant::now();
        save();
        let img = wait_for_screen(&display, &window, &shot, Duration::from_secs(5), how, is(*rgb));
        let latency = saved.elapsed();
        eprintln!("{how}: new pixels after {latency:?}");
        assert!(latency < Duration::from_secs(1), "{how}: the change took {latency:?} to show");
        assert_eq!(error_pixels(&img), 0, "{how}: no error overlay");
        // Let late events of this save arrive before counting: exactly one reload each.
        std::thread::sleep(Duration::from_millis(150));
        assert_eq!(count_lines(&lines, "shader reloaded"), 1, "{how}: exactly one reload");
    }

    // A broken save: the old image stays, with the error overlay naming file and line.
    std::fs::write(
        &shader,
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    return vec4<f32>(1.0) +;\n}\n",
    )
    .unwrap();
    let broken =
        wait_for_screen(&display, &window, &shot, Duration::from_secs(5), "the error overlay", |img| {
            error_pixels(img) > 50
        });
    assert_eq!(corner(&broken)[..3], [0, 255, 255], "the last good shader keeps drawing");

    // Fixing it restores rendering and clears the overlay.
    std::fs::write(&shader, solid([1.0, 0.0, 1.0])).unwrap();
    let fixed =
        wait_for_screen(&display, &window, &shot, Duration::from_secs(5), "magenta", is([255, 0, 255]));
    let cleared = wait_for_screen(&display, &window, &shot, Duration::from_secs(5), "no overlay", |img| {
        error_pixels(img) == 0
    });
    assert_eq!(corner(&fixed)[..3], [255, 0, 255]);
    assert_eq!(corner(&cleared)[..3], [255, 0, 255]);

    // Included files are watched too: switch to a shader that includes one, then edit
    // only the included file.
    let include = work.path().join("color.wgsl");
    std::fs::write(&include, "fn color() -> vec3<f32> { return vec3<f32>(1.0, 1.0, 1.0); }\n").unwrap();
    std::fs::write(
        &shader,
        "#include \"color.wgsl\"\nfn main_image(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(color(), 1.0); }\n",
    )
    .unwrap();
    wait_for_screen(
        &display,
        &window,
        &shot,
        Duration::from_secs(5),
        "white from the include",
        is([255, 255, 255]),
    );
    std::fs::write(&include, "fn color() -> vec3<f32> { return vec3<f32>(0.0, 0.0, 0.0); }\n").unwrap();
    wait_for_screen(
        &display,
        &window,
        &shot,
        Duration::from_secs(2),
        "black after editing the include",
        is([0, 0, 0]),
    );

    run(&display, "xdotool", &["windowfocus", "--sync", &window]);
    run(&display, "xdotool", &["key", "Escape"]);
    let start = Instant::now();
    while viewer.0.try_wait().unwrap().is_none() {
        assert!(start.elapsed() < Duration::from_secs(10), "Esc did not close the viewer");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The scene file reloads too: a shader that shows the scene's background follows
/// edits of `background`; a broken scene keeps the old one with the error overlay, and
/// fixing it restores.
#[test]
fn viewer_reloads_the_scene() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let (_xvfb, display) = start_xvfb();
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
    let (_viewer, window, _lines) = start_viewer(
        &display,
        work.path(),
        &["--size", "480x270", "--shader", "background.wgsl", "scene.toml"],
    );
    let shot = work.path().join("shot.png");
    let corner = |img: &RgbaImage| img.get_pixel(460, 20).0;
    let is = |rgb: [u8; 3]| move |img: &RgbaImage| corner(img)[..3] == rgb;
    wait_for_screen(&display, &window, &shot, Duration::from_secs(10), "red", is([255, 0, 0]));

    write_scene("[0.0, 1.0, 0.0]", "1.0");
    wait_for_screen(
        &display,
        &window,
        &shot,
        Duration::from_secs(2),
        "green after the edit",
        is([0, 255, 0]),
    );

    write_scene("[0.0, 0.0, 1.0]", "-1.0");
    let broken =
        wait_for_screen(&display, &window, &shot, Duration::from_secs(5), "the error overlay", |img| {
            error_pixels(img) > 50
        });
    assert_eq!(corner(&broken)[..3], [0, 255, 0], "the previous scene keeps drawing");

    write_scene("[0.0, 0.0, 1.0]", "1.0");
    wait_for_screen(&display, &window, &shot, Duration::from_secs(5), "blue, no overlay", |img| {
        corner(img)[..3] == [0, 0, 255] && error_pixels(img) == 0
    });
}

/// `--accumulate`: while the view is still, jittered frames are averaged until 64 have
/// been; the result is anti-aliased, with far more distinct colours than the
/// single-sample image of the same view.
#[test]
fn viewer_accumulates_a_still_view() {
    let Some(gpu) = gpu() else {
        return;
    };
    if !require_tools() {
        return;
    }
    let (_xvfb, display) = start_xvfb();
    let work = tempfile::tempdir().unwrap();
    let (_viewer, window, lines) =
        start_viewer(&display, work.path(), &["--size", "800x450", "--accumulate"]);
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let line = lines
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
            .expect("accumulation completes");
        if line.contains("accumulation complete") {
            break;
        }
    }
    // The right half of the window: clear of the panel, with both spheres' edges.
    let right_half = |img: &RgbaImage| image::imageops::crop_imm(img, 400, 0, 400, 450).to_image();
    let accumulated = right_half(&screenshot(&display, &window, &work.path().join("accumulated.png")));
    let scene = raysandbox::scene::Scene::builtin();
    let single =
        right_half(&crate::common::gpu_render(gpu, &scene, [800, 450], raysandbox::renderer::Output::Shaded));
    let distinct = |img: &RgbaImage| {
        img.pixels().map(|p| [p.0[0], p.0[1], p.0[2]]).collect::<std::collections::HashSet<_>>().len()
    };
    let (a, s) = (distinct(&accumulated), distinct(&single));
    assert!(a as f64 > 1.5 * s as f64, "accumulated {a} distinct colours vs {s} at one sample");
}
