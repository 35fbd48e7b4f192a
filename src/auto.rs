//! `auto`, the default of the sphere, triangle, offset and accel knobs: from the scene and
//! the current camera, the cheapest variant whose error stays within [`BUDGET`], each
//! with the reason it was picked. The thresholds come from the sweeps of `raysandbox
//! bench auto` (`src/bench/sweeps.rs`, docs/reports/auto.md), and `tests/suite/auto.rs` checks
//! them against a sweep run in the test. Explicit choices (file, command line, panel)
//! are never touched: only the knobs marked in [`AutoKnobs`] are decided.

use std::collections::HashMap;

use glam::DVec3;

use crate::accuracy::{
    Accel, Accuracy, ImplicitMethod, Knob, OffsetMethod, QuadricForm, SphereForm, TorusForm, TriangleForm,
};
use crate::knob_kind::Variant;
use crate::scene::{Scene, Shape, ShapeKind};

/// The error budget: the share of an object's pixels (a sphere's, a triangle's, a
/// surface's lit area) that a variant may get wrong, hit for miss, miss for hit, or
/// shadowed for lit. 0.1%: one pixel in a thousand.
pub const BUDGET: f64 = 1e-3;

/// The lecture's sphere form stays within [`BUDGET`] up to this distance from the eye,
/// in radii; past it the stable form is picked. Measured (docs/reports/auto.md): the lecture
/// form gets no pixel wrong up to 10^2.25 (178) radii, 2% at 10^2.5, 7.6% at 10^3 and
/// every pixel at 10^4.
pub const LECTURE_SPHERE_MAX_RATIO: f64 = 150.0;

/// Möller–Trumbore's absolute determinant epsilon (1e-6) drops hits on triangles whose
/// shortest edge is below this (docs/reports/auto.md: none dropped at an edge of 2e-3, all at
/// 6.3e-4: the determinant scales with the square of the edges, so the edge is sharp).
pub const MOLLER_TRUMBORE_MIN_EDGE: f64 = 2e-3;

/// The fixed offset (1e-4 along the normal) stays within [`BUDGET`] while the
/// coordinates of the visible surfaces stay below this (docs/reports/auto.md: no acne up to
/// 10^2.5, 0.03% of the lit pixels at 10^3, 11% at 10^3.5, where an f32 ulp, 2.4e-4, is
/// past the offset).
pub const FIXED_OFFSET_MAX_COORDINATE: f64 = 1000.0;

/// Ferrari's closed form of the torus quartic stays within [`BUDGET`] up to this
/// distance from the eye, in the torus's outer radii (major + minor); past it the
/// bracketed solver is picked (polishing cannot mend a root the closed form lost).
/// Measured (docs/reports/auto.md's torus sweep, edge-on): 0.028% wrong at 3.2 radii,
/// 0.32% at 5.6, 2.2% at 10, 56% at 32.
pub const CLOSED_TORUS_MAX_RATIO: f64 = 4.0;

/// The textbook quadric quadratic stays within [`BUDGET`] up to this distance from the
/// eye, in the quadric's sizes (the smallest half side of its box); past it, or for a
/// quadric without a box, the stable form is picked. Measured (docs/reports/auto.md's
/// quadric sweep, a unit sphere written as a quadric): no pixel wrong up to 178 sizes,
/// 2.1% at 316, 7.6% at 1,000, as the lecture sphere form.
pub const LECTURE_QUADRIC_MAX_RATIO: f64 = 150.0;

/// How far from the eye, in its sizes, over-relaxed sphere tracing stays within
/// [`BUDGET`] at the default ε = 1e-5 (docs/reports/auto.md's implicit sweep, a ball's
/// distance function against the f64 sphere: no pixel wrong from 5.6 to 18 sizes, 0.2%
/// at 32, 1.8% at 1,000).
pub const SPHERE_TRACE_MAX_RATIO: f64 = 20.0;

/// [`SPHERE_TRACE_MAX_RATIO`] for a trace that stops at `epsilon` (t + s) (s the box's
/// half diagonal). For a distance function every ray that passes that close to the
/// surface is a hit, so the silhouette grows by ε (D + s) at a distance D: on a
/// silhouette of radius r, 2 ε (D + s) / r of its pixels on average, which is why the
/// ratio is (D + s) over a size and the bound scales with 1 / ε. On a pixel grid the
/// centres nearest the silhouette can lie much closer than the average (16 of a ball's
/// 7,989 pixels within 0.017 pixels of it in the sweep), so the measured bound is 20
/// sizes where the average alone gives BUDGET / (2 ε) = 50. The box's smallest half
/// side stands in for r: `auto` does not know the function.
pub fn sphere_trace_max_ratio(epsilon: f64) -> f64 {
    SPHERE_TRACE_MAX_RATIO * 1e-5 / epsilon
}

/// Below this many objects, brute force is faster than the BVH (docs/reports/scale.md: the
/// crossover was at 10 triangles).
pub const BVH_MIN_OBJECTS: usize = 10;

pub use crate::accuracy::AutoKnobs;

/// `scene.accuracy` with the knobs of `scene.auto` decided for `camera` (the scene's
/// own, or the viewer's current one); the decisions, one per knob.
pub fn apply(scene: &mut Scene, camera: &crate::camera::Camera, geometry: &GeometryFacts) -> Vec<Decision> {
    let (accuracy, decisions) = decide(scene, camera, scene.accuracy, scene.auto, geometry);
    scene.accuracy = accuracy;
    decisions
}

/// Applies the user's `knobs` over a loaded scene's: their variants, their `auto`s, and
/// the decisions for the knobs left to `auto`.
pub fn apply_knobs(
    scene: &mut Scene,
    knobs: &crate::accuracy::Knobs,
    geometry: &GeometryFacts,
) -> Vec<Decision> {
    scene.accuracy = knobs.apply(scene.accuracy);
    scene.auto = knobs.apply_auto(scene.auto);
    let camera = scene.camera;
    apply(scene, &camera, geometry)
}

/// The facts of a scene that do not depend on the camera, worked out once per scene.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryFacts {
    /// Edges two or more triangles share (by exact vertex positions): where Cramer's
    /// rule can let rays through.
    pub shared_edges: usize,
    /// The shortest triangle edge, if there are triangles.
    pub shortest_edge: Option<f64>,
    /// The largest absolute vertex coordinate of any triangle.
    pub triangle_extent: f64,
    /// Spheres, triangles and shapes with a box: what the BVH would hold.
    pub objects: usize,
    /// The scene's own implicit surfaces (`[[implicits]]`).
    pub implicits: usize,
    /// The first of them (its index among the shapes) that gives no Lipschitz bound.
    pub implicit_without_bound: Option<usize>,
}

impl GeometryFacts {
    /// Works the facts out: linear in the triangle count (a hash of the edges).
    pub fn of(scene: &Scene) -> GeometryFacts {
        let key = |p: DVec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let mut edges: HashMap<([u64; 3], [u64; 3]), u32> = HashMap::with_capacity(scene.triangles.len() * 3);
        let mut shortest = f64::INFINITY;
        let mut extent = 0.0f64;
        for t in &scene.triangles {
            let [a, b, c] = t.vertices;
            shortest = shortest.min((b - a).length()).min((c - b).length()).min((a - c).length());
            extent = extent.max(a.abs().max_element()).max(b.abs().max_element()).max(c.abs().max_element());
            let v = t.vertices.map(key);
            for (p, q) in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
                *edges.entry(if p < q { (p, q) } else { (q, p) }).or_default() += 1;
            }
        }
        GeometryFacts {
            shared_edges: edges.values().filter(|&&n| n > 1).count(),
            shortest_edge: (!scene.triangles.is_empty()).then_some(shortest),
            triangle_extent: extent,
            objects: scene.spheres.len()
                + scene.triangles.len()
                + scene.shapes.iter().filter(|s| crate::bvh::shape_bounds(s).is_some()).count(),
            implicits: scene.shapes.iter().filter(|s| matches!(s.kind, ShapeKind::Implicit { .. })).count(),
            implicit_without_bound: scene
                .shapes
                .iter()
                .position(|s| matches!(s.kind, ShapeKind::Implicit { lipschitz: None, .. })),
        }
    }
}

/// The facts that depend on the camera too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewFacts {
    /// The sphere farthest from the eye in its own radii, and that ratio.
    pub farthest_sphere: Option<(usize, f64)>,
    /// A bound on the largest absolute coordinate of any point the camera can see (and
    /// of the eye): where secondary rays start. Infinite with an endless shape (a plane
    /// is seen out to the horizon).
    pub magnitude: f64,
    /// The quadric farthest from the eye in its sizes (index among the shapes, ratio;
    /// infinite for one without a box).
    pub farthest_quadric: Option<(usize, f64)>,
    /// The torus farthest from the eye in its outer radii.
    pub farthest_torus: Option<(usize, f64)>,
    /// The implicit farthest from the eye in its sizes: (the eye's distance to its box
    /// plus the box's half diagonal) over the box's smallest half side.
    pub farthest_implicit: Option<(usize, f64)>,
}

impl ViewFacts {
    /// Works the facts out for `camera`: linear in the sphere count.
    pub fn of(scene: &Scene, camera: &crate::camera::Camera, geometry: &GeometryFacts) -> ViewFacts {
        let eye = camera.from;
        let farthest = scene
            .spheres
            .iter()
            .enumerate()
            .map(|(i, s)| (i, (s.center - eye).length() / s.radius))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let spheres = scene.spheres.iter().map(|s| visible_extent(s.center, s.radius, eye));
        let shapes = scene.shapes.iter().map(|s| s.world_bounds().map_or(f64::INFINITY, magnitude_of));
        let magnitude =
            spheres.chain(shapes).fold(eye.abs().max_element().max(geometry.triangle_extent), f64::max);
        let farthest_shape = |ratio: &dyn Fn(&Shape) -> Option<f64>| {
            let ratios = scene.shapes.iter().enumerate().filter_map(|(i, s)| Some((i, ratio(s)?)));
            ratios.max_by(|a, b| a.1.total_cmp(&b.1))
        };
        let farthest_quadric = farthest_shape(&|s| match s.kind {
            ShapeKind::Quadric { .. } => Some(match s.local_bounds() {
                Some([lo, hi]) => {
                    (s.center + s.to_world(0.5 * (lo + hi)) - eye).length() / smallest_half(lo, hi)
                }
                None => f64::INFINITY,
            }),
            _ => None,
        });
        let farthest_torus = farthest_shape(&|s| match s.kind {
            ShapeKind::Torus { major, minor } => Some((s.center - eye).length() / (major + minor)),
            _ => None,
        });
        let farthest_implicit = farthest_shape(&|s| match s.kind {
            ShapeKind::Implicit { half, .. } => {
                let outside = ((eye - s.center).abs() - half).max(DVec3::ZERO).length();
                Some((outside + half.length()) / smallest_half(-half, half))
            }
            _ => None,
        });
        ViewFacts {
            farthest_sphere: farthest,
            magnitude,
            farthest_quadric,
            farthest_torus,
            farthest_implicit,
        }
    }
}

/// The largest absolute coordinate of a box.
fn magnitude_of([lo, hi]: [DVec3; 2]) -> f64 {
    lo.abs().max(hi.abs()).max_element()
}

/// The smallest half side of the box `[lo, hi]`.
fn smallest_half(lo: DVec3, hi: DVec3) -> f64 {
    0.5 * (hi - lo).min_element()
}

/// A bound on the coordinates of the points of a sphere seen from `eye`: every such
/// point lies within the horizon distance sqrt(d² - r²) of the eye (d the distance to the
/// centre), and on the sphere; the smaller of the two bounds. A ground sphere of radius
/// 1000 seen from 3 above is seen out to about 77, not to 2000.
fn visible_extent(center: DVec3, radius: f64, eye: DVec3) -> f64 {
    let whole = center.abs().max_element() + radius;
    let d = (center - eye).length();
    if d <= radius {
        // Inside: everything is visible.
        return whole;
    }
    let horizon = (d * d - radius * radius).sqrt();
    whole.min(eye.abs().max_element() + horizon)
}

/// One knob's decision.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// The knob's name (`sphere`, `triangle`, `offset` or `accel`).
    pub knob: &'static str,
    /// The variant, as the scene file writes it.
    pub variant: String,
    /// Whether `auto` picked it (else it was given and is kept).
    pub automatic: bool,
    /// The fact that decided it, with the threshold it was weighed against.
    pub reason: String,
}

impl std::fmt::Display for Decision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let how = if self.automatic { "auto" } else { "chosen" };
        write!(f, "{}: {} ({how}) — {}", self.knob, self.variant, self.reason)
    }
}

/// `accuracy` with every knob in `auto` decided for `scene`'s view, and one
/// [`Decision`] per knob (sphere, triangle, offset, accel), chosen ones included with the
/// facts that bear on them.
pub fn decide(
    scene: &Scene,
    camera: &crate::camera::Camera,
    accuracy: Accuracy,
    auto: AutoKnobs,
    geometry: &GeometryFacts,
) -> (Accuracy, Vec<Decision>) {
    let view = ViewFacts::of(scene, camera, geometry);
    let mut out = accuracy;
    let decisions = Knob::ALL
        .into_iter()
        .filter_map(|knob| {
            let (code, reason) = pick(knob, &view, geometry, &accuracy)?;
            let automatic = auto.has(knob);
            if automatic {
                out.set_code(knob, code);
            }
            Some(Decision { knob: knob.name(), variant: out.value_name(knob), automatic, reason })
        })
        .collect();
    (out, decisions)
}

/// `auto`'s rule for `knob`: the variant it picks for this view (by its number) and why;
/// `None` for a knob whose row in the knob table (src/accuracy.rs) leaves it out of
/// `auto`. A new knob that `auto` decides needs its arm here.
fn pick(
    knob: Knob,
    view: &ViewFacts,
    geometry: &GeometryFacts,
    accuracy: &Accuracy,
) -> Option<(u32, String)> {
    fn numbered<T: Variant>((variant, reason): (T, String)) -> (u32, String) {
        (variant.number(), reason)
    }
    match knob {
        Knob::Sphere => Some(numbered(sphere_pick(view))),
        Knob::Triangle => Some(numbered(triangle_pick(geometry))),
        Knob::Offset => Some(numbered(offset_pick(view))),
        Knob::Accel => Some(numbered(accel_pick(geometry))),
        Knob::Implicit => Some(numbered(implicit_pick(view, geometry, accuracy))),
        Knob::Quadric => Some(numbered(quadric_pick(view))),
        Knob::Torus => Some(numbered(torus_pick(view))),
        Knob::Samples
        | Knob::Depth
        | Knob::Fresnel
        | Knob::Steps
        | Knob::Gradient
        | Knob::Epsilon
        | Knob::Omega => None,
    }
}

/// Sphere tracing only where every implicit says how steep it is and none is so far
/// away in its sizes that sphere tracing's stopping distance grows its silhouette past
/// the budget ([`sphere_trace_max_ratio`]); else bracketing, which needs only a
/// continuous function and refines its root to the last bit.
fn implicit_pick(
    view: &ViewFacts,
    geometry: &GeometryFacts,
    accuracy: &Accuracy,
) -> (ImplicitMethod, String) {
    use crate::knob_kind::KnobKind;
    let epsilon = crate::knob_kind::Epsilon::constant(accuracy.epsilon);
    let max_ratio = sphere_trace_max_ratio(epsilon);
    match (geometry.implicits, geometry.implicit_without_bound, view.farthest_implicit) {
        (0, _, _) => (ImplicitMethod::SphereTrace, "no implicits: not compiled in".to_string()),
        (_, Some(i), _) => (
            ImplicitMethod::Bisection,
            format!(
                "shape {i} gives no Lipschitz bound: sphere tracing could step through it; \
                 bracketing needs only a continuous function"
            ),
        ),
        (_, None, Some((i, ratio))) if ratio > max_ratio => (
            ImplicitMethod::Bisection,
            format!(
                "shape {i} is {} of its sizes from the eye: sphere tracing's stop at {} (t + box) \
                 grows its silhouette by ~{:.2}% of its pixels on average, more where pixel \
                 centres lie near it (within budget up to ~{} sizes); bracketing refines to \
                 the last bit",
                sci(ratio),
                sci(epsilon),
                200.0 * epsilon * ratio,
                sci(max_ratio)
            ),
        ),
        (n, None, farthest) => (
            ImplicitMethod::OverRelaxed,
            format!(
                "{n} implicit{} with a Lipschitz bound, the farthest {} of its sizes from the eye \
                 (sphere tracing within budget up to ~{} at {}): over-relaxed sphere tracing, \
                 with its fallback to plain steps, cannot step through {}",
                if n == 1 { "" } else { "s" },
                sci(farthest.map_or(0.0, |(_, r)| r)),
                sci(max_ratio),
                sci(epsilon),
                if n == 1 { "it" } else { "them" }
            ),
        ),
    }
}

/// The textbook quadratic while every quadric is near the eye in its sizes; else the
/// stable form.
fn quadric_pick(view: &ViewFacts) -> (QuadricForm, String) {
    match view.farthest_quadric {
        None => (QuadricForm::Lecture, "no quadrics: not compiled in".to_string()),
        Some((i, ratio)) if ratio.is_infinite() => {
            (QuadricForm::Stable, format!("shape {i} has no box: it reaches out to the horizon"))
        }
        Some((i, ratio)) if ratio > LECTURE_QUADRIC_MAX_RATIO => (
            QuadricForm::Stable,
            format!(
                "shape {i} is {} of its sizes from the eye (lecture form wrong beyond ~{})",
                sci(ratio),
                sci(LECTURE_QUADRIC_MAX_RATIO)
            ),
        ),
        Some((i, ratio)) => (
            QuadricForm::Lecture,
            format!(
                "the farthest quadric (shape {i}) is {} of its sizes from the eye (lecture form \
                 within budget up to ~{})",
                sci(ratio),
                sci(LECTURE_QUADRIC_MAX_RATIO)
            ),
        ),
    }
}

/// Ferrari's closed form while every torus is near the eye in its radii; else the
/// bracketed solver (polishing cannot mend a root the closed form lost).
fn torus_pick(view: &ViewFacts) -> (TorusForm, String) {
    match view.farthest_torus {
        None => (TorusForm::Closed, "no tori: not compiled in".to_string()),
        Some((i, ratio)) if ratio > CLOSED_TORUS_MAX_RATIO => (
            TorusForm::Bracketed,
            format!(
                "shape {i} is {} outer radii from the eye (closed form wrong beyond ~{})",
                sci(ratio),
                sci(CLOSED_TORUS_MAX_RATIO)
            ),
        ),
        Some((i, ratio)) => (
            TorusForm::Closed,
            format!(
                "the farthest torus (shape {i}) is {} outer radii from the eye (closed form within \
                 budget up to ~{})",
                sci(ratio),
                sci(CLOSED_TORUS_MAX_RATIO)
            ),
        ),
    }
}

fn sphere_pick(view: &ViewFacts) -> (SphereForm, String) {
    match view.farthest_sphere {
        None => (SphereForm::Lecture, "no spheres: not compiled in".to_string()),
        Some((i, ratio)) if ratio > LECTURE_SPHERE_MAX_RATIO => (
            SphereForm::Stable,
            format!(
                "sphere {i} is {} radii from the eye (lecture form wrong beyond ~{})",
                sci(ratio),
                sci(LECTURE_SPHERE_MAX_RATIO)
            ),
        ),
        Some((i, ratio)) => (
            SphereForm::Lecture,
            format!(
                "the farthest sphere ({i}) is {} radii from the eye (lecture form within budget up to ~{})",
                sci(ratio),
                sci(LECTURE_SPHERE_MAX_RATIO)
            ),
        ),
    }
}

fn triangle_pick(geometry: &GeometryFacts) -> (TriangleForm, String) {
    match geometry.shortest_edge {
        None => (TriangleForm::Cramer, "no triangles: not compiled in".to_string()),
        Some(edge) if edge < MOLLER_TRUMBORE_MIN_EDGE => (
            TriangleForm::Watertight,
            format!(
                "shortest edge {} (Moller-Trumbore drops hits below {}; watertight has no epsilon)",
                sci(edge),
                sci(MOLLER_TRUMBORE_MIN_EDGE)
            ),
        ),
        Some(edge) if geometry.shared_edges > 0 => (
            TriangleForm::MollerTrumbore,
            format!(
                "{} shared edge{} (Cramer's rule cracks along them), shortest edge {}",
                geometry.shared_edges,
                if geometry.shared_edges == 1 { "" } else { "s" },
                sci(edge)
            ),
        ),
        Some(edge) => (
            TriangleForm::Cramer,
            format!("no shared edges, shortest edge {}: no crack, no epsilon to fall under", sci(edge)),
        ),
    }
}

fn offset_pick(view: &ViewFacts) -> (OffsetMethod, String) {
    let (offset, verdict) = if view.magnitude > FIXED_OFFSET_MAX_COORDINATE {
        (OffsetMethod::ScaleAware, "the fixed offset shows acne beyond")
    } else {
        (OffsetMethod::Fixed, "the fixed offset is free of acne up to")
    };
    let reason = format!(
        "visible coordinates up to {} ({verdict} ~{})",
        sci(view.magnitude),
        sci(FIXED_OFFSET_MAX_COORDINATE)
    );
    (offset, reason)
}

fn accel_pick(geometry: &GeometryFacts) -> (Accel, String) {
    let objects = geometry.objects;
    let accel = if objects >= BVH_MIN_OBJECTS { Accel::Bvh } else { Accel::None };
    let reason = format!(
        "{objects} objects (brute force is faster below {BVH_MIN_OBJECTS}, docs/reports/scale.md; the image is the same)"
    );
    (accel, reason)
}

/// `x` in scientific notation with two significant figures (1.2e4).
pub(crate) fn sci(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    format!("{x:.1e}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{acne_scene, far_sphere_scene, icosphere_scene, quad_scene};

    fn auto(scene: &Scene) -> Accuracy {
        decide(scene, &scene.camera, scene.accuracy, AutoKnobs::ALL, &GeometryFacts::of(scene)).0
    }

    #[test]
    fn a_sphere_near_the_eye_keeps_the_lecture_form_and_a_far_one_gets_the_stable_form() {
        assert_eq!(auto(&far_sphere_scene(10.0)).sphere, SphereForm::Lecture);
        assert_eq!(auto(&far_sphere_scene(1e4)).sphere, SphereForm::Stable);
    }

    #[test]
    fn shared_edges_get_moller_trumbore_and_a_closed_mesh_too() {
        assert_eq!(auto(&quad_scene()).triangle, TriangleForm::MollerTrumbore);
        let mesh = icosphere_scene();
        assert!(GeometryFacts::of(&mesh).shared_edges > 7000);
        assert_eq!(auto(&mesh).triangle, TriangleForm::MollerTrumbore);
    }

    #[test]
    fn the_acne_scene_far_out_gets_the_scale_aware_offset() {
        assert_eq!(auto(&acne_scene(1.0, DVec3::ZERO)).offset, OffsetMethod::Fixed);
        assert_eq!(auto(&acne_scene(1e4, DVec3::new(1e5, 0.0, 0.0))).offset, OffsetMethod::ScaleAware);
    }

    #[test]
    fn a_huge_ground_sphere_is_bounded_by_its_horizon() {
        let bound = visible_extent(DVec3::new(0.0, -1000.0, 0.0), 1000.0, DVec3::new(0.0, 3.0, 7.0));
        assert!(bound < 100.0, "{bound}");
    }

    /// `auto` has a rule for exactly the knobs whose row lets it decide them, and its
    /// decisions come in the table's order.
    #[test]
    fn auto_decides_the_knobs_the_table_gives_it_and_no_other() {
        let scene = far_sphere_scene(10.0);
        let geometry = GeometryFacts::of(&scene);
        let view = ViewFacts::of(&scene, &scene.camera, &geometry);
        for knob in Knob::ALL {
            assert_eq!(pick(knob, &view, &geometry, &scene.accuracy).is_some(), knob.auto(), "{knob}");
        }
        let (_, decisions) = decide(&scene, &scene.camera, scene.accuracy, AutoKnobs::ALL, &geometry);
        let knobs: Vec<&str> = decisions.iter().map(|d| d.knob).collect();
        assert_eq!(knobs, ["sphere", "triangle", "offset", "accel", "quadric", "torus", "implicit"]);
    }

    #[test]
    fn chosen_knobs_are_kept() {
        let scene = far_sphere_scene(1e4);
        let given = Accuracy { sphere: SphereForm::Lecture, ..scene.accuracy };
        let (out, decisions) =
            decide(&scene, &scene.camera, given, AutoKnobs::NONE, &GeometryFacts::of(&scene));
        assert_eq!(out, given);
        assert!(decisions.iter().all(|d| !d.automatic));
        assert!(decisions[0].to_string().starts_with("sphere: lecture (chosen) — sphere 0 is 1.0e4 radii"));
    }

    fn triangle(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> crate::scene::Triangle {
        crate::scene::Triangle {
            vertices: [DVec3::from(a), DVec3::from(b), DVec3::from(c)],
            normals: None,
            material: 0,
        }
    }

    /// The geometry's facts from their definitions: the shortest of every edge (each
    /// of a triangle's three), the edges two triangles share, the largest coordinate of
    /// any vertex, the objects.
    #[test]
    fn geometry_facts_are_the_edges_the_extent_and_the_count() {
        let mut scene = quad_scene();
        let facts = GeometryFacts::of(&scene);
        assert_eq!(facts.shared_edges, 1, "the diagonal");
        assert_eq!(facts.shortest_edge, Some(2.0));
        assert_eq!((facts.triangle_extent, facts.objects), (1.0, 2));
        // One short edge in each position of a triangle, away from the origin (where a
        // sum of corners would pass for their difference).
        for (k, t) in [
            triangle([5.0, 5.0, 5.0], [5.25, 5.0, 5.0], [5.0, 8.0, 5.0]),
            triangle([5.0, 8.0, 5.0], [5.0, 5.0, 5.0], [5.25, 5.0, 5.0]),
            triangle([5.25, 5.0, 5.0], [5.0, 8.0, 5.0], [5.0, 5.0, 5.0]),
        ]
        .into_iter()
        .enumerate()
        {
            scene.triangles = vec![t];
            assert_eq!(GeometryFacts::of(&scene).shortest_edge, Some(0.25), "edge {k}");
        }
        for axis in 0..3 {
            let mut far = [0.0; 3];
            far[axis] = -7.0;
            for corner in 0..3 {
                let mut v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
                v[corner] = far;
                scene.triangles = vec![triangle(v[0], v[1], v[2])];
                assert_eq!(GeometryFacts::of(&scene).triangle_extent, 7.0, "axis {axis}, corner {corner}");
            }
        }
        scene.triangles.clear();
        let empty = GeometryFacts::of(&scene);
        assert_eq!((empty.shortest_edge, empty.shared_edges, empty.objects), (None, 0, 0));
    }

    /// The view's facts: the farthest sphere by distance over radius, and the largest
    /// coordinate seen (the eye's, a triangle's, a sphere's bounded by its horizon).
    #[test]
    fn view_facts_are_the_farthest_sphere_and_the_largest_coordinate_seen() {
        let mut scene = far_sphere_scene(10.0);
        scene.spheres.push(crate::scene::Sphere {
            center: DVec3::new(0.0, 0.0, -30.0),
            radius: 2.0,
            material: 0,
        });
        let geometry = GeometryFacts::of(&scene);
        let view = ViewFacts::of(&scene, &scene.camera, &geometry);
        assert_eq!(view.farthest_sphere, Some((1, 15.0)));
        assert_eq!(view.magnitude, 896f64.sqrt(), "the far sphere up to its horizon, 30² - 2² away");
        let geometry = GeometryFacts { triangle_extent: 50.0, ..geometry };
        assert_eq!(ViewFacts::of(&scene, &scene.camera, &geometry).magnitude, 50.0);
        let mut camera = scene.camera;
        // Distances from the eye, not from the origin: 15 radii and 35 / 2.
        camera.from = DVec3::new(0.0, 0.0, 5.0);
        assert_eq!(ViewFacts::of(&scene, &camera, &geometry).farthest_sphere, Some((1, 17.5)));
        camera.from = DVec3::new(0.0, 80.0, 0.0);
        assert_eq!(ViewFacts::of(&scene, &camera, &geometry).magnitude, 80.0, "the eye's");
        // The horizon of a sphere of radius 5 seen from 13 away is 12 away.
        assert_eq!(visible_extent(DVec3::new(0.0, 0.0, 100.0), 5.0, DVec3::new(0.0, 0.0, 113.0)), 105.0);
        assert_eq!(visible_extent(DVec3::new(0.0, 0.0, 100.0), 5.0, DVec3::new(0.0, 0.0, 87.0)), 99.0);
        assert_eq!(visible_extent(DVec3::new(3.0, 0.0, 0.0), 5.0, DVec3::ZERO), 8.0, "inside: all of it");
    }

    /// Each rule at its threshold and on both sides of it, with the reason naming the
    /// fact.
    #[test]
    fn each_rule_picks_by_its_threshold() {
        let geometry = |shortest: Option<f64>, shared: usize, objects: usize| GeometryFacts {
            shared_edges: shared,
            shortest_edge: shortest,
            triangle_extent: 1.0,
            objects,
            implicits: 0,
            implicit_without_bound: None,
        };
        assert_eq!(triangle_pick(&geometry(None, 0, 1)).0, TriangleForm::Cramer);
        let implicits = |n: usize, without: Option<usize>| GeometryFacts {
            implicits: n,
            implicit_without_bound: without,
            ..geometry(None, 0, 0)
        };
        let view = |magnitude: f64, farthest: Option<(usize, f64)>| ViewFacts {
            farthest_sphere: farthest,
            magnitude,
            farthest_quadric: None,
            farthest_torus: None,
            farthest_implicit: None,
        };
        let near = ViewFacts { farthest_implicit: Some((1, 10.0)), ..view(1.0, None) };
        let accuracy = Accuracy::default();
        assert_eq!(implicit_pick(&near, &implicits(2, None), &accuracy).0, ImplicitMethod::OverRelaxed);
        let (method, reason) = implicit_pick(&near, &implicits(2, Some(3)), &accuracy);
        assert_eq!(method, ImplicitMethod::Bisection);
        assert!(reason.contains("shape 3 gives no Lipschitz bound"), "{reason}");
        // 20 sizes at ε = 1e-5; a coarser ε brings the bound in.
        let far = ViewFacts { farthest_implicit: Some((4, 21.0)), ..view(1.0, None) };
        let (method, reason) = implicit_pick(&far, &implicits(1, None), &accuracy);
        assert_eq!(method, ImplicitMethod::Bisection);
        assert!(reason.starts_with("shape 4 is 2.1e1 of its sizes"), "{reason}");
        let coarse = Accuracy { epsilon: 4, ..accuracy };
        assert_eq!(implicit_pick(&near, &implicits(1, None), &coarse).0, ImplicitMethod::Bisection);
        let quadric =
            |ratio: f64| quadric_pick(&ViewFacts { farthest_quadric: Some((0, ratio)), ..view(1.0, None) });
        assert_eq!(quadric(LECTURE_QUADRIC_MAX_RATIO).0, QuadricForm::Lecture);
        assert_eq!(quadric(LECTURE_QUADRIC_MAX_RATIO * 1.01).0, QuadricForm::Stable);
        assert!(quadric(f64::INFINITY).1.contains("no box"), "{}", quadric(f64::INFINITY).1);
        let torus =
            |ratio: f64| torus_pick(&ViewFacts { farthest_torus: Some((0, ratio)), ..view(1.0, None) });
        assert_eq!(torus(CLOSED_TORUS_MAX_RATIO).0, TorusForm::Closed);
        assert_eq!(torus(CLOSED_TORUS_MAX_RATIO * 1.01).0, TorusForm::Bracketed);
        assert_eq!(triangle_pick(&geometry(Some(1e-3), 0, 1)).0, TriangleForm::Watertight);
        assert_eq!(triangle_pick(&geometry(Some(MOLLER_TRUMBORE_MIN_EDGE), 0, 1)).0, TriangleForm::Cramer);
        let (form, reason) = triangle_pick(&geometry(Some(1.0), 3, 1));
        assert_eq!(form, TriangleForm::MollerTrumbore);
        assert!(reason.starts_with("3 shared edges"), "{reason}");
        assert!(triangle_pick(&geometry(Some(1.0), 1, 1)).1.starts_with("1 shared edge "));
        assert_eq!(accel_pick(&geometry(None, 0, BVH_MIN_OBJECTS - 1)).0, Accel::None);
        assert_eq!(accel_pick(&geometry(None, 0, BVH_MIN_OBJECTS)).0, Accel::Bvh);
        assert!(accel_pick(&geometry(None, 0, 12)).1.starts_with("12 objects"));
        assert_eq!(offset_pick(&view(FIXED_OFFSET_MAX_COORDINATE, None)).0, OffsetMethod::Fixed);
        assert_eq!(offset_pick(&view(1001.0, None)).0, OffsetMethod::ScaleAware);
        assert_eq!(sphere_pick(&view(1.0, None)).0, SphereForm::Lecture);
        assert_eq!(sphere_pick(&view(1.0, Some((2, LECTURE_SPHERE_MAX_RATIO)))).0, SphereForm::Lecture);
        let (form, reason) = sphere_pick(&view(1.0, Some((2, 151.0))));
        assert_eq!(form, SphereForm::Stable);
        assert!(reason.starts_with("sphere 2 is 1.5e2 radii"), "{reason}");
        assert_eq!([sci(0.0), sci(f64::INFINITY), sci(12345.0)], ["0", "inf", "1.2e4"]);
    }

    /// The user's knobs over the scene's: a chosen one is kept and not automatic, one
    /// set to `auto` is decided, and every knob `auto` knows has its decision.
    #[test]
    fn apply_knobs_applies_the_choices_and_decides_the_rest() {
        let mut scene = far_sphere_scene(1e4);
        scene.auto = AutoKnobs::NONE;
        let knobs = crate::accuracy::Knobs {
            triangle: Some(TriangleForm::Watertight),
            auto: AutoKnobs::of(&[crate::accuracy::Knob::Sphere]),
            ..Default::default()
        };
        let geometry = GeometryFacts::of(&scene);
        let decisions = apply_knobs(&mut scene, &knobs, &geometry);
        assert_eq!(
            (scene.accuracy.sphere, scene.accuracy.triangle),
            (SphereForm::Stable, TriangleForm::Watertight)
        );
        assert_eq!(scene.auto, AutoKnobs::of(&[crate::accuracy::Knob::Sphere]));
        let automatic: Vec<(&str, bool)> = decisions.iter().map(|d| (d.knob, d.automatic)).collect();
        assert_eq!(
            automatic,
            [
                ("sphere", true),
                ("triangle", false),
                ("offset", false),
                ("accel", false),
                ("quadric", false),
                ("torus", false),
                ("implicit", false)
            ]
        );
        assert!(decisions[0].to_string().starts_with("sphere: stable (auto) — "), "{}", decisions[0]);
    }
}
