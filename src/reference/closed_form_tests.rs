//! The reference's shading against closed forms, pixel by pixel: at the centre pixel of
//! a 33 x 33 image the camera ray runs along the view axis, so the surface point, its
//! normal and every angle are known exactly. These share no code with the renderer
//! (`tests/suite/gpu_vs_reference.rs` checks the GPU the same way).

use glam::DVec3;

use crate::renderer::FrameParams;
use crate::scene::Scene;

/// The centre pixel's linear colour of `source` (a scene file) in the reference.
fn centre(source: &str) -> DVec3 {
    let scene = Scene::from_toml(source, "closed-form.toml").unwrap_or_else(|e| panic!("{e}"));
    let frame = FrameParams::new(&scene.camera, [33, 33]).unwrap();
    super::render(&scene, &frame).color[16 * 33 + 16]
}

fn assert_close(got: DVec3, want: DVec3, what: &str) {
    assert!((got - want).abs().max_element() < 1e-12, "{what}: {got} vs {want}");
}

/// A unit sphere at the origin seen from +z: the centre pixel sees (0, 0, 1), normal +z.
const HEAD_ON: &str = "ambient = [0.1, 0.1, 0.1]\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
                       [[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\n";

#[test]
fn a_point_light_falls_off_with_the_square_of_its_distance() {
    // 4 units from the light, cos = 1: 0.8 x (0.1 + 8 / 16).
    let lit =
        centre(&format!("{HEAD_ON}[[lights]]\ntype = \"point\"\nposition = [0, 0, 5]\nintensity = 8.0\n"));
    assert_close(lit, DVec3::splat(0.8 * (0.1 + 0.5)), "point light");
}

#[test]
fn lambert_follows_the_cosine_and_a_light_behind_the_surface_adds_nothing() {
    // The light 60 degrees off the normal: cos = 0.5.
    let angle = 60f64.to_radians();
    let direction = [-angle.sin(), 0.0, -angle.cos()];
    let light =
        |d: [f64; 3]| format!("[[lights]]\ntype = \"directional\"\ndirection = {d:?}\nintensity = 0.6\n");
    assert_close(
        centre(&format!("{HEAD_ON}{}", light(direction))),
        DVec3::splat(0.8 * (0.1 + 0.3)),
        "cos 0.5",
    );
    assert_close(
        centre(&format!("{HEAD_ON}{}", light([0.0, 0.0, 1.0]))),
        DVec3::splat(0.8 * 0.1),
        "from behind",
    );
}

#[test]
fn an_occluder_on_the_way_to_the_light_leaves_only_the_ambient() {
    // The light at (0, 3, 4) is sqrt(18) from (0, 0, 1) at 45 degrees off the normal; a
    // small sphere halfway blocks it (and stays out of the centre pixel's view).
    let light = "[[lights]]\ntype = \"point\"\nposition = [0, 3, 4]\nintensity = 9.0\n";
    let open = centre(&format!("{HEAD_ON}{light}"));
    assert_close(open, DVec3::splat(0.8 * (0.1 + 9.0 / 18.0 * 0.5f64.sqrt())), "unblocked");
    let blocked = centre(&format!("{HEAD_ON}{light}[[spheres]]\ncenter = [0, 1.5, 2.5]\nradius = 0.3\n"));
    assert_close(blocked, DVec3::splat(0.8 * 0.1), "blocked");
}

#[test]
fn a_highlight_seen_along_the_mirror_direction_adds_specular_times_radiance() {
    // Light from behind the camera: n . h = 1, so the highlight is specular x radiance
    // whatever the shininess.
    let source = "ambient = [0.1, 0.1, 0.1]\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
                  [materials.shiny]\ncolor = [0.5, 0.5, 0.5]\nspecular = 0.25\nshininess = 30.0\n\
                  [[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\nmaterial = \"shiny\"\n\
                  [[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nintensity = 0.6\n";
    assert_close(centre(source), DVec3::splat(0.5 * (0.1 + 0.6) + 0.25 * 0.6), "Blinn-Phong at n . h = 1");
}

#[test]
fn the_checker_colours_cells_by_the_parity_of_the_cell_behind_the_surface() {
    // A floor at y = 0 facing up, seen straight down; the point is nudged below the
    // floor (cell y = -1), so the cell (0, -1, 0) is odd (the checker's colour) and
    // (1, -1, 0) even (the material's).
    let floor = |x: f64| {
        format!(
            "ambient = [0.0, 0.0, 0.0]\n[camera]\nfrom = [{x}, 5, 0.5]\nto = [{x}, 0, 0.5]\nup = [0, 0, -1]\n\
             [materials.floor]\ncolor = [0.9, 0.8, 0.7]\nchecker = {{ color = [0.2, 0.3, 0.4], size = 1.0 }}\n\
             [[triangles]]\nvertices = [[-10, 0, 10], [10, 0, 10], [0, 0, -10]]\nmaterial = \"floor\"\n\
             [[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nintensity = 1.0\n"
        )
    };
    assert_close(centre(&floor(0.5)), DVec3::new(0.2, 0.3, 0.4), "odd cell");
    assert_close(centre(&floor(1.5)), DVec3::new(0.9, 0.8, 0.7), "even cell");
}

#[test]
fn a_head_on_mirror_shows_the_background_tinted_and_depth_zero_cuts_it_off() {
    let mirror = |depth: u32| {
        format!(
            "background = [0.2, 0.4, 0.6]\n[render]\ndepth = {depth}\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
             [materials.mirror]\ntype = \"mirror\"\ncolor = [0.5, 0.5, 0.5]\n\
             [[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\nmaterial = \"mirror\"\n"
        )
    };
    // The reflected ray goes straight back past the camera into the background.
    assert_close(centre(&mirror(1)), DVec3::new(0.1, 0.2, 0.3), "depth 1");
    assert_close(centre(&mirror(0)), DVec3::ZERO, "depth 0: the mirror's ray is cut off");
}

#[test]
fn index_matched_glass_passes_the_scene_behind_it_unchanged() {
    // Glass of index 1 reflects nothing (both Fresnel forms are 0 at cos = 1) and bends
    // nothing; the sphere behind is lit from the side (cos 45 degrees), its light passing
    // wide of the glass.
    let scene = |glass: bool, fresnel: &str| {
        let glass = if glass {
            "[materials.glass]\ntype = \"glass\"\nior = 1.0\ncolor = [1, 1, 1]\n\
             [[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\nmaterial = \"glass\"\n"
        } else {
            ""
        };
        format!(
            "ambient = [0.1, 0.1, 0.1]\n[render]\nfresnel = \"{fresnel}\"\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
             {glass}[[spheres]]\ncenter = [0, 0, -5]\nradius = 1.0\n\
             [[lights]]\ntype = \"directional\"\ndirection = [-0.7071067811865476, 0, -0.7071067811865476]\nintensity = 0.5\n"
        )
    };
    let behind = DVec3::splat(0.8 * (0.1 + 0.5 * 0.5f64.sqrt()));
    assert_close(centre(&scene(false, "exact")), behind, "no glass");
    assert_close(centre(&scene(true, "exact")), behind, "through glass, exact Fresnel");
    assert_close(centre(&scene(true, "schlick")), behind, "through glass, Schlick");
}
