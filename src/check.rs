//! `raysandbox check SCENE.toml`: what the scene's pipeline will contain, each accuracy
//! knob with where its value came from, and the facts of the scene that decide whether
//! that value is accurate enough, each weighed against the error measured for it in
//! docs/accuracy.md and docs/scale.md. One line per item.

use std::collections::HashMap;

use glam::DVec3;

use crate::accuracy::{Accel, Accuracy, OffsetMethod, SphereForm, TriangleForm};
use crate::features::Features;
use crate::scene::Scene;

/// Where a knob's value came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The default: the file does not set it.
    Default,
    /// The file's `[render]` table.
    File,
    /// The command line, over the file.
    CommandLine,
}

impl Source {
    fn name(self) -> &'static str {
        match self {
            Source::Default => "default",
            Source::File => "set in the file",
            Source::CommandLine => "set on the command line",
        }
    }
}

/// Which `[render]` keys `source` (a scene file's text) sets; empty if it has none or
/// does not parse (it was validated before).
pub fn render_keys(source: &str) -> Vec<String> {
    let Ok(table) = source.parse::<toml::Table>() else {
        return Vec::new();
    };
    match table.get("render") {
        Some(toml::Value::Table(render)) => render.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// The distance in sphere radii from the eye beyond which the lecture's sphere form is
/// flagged: at 1e3 radii it gets 4.05% of a sphere's pixels wrong (hit for miss or miss
/// for hit), at 1e4 54.4%, on the diffuse scene (about 1e1) none (docs/accuracy.md).
/// A decade below the first failure measured; no sweep between 1e1 and 1e3 yet.
const LECTURE_SPHERE_SAFE_RATIO: f64 = 1e2;

/// The triangle size (shortest edge) below which Moller-Trumbore's absolute determinant
/// epsilon (1e-6) is flagged: it drops 896 of 4,096 pixels of triangles of size 1e-4
/// (tests/suite/extremes.rs, README "Speed against accuracy"). The determinant scales
/// with the square of the edges, so edges below 1e-3 fall under the epsilon even face
/// on; flagged a decade before.
const MOLLER_TRUMBORE_MIN_EDGE: f64 = 1e-2;

/// The fixed offset along the normal (shaders/raytrace.wgsl `SHADOW_EPSILON`). Flagged
/// when an f32 ulp of the hit points comes within a factor of 4 of it: the lecture's hit
/// point o + t·d is off by a few ulps, and the acne scene at 1e5 (ulp 7.8e-3) self-shadows.
const FIXED_OFFSET: f64 = 1e-4;

/// Below this many objects brute force is faster than the BVH (docs/scale.md: the
/// crossover was at 10 triangles).
const BVH_CROSSOVER: usize = 10;

/// The report for `scene`; `source(knob)` says where each knob's value came from
/// (`"sphere"`, `"triangle"`, `"offset"`, `"accel"`).
pub fn check_lines(scene: &Scene, source: impl Fn(&str) -> Source) -> Vec<String> {
    let features = Features::of(scene);
    let built = features.built_accuracy(scene.accuracy);
    let mut lines = vec![objects_line(scene), shader_line(features, built)];
    lines.push(sphere_line(scene, source("sphere")));
    lines.push(triangle_line(scene, source("triangle")));
    lines.push(offset_line(scene, source("offset")));
    lines.push(accel_line(scene, source("accel")));
    lines
}

fn objects_line(scene: &Scene) -> String {
    format!(
        "objects: {} spheres, {} triangles, {} materials, {} lights",
        scene.spheres.len(),
        scene.triangles.len(),
        scene.materials.len(),
        scene.lights.len()
    )
}

fn shader_line(features: Features, built: Accuracy) -> String {
    let mut parts = features.names();
    if parts.is_empty() {
        parts.push("no objects");
    }
    let depth = if features.reflective() {
        format!("depth {}", built.depth)
    } else {
        "no bounces (no mirrors or glass)".to_string()
    };
    let accel = match built.accel {
        Accel::Bvh => "BVH",
        Accel::None => "brute force",
    };
    format!("shader: {}; {accel}; {depth}; {} spp", parts.join(", "), built.samples)
}

fn sphere_line(scene: &Scene, source: Source) -> String {
    let form = scene.accuracy.sphere;
    let head = format!("sphere: {form} ({})", source.name());
    let eye = scene.camera.from;
    let farthest = scene
        .spheres
        .iter()
        .enumerate()
        .map(|(i, s)| (i, (s.center - eye).length() / s.radius))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let Some((index, ratio)) = farthest else {
        return format!("{head} — no spheres: not compiled in");
    };
    let fact = format!("sphere {index} is {} radii from the eye", sci(ratio));
    match form {
        SphereForm::Lecture if ratio > LECTURE_SPHERE_SAFE_RATIO => format!(
            "{head} — {fact}: the lecture form gets 4% of a sphere's pixels wrong at 1e3 radii and \
             54% at 1e4 (docs/accuracy.md); stable has no such error at the same cost"
        ),
        SphereForm::Lecture => format!(
            "{head} — {fact}: within {} radii, a decade short of 1e3, where the lecture form starts to \
             go wrong (docs/accuracy.md)",
            sci(LECTURE_SPHERE_SAFE_RATIO)
        ),
        SphereForm::Stable => format!("{head} — {fact}: the stable form is right at every distance measured"),
    }
}

fn triangle_line(scene: &Scene, source: Source) -> String {
    let form = scene.accuracy.triangle;
    let head = format!("triangle: {form} ({})", source.name());
    if scene.triangles.is_empty() {
        return format!("{head} — no triangles: not compiled in");
    }
    let shared = shared_edges(scene);
    let shortest = scene
        .triangles
        .iter()
        .flat_map(|t| {
            let [a, b, c] = t.vertices;
            [(b - a).length(), (c - b).length(), (a - c).length()]
        })
        .fold(f64::INFINITY, f64::min);
    let plural = if shared == 1 { "" } else { "s" };
    let fact = format!("{shared} shared edge{plural}, shortest edge {}", sci(shortest));
    match form {
        TriangleForm::Cramer if shared > 0 => format!(
            "{head} — {fact}: Cramer's rule lets rays through shared edges (0.77% of the pixels \
             of a quad's diagonal, docs/accuracy.md); watertight leaves none"
        ),
        TriangleForm::MollerTrumbore if shortest < MOLLER_TRUMBORE_MIN_EDGE => format!(
            "{head} — {fact}: Moller-Trumbore's 1e-6 determinant epsilon drops hits on triangles \
             this small (896 of 4,096 pixels at size 1e-4); watertight has no epsilon"
        ),
        TriangleForm::Watertight => format!("{head} — {fact}: no cracks and no epsilon"),
        _ => format!("{head} — {fact}: no failure measured for this form here"),
    }
}

fn offset_line(scene: &Scene, source: Source) -> String {
    let method = scene.accuracy.offset;
    let head = format!("offset: {method} ({})", source.name());
    let magnitude = coordinate_magnitude(scene);
    // The spacing of f32 values at that magnitude: a hit point is only known to about it.
    let ulp = magnitude * f64::from(f32::EPSILON);
    let fact = format!("largest coordinate seen {}, an f32 ulp there is {}", sci(magnitude), sci(ulp));
    match method {
        OffsetMethod::Fixed if ulp > FIXED_OFFSET / 4.0 => format!(
            "{head} — {fact}, near the fixed offset {}: shadow acne (the acne scene at 1e5 self-shadows, \
             docs/accuracy.md); scale-aware grows with the coordinates",
            sci(FIXED_OFFSET)
        ),
        OffsetMethod::Fixed => {
            format!("{head} — {fact}, far below the fixed offset {}: no acne", sci(FIXED_OFFSET))
        }
        OffsetMethod::ScaleAware => format!("{head} — {fact}: the offset grows with it"),
    }
}

fn accel_line(scene: &Scene, source: Source) -> String {
    let accel = scene.accuracy.accel;
    let head = format!("accel: {accel} ({})", source.name());
    let objects = scene.spheres.len() + scene.triangles.len();
    let fact = format!("{objects} objects");
    match accel {
        Accel::Bvh if objects < BVH_CROSSOVER => format!(
            "{head} — {fact}: below {BVH_CROSSOVER}, where brute force measured faster (docs/scale.md); \
             the image is the same"
        ),
        Accel::None if objects >= BVH_CROSSOVER => format!(
            "{head} — {fact}: brute force costs every ray every object (1.2 s a frame at 1k triangles, \
             docs/scale.md); the BVH draws the same image"
        ),
        _ => format!("{head} — {fact}"),
    }
}

/// Edges that two or more triangles have, by exact vertex positions.
fn shared_edges(scene: &Scene) -> usize {
    let key = |p: DVec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let mut edges: HashMap<([u64; 3], [u64; 3]), u32> = HashMap::new();
    for t in &scene.triangles {
        let v = t.vertices.map(key);
        for (a, b) in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
            *edges.entry(if a < b { (a, b) } else { (b, a) }).or_default() += 1;
        }
    }
    edges.values().filter(|&&n| n > 1).count()
}

/// The image the hit points are sampled on: enough to see every object that covers a
/// few percent of the view, cheap for the f64 reference.
const SAMPLE_RESOLUTION: [u32; 2] = [64, 36];

/// The largest absolute coordinate of the points where secondary rays start: the hit
/// points of camera rays on a coarse grid, traced by the f64 reference with the robust
/// knobs, and the eye. What matters is where the surfaces are seen, not how far they
/// reach: the ground of spheres.toml is a sphere of radius 1000, hit near the origin.
fn coordinate_magnitude(scene: &Scene) -> f64 {
    let max = |p: DVec3| p.abs().max_element();
    let eye = max(scene.camera.from);
    let (Ok(basis), Ok(frame)) =
        (scene.camera.basis(), crate::renderer::FrameParams::new(&scene.camera, SAMPLE_RESOLUTION))
    else {
        return eye;
    };
    let robust = Scene { accuracy: crate::fixtures::REFERENCE_ACCURACY, ..scene.clone() };
    let image = crate::reference::render(&robust, &frame);
    let [w, h] = SAMPLE_RESOLUTION;
    let mut magnitude = eye;
    for j in 0..h {
        for i in 0..w {
            let k = (j * w + i) as usize;
            if image.hit[k] {
                let ray = basis.ray_for_pixel(&scene.camera.film, i, j, SAMPLE_RESOLUTION);
                magnitude = magnitude.max(max(ray.origin + image.t[k] * ray.direction));
            }
        }
    }
    magnitude
}

/// `x` in scientific notation with two significant figures (1.2e4).
fn sci(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    format!("{x:.1e}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{acne_scene, far_sphere_scene, quad_scene};

    fn lines(scene: &Scene) -> Vec<String> {
        check_lines(scene, |_| Source::Default)
    }

    #[test]
    fn a_far_sphere_is_named_with_its_distance_in_radii() {
        let report = lines(&far_sphere_scene(1e4));
        let sphere = report.iter().find(|l| l.starts_with("sphere:")).unwrap();
        assert!(sphere.contains("is 1.0e4 radii from the eye") && sphere.contains("54%"), "{sphere}");
        let near = lines(&far_sphere_scene(10.0));
        let sphere = near.iter().find(|l| l.starts_with("sphere:")).unwrap();
        assert!(!sphere.contains("54%"), "{sphere}");
    }

    #[test]
    fn a_quad_has_one_shared_edge_and_cramer_is_flagged() {
        let report = lines(&quad_scene());
        let triangle = report.iter().find(|l| l.starts_with("triangle:")).unwrap();
        assert!(
            triangle.contains("1 shared edge,") && triangle.contains("watertight leaves none"),
            "{triangle}"
        );
    }

    #[test]
    fn the_acne_scene_far_out_is_flagged_for_the_fixed_offset() {
        let far = lines(&acne_scene(1e4, DVec3::new(1e5, 0.0, 0.0)));
        assert!(far.iter().any(|l| l.starts_with("offset:") && l.contains("shadow acne")), "{far:?}");
        let near = lines(&acne_scene(1.0, DVec3::ZERO));
        assert!(near.iter().any(|l| l.starts_with("offset:") && l.contains("no acne")), "{near:?}");
    }

    #[test]
    fn render_keys_are_read_off_the_file() {
        assert_eq!(render_keys("[render]\nsphere = \"stable\"\n"), ["sphere"]);
        assert!(render_keys("[camera]\n").is_empty());
    }
}
