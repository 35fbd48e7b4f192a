//! The scene's own implicit surfaces in the f64 reference (docs/design.md §17.6): the
//! function interpreted in f64 (`wgsl_eval/`), every root found by a bracketed search
//! whatever the GPU's knobs, and the normal from f64 central differences.
//!
//! The search: with a Lipschitz bound L, sphere tracing by |f| / L (which cannot step
//! over a root when L holds) until |f| / L is below 2^-40 of the box, then a step across
//! and bisection; without one, [`SAMPLES`] equal steps across the box and bisection of
//! the first sign change. Bisection runs until the bracket's ends are neighbouring f64s.

use glam::DVec3;

use super::wgsl_eval::Interpreter;
use super::{NO_HIT, Surface};
use crate::camera::Ray;
use crate::knob_kind::KnobKind;
use crate::scene::{Scene, Shape, ShapeKind};

/// Steps across the box of an implicit without a Lipschitz bound: a pair of roots closer
/// than 1/1024 of the box's crossing can be missed, by the reference too.
pub const SAMPLES: u32 = 1024;

/// The most sphere-tracing steps of one ray (grazing rays converge slowly).
const MAX_TRACE_STEPS: u32 = 100_000;

/// The scene's functions, ready to evaluate; an entry is the reason the interpreter
/// cannot run that function (the reference then sees no surface there).
pub struct Implicits<'a> {
    evaluators: Vec<Result<Interpreter<'a>, String>>,
}

impl<'a> Implicits<'a> {
    pub fn of(scene: &'a Scene) -> Implicits<'a> {
        let evaluators = scene
            .functions
            .iter()
            .map(|f| Interpreter::new(&f.file.module, &f.name).map_err(|e| format!("{}: {e}", f.file.name)))
            .collect();
        Implicits { evaluators }
    }

    /// The function `function` at `p`; NaN where it cannot be evaluated.
    fn value(&self, function: u32, p: DVec3) -> f64 {
        match self.evaluators.get(function as usize) {
            Some(Ok(interpreter)) => interpreter.value_at(p).unwrap_or(f64::NAN),
            _ => f64::NAN,
        }
    }
}

/// Why the reference cannot draw `scene`'s implicit functions, if it cannot: the first
/// function the interpreter refuses, and what in it.
pub fn reference_support(scene: &Scene) -> Result<(), String> {
    match Implicits::of(scene).evaluators.into_iter().find_map(Result::err) {
        Some(reason) => Err(reason),
        None => Ok(()),
    }
}

/// The function's first root in (t_min, t_max) along the ray inside the shape's box, or
/// [`NO_HIT`].
pub fn intersect_implicit(implicits: &Implicits, shape: &Shape, ray: &Ray, t_min: f64, t_max: f64) -> f64 {
    let ShapeKind::Implicit { function, half, lipschitz } = shape.kind else { return NO_HIT };
    let (near, far) = box_interval(ray, shape.center - half, shape.center + half);
    let (t0, t1) = (near.max(t_min), far.min(t_max));
    if !(t0 < t1) {
        return NO_HIT;
    }
    let f = |t: f64| implicits.value(function, ray.origin + t * ray.direction);
    match lipschitz {
        Some(l) => traced(&f, l, half.length(), t0, t1),
        None => sampled(&f, t0, t1),
    }
}

/// The ray's part (near, far) inside the box.
fn box_interval(ray: &Ray, lo: DVec3, hi: DVec3) -> (f64, f64) {
    let inv = ray.direction.recip();
    let a = (lo - ray.origin) * inv;
    let b = (hi - ray.origin) * inv;
    let (near, far) = (a.min(b), a.max(b));
    // A zero component gives NaN for a ray on the slab's face: inside, as the GPU has it.
    let pick = |x: f64, fallback: f64| if x.is_nan() { fallback } else { x };
    let near =
        [near.x, near.y, near.z].into_iter().map(|x| pick(x, f64::NEG_INFINITY)).fold(f64::MIN, f64::max);
    let far = [far.x, far.y, far.z].into_iter().map(|x| pick(x, f64::INFINITY)).fold(f64::MAX, f64::min);
    (near, far)
}

fn sampled(f: &impl Fn(f64) -> f64, t0: f64, t1: f64) -> f64 {
    let dt = (t1 - t0) / f64::from(SAMPLES);
    let (mut a, mut fa) = (t0, f(t0));
    for i in 1..=SAMPLES {
        let b = t0 + f64::from(i) * dt;
        let fb = f(b);
        if fa == 0.0 && a > t0 {
            return a;
        }
        if (fa < 0.0) != (fb < 0.0) {
            return bisected(f, a, fa, b);
        }
        (a, fa) = (b, fb);
    }
    NO_HIT
}

/// Sphere tracing with a bound that holds cannot cross a root; near one it crawls, so
/// once within `2^-40 size` it steps across and bisects. With no sign change there, a
/// function that still falls is touching zero (taken where the trace stopped); one that
/// rises is being left (the ray started on the surface), and the trace goes on.
fn traced(f: &impl Fn(f64) -> f64, lipschitz: f64, size: f64, t0: f64, t1: f64) -> f64 {
    let f0 = f(t0);
    let side = if f0 < 0.0 { -1.0 } else { 1.0 };
    let close = size * 2f64.powi(-40);
    let mut t = t0;
    for _ in 0..MAX_TRACE_STEPS {
        let value = side * f(t);
        if value.is_nan() {
            return NO_HIT;
        }
        let radius = value / lipschitz;
        if radius <= close {
            let across = t + 4.0 * close;
            let beyond = side * f(across);
            if beyond < 0.0 {
                return bisected(f, t, side * value, across);
            }
            if beyond <= value {
                return t;
            }
            // Leaving the surface (a shadow ray starts on it): no root here.
            t = across;
            continue;
        }
        t += radius;
        if t > t1 {
            return NO_HIT;
        }
    }
    NO_HIT
}

/// The root in (a, b), f(a) = `fa` and f(b) of opposite signs, to neighbouring f64s:
/// the end on the ray's side.
fn bisected(f: &impl Fn(f64) -> f64, mut a: f64, fa: f64, mut b: f64) -> f64 {
    let negative = fa < 0.0;
    loop {
        let m = 0.5 * (a + b);
        if !(m > a && m < b) {
            return a;
        }
        if (f(m) < 0.0) == negative {
            a = m;
        } else {
            b = m;
        }
    }
}

/// The hit point (with the scale-aware offset, moved onto the surface by a Newton step
/// along the gradient, as the shader does) and the normal from f64 central differences.
pub fn implicit_surface(
    implicits: &Implicits,
    shape: &Shape,
    ray: &Ray,
    hit_point: DVec3,
    scale_aware: bool,
) -> Surface {
    let ShapeKind::Implicit { function, half, .. } = shape.kind else {
        return super::shapes::shape_surface(shape, ray, hit_point, scale_aware);
    };
    let f = |p: DVec3| implicits.value(function, p);
    let gradient = |p: DVec3| {
        let h = 1e-6 * p.abs().max_element().max(half.length());
        let d = |axis: DVec3| (f(p + h * axis) - f(p - h * axis)) / (2.0 * h);
        DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
    };
    let mut position = hit_point;
    if scale_aware {
        let g = gradient(position);
        let gg = g.dot(g);
        let value = f(position);
        if gg > 0.0 && value.is_finite() {
            position -= (value / gg) * g;
        }
    }
    super::shapes::gradient_surface(gradient(position), position, ray, shape.material)
}

/// The GPU's root finders (`shaders/implicits.wgsl`) in f32 for the f32 CPU mode: the
/// same steps in f32, the function evaluated in f64 at the f32 point and rounded to f32
/// (the interpreter has no f32 arithmetic). Hits in (0, t_max), or NO_HIT as f32.
pub fn intersect_implicit_f32(
    implicits: &Implicits,
    accuracy: &crate::accuracy::Accuracy,
    shape: &Shape,
    o: glam::Vec3,
    d: glam::Vec3,
    t_max: f32,
) -> f32 {
    use crate::accuracy::ImplicitMethod;
    const NO_HIT_F32: f32 = 3.0e38;
    let ShapeKind::Implicit { function, half, lipschitz } = shape.kind else { return NO_HIT_F32 };
    let (lo, hi) = ((shape.center - half).as_vec3(), (shape.center + half).as_vec3());
    let safe = glam::Vec3::select(d.abs().cmplt(glam::Vec3::splat(1e-30)), glam::Vec3::splat(1e-30), d);
    let inv = safe.recip();
    let (a, b) = ((lo - o) * inv, (hi - o) * inv);
    let (t0, t1) = (a.min(b).max_element().max(0.0), a.max(b).min_element().min(t_max));
    if !(t0 < t1) {
        return NO_HIT_F32;
    }
    let f = |t: f32| implicits.value(function, (o + t * d).as_dvec3()) as f32;
    let steps = accuracy.steps;
    let regula_falsi = accuracy.implicit == ImplicitMethod::RegulaFalsi;
    match accuracy.implicit {
        ImplicitMethod::Bisection | ImplicitMethod::RegulaFalsi => {
            let dt = (t1 - t0) / steps as f32;
            let (mut a, mut fa) = (t0, f(t0));
            for i in 1..=steps {
                let b = t0 + i as f32 * dt;
                let fb = f(b);
                if (fa < 0.0) != (fb < 0.0) {
                    return refined_f32(&f, a, fa, b, fb, regula_falsi);
                }
                (a, fa) = (b, fb);
            }
            NO_HIT_F32
        }
        ImplicitMethod::SphereTrace | ImplicitMethod::OverRelaxed => {
            let lipschitz = lipschitz.map_or(1.0, |l| l as f32);
            let size = half.as_vec3().length();
            let side = if f(t0) >= 0.0 { 1.0 } else { -1.0 };
            let over = crate::knob_kind::Omega::constant(accuracy.omega) as f32;
            let epsilon = crate::knob_kind::Epsilon::constant(accuracy.epsilon) as f32;
            let mut omega = if accuracy.implicit == ImplicitMethod::OverRelaxed { over } else { 1.0 };
            let (mut t, mut last_t, mut last_radius, mut step) = (t0, t0, 0.0f32, 0.0f32);
            for i in 0..steps {
                let value = side * f(t);
                let radius = value / lipschitz;
                if omega > 1.0 && (radius < 0.0 || radius + last_radius < step) {
                    omega = 1.0;
                    step = last_radius;
                    t = last_t + step;
                    continue;
                }
                if radius < 0.0 {
                    return refined_f32(&f, last_t, side * last_radius * lipschitz, t, side * value, false);
                }
                let close = epsilon * (t + size);
                if radius < close {
                    if i > 0 {
                        return t;
                    }
                    (last_t, last_radius, step) = (t, radius, close);
                    t += step;
                    continue;
                }
                (last_t, last_radius, step) = (t, radius, omega * radius);
                t += step;
                if t > t1 {
                    return NO_HIT_F32;
                }
            }
            NO_HIT_F32
        }
    }
}

/// Twin of `implicit_refined` in the shader.
fn refined_f32(
    f: &impl Fn(f32) -> f32,
    mut a: f32,
    mut fa: f32,
    mut b: f32,
    mut fb: f32,
    falsi: bool,
) -> f32 {
    let mut kept = 0;
    for _ in 0..48 {
        let mut m = 0.5 * (a + b);
        if falsi && fb != fa {
            m = b - fb * (b - a) / (fb - fa);
        }
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
            if !(m > a && m < b) {
                break;
            }
        }
        let fm = f(m);
        if (fm < 0.0) == (fa < 0.0) {
            (a, fa) = (m, fm);
            if kept == -1 {
                fb *= 0.5;
            }
            kept = -1;
        } else {
            (b, fb) = (m, fm);
            if kept == 1 {
                fa *= 0.5;
            }
            kept = 1;
        }
    }
    a
}
