//! The reference's shading against closed forms, pixel by pixel: at the centre pixel of
//! a 33 x 33 image the camera ray runs along the view axis, so the surface point, its
//! normal and every angle are known exactly. These share no code with the renderer
//! (`tests/suite/gpu_vs_reference.rs` checks the GPU the same way).

use glam::DVec3;

use crate::accuracy::{OffsetMethod, SphereForm, TriangleForm};
use crate::camera::Ray;
use crate::frame::FrameParams;
use crate::scene::{Sphere, Triangle};

/// The centre pixel's linear colour of `source` (a scene file) in the reference, the
/// same with either offset method (the scale-aware one recomputes the hit point from
/// the surface: it must be the same point).
fn centre(source: &str) -> DVec3 {
    let mut scene = crate::loader::from_toml(source, "closed-form.toml").unwrap_or_else(|e| panic!("{e}"));
    let frame = FrameParams::new(&scene.camera, [33, 33]).unwrap();
    let fixed = super::render(&scene, &frame).color[16 * 33 + 16];
    scene.accuracy.offset = OffsetMethod::ScaleAware;
    let scale_aware = super::render(&scene, &frame).color[16 * 33 + 16];
    assert!(
        (fixed - scale_aware).abs().max_element() < 1e-12,
        "fixed {fixed} against scale-aware {scale_aware}"
    );
    fixed
}

fn assert_close(got: DVec3, want: DVec3, what: &str) {
    assert!((got - want).abs().max_element() < 1e-12, "{what}: {got} vs {want}");
}

/// A unit sphere at the origin seen from +z: the centre pixel sees (0, 0, 1), normal +z.
/// The background is not black, so that a diffuse surface that reflected it would show.
const HEAD_ON: &str = "ambient = [0.1, 0.1, 0.1]\nbackground = [0.3, 0.5, 0.7]\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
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

/// A light 0.6 rad off the normal of a floor seen straight down: the half vector is
/// 0.3 rad off it, so the highlight is specular x cos(0.3)^shininess x radiance, and
/// Lambert's term cos(0.6) x radiance.
#[test]
fn a_highlight_off_the_mirror_direction_falls_off_as_the_half_angles_cosine_to_the_shininess() {
    let to_light = DVec3::new(0.6f64.sin(), 0.6f64.cos(), 0.0);
    let source = format!(
        "ambient = [0.1, 0.1, 0.1]\n[camera]\nfrom = [0, 5, 0]\nto = [0, 0, 0]\nup = [0, 0, -1]\n\
         [materials.shiny]\ncolor = [0.5, 0.5, 0.5]\nspecular = 0.25\nshininess = 8.0\n\
         [[triangles]]\nvertices = [[-10, 0, 10], [10, 0, 10], [0, 0, -10]]\nmaterial = \"shiny\"\n\
         [[lights]]\ntype = \"directional\"\ndirection = {:?}\nintensity = 0.6\n",
        (-to_light).to_array()
    );
    let want = 0.5 * (0.1 + 0.6 * 0.6f64.cos()) + 0.25 * 0.3f64.cos().powi(8) * 0.6;
    assert_close(centre(&source), DVec3::splat(want), "Blinn-Phong at n . h = cos 0.3");
}

#[test]
fn the_checker_colours_cells_by_the_parity_of_the_cell_behind_the_surface() {
    // A floor at y = 0 facing up, seen straight down; the point is nudged below the
    // floor (cell y = -1), so the cell (0, -1, 0) is odd (the checker's colour) and
    // (1, -1, 0) even (the material's).
    let (odd, even) = (DVec3::new(0.2, 0.3, 0.4), DVec3::new(0.9, 0.8, 0.7));
    assert_close(centre(&checker_floor(0.5, 0.0, 1.0)), odd, "odd cell");
    assert_close(centre(&checker_floor(1.5, 0.0, 1.0)), even, "even cell");
    // Squares of 2: x = 2.5, z = 0.5 is the cell (1, -1, 0), even; (5, -1, 1) if the
    // point were multiplied by the size instead of divided.
    assert_close(centre(&checker_floor(2.5, 0.0, 2.0)), even, "squares of 2");
    // The nudge is a thousandth of a square: with squares of 0.5 a floor at y = 0.001
    // is evaluated at y = 0.0005, still in the cell y = 0 (even); a nudge of 0.002
    // (a thousandth divided by the size) would reach the cell y = -1.
    assert_close(centre(&checker_floor(0.25, 0.001, 0.5)), even, "nudge in squares");
    // Seen from below, the cell behind the floor's outward face is still (0, -1, 0).
    let below = checker_floor(0.5, 0.0, 1.0).replace("from = [0.5, 5, 0.5]", "from = [0.5, -5, 0.5]");
    let ambient_only = below.replace("ambient = [0.0, 0.0, 0.0]", "ambient = [1.0, 1.0, 1.0]");
    assert_close(centre(&ambient_only), odd, "from below");
}

/// A floor at height `y` facing up with a checker of squares of `size`, seen straight
/// down at (`x`, 0.25 (`size` below 1) or 0.5), lit head on at full intensity.
fn checker_floor(x: f64, y: f64, size: f64) -> String {
    let z = if size < 1.0 { 0.25 * size } else { 0.5 };
    format!(
        "ambient = [0.0, 0.0, 0.0]\n[camera]\nfrom = [{x}, 5, {z}]\nto = [{x}, {y}, {z}]\nup = [0, 0, -1]\n\
         [materials.floor]\ncolor = [0.9, 0.8, 0.7]\nchecker = {{ color = [0.2, 0.3, 0.4], size = {size} }}\n\
         [[triangles]]\nvertices = [[-10, {y}, 10], [10, {y}, 10], [0, {y}, -10]]\nmaterial = \"floor\"\n\
         [[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nintensity = 1.0\n"
    )
}

/// Cells far past the range of an integer saturate, as the shader's `i32` conversion
/// does, and their parity sum wraps as WGSL's integers do: a checker of tiny squares
/// seen at large coordinates is shaded, not a panic on overflow.
#[test]
fn a_checker_of_cells_past_the_integer_range_shades_without_overflow() {
    let colour = centre(&checker_floor(3.0, 0.0, 1.0e-30));
    assert!(colour.is_finite() && colour.min_element() > 0.0, "{colour}");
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

/// Between two facing mirrors the centre ray bounces for ever; at depth `d` it sees
/// `d + 1` surfaces, each through one more tint: e (1 + c + ... + c^d) of glowing
/// mirrors of tint c.
#[test]
fn facing_mirrors_show_one_more_reflection_per_level_of_depth() {
    let (e, c) = (0.1f64, 0.5f64);
    let mirrors = |depth: u32| {
        format!(
            "[render]\ndepth = {depth}\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
             [materials.mirror]\ntype = \"mirror\"\ncolor = [{c}, {c}, {c}]\nemission = [{e}, {e}, {e}]\n\
             [[triangles]]\nvertices = [[-50, -50, -5], [50, -50, -5], [0, 50, -5]]\nmaterial = \"mirror\"\n\
             [[triangles]]\nvertices = [[-50, -50, 15], [50, -50, 15], [0, 50, 15]]\nmaterial = \"mirror\"\n"
        )
    };
    for depth in [0, 1, 2, 5] {
        let want = e * (0..=depth).map(|i| c.powi(i as i32)).sum::<f64>();
        assert_close(centre(&mirrors(depth)), DVec3::splat(want), &format!("depth {depth}"));
    }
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

#[test]
fn every_sphere_form_gives_the_analytic_hits() {
    let sphere = Sphere { center: DVec3::new(1.0, 2.0, 3.0), radius: 2.0, material: 0 };
    let ray = |o: DVec3, d: DVec3| Ray { origin: sphere.center + o, direction: d.normalize() };
    for form in SphereForm::ALL {
        let hit = |r: Ray| super::intersect_sphere(form, &r, &sphere, 0.0, super::NO_HIT);
        assert!((hit(ray(DVec3::new(0.0, 0.0, 7.0), -DVec3::Z)) - 5.0).abs() < 1e-12, "{form}: outside");
        assert!((hit(ray(DVec3::new(0.0, 0.0, 1.0), -DVec3::Z)) - 3.0).abs() < 1e-12, "{form}: inside");
        // Off-axis by 1.2: the chord's half is 1.6, so t = 7 - 1.6.
        assert!((hit(ray(DVec3::new(1.2, 0.0, 7.0), -DVec3::Z)) - 5.4).abs() < 1e-12, "{form}: off axis");
        assert_eq!(hit(ray(DVec3::new(2.5, 0.0, 7.0), -DVec3::Z)), super::NO_HIT, "{form}: beside");
        assert_eq!(hit(ray(DVec3::new(0.0, 0.0, 7.0), DVec3::Z)), super::NO_HIT, "{form}: behind");
        let near =
            super::intersect_sphere(form, &ray(DVec3::new(0.0, 0.0, 7.0), -DVec3::Z), &sphere, 0.0, 4.0);
        assert_eq!(near, super::NO_HIT, "{form}: beyond t_max");
    }
}

#[test]
fn every_triangle_form_gives_the_hits_distance_and_barycentrics() {
    let triangle = Triangle {
        vertices: [DVec3::new(1.0, 1.0, 1.0), DVec3::new(3.0, 1.0, 1.0), DVec3::new(1.0, 5.0, 1.0)],
        normals: None,
        material: 0,
    };
    // The point a + 0.25 (b - a) + 0.5 (c - a) = (1.5, 3, 1), from 4 units above.
    let down = Ray { origin: DVec3::new(1.5, 3.0, 5.0), direction: -DVec3::Z };
    let beside = Ray { origin: DVec3::new(2.6, 4.0, 5.0), direction: -DVec3::Z };
    for form in TriangleForm::ALL {
        let tbg = super::intersect_triangle(form, &down, &triangle, 0.0, super::NO_HIT);
        assert!((tbg - DVec3::new(4.0, 0.25, 0.5)).length() < 1e-12, "{form}: {tbg}");
        let up = Ray { direction: DVec3::Z, ..down };
        assert_eq!(
            super::intersect_triangle(form, &up, &triangle, 0.0, super::NO_HIT).x,
            super::NO_HIT,
            "{form}"
        );
        assert_eq!(
            super::intersect_triangle(form, &beside, &triangle, 0.0, super::NO_HIT).x,
            super::NO_HIT,
            "{form}"
        );
        assert_eq!(
            super::intersect_triangle(form, &down, &triangle, 0.0, 3.0).x,
            super::NO_HIT,
            "{form}: t_max"
        );
    }
}

/// Every pixel of the image is the pixel its index says: a lopsided scene's hit mask
/// is the camera ray of each pixel, cast on its own.
#[test]
fn each_pixel_is_traced_through_its_own_centre() {
    let source = "[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n[film]\nwidth = 1.0\nheight = 0.6\ndistance = 2.0\n\
                  [[spheres]]\ncenter = [1.2, 0.7, 0]\nradius = 0.9\n\
                  [[triangles]]\nvertices = [[-2.5, -1.5, 0], [-0.5, -1.5, 0], [-2.5, 1.0, 0]]\n";
    let scene = crate::loader::from_toml(source, "lopsided.toml").unwrap();
    let resolution = [20, 12];
    let frame = FrameParams::new(&scene.camera, resolution).unwrap();
    let image = super::render(&scene, &frame);
    let basis = scene.camera.basis().unwrap();
    let mut hits = 0;
    for j in 0..12 {
        for i in 0..20 {
            let ray = basis.ray_for_pixel(&scene.camera.film, i, j, resolution);
            let expected = super::hit_distance(&scene, &ray).is_some();
            assert_eq!(image.hit[(j * 20 + i) as usize], expected, "pixel {i},{j}");
            hits += usize::from(expected);
        }
    }
    assert!(hits > 20 && hits < 200, "a lopsided mask: {hits} of 240");
    // One camera ray per pixel, and one shadow ray per lit hit at most (no lights: none).
    assert_eq!(image.rays, 240);
    let banded =
        super::render_progressive(&scene, &frame, 3, &std::sync::atomic::AtomicBool::new(false), |_, _| {})
            .unwrap();
    assert_eq!(banded.rays, 240, "the bands' rays add up");
    let rgba = image.to_rgba8();
    assert_eq!(rgba.dimensions(), (20, 12));
    for (k, c) in image.color.iter().enumerate() {
        let want =
            [super::linear_to_srgb8(c.x), super::linear_to_srgb8(c.y), super::linear_to_srgb8(c.z), 255];
        assert_eq!(rgba.as_raw()[4 * k..4 * k + 4], want, "pixel {k}");
    }
}

/// A triangle's hit point and its interpolated shading normal: the point
/// a + 0.25 (b - a) + 0.5 (c - a) (no corner at the origin, so that every corner's share
/// counts) seen straight down, a point light 2 above it, and vertex
/// normals whose barycentric mean (0.25, 0.25, 0.5 of them) tilts the shading normal.
#[test]
fn a_triangles_point_and_interpolated_normal_have_their_closed_form() {
    let s = 0.5f64.sqrt();
    let (na, nb, nc) = (DVec3::Y, DVec3::new(s, s, 0.0), DVec3::new(0.0, s, s));
    let mesh = |normals: &str| {
        format!(
            "ambient = [0.1, 0.1, 0.1]\n[camera]\nfrom = [1.5, 5, 2.0]\nto = [1.5, 0, 2.0]\nup = [0, 0, -1]\n\
             [[meshes]]\nvertices = [[1, 0, 3], [3, 0, 3], [1, 0, 1]]\nindices = [[0, 1, 2]]\n{normals}\
             [[lights]]\ntype = \"point\"\nposition = [1.5, 2, 2.0]\nintensity = 4.0\n"
        )
    };
    assert_close(centre(&mesh("")), DVec3::splat(0.8 * (0.1 + 1.0)), "flat: cos 1 at distance 2");
    let normals = format!("normals = [{:?}, {:?}, {:?}]\n", na.to_array(), nb.to_array(), nc.to_array());
    let shading = (0.25 * na + 0.25 * nb + 0.5 * nc).normalize();
    assert_close(centre(&mesh(&normals)), DVec3::splat(0.8 * (0.1 + shading.y)), "interpolated normal");
}

/// A light the surface faces but its shading normal turns from adds nothing (and
/// subtracts nothing): only the ambient.
#[test]
fn a_light_behind_the_shading_normal_adds_nothing() {
    let s = 0.5f64.sqrt();
    let normals = format!("normals = [{:?}, {:?}, {:?}]\n", [0.0, 1.0, 0.0], [s, s, 0.0], [0.0, s, s]);
    // Above the plane (geometric normal +y) but against the tilted shading normal.
    let to_light = DVec3::new(-1.0, 0.1, -0.5).normalize();
    let shading = (0.25 * DVec3::Y + 0.25 * DVec3::new(s, s, 0.0) + 0.5 * DVec3::new(0.0, s, s)).normalize();
    assert!(to_light.y > 0.0 && shading.dot(to_light) < 0.0);
    let source = format!(
        "ambient = [0.1, 0.1, 0.1]\n[camera]\nfrom = [1.5, 5, 2.0]\nto = [1.5, 0, 2.0]\nup = [0, 0, -1]\n\
         [[meshes]]\nvertices = [[1, 0, 3], [3, 0, 3], [1, 0, 1]]\nindices = [[0, 1, 2]]\n{normals}\
         [[lights]]\ntype = \"directional\"\ndirection = {:?}\nintensity = 1.0\n",
        (-to_light).to_array()
    );
    assert_close(centre(&source), DVec3::splat(0.8 * 0.1), "ambient only");
}

/// A mirror's own highlight adds to what it reflects.
#[test]
fn a_mirror_with_a_highlight_adds_it_to_the_reflection() {
    let source = "background = [0.2, 0.4, 0.6]\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
                  [materials.mirror]\ntype = \"mirror\"\ncolor = [0.5, 0.5, 0.5]\nspecular = 0.25\n\
                  [[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\nmaterial = \"mirror\"\n\
                  [[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nintensity = 0.6\n";
    assert_close(
        centre(source),
        DVec3::new(0.1, 0.2, 0.3) + DVec3::splat(0.25 * 0.6),
        "reflection + highlight",
    );
}

/// A light exactly in the surface's plane does not light it, even where the shading
/// normal leans towards it.
#[test]
fn a_light_in_the_surfaces_plane_adds_nothing() {
    let s = 0.5f64.sqrt();
    let normals = format!("normals = [{:?}, {:?}, {:?}]\n", [0.0, 1.0, 0.0], [s, s, 0.0], [0.0, s, s]);
    let source = format!(
        "ambient = [0.1, 0.1, 0.1]\n[camera]\nfrom = [1.5, 5, 2.0]\nto = [1.5, 0, 2.0]\nup = [0, 0, -1]\n\
         [[meshes]]\nvertices = [[1, 0, 3], [3, 0, 3], [1, 0, 1]]\nindices = [[0, 1, 2]]\n{normals}\
         [[lights]]\ntype = \"directional\"\ndirection = [-1, 0, 0]\nintensity = 1.0\n"
    );
    assert_close(centre(&source), DVec3::splat(0.8 * 0.1), "ambient only");
}

/// One camera ray per pixel and one shadow ray per hit the light faces.
#[test]
fn the_ray_count_is_camera_rays_plus_shadow_rays() {
    let source = "[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
                  [[spheres]]\ncenter = [1.2, 0.7, 0]\nradius = 0.9\n\
                  [[triangles]]\nvertices = [[-2.5, -1.5, 0], [-0.5, -1.5, 0], [-2.5, 1.0, 0]]\n\
                  [[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nintensity = 1.0\n";
    let scene = crate::loader::from_toml(source, "lit.toml").unwrap();
    let frame = FrameParams::new(&scene.camera, [20, 12]).unwrap();
    let image = super::render(&scene, &frame);
    let hits = image.hit.iter().filter(|h| **h).count() as u64;
    assert!(hits > 0);
    assert_eq!(image.rays, 240 + hits, "the light is behind the camera: every hit faces it");
}

/// With 9 samples a pixel inside one flat, evenly lit surface averages 9 equal colours:
/// the closed form.
#[test]
fn supersampling_a_uniform_region_gives_its_colour() {
    let source = "ambient = [0.1, 0.1, 0.1]\n[render]\nsamples = 9\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
                  [[triangles]]\nvertices = [[-5, -5, 0], [5, -5, 0], [0, 5, 0]]\n\
                  [[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nintensity = 0.5\n";
    assert_close(centre(source), DVec3::splat(0.8 * 0.6), "9 samples of cos 1");
}

/// Every sample of a pixel falls inside the pixel: a glowing ring around the centre
/// pixel's footprint (a film of 33 at distance 10 from a plane at distance 10 makes a
/// pixel one unit wide there; the ring leaves a hole of 2 units) is not seen by it,
/// while each neighbour, half of which the ring covers, sees both (3 to 6 of its 9
/// stratified samples: a column of 3 on either side of the edge, and one across it).
#[test]
fn supersampling_samples_only_the_pixels_own_footprint() {
    let quad = |x0: f64, x1: f64, y0: f64, y1: f64| {
        format!(
            "[[meshes]]\nvertices = [[{x0}, {y0}, 0], [{x1}, {y0}, 0], [{x1}, {y1}, 0], [{x0}, {y1}, 0]]\n\
             indices = [[0, 1, 2], [0, 2, 3]]\nmaterial = \"glow\"\n"
        )
    };
    let source = format!(
        "ambient = [0, 0, 0]\n[render]\nsamples = 9\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
         [film]\nwidth = 33.0\nheight = 33.0\ndistance = 10.0\n\
         [materials.glow]\ncolor = [0, 0, 0]\nemission = [1, 1, 1]\n{}{}{}{}",
        quad(-20.0, -1.0, -20.0, 20.0),
        quad(1.0, 20.0, -20.0, 20.0),
        quad(-1.0, 1.0, 1.0, 20.0),
        quad(-1.0, 1.0, -20.0, -1.0),
    );
    assert_close(centre(&source), DVec3::ZERO, "the hole");
    let scene = crate::loader::from_toml(&source, "ring.toml").unwrap_or_else(|e| panic!("{e}"));
    let image = super::render(&scene, &FrameParams::new(&scene.camera, [33, 33]).unwrap());
    for neighbour in [16 * 33 + 15, 16 * 33 + 17, 15 * 33 + 16, 17 * 33 + 16] {
        let c = image.color[neighbour].x;
        assert!(c > 0.0 && c < 1.0, "pixel {neighbour} sees the edge: {c}");
    }
}

/// Through the BVH every pixel finds what brute force finds: the same hit, distance and
/// colour, for a grid of spheres and triangles seen at an angle and straight down an
/// axis (whose rays have zero direction components: the box test's guarded case).
#[test]
fn the_bvh_finds_what_brute_force_finds() {
    let mut source = String::from("ambient = [0.1, 0.1, 0.1]\n");
    for (camera, name) in [
        ("[camera]\nfrom = [7, 5, 9]\nto = [0, 0, 0]\n", "angled"),
        ("[camera]\nfrom = [0, 0, 12]\nto = [0, 0, 0]\n", "down the axis"),
    ] {
        source.truncate("ambient = [0.1, 0.1, 0.1]\n".len());
        source.push_str(camera);
        for (k, (x, y, z)) in
            (0..4).flat_map(|x| (0..4).flat_map(move |y| (0..3).map(move |z| (x, y, z)))).enumerate()
        {
            let c = [f64::from(x) * 1.5 - 2.25, f64::from(y) * 1.5 - 2.25, f64::from(z) * 1.5 - 1.5];
            if k % 3 == 0 {
                let t = |dx: f64, dy: f64| format!("[{}, {}, {}]", c[0] + dx, c[1] + dy, c[2]);
                source.push_str(&format!(
                    "[[triangles]]\nvertices = [{}, {}, {}]\n",
                    t(-0.5, -0.5),
                    t(0.5, -0.4),
                    t(0.0, 0.6)
                ));
            } else {
                source.push_str(&format!(
                    "[[spheres]]\ncenter = {c:?}\nradius = {}\n",
                    0.3 + 0.05 * f64::from(z)
                ));
            }
        }
        source.push_str("[[lights]]\ntype = \"point\"\nposition = [3, 6, 8]\nintensity = 60.0\n");
        let mut scene = crate::loader::from_toml(&source, "grid.toml").unwrap_or_else(|e| panic!("{e}"));
        let frame = FrameParams::new(&scene.camera, [40, 30]).unwrap();
        scene.accuracy.accel = crate::accuracy::Accel::Bvh;
        let bvh = super::render(&scene, &frame);
        scene.accuracy.accel = crate::accuracy::Accel::None;
        let brute = super::render(&scene, &frame);
        let hits = bvh.hit.iter().filter(|h| **h).count();
        assert!(hits > 200 && hits < 1100, "{name}: {hits} of 1200 pixels hit");
        assert_eq!(bvh.hit, brute.hit, "{name}");
        assert_eq!(bvh.t, brute.t, "{name}");
        assert_eq!(bvh.color, brute.color, "{name}");
    }
}

/// The f32 CPU mode (the GPU's arithmetic, on the CPU) finds the f64 reference's hits on
/// a well-conditioned view: the same mask but for pixels within f32 rounding of a
/// silhouette, and the same distances to f32 precision.
#[test]
fn the_f32_cpu_mode_finds_the_f64_hits() {
    let source = "[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
                  [[spheres]]\ncenter = [1.2, 0.7, 0]\nradius = 0.9\n\
                  [[triangles]]\nvertices = [[-2.5, -1.5, 0], [-0.5, -1.5, 0], [-2.5, 1.0, 0]]\n";
    let mut scene = crate::loader::from_toml(source, "f32.toml").unwrap();
    for accel in crate::accuracy::Accel::ALL {
        scene.accuracy.accel = accel;
        let frame = FrameParams::new(&scene.camera, [40, 24]).unwrap();
        let f64_image = super::render(&scene, &frame);
        let (hit, t) = super::hits_f32(&scene, &frame);
        assert_eq!((hit.len(), t.len()), (960, 960), "{accel}");
        let differ = hit.iter().zip(&f64_image.hit).filter(|(a, b)| a != b).count();
        assert!(differ <= 2, "{accel}: {differ} pixels differ");
        let hits = hit.iter().filter(|h| **h).count();
        assert!(hits > 50, "{accel}: {hits} hits");
        for k in 0..960 {
            if hit[k] && f64_image.hit[k] {
                let rel = (f64::from(t[k]) - f64_image.t[k]).abs() / f64_image.t[k];
                assert!(rel < 1e-5, "{accel}: pixel {k}: t {} against {}", t[k], f64_image.t[k]);
            }
        }
    }
}

/// Through index-matched glass with the exact Fresnel weights (0 here) no reflected ray
/// is spawned at all: one pixel traces the camera ray, the ray through the glass, the ray
/// out of it and the shadow ray of the diffuse sphere behind: 4.
#[test]
fn glass_that_reflects_nothing_spawns_no_reflected_rays() {
    let source = "[render]\nfresnel = \"exact\"\n[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n\
                  [materials.glass]\ntype = \"glass\"\nior = 1.0\ncolor = [1, 1, 1]\n\
                  [[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\nmaterial = \"glass\"\n\
                  [[spheres]]\ncenter = [0, 0, -5]\nradius = 1.0\n\
                  [[lights]]\ntype = \"directional\"\ndirection = [-0.7071067811865476, 0, -0.7071067811865476]\nintensity = 0.5\n";
    let scene = crate::loader::from_toml(source, "glass.toml").unwrap();
    let frame = FrameParams::new(&scene.camera, [1, 1]).unwrap();
    assert_eq!(super::render(&scene, &frame).rays, 4);
}

/// `surface_at` on its own, for a sphere of radius 2 and a triangle in a plane, neither
/// through the origin (so that a normal scaled by the radius, or a corner's position
/// added for subtracted, shows), each hit from outside and from inside or behind: the
/// hit point, the unit normal facing the ray, and which side the ray came from.
#[test]
fn a_surface_has_its_point_a_unit_normal_facing_the_ray_and_its_side() {
    let source = "[camera]\nfrom = [0, 0, 20]\nto = [0, 0, 0]\n\
                  [[spheres]]\ncenter = [1, 2, 3]\nradius = 2.0\n\
                  [[triangles]]\nvertices = [[10, 1, 0], [12, 1, 0], [10, 1, -2]]\n";
    let mut scene = crate::loader::from_toml(source, "surfaces.toml").unwrap_or_else(|e| panic!("{e}"));
    let s3 = 3.0f64.sqrt();
    // (origin, direction, point, outward normal, entering)
    let cases = [
        // Off-axis onto the sphere from +z: (2, 2, 3 + √3), normal (1, 0, √3) / 2.
        (
            DVec3::new(2.0, 2.0, 10.0),
            -DVec3::Z,
            DVec3::new(2.0, 2.0, 3.0 + s3),
            DVec3::new(0.5, 0.0, s3 / 2.0),
            true,
        ),
        // From the sphere's centre out along +x.
        (DVec3::new(1.0, 2.0, 3.0), DVec3::X, DVec3::new(3.0, 2.0, 3.0), DVec3::X, false),
        // Down onto the triangle at a + 0.25 (b - a) + 0.5 (c - a); its normal is +y.
        (DVec3::new(10.5, 5.0, -1.0), -DVec3::Y, DVec3::new(10.5, 1.0, -1.0), DVec3::Y, true),
        // Up onto its back.
        (DVec3::new(10.5, -5.0, -1.0), DVec3::Y, DVec3::new(10.5, 1.0, -1.0), DVec3::Y, false),
    ];
    for offset in [OffsetMethod::Fixed, OffsetMethod::ScaleAware] {
        scene.accuracy.offset = offset;
        let frame = super::Frame::for_rays(&scene).unwrap();
        for (origin, direction, point, outward, entering) in cases {
            let ray = Ray { origin, direction };
            let hit = super::closest_hit(&frame, &ray, 0.0, super::NO_HIT);
            let surface = super::surface_at(&frame, &ray, &hit);
            let what = format!("{offset:?} from {origin} along {direction}");
            assert_close(surface.position, point, &format!("{what}: point"));
            let facing = if entering { outward } else { -outward };
            assert_close(surface.geometric_normal, facing, &format!("{what}: geometric normal"));
            assert_close(surface.shading_normal, facing, &format!("{what}: shading normal"));
            assert_eq!(surface.entering, entering, "{what}: entering");
        }
    }
}
