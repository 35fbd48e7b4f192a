//! Edits made in the panel, through the real widgets under Xvfb (found by label in the
//! `widgets` event), surviving reloads as docs/viewer.md and docs/shader-contract.md
//! promise: a material edit stays unless the file changes that material, and a shader
//! parameter keeps its value while its name and type stay.

use std::time::Duration;

use image::RgbaImage;

use crate::common::gpu;
use crate::viewer::is_reload;
use crate::xvfb::{Viewer, Xvfb, require_tools};

/// A red ball (material `ball`) in front of the camera over a green floor (`floor`).
fn scene(ball: &str, floor: &str) -> String {
    format!(
        "[camera]\nfrom = [0.0, 0.0, 5.0]\nto = [0.0, 0.0, 0.0]\n\
         [materials.ball]\ncolor = {ball}\n[materials.floor]\ncolor = {floor}\n\
         [[spheres]]\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"ball\"\n\
         [[spheres]]\ncenter = [0.0, -1001.0, 0.0]\nradius = 1000.0\nmaterial = \"floor\"\n\
         [[lights]]\ntype = \"point\"\nposition = [2.0, 3.0, 4.0]\nintensity = 30.0\n"
    )
}

/// The centre of the image area, in window pixels.
fn image_centre(viewer: &Viewer) -> [u32; 2] {
    let [left, top, w, h] = viewer.image_area();
    [left + w / 2, top + h / 2]
}

fn rgb(img: &RgbaImage, [x, y]: [u32; 2]) -> [u8; 3] {
    let p = img.get_pixel(x, y).0;
    [p[0], p[1], p[2]]
}

/// Click the ball, make it a mirror in the panel: it reflects instead of being red. A
/// save that changes the floor keeps the edit; a save that changes the ball's material
/// takes the file's.
#[test]
fn a_material_edit_survives_reloads_unless_the_file_changes_that_material() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene("[0.9, 0.1, 0.1]", "[0.2, 0.6, 0.2]")).unwrap();
    let mut viewer = Viewer::start(&x, dir, &["--size", "640x480", "scene.toml"]);
    let shot = dir.join("shot.png");
    let ball = image_centre(&viewer);
    let red = |c: [u8; 3]| c[0] > 150 && c[0] > 2 * c[1].max(c[2]);
    let first = x.wait_for_still(&viewer.window, &shot, Duration::from_secs(10));
    assert!(red(rgb(&first, ball)), "the ball is red: {:?}", rgb(&first, ball));

    x.run("xdotool", &["mousemove", "--window", &viewer.window, &ball[0].to_string(), &ball[1].to_string()]);
    std::thread::sleep(Duration::from_millis(200));
    x.run("xdotool", &["click", "1"]);
    let selected = viewer.wait_for(Duration::from_secs(5), "the ball selected", |e| e["event"] == "selected");
    assert_eq!(selected["material"], "`ball`", "{selected}");
    let mirror = viewer.scroll_to(&x, "mirror", "RadioButton");
    viewer.click(&x, &mirror, 0.5);
    viewer.widget("mirror", "RadioButton", |w| w["checked"] == true);
    let mirrored =
        x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(10), "the ball a mirror", |img| {
            !red(rgb(img, ball))
        });
    let edited = rgb(&mirrored, ball);

    // Another material changes in the file: the edit stays.
    std::fs::write(&path, scene("[0.9, 0.1, 0.1]", "[0.6, 0.6, 0.2]")).unwrap();
    viewer.wait_for(Duration::from_secs(10), "the floor's reload", is_reload("scene"));
    let kept = x.wait_for_still(&viewer.window, &shot, Duration::from_secs(10));
    assert!(!red(rgb(&kept, ball)), "the mirror stays after the floor's reload: {:?}", rgb(&kept, ball));

    // The ball's own material changes in the file: the file wins.
    std::fs::write(&path, scene("[0.1, 0.1, 0.9]", "[0.6, 0.6, 0.2]")).unwrap();
    viewer.wait_for(Duration::from_secs(10), "the ball's reload", is_reload("scene"));
    let taken = x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(10), "the ball blue", |img| {
        let c = rgb(img, ball);
        c[2] > 150 && c[2] > 2 * c[0].max(c[1])
    });
    assert_ne!(rgb(&taken, ball), edited);
    viewer.quit(&x);
}

/// A shader with one parameter, `name`, in 0..1 (default 0.2), drawn as the red channel.
fn param_shader(name: &str, comment: &str) -> String {
    format!(
        "// {comment}\nstruct Params {{\n    {name}: f32, // @range 0.0 1.0 @default 0.2\n}}\n\
         @group(2) @binding(0) var<uniform> params: Params;\n\n\
         fn main_image(pixel: vec2<f32>) -> vec4<f32> {{\n    return vec4<f32>(params.{name}, 0.0, 0.0, 1.0);\n}}\n"
    )
}

/// Drag the parameter's slider near its end: the image follows. A save that keeps the
/// parameter's name and type keeps its value; one that renames it starts it again at
/// its default.
#[test]
fn a_shader_parameter_keeps_its_value_through_reloads_while_its_name_and_type_stay() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    let path = dir.join("p.wgsl");
    std::fs::write(&path, param_shader("level", "first")).unwrap();
    let mut viewer = Viewer::start(&x, dir, &["--size", "640x480", "--shader", "p.wgsl"]);
    let shot = dir.join("shot.png");
    let at = image_centre(&viewer);
    let default = rgb(&x.wait_for_still(&viewer.window, &shot, Duration::from_secs(10)), at)[0];

    let slider = viewer.scroll_to(&x, "level", "Slider");
    assert!((slider["value"].as_f64().unwrap() - 0.2).abs() < 1e-6, "{slider}");
    viewer.click(&x, &slider, 0.95);
    viewer.widget("level", "Slider", |w| w["value"].as_f64().is_some_and(|v| v > 0.8));
    let edited = x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(10), "brighter", |img| {
        rgb(img, at)[0] > default + 60
    });
    let edited = rgb(&edited, at)[0];

    std::fs::write(&path, param_shader("level", "second")).unwrap();
    viewer.wait_for(Duration::from_secs(10), "the shader's reload", is_reload("shader"));
    let kept = x.wait_for_still(&viewer.window, &shot, Duration::from_secs(10));
    assert_eq!(rgb(&kept, at)[0], edited, "the same name and type: the value stays");
    viewer.widget("level", "Slider", |w| w["value"].as_f64().is_some_and(|v| v > 0.8));

    std::fs::write(&path, param_shader("brightness", "renamed")).unwrap();
    viewer.wait_for(Duration::from_secs(10), "the renamed shader's reload", is_reload("shader"));
    x.wait_for_screen(&viewer.window, &shot, Duration::from_secs(10), "the default again", |img| {
        rgb(img, at)[0] == default
    });
    let renamed = viewer.widget("brightness", "Slider", |_| true);
    assert!((renamed["value"].as_f64().unwrap() - 0.2).abs() < 1e-6, "{renamed}");
    viewer.quit(&x);
}

/// The render-scale slider set below 1: the scene is traced smaller and the blit
/// (shaders/blit.wgsl) scales it up bilinearly. An image that varies only across stays
/// constant down every column after the scaling, whatever the rows' weights; a blit
/// that mixed a row by the vertical weight would not.
#[test]
fn a_lower_render_scale_scales_an_image_that_varies_across_only_across() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    // A sawtooth across, four trace pixels a tooth: neighbouring texels differ by 64.
    std::fs::write(
        dir.join("saw.wgsl"),
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    return vec4<f32>(fract(pixel.x / 4.0), 0.0, 0.0, 1.0);\n}\n",
    )
    .unwrap();
    let mut viewer = Viewer::start(&x, dir, &["--size", "640x480", "--shader", "saw.wgsl"]);
    let [left, top, width, height] = viewer.image_area();
    let slider = viewer.scroll_to(&x, "render scale", "Slider");
    viewer.click(&x, &slider, 0.15);
    let scaled = viewer.widget("render scale", "Slider", |w| w["value"].as_f64().is_some_and(|v| v < 0.9));
    let trace = viewer.wait_for(Duration::from_secs(10), "a smaller trace", |e| {
        e["event"] == "trace" && e["size"][0].as_u64().is_some_and(|w| w < u64::from(width) * 9 / 10)
    });
    let shot = dir.join("shot.png");
    let img = x.wait_for_still(&viewer.window, &shot, Duration::from_secs(10));
    let mut varying = 0;
    for column in left..left + width {
        let reds: Vec<u8> = (top..top + height).map(|y| img.get_pixel(column, y).0[0]).collect();
        let (lo, hi) = (reds.iter().min().unwrap(), reds.iter().max().unwrap());
        // One level for rounding: a mix of two equal texels is that texel to an ulp.
        if hi - lo > 1 {
            varying += 1;
        }
    }
    assert_eq!(
        varying, 0,
        "{varying} columns vary down the image (scale {}, trace {})",
        scaled["value"], trace["size"]
    );
    // And the scaling is smooth across: more distinct reds than the trace has texels' worth.
    let row: std::collections::BTreeSet<u8> =
        (left..left + width).map(|c| img.get_pixel(c, top + height / 2).0[0]).collect();
    assert!(row.len() > 8, "a smooth ramp across, not four steps: {row:?}");
    viewer.quit(&x);
}
