//! Planes, quadrics and tori in the reference: the twins of `intersect_shape` and
//! `shape_surface` in `shaders/shapes.wgsl`, on the kernels of `shape_kernels.rs`.

use glam::{DVec3, Vec3};

use super::shapes_f64 as k;
use super::{Surface, face_forward};
use crate::accuracy::{Accuracy, QuadricForm, TorusForm};
use crate::camera::Ray;
use crate::scene::{Shape, ShapeKind};

/// Twin of `intersect_shape` in the shader: the nearest hit in (t_min, t_max) of the ray
/// and the shape, by the forms `accuracy` chooses, or [`k::NO_HIT`]. An implicit needs
/// the scene's functions (`implicits.rs`): [`k::NO_HIT`] here.
pub fn intersect_shape(accuracy: &Accuracy, ray: &Ray, shape: &Shape, t_min: f64, t_max: f64) -> f64 {
    let (o, d) = k::to_local(ray.origin, ray.direction, shape.center, shape.axes);
    match shape.kind {
        ShapeKind::Implicit { .. } => k::NO_HIT,
        ShapeKind::Plane { bound } => {
            let (code, extent) = bound.code_and_extent();
            k::plane(o, d, code, extent, t_min, t_max)
        }
        ShapeKind::Quadric { coefficients, clip } => {
            let clip = clip.map(|[lo, hi]| (lo, hi));
            match accuracy.quadric {
                QuadricForm::Lecture => k::quadric_lecture(o, d, &coefficients, clip, t_min, t_max),
                QuadricForm::Stable => k::quadric_stable(o, d, &coefficients, clip, t_min, t_max),
            }
        }
        ShapeKind::Torus { major, minor } => match accuracy.torus {
            TorusForm::Closed => k::torus_closed(o, d, major, minor, t_min, t_max),
            TorusForm::Polished => k::torus_polished(o, d, major, minor, t_min, t_max),
            TorusForm::Bracketed => k::torus_bracketed(o, d, major, minor, t_min, t_max),
        },
    }
}

/// [`intersect_shape`] in f32, for the f32 CPU mode: the shape rounded as the GPU gets
/// it, the ray from `o` along `d`, hits in (0, t_max). An implicit needs the scene's
/// functions (`implicits.rs`'s `intersect_implicit_f32`): NO_HIT here.
pub fn intersect_shape_f32(accuracy: &Accuracy, o: Vec3, d: Vec3, shape: &Shape, t_max: f32) -> f32 {
    use super::shapes_f32 as k32;
    let v = |p: DVec3| p.as_vec3();
    let (o, d) = k32::to_local(o, d, v(shape.center), shape.axes.map(v));
    let f = |x: f64| x as f32;
    match shape.kind {
        ShapeKind::Implicit { .. } => k32::NO_HIT,
        ShapeKind::Plane { bound } => {
            let (code, extent) = bound.code_and_extent();
            k32::plane(o, d, code, extent.map(f), 0.0, t_max)
        }
        ShapeKind::Quadric { coefficients, clip } => {
            let q = coefficients.map(f);
            let clip = clip.map(|[lo, hi]| (v(lo), v(hi)));
            match accuracy.quadric {
                QuadricForm::Lecture => k32::quadric_lecture(o, d, &q, clip, 0.0, t_max),
                QuadricForm::Stable => k32::quadric_stable(o, d, &q, clip, 0.0, t_max),
            }
        }
        ShapeKind::Torus { major, minor } => {
            let (major, minor) = (f(major), f(minor));
            match accuracy.torus {
                TorusForm::Closed => k32::torus_closed(o, d, major, minor, 0.0, t_max),
                TorusForm::Polished => k32::torus_polished(o, d, major, minor, 0.0, t_max),
                TorusForm::Bracketed => k32::torus_bracketed(o, d, major, minor, 0.0, t_max),
            }
        }
    }
}

/// Twin of `shape_surface` in the shader: the hit point (with the scale-aware offset,
/// moved onto the surface by one Newton step along the gradient: projected, on a plane)
/// and the normal from the surface's gradient.
pub(super) fn shape_surface(shape: &Shape, ray: &Ray, hit_point: DVec3, scale_aware: bool) -> Surface {
    let mut position = hit_point;
    let mut local = shape.to_local(position);
    if scale_aware {
        let g = shape.local_gradient(local);
        let gg = g.dot(g);
        if gg > 0.0 {
            local -= (shape_value(shape, local) / gg) * g;
            position = shape.center + shape.to_world(local);
        }
    }
    gradient_surface(shape.to_world(shape.local_gradient(local)), position, ray, shape.material)
}

/// The surface at `position` whose outward normal is along `gradient` (a world vector),
/// turned to face the ray. A zero gradient (a cone's apex) or one that is not finite has
/// no normal: the surface faces the ray.
pub(super) fn gradient_surface(gradient: DVec3, position: DVec3, ray: &Ray, material: u32) -> Surface {
    let length_squared = gradient.dot(gradient);
    let outward = if length_squared > 0.0 && length_squared.is_finite() {
        gradient / length_squared.sqrt()
    } else {
        -ray.direction
    };
    let n = face_forward(outward, ray.direction);
    Surface {
        position,
        geometric_normal: n,
        shading_normal: n,
        entering: outward.dot(ray.direction) < 0.0,
        material,
    }
}

/// Twin of `shape_value` in the shader: the shape's function at `p`, in its coordinates.
fn shape_value(shape: &Shape, p: DVec3) -> f64 {
    match shape.kind {
        ShapeKind::Implicit { .. } => 0.0,
        ShapeKind::Plane { .. } => p.z,
        ShapeKind::Quadric { coefficients, .. } => crate::scene::shapes::quadric_value(&coefficients, p),
        ShapeKind::Torus { major, minor } => crate::scene::shapes::torus_value(major, minor, p),
    }
}
