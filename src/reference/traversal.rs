//! How rays find what they hit: the twins of `closest_hit`, `occluded` and their brute
//! force and BVH variants in shaders/intersect.wgsl, and the f32 CPU mode's camera rays.
//! The walk of the tree is written once ([`walk_closest`], [`walk_any`]) for the f64
//! reference and the f32 mode.

#![allow(clippy::neg_cmp_op_on_partial_ord)]

use glam::{DVec3, Vec3};

use super::{
    Frame, Hit, HitKind, intersect_shape, intersect_sphere, intersect_triangle_cramer,
    intersect_triangle_moller_trumbore, kernels_f32, kernels_f64,
};
use crate::accuracy::{Accel, SphereForm, TriangleForm};
use crate::bvh::{Aabb, Bvh, SHAPE_BIT, TRIANGLE_BIT};
use crate::camera::Ray;
use crate::frame::FrameParams;
use crate::gpu_scene::{GpuBvh, GpuBvhNode, GpuSceneData};
use crate::scene::{Scene, Triangle};

/// Twin of `PreparedRay` in the shader: what the tests need of the ray alone.
pub(super) struct PreparedRay {
    ray: Ray,
    shear: kernels_f64::Shear,
    inverse_direction: DVec3,
}

/// The shader's `MIN_DIRECTION_COMPONENT`.
pub const MIN_DIRECTION_COMPONENT: f64 = 1.0e-20;

/// Twin of `prepare_ray` in the shader.
fn prepare_ray(ray: &Ray) -> PreparedRay {
    let safe = ray.direction.to_array().map(|d| {
        if d.abs() < MIN_DIRECTION_COMPONENT {
            MIN_DIRECTION_COMPONENT.copysign(if d >= 0.0 { 1.0 } else { -1.0 })
        } else {
            d
        }
    });
    PreparedRay {
        ray: *ray,
        shear: kernels_f64::shear(ray.direction),
        inverse_direction: 1.0 / DVec3::from(safe),
    }
}

/// Twin of `intersect_triangle` in the shader, with the ray's shear worked out already.
fn intersect_triangle(
    form: TriangleForm,
    ray: &PreparedRay,
    triangle: &Triangle,
    t_min: f64,
    t_max: f64,
) -> DVec3 {
    match form {
        TriangleForm::Cramer => intersect_triangle_cramer(&ray.ray, triangle, t_min, t_max),
        TriangleForm::MollerTrumbore => intersect_triangle_moller_trumbore(&ray.ray, triangle, t_min, t_max),
        TriangleForm::Watertight => {
            let [a, b, c] = triangle.vertices;
            DVec3::from(kernels_f64::triangle_watertight_sheared(
                ray.ray.origin,
                &ray.shear,
                a,
                b,
                c,
                t_min,
                t_max,
            ))
        }
    }
}

/// Twin of `closest_hit` in the shader: spheres, triangles and shapes by brute force, or
/// through the tree and then the shapes without a box.
pub(super) fn closest_hit(frame: &Frame, ray: &Ray, t_min: f64, t_max: f64) -> Hit {
    let prepared = prepare_ray(ray);
    let hit = match frame.bvh {
        Some(bvh) => closest_hit_bvh(frame, bvh, &prepared, t_min, t_max),
        None => closest_hit_brute(frame, &prepared, t_min, t_max),
    };
    closest_shape(frame, ray, t_min, hit)
}

/// Twin of `occluded` in the shader.
pub(super) fn occluded(frame: &Frame, ray: &Ray, t_max: f64) -> bool {
    let prepared = prepare_ray(ray);
    let blocked = match frame.bvh {
        Some(bvh) => occluded_bvh(frame, bvh, &prepared, t_max),
        None => occluded_brute(frame, &prepared, t_max),
    };
    blocked || occluded_by_shape(frame, ray, t_max)
}

/// The shapes a ray tests after the walk (all of them without a tree), by index.
fn walked_shapes<'a>(frame: &'a Frame) -> Box<dyn Iterator<Item = usize> + 'a> {
    match frame.bvh {
        Some(bvh) => Box::new(bvh.free_shapes.iter().map(|&i| i as usize)),
        None => Box::new(0..frame.scene.shapes.len()),
    }
}

/// Twin of `closest_shape` in the shader: `hit`, or a shape closer (every shape by brute
/// force; only those without a box after the tree).
fn closest_shape(frame: &Frame, ray: &Ray, t_min: f64, mut hit: Hit) -> Hit {
    for i in walked_shapes(frame) {
        let t = any_shape(frame, ray, &frame.scene.shapes[i], t_min, hit.t);
        if t < hit.t {
            hit = Hit { t, kind: HitKind::Shape, index: i, beta: 0.0, gamma: 0.0 };
        }
    }
    hit
}

/// Twin of `occluded_by_shape` in the shader.
fn occluded_by_shape(frame: &Frame, ray: &Ray, t_max: f64) -> bool {
    walked_shapes(frame).any(|i| any_shape(frame, ray, &frame.scene.shapes[i], 0.0, t_max) < t_max)
}

/// Twin of `intersect_shape` in the shader, the scene's implicit functions included.
fn any_shape(frame: &Frame, ray: &Ray, shape: &crate::scene::Shape, t_min: f64, t_max: f64) -> f64 {
    match shape.kind {
        crate::scene::ShapeKind::Implicit { .. } => {
            super::implicits::intersect_implicit(&frame.implicits, shape, ray, t_min, t_max)
        }
        _ => intersect_shape(&frame.accuracy, ray, shape, t_min, t_max),
    }
}

fn closest_hit_brute(frame: &Frame, ray: &PreparedRay, t_min: f64, t_max: f64) -> Hit {
    let mut hit = Hit { t: t_max, kind: HitKind::None, index: 0, beta: 0.0, gamma: 0.0 };
    for _ in 0..frame.scene.spheres.len() + frame.scene.triangles.len() {
        super::inspect_log::count_primitive();
    }
    for (i, sphere) in frame.scene.spheres.iter().enumerate() {
        let t = intersect_sphere(frame.accuracy.sphere, &ray.ray, sphere, t_min, hit.t);
        if t < hit.t {
            hit = Hit { t, kind: HitKind::Sphere, index: i, beta: 0.0, gamma: 0.0 };
        }
    }
    for (i, triangle) in frame.scene.triangles.iter().enumerate() {
        let tbg = intersect_triangle(frame.accuracy.triangle, ray, triangle, t_min, hit.t);
        if tbg.x < hit.t {
            hit = Hit { t: tbg.x, kind: HitKind::Triangle, index: i, beta: tbg.y, gamma: tbg.z };
        }
    }
    hit
}

fn occluded_brute(frame: &Frame, ray: &PreparedRay, t_max: f64) -> bool {
    for sphere in &frame.scene.spheres {
        super::inspect_log::count_primitive();
        if intersect_sphere(frame.accuracy.sphere, &ray.ray, sphere, 0.0, t_max) < t_max {
            return true;
        }
    }
    for triangle in &frame.scene.triangles {
        super::inspect_log::count_primitive();
        if intersect_triangle(frame.accuracy.triangle, ray, triangle, 0.0, t_max).x < t_max {
            return true;
        }
    }
    false
}

/// The shader's `BOX_ROBUST` in f64: 1 + 2 gamma(3) for f64's epsilon.
pub const BOX_ROBUST_F64: f64 = 1.0 + 2.0 * (3.0 * 0.5 * f64::EPSILON) / (1.0 - 3.0 * 0.5 * f64::EPSILON);

/// The shader's `BOX_ROBUST`.
pub const BOX_ROBUST_F32: f32 = 1.0000004;

/// The shader's `BOX_MISS`.
pub const BOX_MISS_F32: f32 = 3.4e38;

/// Twin of `box_entry` in the shader, in f64: where the ray enters `bounds` within
/// (t_min, t_max), or `None`.
pub fn box_entry(
    bounds: &Aabb,
    origin: DVec3,
    inverse_direction: DVec3,
    t_min: f64,
    t_max: f64,
) -> Option<f64> {
    let t0 = (bounds.min - origin) * inverse_direction;
    let t1 = (bounds.max - origin) * inverse_direction;
    let (near, far) = (t0.min(t1), t0.max(t1));
    let enter = near.x.max(near.y).max(near.z.max(t_min));
    let leave = far.x.min(far.y).min(far.z.min(t_max)) * BOX_ROBUST_F64;
    (enter <= leave).then_some(enter)
}

/// Twin of `box_entry` in the shader, in f32 on the GPU's boxes.
fn box_entry_f32(node: &GpuBvhNode, origin: Vec3, inverse_direction: Vec3, t_min: f32, t_max: f32) -> f32 {
    let t0 = (Vec3::from(node.min) - origin) * inverse_direction;
    let t1 = (Vec3::from(node.max) - origin) * inverse_direction;
    let (near, far) = (t0.min(t1), t0.max(t1));
    let enter = near.x.max(near.y).max(near.z.max(t_min));
    let leave = far.x.min(far.y).min(far.z.min(t_max)) * BOX_ROBUST_F32;
    if enter <= leave { enter } else { BOX_MISS_F32 }
}

/// The walk of `closest_hit_bvh` in the shader, for any float type: depth first, the
/// nearer child first, the farther one on a stack. `node(i)` is node `i`'s
/// `(left_or_first, count)`; `entry(i, t)` is where the ray enters node `i`'s box before
/// `t`, `None` for a miss; `visit(primitive, t)` tests one primitive against the closest
/// hit so far, `t`, and returns the new closest distance. Returns the closest distance.
pub(crate) fn walk_closest<T: Copy + PartialOrd>(
    node: impl Fn(usize) -> (u32, u32),
    primitives: &[u32],
    t_max: T,
    entry: impl Fn(usize, T) -> Option<T>,
    mut visit: impl FnMut(u32, T) -> T,
) -> T {
    let mut t = t_max;
    if entry(0, t).is_none() {
        return t;
    }
    let mut stack = Vec::with_capacity(crate::bvh::MAX_TREE_DEPTH as usize);
    let mut index = 0;
    loop {
        let (left_or_first, count) = node(index);
        if count > 0 {
            for &p in &primitives[left_or_first as usize..][..count as usize] {
                t = visit(p, t);
            }
        } else {
            let (left, right) = (index + 1, left_or_first as usize);
            // The shader ends a walk here, on data that is not a tree; a built tree
            // never has it.
            assert!(right > index, "node {index}'s right child {right} is not after it");
            match (entry(left, t), entry(right, t)) {
                (Some(t_left), Some(t_right)) => {
                    let left_first = t_left <= t_right;
                    index = if left_first { left } else { right };
                    stack.push(if left_first { right } else { left });
                    assert!(
                        stack.len() <= crate::bvh::MAX_TREE_DEPTH as usize,
                        "the shader's stack overflows"
                    );
                    continue;
                }
                (Some(_), None) => {
                    index = left;
                    continue;
                }
                (None, Some(_)) => {
                    index = right;
                    continue;
                }
                (None, None) => {}
            }
        }
        match stack.pop() {
            Some(next) => index = next,
            None => return t,
        }
    }
}

/// The walk of `occluded_bvh` in the shader: `true` at the first primitive for which
/// `visit` says so.
pub(crate) fn walk_any(
    node: impl Fn(usize) -> (u32, u32),
    primitives: &[u32],
    enters: impl Fn(usize) -> bool,
    mut visit: impl FnMut(u32) -> bool,
) -> bool {
    if !enters(0) {
        return false;
    }
    let mut stack = Vec::with_capacity(crate::bvh::MAX_TREE_DEPTH as usize);
    let mut index = 0;
    loop {
        let (left_or_first, count) = node(index);
        if count > 0 {
            for &p in &primitives[left_or_first as usize..][..count as usize] {
                if visit(p) {
                    return true;
                }
            }
        } else {
            let (left, right) = (index + 1, left_or_first as usize);
            assert!(right > index, "node {index}'s right child {right} is not after it");
            match (enters(left), enters(right)) {
                (true, true) => {
                    index = left;
                    stack.push(right);
                    assert!(
                        stack.len() <= crate::bvh::MAX_TREE_DEPTH as usize,
                        "the shader's stack overflows"
                    );
                    continue;
                }
                (true, false) => {
                    index = left;
                    continue;
                }
                (false, true) => {
                    index = right;
                    continue;
                }
                (false, false) => {}
            }
        }
        match stack.pop() {
            Some(next) => index = next,
            None => return false,
        }
    }
}

/// Twin of `closer_primitive` in the shader.
fn closer_primitive(frame: &Frame, ray: &PreparedRay, primitive: u32, t_min: f64, hit: Hit) -> Hit {
    if primitive & SHAPE_BIT != 0 {
        let i = (primitive & !SHAPE_BIT) as usize;
        let t = any_shape(frame, &ray.ray, &frame.scene.shapes[i], t_min, hit.t);
        if t < hit.t {
            return Hit { t, kind: HitKind::Shape, index: i, beta: 0.0, gamma: 0.0 };
        }
        return hit;
    }
    if primitive & TRIANGLE_BIT != 0 {
        let i = (primitive & !TRIANGLE_BIT) as usize;
        let tbg = intersect_triangle(frame.accuracy.triangle, ray, &frame.scene.triangles[i], t_min, hit.t);
        if tbg.x < hit.t {
            return Hit { t: tbg.x, kind: HitKind::Triangle, index: i, beta: tbg.y, gamma: tbg.z };
        }
        return hit;
    }
    let i = primitive as usize;
    let t = intersect_sphere(frame.accuracy.sphere, &ray.ray, &frame.scene.spheres[i], t_min, hit.t);
    if t < hit.t {
        return Hit { t, kind: HitKind::Sphere, index: i, beta: 0.0, gamma: 0.0 };
    }
    hit
}

/// Twin of `closest_hit_bvh` in the shader.
fn closest_hit_bvh(frame: &Frame, bvh: &Bvh, ray: &PreparedRay, t_min: f64, t_max: f64) -> Hit {
    let mut hit = Hit { t: t_max, kind: HitKind::None, index: 0, beta: 0.0, gamma: 0.0 };
    if bvh.nodes.is_empty() {
        return hit;
    }
    let (o, inv) = (ray.ray.origin, ray.inverse_direction);
    super::counters::ray();
    walk_closest(
        |i| (bvh.nodes[i].left_or_first, bvh.nodes[i].count),
        &bvh.primitives,
        t_max,
        |i, t| {
            super::counters::box_test();
            box_entry(&bvh.nodes[i].bounds, o, inv, t_min, t)
        },
        |p, _| {
            super::counters::primitive_test();
            hit = closer_primitive(frame, ray, p, t_min, hit);
            hit.t
        },
    );
    hit
}

/// Twin of `occluded_bvh` in the shader.
fn occluded_bvh(frame: &Frame, bvh: &Bvh, ray: &PreparedRay, t_max: f64) -> bool {
    if bvh.nodes.is_empty() {
        return false;
    }
    let (o, inv) = (ray.ray.origin, ray.inverse_direction);
    let none = Hit { t: t_max, kind: HitKind::None, index: 0, beta: 0.0, gamma: 0.0 };
    super::counters::ray();
    walk_any(
        |i| (bvh.nodes[i].left_or_first, bvh.nodes[i].count),
        &bvh.primitives,
        |i| {
            super::counters::box_test();
            box_entry(&bvh.nodes[i].bounds, o, inv, 0.0, t_max).is_some()
        },
        |p| {
            super::counters::primitive_test();
            closer_primitive(frame, ray, p, 0.0, none).t < t_max
        },
    )
}

/// The f32 CPU mode: the camera ray and closest hit of every pixel, computed in f32
/// with the shader's formulas and the scene's accuracy knobs, through the GPU's own f32
/// BVH boxes when `accel = "bvh"` (what a GPU computes, but on a CPU whose f32
/// arithmetic is exactly rounded, with no fused multiply-adds and exact division). Where
/// it agrees with the GPU and both differ from the f64 reference, the difference is
/// f32's; where the GPU differs from it, it is the GPU's. Returns the hit mask and the
/// hit distances (`kernels_f32::NO_HIT` for a miss), row-major.
pub fn hits_f32(scene: &Scene, frame: &FrameParams) -> (Vec<bool>, Vec<f32>) {
    let [width, height] = frame.resolution;
    let mode = F32Mode::new(scene, frame);
    let mut hit = Vec::with_capacity((width * height) as usize);
    let mut t_out = Vec::with_capacity((width * height) as usize);
    for j in 0..height {
        for i in 0..width {
            let (_, t) = mode.camera_hit(i, j);
            hit.push(t < kernels_f32::NO_HIT);
            t_out.push(t);
        }
    }
    (hit, t_out)
}

/// The f32 CPU mode of one scene and frame ([`hits_f32`]), ready to trace camera rays.
pub struct F32Mode<'a> {
    eye: Vec3,
    basis: [Vec3; 3],
    film: [f32; 3],
    resolution: [f32; 2],
    spheres: Vec<(Vec3, f32)>,
    triangles: Vec<[Vec3; 3]>,
    accuracy: crate::accuracy::Accuracy,
    shapes: &'a [crate::scene::Shape],
    implicits: super::implicits::Implicits<'a>,
    bvh: Option<GpuBvh>,
}

impl<'a> F32Mode<'a> {
    pub fn new(scene: &'a Scene, frame: &FrameParams) -> F32Mode<'a> {
        let b = &frame.basis;
        let accuracy = scene.accuracy;
        F32Mode {
            eye: b.e.as_vec3(),
            basis: [b.u.as_vec3(), b.v.as_vec3(), b.w.as_vec3()],
            film: [frame.film.width as f32, frame.film.height as f32, frame.film.distance as f32],
            resolution: frame.resolution.map(|r| r as f32),
            spheres: scene.spheres.iter().map(|s| (s.center.as_vec3(), s.radius as f32)).collect(),
            triangles: scene.triangles.iter().map(|t| t.vertices.map(|p| p.as_vec3())).collect(),
            accuracy,
            shapes: &scene.shapes,
            implicits: super::implicits::Implicits::of(scene),
            bvh: (accuracy.accel == Accel::Bvh)
                .then(|| GpuBvh::from_bvh(&Bvh::of(scene), &GpuSceneData::from_scene(scene), &scene.shapes))
                .filter(|bvh| !bvh.nodes.is_empty()),
        }
    }

    /// The camera ray's direction through the centre of pixel (i, j) (`camera_ray` in
    /// the prelude, in f32; it starts at the eye) and its closest hit distance
    /// (`kernels_f32::NO_HIT` for a miss).
    pub fn camera_hit(&self, i: u32, j: u32) -> (Vec3, f32) {
        let [u, v, w] = self.basis;
        let [film_width, film_height, distance] = self.film;
        let [res_x, res_y] = self.resolution;
        let x = film_width * (0.5 - (i as f32 + 0.5) / res_x);
        let y = film_height * ((j as f32 + 0.5) / res_y - 0.5);
        let d = -(x * u + y * v + distance * w).normalize();
        (d, self.closest(d))
    }

    /// The closest hit distance along `d` from the eye.
    fn closest(&self, d: Vec3) -> f32 {
        let t = match &self.bvh {
            Some(bvh) => {
                let safe = d.to_array().map(|c| {
                    let tiny = MIN_DIRECTION_COMPONENT as f32;
                    if c.abs() < tiny { if c >= 0.0 { tiny } else { -tiny } } else { c }
                });
                let inv = 1.0 / Vec3::from(safe);
                let shear = kernels_f32::shear(d);
                walk_closest(
                    |k| (bvh.nodes[k].left_or_first, bvh.nodes[k].count),
                    &bvh.primitives,
                    kernels_f32::NO_HIT,
                    |k, t| {
                        Some(box_entry_f32(&bvh.nodes[k], self.eye, inv, 0.0, t))
                            .filter(|&e| e != BOX_MISS_F32)
                    },
                    |p, t| self.intersect(d, &shear, p, t),
                )
            }
            None => {
                let shear = kernels_f32::shear(d);
                let spheres = (0..self.spheres.len() as u32).map(|i| i);
                let triangles = (0..self.triangles.len() as u32).map(|i| i | TRIANGLE_BIT);
                spheres.chain(triangles).fold(kernels_f32::NO_HIT, |t, p| self.intersect(d, &shear, p, t))
            }
        };
        match &self.bvh {
            Some(bvh) => bvh.free_shapes.iter().fold(t, |t, &i| self.shape(d, i as usize, t)),
            None => (0..self.shapes.len()).fold(t, |t, i| self.shape(d, i, t)),
        }
    }

    /// Shape `i`'s hit along `d` if it is closer than `t`, else `t`.
    fn shape(&self, d: Vec3, i: usize, t: f32) -> f32 {
        let shape = &self.shapes[i];
        t.min(match shape.kind {
            crate::scene::ShapeKind::Implicit { .. } => super::implicits::intersect_implicit_f32(
                &self.implicits,
                &self.accuracy,
                shape,
                self.eye,
                d,
                t,
            ),
            _ => super::shapes::intersect_shape_f32(&self.accuracy, self.eye, d, shape, t),
        })
    }

    /// Primitive reference `p`'s hit along `d` if it is closer than `t`, else `t`.
    fn intersect(&self, d: Vec3, shear: &kernels_f32::Shear, p: u32, t: f32) -> f32 {
        let eye = self.eye;
        if p & SHAPE_BIT != 0 {
            return self.shape(d, (p & !SHAPE_BIT) as usize, t);
        }
        if p & TRIANGLE_BIT != 0 {
            let [a, b, c] = self.triangles[(p & !TRIANGLE_BIT) as usize];
            let (s, _, _) = match self.accuracy.triangle {
                TriangleForm::Cramer => kernels_f32::triangle_cramer(eye, d, a, b, c, 0.0, t),
                TriangleForm::MollerTrumbore => {
                    kernels_f32::triangle_moller_trumbore(eye, d, a, b, c, 0.0, t)
                }
                TriangleForm::Watertight => {
                    kernels_f32::triangle_watertight_sheared(eye, shear, a, b, c, 0.0, t)
                }
            };
            return t.min(s);
        }
        let (center, radius) = self.spheres[p as usize];
        let s = match self.accuracy.sphere {
            SphereForm::Lecture => kernels_f32::sphere_lecture(eye, d, center, radius, 0.0, t),
            SphereForm::Stable => kernels_f32::sphere_stable(eye, d, center, radius, 0.0, t),
        };
        t.min(s)
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::{BOX_MISS_F32, box_entry, box_entry_f32, walk_closest};
    use crate::bvh::Aabb;
    use crate::gpu_scene::GpuBvhNode;

    /// Rays into the unit cube [0, 1]³ and past it, with where each enters, or `None`.
    /// The slanted one leaves the y slab (at 2√2) before it reaches the x slab (2.5√2):
    /// it misses by less than one unit of distance.
    fn cube_rays() -> [(DVec3, DVec3, f64, Option<f64>); 5] {
        let slant = DVec3::new(1.0, 1.0, 0.0).normalize();
        [
            (DVec3::new(-5.0, 0.5, 0.5), DVec3::X, 100.0, Some(5.0)),
            (DVec3::new(-5.0, 2.0, 0.5), DVec3::X, 100.0, None),
            (DVec3::new(-5.0, 0.5, 0.5), DVec3::X, 4.0, None),
            (DVec3::new(0.5, 0.5, 0.5), -DVec3::Z, 100.0, Some(0.0)),
            (DVec3::new(-2.5, -1.0, 0.5), slant, 100.0, None),
        ]
    }

    /// The guarded reciprocal direction the walks use.
    fn inverse(direction: DVec3) -> DVec3 {
        super::prepare_ray(&crate::camera::Ray { origin: DVec3::ZERO, direction }).inverse_direction
    }

    #[test]
    fn a_box_is_entered_where_the_ray_crosses_its_first_face_within_the_interval() {
        let cube = Aabb { min: DVec3::ZERO, max: DVec3::ONE };
        for (origin, direction, t_max, want) in cube_rays() {
            let got = box_entry(&cube, origin, inverse(direction), 0.0, t_max);
            assert_eq!(got, want, "from {origin} along {direction} before {t_max}");
        }
    }

    #[test]
    fn the_f32_box_test_gives_the_same_entries_and_box_miss_for_a_miss() {
        let node = GpuBvhNode { min: [0.0; 3], left_or_first: 0, max: [1.0; 3], count: 1 };
        for (origin, direction, t_max, want) in cube_rays() {
            let got = box_entry_f32(&node, origin.as_vec3(), inverse(direction).as_vec3(), 0.0, t_max as f32);
            assert_eq!(got, want.map_or(BOX_MISS_F32, |t| t as f32), "from {origin} along {direction}");
        }
    }

    /// A root with two leaves: the walk visits the leaf the ray enters first first,
    /// whichever side it is on, and keeps the nearest hit.
    #[test]
    fn the_walk_visits_the_nearer_child_first() {
        // Node 0: interior, right child 2; node 1: leaf of primitive 10; node 2: leaf of 20.
        let nodes = [(2u32, 0u32), (0, 1), (1, 1)];
        let primitives = [10u32, 20];
        for (left_entry, right_entry, first) in [(1.0, 2.0, 10), (2.0, 1.0, 20)] {
            let mut order = Vec::new();
            let entries = [0.0, left_entry, right_entry];
            let t = walk_closest(
                |k| nodes[k],
                &primitives,
                100.0,
                |k, t| (entries[k] < t).then_some(entries[k]),
                |p, t: f64| {
                    order.push(p);
                    t.min(f64::from(p))
                },
            );
            assert_eq!(order[0], first, "entries {left_entry}, {right_entry}: visited {order:?}");
            assert_eq!(t, 10.0);
        }
    }
}
