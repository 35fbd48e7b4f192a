// The scene's own implicit surfaces, f(p) = 0 for a WGSL function of the scene's inside
// a box (docs/design.md §17.6), `#include`d by raytrace.wgsl. The function is
// `implicit_value(function, p)` (shaders/scene_functions.wgsl); the root finder is
// IMPLICIT_METHOD, its steps IMPLICIT_STEPS, the normal's difference step GRADIENT_STEP.
// Mirrored in f64 by src/reference/implicits.rs.

const IMPLICIT_SPHERE_TRACE: u32 = 0u;
const IMPLICIT_OVER_RELAXED: u32 = 1u;
const IMPLICIT_BISECTION: u32 = 2u;
const IMPLICIT_REGULA_FALSI: u32 = 3u;
const GRADIENT_FIXED: u32 = 0u;
const GRADIENT_SCALE_AWARE: u32 = 1u;

// IMPLICIT_OMEGA, over-relaxation's factor, and IMPLICIT_EPSILON, where sphere tracing
// stops (within that fraction of the distance travelled plus the box's size), are the
// knobs `omega` and `epsilon` (overrides in raytrace.wgsl).
// The most halvings of a bracket: far beyond f32's 24 bits; the loop ends as soon as the
// bracket stops shrinking.
const IMPLICIT_REFINE: u32 = 48u;
// The fixed central-difference step; the scale-aware step is the larger of 2^-10 of the
// box's half diagonal and 2^-16 of the point's largest coordinate (128 of its ulps, so
// the difference keeps 7 bits however far from the origin the surface is).
const GRADIENT_FIXED_STEP: f32 = 1.0e-3;
const GRADIENT_BOX_STEP: f32 = 0.0009765625;
const GRADIENT_ULP_STEP: f32 = 0.0000152587890625;

// The part (t_near, t_far) of the ray inside the box [lo, hi], empty when t_near > t_far.
// A direction component of 0 is taken as 1e-30 (WGSL may assume no infinities): the
// slab's distances are then finite and huge, as the f64 reference's infinite ones.
fn box_interval(o: vec3<f32>, d: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> vec2<f32> {
    let inv = 1.0 / select(d, vec3<f32>(1.0e-30), abs(d) < vec3<f32>(1.0e-30));
    let a = (lo - o) * inv;
    let b = (hi - o) * inv;
    let near = min(a, b);
    let far = max(a, b);
    return vec2<f32>(max(max(near.x, near.y), near.z), min(min(far.x, far.y), far.z));
}

// The first root in (t_min, t_max) of the shape's function along the ray, or NO_HIT.
fn intersect_implicit(ray: Ray, shape: Shape, t_min: f32, t_max: f32) -> f32 {
    let span = box_interval(ray.origin, ray.direction, shape.clip_min, shape.clip_max);
    let t0 = max(span.x, t_min);
    let t1 = min(span.y, t_max);
    if !(t0 < t1) {
        return NO_HIT;
    }
    if IMPLICIT_METHOD == IMPLICIT_BISECTION || IMPLICIT_METHOD == IMPLICIT_REGULA_FALSI {
        return implicit_bracketed(ray, shape, t0, t1);
    }
    return implicit_sphere_traced(ray, shape, t0, t1);
}

// Sphere tracing (Hart 1996) from t0: steps of |f| / L, with L the scene's Lipschitz
// bound (1 when it gives none: then a step may cross the surface). Over-relaxed
// (Keinert et al. 2014): steps of ω |f| / L while consecutive unbounding spheres
// overlap; when they do not, the step may have jumped a surface, so back to the plain
// step from the last point and ω = 1 from there on. A sign change is refined as a
// bracket. Rays that start inside (a glass's refracted ray) trace -f.
fn implicit_sphere_traced(ray: Ray, shape: Shape, t0: f32, t1: f32) -> f32 {
    let function = shape.bound;
    let lipschitz = select(1.0, shape.p0.w, shape.p0.w > 0.0);
    let size = length(shape.p0.xyz);
    // The side is the first value's sign: the function is called at one place only
    // (each call is a copy of every scene function once the driver inlines it).
    var side = 1.0;
    var omega = select(1.0, IMPLICIT_OMEGA, IMPLICIT_METHOD == IMPLICIT_OVER_RELAXED);
    var t = t0;
    var last_t = t0;
    var last_radius = 0.0;
    var step = 0.0;
    for (var i = 0u; i < IMPLICIT_STEPS; i += 1u) {
        let raw = implicit_value(function, ray.origin + t * ray.direction);
        if i == 0u {
            side = select(-1.0, 1.0, raw >= 0.0);
        }
        let value = side * raw;
        let radius = value / lipschitz;
        if omega > 1.0 && (radius < 0.0 || radius + last_radius < step) {
            omega = 1.0;
            step = last_radius;
            t = last_t + step;
            continue;
        }
        if radius < 0.0 {
            // Crossed: the bound was too small (or none was given).
            let root = implicit_refined(ray, function, last_t, side * last_radius * lipschitz, t, side * value);
            inspect_implicit(root, i + 1u + u32(inspect_bracket.z), inspect_bracket.x, inspect_bracket.y);
            return root;
        }
        let close = IMPLICIT_EPSILON * (t + size);
        if radius < close {
            if i > 0u {
                inspect_implicit(t, i + 1u, last_t, t);
                return t;
            }
            // The ray starts on the surface (a shadow ray): step off it.
            last_t = t;
            last_radius = radius;
            step = close;
            t += step;
            continue;
        }
        last_t = t;
        last_radius = radius;
        step = omega * radius;
        t += step;
        if t > t1 {
            return NO_HIT;
        }
    }
    return NO_HIT;
}

// The box crossed in IMPLICIT_STEPS equal steps; the first step whose ends differ in
// sign refined as a bracket. Misses a pair of roots closer than a step.
fn implicit_bracketed(ray: Ray, shape: Shape, t0: f32, t1: f32) -> f32 {
    let function = shape.bound;
    let dt = (t1 - t0) / f32(IMPLICIT_STEPS);
    var a = t0;
    var fa = 0.0;
    // From i = 0, the bracket's first end: the function is called at one place only.
    for (var i = 0u; i <= IMPLICIT_STEPS; i += 1u) {
        let b = select(t0 + f32(i) * dt, t0, i == 0u);
        let fb = implicit_value(function, ray.origin + b * ray.direction);
        if i > 0u && (fa < 0.0) != (fb < 0.0) {
            let root = implicit_refined(ray, function, a, fa, b, fb);
            inspect_implicit(root, i + 1u + u32(inspect_bracket.z), inspect_bracket.x, inspect_bracket.y);
            return root;
        }
        a = b;
        fa = fb;
    }
    return NO_HIT;
}

// The root in the bracket (a, b), f(a) and f(b) of opposite signs, by bisection or
// Illinois regula falsi (IMPLICIT_METHOD; sphere tracing's crossings by bisection), to
// f32's last bit. Returns the bracket's end on the ray's side: its point is never
// beyond the surface.
fn implicit_refined(ray: Ray, function: u32, a_in: f32, fa_in: f32, b_in: f32, fb_in: f32) -> f32 {
    var a = a_in;
    var fa = fa_in;
    var b = b_in;
    var fb = fb_in;
    var kept = 0;
    var halvings = 0u;
    for (var i = 0u; i < IMPLICIT_REFINE; i += 1u) {
        halvings = i;
        var m = 0.5 * (a + b);
        if IMPLICIT_METHOD == IMPLICIT_REGULA_FALSI && fb != fa {
            m = b - fb * (b - a) / (fb - fa);
        }
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
            if !(m > a && m < b) {
                break;
            }
        }
        let fm = implicit_value(function, ray.origin + m * ray.direction);
        if (fm < 0.0) == (fa < 0.0) {
            a = m;
            fa = fm;
            // Illinois: the end kept twice in a row has its value halved.
            if kept == -1 {
                fb *= 0.5;
            }
            kept = -1;
        } else {
            b = m;
            fb = fm;
            if kept == 1 {
                fa *= 0.5;
            }
            kept = 1;
        }
        halvings = i + 1u;
    }
    inspect_refined(a, b, halvings);
    return a;
}

// The central-difference gradient of the function at `p`, with the step GRADIENT_STEP
// chooses.
fn implicit_gradient(shape: Shape, p: vec3<f32>) -> vec3<f32> {
    var h = GRADIENT_FIXED_STEP;
    if GRADIENT_STEP == GRADIENT_SCALE_AWARE {
        let a = abs(p);
        h = max(GRADIENT_BOX_STEP * length(shape.p0.xyz), GRADIENT_ULP_STEP * max(max(a.x, a.y), a.z));
    }
    // The six values from one call in a loop: each call of `implicit_value` is a copy
    // of every scene function once the driver inlines it (docs/design.md §17.6).
    var plus = vec3<f32>(0.0);
    var minus = vec3<f32>(0.0);
    for (var k = 0u; k < 6u; k += 1u) {
        let axis = k / 2u;
        let offset = vec3<f32>(select(0.0, h, axis == 0u), select(0.0, h, axis == 1u), select(0.0, h, axis == 2u));
        let forward = (k & 1u) == 0u;
        let value = implicit_value(shape.bound, select(p - offset, p + offset, forward));
        let mask = vec3<bool>(axis == 0u, axis == 1u, axis == 2u);
        plus = select(plus, vec3<f32>(value), mask & vec3<bool>(forward));
        minus = select(minus, vec3<f32>(value), mask & vec3<bool>(!forward));
    }
    return (plus - minus) / (2.0 * h);
}
