//! The ray inspector's log in f64: the twin of shaders/inspect.wgsl. While [`recording`]
//! runs on this thread, every ray the reference traces (the camera ray, each reflected
//! and refracted ray, each shadow ray) is recorded at the points where the shader writes
//! its log, with the same fields, so that the GPU's f32 tree and this one line up ray by
//! ray (src/inspect/). Off, each hook is one thread-local read.

use std::cell::RefCell;

use glam::DVec3;

use super::{Hit, HitKind, Surface};
use crate::camera::Ray;

/// What a ray is in the Whitted tree: the shader's `RAY_*`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RayKind {
    Camera = 0,
    Reflected = 1,
    Refracted = 2,
    Shadow = 3,
}

impl RayKind {
    /// The kind the shader writes as `code`; `None` for anything else.
    pub fn from_code(code: u32) -> Option<RayKind> {
        [RayKind::Camera, RayKind::Reflected, RayKind::Refracted, RayKind::Shadow].get(code as usize).copied()
    }
}

/// One ray, as the shader's `InspectRay` (shaders/inspect.wgsl says what each field
/// holds): a closest-hit ray's hit, or a shadow ray's light (`hit_index`), distance
/// (`t`) and whether it is blocked (`blocked`).
#[derive(Clone, Debug, PartialEq)]
pub struct RayRecord {
    pub kind: RayKind,
    pub parent: Option<usize>,
    pub depth: u32,
    pub origin: DVec3,
    pub direction: DVec3,
    pub weight: DVec3,
    pub t: f64,
    /// What the ray hit: the shader's `HIT_*` (none, sphere, triangle, shape).
    pub hit_kind: u32,
    pub hit_index: usize,
    pub blocked: bool,
    pub beta: f64,
    pub gamma: f64,
    pub position: DVec3,
    pub geometric_normal: DVec3,
    pub shading_normal: DVec3,
    pub discriminant: f64,
    pub fresnel: Option<f64>,
    pub offset: DVec3,
    pub contribution: DVec3,
    pub box_tests: u64,
    pub primitive_tests: u64,
}

struct Log {
    rays: Vec<RayRecord>,
    /// The ray whose shading is in progress: its shadow rays' parent.
    current: Option<usize>,
    boxes: u64,
    primitives: u64,
}

thread_local! {
    static LOG: RefCell<Option<Log>> = const { RefCell::new(None) };
}

/// Runs `f` with the log on for this thread and returns what it recorded.
pub fn recording<T>(f: impl FnOnce() -> T) -> (T, Vec<RayRecord>) {
    LOG.with(|log| {
        *log.borrow_mut() = Some(Log { rays: Vec::new(), current: None, boxes: 0, primitives: 0 })
    });
    let out = f();
    let log = LOG.with(|log| log.borrow_mut().take());
    (out, log.map(|l| l.rays).unwrap_or_default())
}

fn with_log<T>(f: impl FnOnce(&mut Log) -> T) -> Option<T> {
    LOG.with(|log| log.borrow_mut().as_mut().map(f))
}

/// Twin of `inspect_begin`: starts the record of a ray; its index, `None` while not
/// recording.
pub(super) fn begin(
    kind: RayKind,
    parent: Option<usize>,
    depth: u32,
    ray: &Ray,
    weight: DVec3,
) -> Option<usize> {
    with_log(|log| {
        let from = parent.map(|p| &log.rays[p]);
        let (depth, weight) = match (kind, from) {
            (RayKind::Shadow, Some(p)) => (p.depth, p.weight),
            _ => (depth, weight),
        };
        log.rays.push(RayRecord {
            kind,
            parent,
            depth,
            origin: ray.origin,
            direction: ray.direction,
            weight,
            t: super::NO_HIT,
            hit_kind: 0,
            hit_index: 0,
            blocked: false,
            beta: 0.0,
            gamma: 0.0,
            position: DVec3::ZERO,
            geometric_normal: DVec3::ZERO,
            shading_normal: DVec3::ZERO,
            discriminant: 0.0,
            fresnel: None,
            offset: from.map_or(DVec3::ZERO, |p| ray.origin - p.position),
            contribution: DVec3::ZERO,
            box_tests: 0,
            primitive_tests: 0,
        });
        log.boxes = 0;
        log.primitives = 0;
        log.rays.len() - 1
    })
}

fn update(i: Option<usize>, f: impl FnOnce(&mut RayRecord, u64, u64)) {
    if let Some(i) = i {
        with_log(|log| f(&mut log.rays[i], log.boxes, log.primitives));
    }
}

/// Twin of `inspect_hit`; `discriminant` is the sphere form's, for a sphere hit.
pub(super) fn hit(i: Option<usize>, hit: &Hit, discriminant: impl FnOnce() -> f64) {
    update(i, |r, boxes, primitives| {
        r.t = hit.t;
        r.hit_kind = match hit.kind {
            HitKind::None => 0,
            HitKind::Sphere => 1,
            HitKind::Triangle => 2,
            HitKind::Shape => 3,
        };
        r.hit_index = hit.index;
        r.beta = hit.beta;
        r.gamma = hit.gamma;
        r.box_tests = boxes;
        r.primitive_tests = primitives;
        if hit.kind == HitKind::Sphere {
            r.discriminant = discriminant();
        }
    });
}

/// Twin of `inspect_shadow`.
pub(super) fn shadow(i: Option<usize>, light: usize, distance: f64, blocked: bool, contribution: DVec3) {
    update(i, |r, boxes, primitives| {
        r.t = distance;
        r.blocked = blocked;
        r.hit_index = light;
        r.box_tests = boxes;
        r.primitive_tests = primitives;
        r.contribution = contribution;
    });
}

/// Twin of `inspect_surface`.
pub(super) fn surface(i: Option<usize>, surface: &Surface) {
    update(i, |r, _, _| {
        r.position = surface.position;
        r.geometric_normal = surface.geometric_normal;
        r.shading_normal = surface.shading_normal;
    });
}

/// Twin of `inspect_contribution`.
pub(super) fn contribution(i: Option<usize>, contribution: DVec3) {
    update(i, |r, _, _| r.contribution = contribution);
}

/// Twin of `inspect_fresnel`.
pub(super) fn fresnel(i: Option<usize>, reflectance: f64) {
    update(i, |r, _, _| r.fresnel = Some(reflectance));
}

/// Sets the ray whose shadow rays come next (the shader's `inspect_current`).
pub(super) fn set_current(i: Option<usize>) {
    with_log(|log| log.current = i);
}

/// The ray whose shading is in progress.
pub(super) fn current() -> Option<usize> {
    with_log(|log| log.current).flatten()
}

/// Twin of `inspect_count`: a box test of the walk in progress.
pub(super) fn count_box() {
    with_log(|log| log.boxes += 1);
}

/// Twin of `inspect_count`: a primitive test of the walk in progress.
pub(super) fn count_primitive() {
    with_log(|log| log.primitives += 1);
}
