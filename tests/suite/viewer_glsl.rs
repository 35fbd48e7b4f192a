//! GLSL shaders in the real viewer under Xvfb: the image the right way up, hot reload
//! with located errors, GLSL Sandbox's surface under the mouse, Shadertoy's iMouse.

use std::path::Path;
use std::time::Duration;

use image::RgbaImage;

use crate::common::{gpu, root};
use crate::xvfb::{Viewer, Xvfb, require_tools};

fn copy_example(dir: &Path, name: &str) {
    std::fs::copy(root().join("examples/shaders/glsl").join(name), dir.join(name)).unwrap();
}

/// The pixel at `(x, y)` of the image area.
fn at(img: &RgbaImage, area: [u32; 4], x: u32, y: u32) -> [u8; 3] {
    let p = img.get_pixel(area[0] + x, area[1] + y).0;
    [p[0], p[1], p[2]]
}

/// Starts the viewer on `shader` with the panel hidden (H), and returns it with the
/// image area (the whole window).
fn start(x: &Xvfb, dir: &Path, shader: &str) -> (Viewer, [u32; 4]) {
    let mut viewer = Viewer::start(x, dir, &["--size", "320x180", "--shader", shader]);
    viewer.press_until(x, "h", "the panel hidden", |e| {
        e["event"] == "trace" && e["size"].as_array().is_some_and(|s| s[0] == 320)
    });
    (viewer, [0, 0, 320, 180])
}

/// A GLSL Sandbox gradient shows green at the top and red at the right, as on the site;
/// a `sed -i` save reloads it; a broken save keeps the image and reports the user's
/// line.
#[test]
fn viewer_runs_and_reloads_a_glsl_sandbox_shader_the_right_way_up() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    copy_example(dir, "gradient.frag");
    let (mut viewer, area) = start(&x, dir, "gradient.frag");
    let shot = dir.join("shot.png");
    let img = x.wait_for_still(&viewer.window, &shot, Duration::from_secs(5));
    let top_left = at(&img, area, 2, 2);
    let bottom_right = at(&img, area, 317, 177);
    assert!(top_left[1] > 240 && top_left[0] < 10, "top left {top_left:?}: green high, red low");
    assert!(
        bottom_right[0] > 240 && bottom_right[1] < 10,
        "bottom right {bottom_right:?}: red high, green low"
    );

    let status = std::process::Command::new("sed")
        .args(["-i", "s/position.x, position.y, 0.0/0.0, 0.0, 1.0/", "gradient.frag"])
        .current_dir(dir)
        .status()
        .unwrap();
    assert!(status.success());
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "blue", |img| {
        at(img, area, 160, 90) == [0, 0, 255]
    });
    std::fs::write(dir.join("gradient.frag"), "void main() {\n  gl_FragColor = vec4(1.0) +;\n}\n").unwrap();
    let failed = viewer.wait_for(Duration::from_secs(5), "reload_failed", |e| e["event"] == "reload_failed");
    assert_eq!((failed["line"].as_u64(), failed["column"].as_u64()), (Some(2), Some(29)), "{failed}");
    assert!(failed["file"].as_str().unwrap().ends_with("gradient.frag"), "{failed}");
    let img = x.screenshot(&viewer.window, &shot);
    assert_eq!(at(&img, area, 160, 20), [0, 0, 255], "the last good shader keeps drawing");
    viewer.quit(&x);
}

/// GLSL Sandbox's surface: a left drag pans the checker, a right drag zooms it, and a
/// shift-click brings the first image back, pixel for pixel.
#[test]
fn viewer_pans_zooms_and_resets_glsl_sandboxs_surface() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    copy_example(dir, "surface.frag");
    let (viewer, _) = start(&x, dir, "surface.frag");
    let shot = dir.join("shot.png");
    let first = x.wait_for_still(&viewer.window, &shot, Duration::from_secs(5));
    let drag = |button: &str, to: [u32; 2]| {
        x.run("xdotool", &["mousemove", "--window", &viewer.window, "100", "90"]);
        std::thread::sleep(Duration::from_millis(200));
        x.run("xdotool", &["mousedown", button]);
        for k in 1..=4u32 {
            let p = [100 + (to[0] - 100) * k / 4, 90 + (to[1] - 90) * k / 4].map(|v| v.to_string());
            x.run("xdotool", &["mousemove", "--window", &viewer.window, &p[0], &p[1]]);
            std::thread::sleep(Duration::from_millis(50));
        }
        x.run("xdotool", &["mouseup", button]);
    };
    let differs = |a: &RgbaImage, b: &RgbaImage| a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    drag("1", [130, 100]);
    let panned = x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "panned", |img| {
        differs(img, &first) > 1000
    });
    // Panned by (30, 10) pixels: the first image, moved right 30 and down 10.
    let shifted = (40..140u32)
        .flat_map(|y| (40..280u32).map(move |x| (x, y)))
        .filter(|&(x, y)| panned.get_pixel(x + 30, y + 10) != first.get_pixel(x, y))
        .count();
    assert!(shifted < 100, "{shifted} pixels are not the first image moved by the drag");
    drag("3", [160, 120]);
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "zoomed", |img| {
        differs(img, &panned) > 1000
    });
    x.run("xdotool", &["keydown", "Shift_L"]);
    std::thread::sleep(Duration::from_millis(200));
    x.run("xdotool", &["mousemove", "--window", &viewer.window, "100", "90"]);
    std::thread::sleep(Duration::from_millis(200));
    x.run("xdotool", &["click", "1"]);
    std::thread::sleep(Duration::from_millis(200));
    x.run("xdotool", &["keyup", "Shift_L"]);
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "reset", |img| {
        differs(img, &first) == 0
    });
    viewer.quit(&x);
}

/// Shadertoy's iMouse: a click puts the shader's white pixel under the pointer.
#[test]
fn viewer_feeds_shadertoys_imouse_from_clicks() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    copy_example(dir, "shadertoy_mouse.glsl");
    let (viewer, area) = start(&x, dir, "shadertoy_mouse.glsl");
    let shot = dir.join("shot.png");
    // Move in steps and let the window see the pointer arrive, then press. Under load
    // on a shared machine Xvfb has delivered a press before the motion that led to it;
    // the press is then tried again (at most three times), each time from a release.
    let mut white = Vec::new();
    for _ in 0..3 {
        for (px, py) in [(180, 40), (195, 48), (200, 50)] {
            x.run("xdotool", &["mousemove", "--window", &viewer.window, &px.to_string(), &py.to_string()]);
            std::thread::sleep(Duration::from_millis(100));
        }
        std::thread::sleep(Duration::from_millis(200));
        x.run("xdotool", &["mousedown", "1"]);
        let img = x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(5), "a white pixel", |img| {
            img.pixels().any(|p| p.0[0] == 255)
        });
        x.run("xdotool", &["mouseup", "1"]);
        white = img.enumerate_pixels().filter(|(_, _, p)| p.0[0] == 255).map(|(x, y, _)| (x, y)).collect();
        if white.len() == 1 && white[0].0.abs_diff(area[0] + 200) <= 1 {
            break;
        }
    }
    assert_eq!(white.len(), 1, "{white:?}");
    let (wx, wy) = white[0];
    // The pointer's pixel, give or take the half pixel between the cursor's position
    // and the pixel's centre.
    assert!(wx.abs_diff(area[0] + 200) <= 1 && wy.abs_diff(area[1] + 50) <= 1, "white at {white:?}");
    viewer.quit(&x);
}
