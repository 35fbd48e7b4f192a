//! The ray inspector (docs/inspector.md): one pixel's Whitted tree, ray by ray, with the
//! lecture's quantities for each (origin, direction, what is hit, t, the hit point, the
//! normals, the barycentrics, the sphere form's discriminant, the Fresnel weight, the
//! offset of the next origin, the colour it adds), as the GPU computed them in f32
//! ([`gpu`]: the built-in tracer's debug pipeline) beside the f64 reference
//! (src/reference/inspect_log.rs, the same rays recorded at the same points), and the
//! camera ray as the f32 CPU mode computes it (`reference::F32Mode`). Values
//! that differ by more than a relative threshold are marked, and so is the first ray
//! on which the two disagree about what is hit. [`text`] writes it for people, and
//! serde writes it as JSON for scripts (`raysandbox inspect`).

pub mod gpu;
pub mod text;

use glam::DVec3;

use crate::frame::{FrameParams, RenderError};
use crate::gpu::Gpu;
use crate::gpu_scene::GpuInspectRay;
use crate::reference::inspect_log::{RayKind, RayRecord};
use crate::scene::Scene;

/// The relative difference above which a GPU value is marked as differing from f64:
/// f32 carries about 7 digits, and a value that went through a few dozen operations
/// keeps about 5 of them.
pub const DIFFERENCE_THRESHOLD: f64 = 1e-4;

/// One ray's quantities, from either column, in f64.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RayValues {
    pub kind: RayKind,
    /// The ray whose hit spawned this one (an index into the same column).
    pub parent: Option<usize>,
    /// Bounces before it (a shadow ray: its parent's).
    pub depth: u32,
    pub origin: [f64; 3],
    pub direction: [f64; 3],
    /// What it carries of the pixel's colour.
    pub weight: [f64; 3],
    /// What it hit: "nothing", "sphere 2", "triangle 17", "shape 0"; a shadow ray's
    /// "light 0" or "light 0, blocked".
    pub hit: String,
    /// The hit distance (a miss: the tracer's NO_HIT); a shadow ray's: to the light.
    pub t: f64,
    /// The hit point, and the normals facing the ray (closest-hit rays that hit).
    pub position: Option<[f64; 3]>,
    pub geometric_normal: Option<[f64; 3]>,
    pub shading_normal: Option<[f64; 3]>,
    /// A triangle hit's barycentrics (α, β, γ).
    pub barycentrics: Option<[f64; 3]>,
    /// A sphere hit's discriminant in the form the knobs select.
    pub discriminant: Option<f64>,
    /// The Fresnel reflectance where this ray's hit split glass.
    pub fresnel: Option<f64>,
    /// Its origin minus its parent's hit point: the offset against self-intersection.
    pub offset: Option<[f64; 3]>,
    /// The colour it adds to the pixel (weight included); a shadow ray's: the light's
    /// radiance times the cosine where it reaches the light.
    pub contribution: [f64; 3],
    /// Ray-box and ray-primitive tests of its walk.
    pub box_tests: u64,
    pub primitive_tests: u64,
    /// An implicit surface's hit: how its root finder got there (the GPU's column only:
    /// the reference finds its roots its own way, to f64's precision).
    pub implicit: Option<ImplicitSearch>,
}

/// How the root finder of an implicit surface (the IMPLICIT_METHOD knob,
/// shaders/implicits.wgsl) found the hit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ImplicitSearch {
    /// Function evaluations: sphere tracing's steps or the bracketing samples, and the
    /// refinement's halvings.
    pub steps: u32,
    /// The last interval: the last two points of sphere tracing, or the refined bracket.
    pub interval: [f64; 2],
}

/// The hit's name in [`RayValues::hit`].
fn hit_name(kind: RayKind, hit_kind: u32, index: usize, blocked: bool) -> String {
    if kind == RayKind::Shadow {
        return if blocked { format!("light {index}, blocked") } else { format!("light {index}") };
    }
    match hit_kind {
        1 => format!("sphere {index}"),
        2 => format!("triangle {index}"),
        3 => format!("shape {index}"),
        _ => "nothing".to_string(),
    }
}

impl RayValues {
    fn new(r: &RayRecord) -> RayValues {
        let hits = r.kind != RayKind::Shadow && r.hit_kind != 0;
        let v = |v: DVec3| v.to_array();
        RayValues {
            kind: r.kind,
            parent: r.parent,
            depth: r.depth,
            origin: v(r.origin),
            direction: v(r.direction),
            weight: v(r.weight),
            hit: hit_name(r.kind, r.hit_kind, r.hit_index, r.blocked),
            t: r.t,
            position: hits.then(|| v(r.position)),
            geometric_normal: hits.then(|| v(r.geometric_normal)),
            shading_normal: hits.then(|| v(r.shading_normal)),
            barycentrics: (hits && r.hit_kind == 2).then_some([1.0 - r.beta - r.gamma, r.beta, r.gamma]),
            discriminant: (hits && r.hit_kind == 1).then_some(r.discriminant),
            fresnel: r.fresnel,
            offset: r.parent.map(|_| v(r.offset)),
            contribution: v(r.contribution),
            box_tests: r.box_tests,
            primitive_tests: r.primitive_tests,
            implicit: None,
        }
    }

    /// The GPU's record, widened to f64 exactly; `None` for a kind the shader never
    /// writes.
    fn from_gpu(r: &GpuInspectRay) -> Option<RayValues> {
        let kind = RayKind::from_code(r.kind)?;
        let w = |v: [f32; 3]| glam::Vec3::from(v).as_dvec3();
        let blocked = kind == RayKind::Shadow && r.hit_kind == 1;
        let record = RayRecord {
            kind,
            parent: (r.parent != u32::MAX).then_some(r.parent as usize),
            depth: r.depth,
            origin: w(r.origin),
            direction: w(r.direction),
            weight: w(r.weight),
            t: f64::from(r.t),
            hit_kind: if kind == RayKind::Shadow { 0 } else { r.hit_kind },
            hit_index: r.hit_index as usize,
            blocked,
            beta: f64::from(r.beta),
            gamma: f64::from(r.gamma),
            position: w(r.position),
            geometric_normal: w(r.geometric_normal),
            shading_normal: w(r.shading_normal),
            discriminant: f64::from(r.discriminant),
            fresnel: (r.fresnel >= 0.0).then_some(f64::from(r.fresnel)),
            offset: w(r.offset),
            contribution: w(r.contribution),
            box_tests: u64::from(r.box_tests),
            primitive_tests: u64::from(r.primitive_tests),
        };
        let implicit = (r.implicit_found == 1).then(|| ImplicitSearch {
            steps: r.implicit_steps,
            interval: r.implicit_interval.map(f64::from),
        });
        Some(RayValues { implicit, ..RayValues::new(&record) })
    }

    /// The quantities compared between the columns, by name: each one's numbers.
    pub fn quantities(&self) -> Vec<(&'static str, Vec<f64>)> {
        let mut out = vec![
            ("origin", self.origin.to_vec()),
            ("direction", self.direction.to_vec()),
            ("weight", self.weight.to_vec()),
            ("t", vec![self.t]),
        ];
        let optional: [(&'static str, Option<Vec<f64>>); 7] = [
            ("position", self.position.map(|v| v.to_vec())),
            ("geometric normal", self.geometric_normal.map(|v| v.to_vec())),
            ("shading normal", self.shading_normal.map(|v| v.to_vec())),
            ("barycentrics", self.barycentrics.map(|v| v.to_vec())),
            ("discriminant", self.discriminant.map(|v| vec![v])),
            ("fresnel", self.fresnel.map(|v| vec![v])),
            ("offset", self.offset.map(|v| v.to_vec())),
        ];
        out.extend(optional.into_iter().filter_map(|(name, v)| Some((name, v?))));
        out.push(("contribution", self.contribution.to_vec()));
        out
    }
}

/// The relative difference of `a` from the reference `b`: the largest component
/// difference over the largest reference component (absolute where that is below
/// 1e-6, so that a zero reference does not divide).
pub fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-6);
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// The camera ray as the f32 CPU mode computes it: the shader's formulas in exactly
/// rounded f32 (`reference::F32Mode`, the error view's and `bench accuracy`'s hit/miss).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct F32Camera {
    pub direction: [f64; 3],
    /// The closest hit distance (the tracer's NO_HIT for a miss).
    pub t: f64,
    pub hit: bool,
}

/// One pixel inspected: the GPU's column, the f32 CPU mode's camera ray and the f64
/// reference's column.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Inspection {
    /// Column and row from the top.
    pub pixel: [u32; 2],
    pub resolution: [u32; 2],
    /// The camera ray's film position in camera coordinates (x, y, film distance).
    pub film_gpu: [f64; 3],
    pub film_f64: [f64; 3],
    /// The inspected ray's colour (linear RGB).
    pub color_gpu: [f64; 3],
    pub color_f64: [f64; 3],
    pub gpu: Vec<RayValues>,
    /// The camera ray in the f32 CPU mode.
    pub f32_cpu: F32Camera,
    pub f64: Vec<RayValues>,
    /// Rays the GPU's log had no room for.
    pub dropped: u32,
    /// The first ray (in tracing order) on which the GPU and f64 disagree about what
    /// is hit, or where one has a ray the other has not.
    pub first_disagreement: Option<usize>,
    pub threshold: f64,
}

impl Inspection {
    /// Inspects `pixel` of `scene` from `frame` on `gpu` and in f64.
    pub fn of(
        gpu: &Gpu,
        scene: &Scene,
        frame: &FrameParams,
        pixel: [u32; 2],
    ) -> Result<Inspection, RenderError> {
        Inspection::with(gpu, &gpu::inspect_renderer(gpu, scene)?, scene, frame, pixel)
    }

    /// [`Inspection::of`] with `scene`'s debug renderer ([`gpu::inspect_renderer`]).
    pub fn with(
        gpu: &Gpu,
        renderer: &crate::renderer::Renderer,
        scene: &Scene,
        frame: &FrameParams,
        pixel: [u32; 2],
    ) -> Result<Inspection, RenderError> {
        let on_gpu = gpu::gpu_inspect_with(gpu, renderer, frame, pixel)?;
        let reference = crate::reference::inspect(scene, frame, pixel);
        let widen = |v: [f32; 4]| [v[0], v[1], v[2]].map(f64::from);
        let gpu_rays: Vec<RayValues> = on_gpu.rays.iter().filter_map(RayValues::from_gpu).collect();
        let f64_rays: Vec<RayValues> = reference.rays.iter().map(RayValues::new).collect();
        let (direction, t) = crate::reference::F32Mode::new(scene, frame).camera_hit(pixel[0], pixel[1]);
        let f32_cpu = F32Camera {
            direction: direction.as_dvec3().to_array(),
            t: f64::from(t),
            hit: t < crate::reference::kernels_f32::NO_HIT,
        };
        Ok(Inspection {
            pixel,
            resolution: frame.resolution,
            film_gpu: widen(on_gpu.header.film),
            film_f64: reference.film.to_array(),
            color_gpu: widen(on_gpu.header.color),
            color_f64: reference.color.to_array(),
            first_disagreement: first_disagreement(&gpu_rays, &f64_rays),
            gpu: gpu_rays,
            f32_cpu,
            f64: f64_rays,
            dropped: on_gpu.header.dropped,
            threshold: DIFFERENCE_THRESHOLD,
        })
    }

    /// The names of ray `k`'s quantities whose GPU value differs from f64's by more
    /// than the threshold.
    pub fn differing(&self, k: usize) -> Vec<&'static str> {
        let (Some(a), Some(b)) = (self.gpu.get(k), self.f64.get(k)) else {
            return Vec::new();
        };
        let theirs = b.quantities();
        a.quantities()
            .into_iter()
            .filter(|(name, values)| {
                theirs
                    .iter()
                    .find(|(n, _)| n == name)
                    .is_some_and(|(_, reference)| relative_difference(values, reference) > self.threshold)
            })
            .map(|(name, _)| name)
            .collect()
    }
}

/// The first ray on which the columns disagree about the tree: what it is, where it
/// comes from, or what it hits.
pub fn first_disagreement(gpu: &[RayValues], reference: &[RayValues]) -> Option<usize> {
    let same = |a: &RayValues, b: &RayValues| (a.kind, a.parent, &a.hit) == (b.kind, b.parent, &b.hit);
    (0..gpu.len().max(reference.len())).find(|&k| match (gpu.get(k), reference.get(k)) {
        (Some(a), Some(b)) => !same(a, b),
        _ => true,
    })
}
