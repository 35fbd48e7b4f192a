// Planes, quadrics and tori (docs/design.md §17), included by shaders/raytrace.wgsl
// (whose constants, `Hit`, `Surface` and knobs they use). Each shape is intersected in
// its own coordinates, by the forms QUADRIC_FORM and TORUS_FORM select. A shape with a
// box is a BVH primitive (shaders/intersect.wgsl's `closer_primitive`); the others, and
// every shape under brute force, are tested by every ray after the spheres and
// triangles (`closest_shape`, `occluded_by_shape`). The f64 and f32 twins are in src/reference/shape_kernels.rs and src/reference/shapes.rs.

const QUADRIC_LECTURE: u32 = 0u;
const QUADRIC_STABLE: u32 = 1u;
const TORUS_CLOSED: u32 = 0u;
const TORUS_POLISHED: u32 = 1u;
const TORUS_BRACKETED: u32 = 2u;

// The most steps of the bracketed root search on one interval.
const MAX_ROOT_STEPS: u32 = 80u;
// The Newton steps of the polished closed form.
const POLISH_STEPS: u32 = 2u;

// The ray in a shape's coordinates.
fn shape_local_ray(ray: Ray, shape: Shape) -> Ray {
    let f = ray.origin - shape.center;
    let o = vec3<f32>(dot(f, shape.axis_x), dot(f, shape.axis_y), dot(f, shape.axis_z));
    let d = vec3<f32>(dot(ray.direction, shape.axis_x), dot(ray.direction, shape.axis_y), dot(ray.direction, shape.axis_z));
    return Ray(o, d);
}

// The plane z = 0, bounded by nothing (bound 0), the rectangle |x| <= extent.x,
// |y| <= extent.y (1) or the disc of radius extent.x (2).
fn intersect_plane(o: vec3<f32>, d: vec3<f32>, bound: u32, extent: vec2<f32>, t_min: f32, t_max: f32) -> f32 {
    if d.z == 0.0 {
        return NO_HIT;
    }
    let t = -o.z / d.z;
    if !(t > t_min && t < t_max) {
        return NO_HIT;
    }
    let x = o.x + t * d.x;
    let y = o.y + t * d.y;
    var inside = true;
    if bound == 1u {
        inside = abs(x) <= extent.x && abs(y) <= extent.y;
    } else if bound == 2u {
        inside = x * x + y * y <= extent.x * extent.x;
    }
    return select(NO_HIT, t, inside);
}

// The ten coefficients A..J of a quadric.
struct Quadric {
    q0: vec4<f32>,
    q1: vec4<f32>,
    q2: vec2<f32>,
}

fn quadric_value(q: Quadric, p: vec3<f32>) -> f32 {
    return q.q0.x * p.x * p.x + q.q0.y * p.y * p.y + q.q0.z * p.z * p.z + q.q0.w * p.x * p.y + q.q1.x * p.x * p.z
        + q.q1.y * p.y * p.z + q.q1.z * p.x + q.q1.w * p.y + q.q2.x * p.z + q.q2.y;
}

// (a, b, c) of a t^2 + b t + c: the quadric along the ray.
fn quadric_terms(q: Quadric, o: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    let a = q.q0.x * d.x * d.x + q.q0.y * d.y * d.y + q.q0.z * d.z * d.z + q.q0.w * d.x * d.y + q.q1.x * d.x * d.z
        + q.q1.y * d.y * d.z;
    let b = 2.0 * (q.q0.x * o.x * d.x + q.q0.y * o.y * d.y + q.q0.z * o.z * d.z) + q.q0.w * (o.x * d.y + o.y * d.x)
        + q.q1.x * (o.x * d.z + o.z * d.x) + q.q1.y * (o.y * d.z + o.z * d.y) + q.q1.z * d.x + q.q1.w * d.y
        + q.q2.x * d.z;
    return vec3<f32>(a, b, quadric_value(q, o));
}

fn inside_clip(p: vec3<f32>, shape: Shape) -> bool {
    if shape.bound == 0u {
        return true;
    }
    return all(p >= shape.clip_min) && all(p <= shape.clip_max);
}

// The nearer of two roots in (t_min, t_max) whose point is inside the clip box, or NO_HIT.
fn nearer_root(o: vec3<f32>, d: vec3<f32>, t0: f32, t1: f32, shape: Shape, t_min: f32, t_max: f32) -> f32 {
    let near = min(t0, t1);
    let far = max(t0, t1);
    if near > t_min && near < t_max && inside_clip(o + near * d, shape) {
        return near;
    }
    if far > t_min && far < t_max && inside_clip(o + far * d, shape) {
        return far;
    }
    return NO_HIT;
}

// The textbook quadratic formula: a = 0 is a miss, a small a cancels.
fn intersect_quadric_lecture(o: vec3<f32>, d: vec3<f32>, q: Quadric, shape: Shape, t_min: f32, t_max: f32) -> f32 {
    let abc = quadric_terms(q, o, d);
    let discriminant = abc.y * abc.y - 4.0 * abc.x * abc.z;
    if abc.x == 0.0 || !(discriminant > 0.0) {
        return NO_HIT;
    }
    let root = sqrt(discriminant);
    let t0 = (-abc.y - root) / (2.0 * abc.x);
    let t1 = (-abc.y + root) / (2.0 * abc.x);
    return nearer_root(o, d, t0, t1, shape, t_min, t_max);
}

// The ray restarted at its closest approach to the shape's centre, then the q form.
fn intersect_quadric_stable(o: vec3<f32>, d: vec3<f32>, q: Quadric, shape: Shape, t_min: f32, t_max: f32) -> f32 {
    let t_c = -dot(o, d) / dot(d, d);
    let o_c = o + t_c * d;
    let abc = quadric_terms(q, o_c, d);
    let discriminant = abc.y * abc.y - 4.0 * abc.x * abc.z;
    if !(discriminant > 0.0) {
        return NO_HIT;
    }
    let qq = -0.5 * (abc.y + select(-1.0, 1.0, abc.y >= 0.0) * sqrt(discriminant));
    var s0 = NO_HIT;
    if abc.x != 0.0 {
        s0 = qq / abc.x;
    }
    let s1 = abc.z / qq;
    return nearer_root(o, d, t_c + s0, t_c + s1, shape, t_min, t_max);
}

// The torus's function along the ray at t and its derivative.
fn torus_along(major: f32, minor: f32, o: vec3<f32>, d: vec3<f32>, t: f32) -> vec2<f32> {
    let p = o + t * d;
    let k = dot(p, p) + major * major - minor * minor;
    let radial = 4.0 * k - 8.0 * major * major;
    let gradient = vec3<f32>(radial * p.x, radial * p.y, 4.0 * k * p.z);
    return vec2<f32>(k * k - 4.0 * major * major * (p.x * p.x + p.y * p.y), dot(gradient, d));
}

// A quartic's coefficients, highest first: c4 t^4 + c3 t^3 + c2 t^2 + c1 t + c0.
struct Quartic {
    c4: f32,
    c3: f32,
    c2: f32,
    c1: f32,
    c0: f32,
}

fn torus_quartic(major: f32, minor: f32, o: vec3<f32>, d: vec3<f32>) -> Quartic {
    let dd = dot(d, d);
    let n = dot(o, d);
    let k = dot(o, o) + major * major - minor * minor;
    let four_r2 = 4.0 * major * major;
    let d_xy = d.x * d.x + d.y * d.y;
    let o_xy = o.x * o.x + o.y * o.y;
    let od_xy = o.x * d.x + o.y * d.y;
    return Quartic(dd * dd, 4.0 * dd * n, 4.0 * n * n + 2.0 * dd * k - four_r2 * d_xy, 4.0 * n * k - 2.0 * four_r2 * od_xy,
        k * k - four_r2 * o_xy);
}

fn cube_root(x: f32) -> f32 {
    return select(-1.0, 1.0, x >= 0.0) * pow(abs(x), 1.0 / 3.0);
}

// The real roots of x^2 + b x + c (monic), by the q form, and how many (2 when two, 1
// for the double root 0).
struct Roots2 {
    r: vec2<f32>,
    count: u32,
}

fn solve_quadratic(b: f32, c: f32) -> Roots2 {
    let discriminant = b * b - 4.0 * c;
    if !(discriminant >= 0.0) {
        return Roots2(vec2<f32>(NO_HIT), 0u);
    }
    let q = -0.5 * (b + select(-1.0, 1.0, b >= 0.0) * sqrt(discriminant));
    if q == 0.0 {
        return Roots2(vec2<f32>(0.0, NO_HIT), 1u);
    }
    return Roots2(vec2<f32>(q, c / q), 2u);
}

// The largest real root of x^3 + a x^2 + b x + c, polished by one Newton step.
fn cubic_largest_root(a: f32, b: f32, c: f32) -> f32 {
    let shift = a / 3.0;
    let p = b - a * shift;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    let discriminant = 0.25 * q * q + p * p * p / 27.0;
    var y = 0.0;
    if discriminant > 0.0 {
        let u = cube_root(-0.5 * q - select(-1.0, 1.0, q >= 0.0) * sqrt(discriminant));
        y = u - p / (3.0 * u);
    } else {
        let rho = sqrt(max(-p / 3.0, 0.0));
        if rho > 0.0 {
            let cosine = clamp(-0.5 * q / (rho * rho * rho), -1.0, 1.0);
            y = 2.0 * rho * cos(acos(cosine) / 3.0);
        }
    }
    let x = y - shift;
    let f = ((x + a) * x + b) * x + c;
    let slope = (3.0 * x + 2.0 * a) * x + b;
    if slope != 0.0 {
        return x - f / slope;
    }
    return x;
}

struct Roots4 {
    r: array<f32, 4>,
    count: u32,
}

// Ferrari's method (see the twin `solve_quartic` in src/reference/shape_kernels.rs).
fn solve_quartic(c: Quartic) -> Roots4 {
    var out = Roots4(array<f32, 4>(NO_HIT, NO_HIT, NO_HIT, NO_HIT), 0u);
    let a = c.c3 / c.c4;
    let b = c.c2 / c.c4;
    let cc = c.c1 / c.c4;
    let dq = c.c0 / c.c4;
    let a2 = a * a;
    let p = b - 0.375 * a2;
    let q = cc - 0.5 * a * b + 0.125 * a2 * a;
    let r = dq - 0.25 * a * cc + 0.0625 * a2 * b - 0.01171875 * a2 * a2;
    let shift = -0.25 * a;
    let m = cubic_largest_root(p, 0.25 * p * p - r, -0.125 * q * q);
    if m > 0.0 {
        let s = sqrt(2.0 * m);
        let half = 0.5 * p + m;
        let skew = q / (2.0 * s);
        let first = solve_quadratic(-s, half + skew);
        for (var i = 0u; i < first.count; i += 1u) {
            out.r[out.count] = first.r[i] + shift;
            out.count += 1u;
        }
        let second = solve_quadratic(s, half - skew);
        for (var i = 0u; i < second.count; i += 1u) {
            out.r[out.count] = second.r[i] + shift;
            out.count += 1u;
        }
    } else {
        let zs = solve_quadratic(p, r);
        for (var i = 0u; i < zs.count; i += 1u) {
            let z = zs.r[i];
            if z >= 0.0 {
                let y = sqrt(z);
                out.r[out.count] = y + shift;
                out.r[out.count + 1u] = -y + shift;
                out.count += 2u;
            }
        }
    }
    return out;
}

fn smallest_in(roots: Roots4, t_min: f32, t_max: f32) -> f32 {
    var best = NO_HIT;
    for (var i = 0u; i < roots.count; i += 1u) {
        let t = roots.r[i];
        if t > t_min && t < t_max && t < best {
            best = t;
        }
    }
    return best;
}

// The quartic's closed form, from the ray as given.
fn intersect_torus_closed(o: vec3<f32>, d: vec3<f32>, major: f32, minor: f32, t_min: f32, t_max: f32) -> f32 {
    return smallest_in(solve_quartic(torus_quartic(major, minor, o, d)), t_min, t_max);
}

// The closed form's roots, each polished by Newton steps on the torus's own function.
fn intersect_torus_polished(o: vec3<f32>, d: vec3<f32>, major: f32, minor: f32, t_min: f32, t_max: f32) -> f32 {
    var roots = solve_quartic(torus_quartic(major, minor, o, d));
    for (var i = 0u; i < roots.count; i += 1u) {
        for (var step = 0u; step < POLISH_STEPS; step += 1u) {
            let g = torus_along(major, minor, o, d, roots.r[i]);
            if g.y != 0.0 {
                roots.r[i] -= g.x / g.y;
            }
        }
    }
    return smallest_in(roots, t_min, t_max);
}

fn horner(c: Quartic, x: f32) -> f32 {
    return (((c.c4 * x + c.c3) * x + c.c2) * x + c.c1) * x + c.c0;
}

// The derivative of a polynomial of degree <= 4 (leading zeros pad lower degrees).
fn derive(c: Quartic) -> Quartic {
    return Quartic(0.0, 4.0 * c.c4, 3.0 * c.c3, 2.0 * c.c2, c.c1);
}

// The root of `c`, monotonic on [lo, hi] with opposite signs at the ends (`f_lo` at lo):
// Newton steps, bisection where they leave the bracket, until it stops shrinking.
fn monotonic_root(c: Quartic, derivative: Quartic, lo_in: f32, hi_in: f32, f_lo: f32) -> f32 {
    let rising = f_lo < 0.0;
    var lo = lo_in;
    var hi = hi_in;
    var x = 0.5 * (lo + hi);
    for (var i = 0u; i < MAX_ROOT_STEPS; i += 1u) {
        let f = horner(c, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == rising {
            lo = x;
        } else {
            hi = x;
        }
        let slope = horner(derivative, x);
        var next = lo;
        if slope != 0.0 {
            next = x - f / slope;
        }
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if next == x || !(next > lo && next < hi) {
            break;
        }
        x = next;
    }
    return x;
}

// The roots of `c` in [lo, hi] in order, given the sorted points inside (lo, hi)
// between which it is monotonic (`splits[..split_count]`).
fn roots_between(c: Quartic, lo: f32, hi: f32, splits: array<f32, 4>, split_count: u32) -> Roots4 {
    let derivative = derive(c);
    var out = Roots4(array<f32, 4>(NO_HIT, NO_HIT, NO_HIT, NO_HIT), 0u);
    var left = lo;
    var f_left = horner(c, left);
    for (var k = 0u; k <= split_count; k += 1u) {
        var right = hi;
        if k < split_count {
            right = splits[k];
        }
        let f_right = horner(c, right);
        if out.count < 4u {
            if f_left == 0.0 {
                out.r[out.count] = left;
                out.count += 1u;
            } else if (f_left < 0.0) != (f_right < 0.0) && f_right != 0.0 {
                out.r[out.count] = monotonic_root(c, derivative, left, right, f_left);
                out.count += 1u;
            }
        }
        left = right;
        f_left = f_right;
    }
    if out.count < 4u && f_left == 0.0 {
        out.r[out.count] = left;
        out.count += 1u;
    }
    return out;
}

// Every root isolated between the derivatives' roots and refined (Yuksel 2022), from
// the ray restarted at its closest approach to the centre, within the bounding sphere.
fn intersect_torus_bracketed(o: vec3<f32>, d: vec3<f32>, major: f32, minor: f32, t_min: f32, t_max: f32) -> f32 {
    let dd = dot(d, d);
    let t_c = -dot(o, d) / dd;
    let o_c = o + t_c * d;
    // A tenth beyond the bounding sphere, which touches the torus along its outer
    // equator: no root at the interval's ends, where rounding could hide it.
    let bound = 1.1 * (major + minor);
    let h2 = dot(o_c, o_c);
    if !(h2 < bound * bound) {
        return NO_HIT;
    }
    let half = sqrt((bound * bound - h2) / dd);
    let lo = -half;
    let hi = half;
    let c = torus_quartic(major, minor, o_c, d);
    let first = derive(c);
    let second = derive(first);
    var bends = solve_quadratic(second.c1 / second.c2, second.c0 / second.c2);
    if bends.count == 2u && bends.r.x > bends.r.y {
        bends.r = bends.r.yx;
    }
    var inside = array<f32, 4>(0.0, 0.0, 0.0, 0.0);
    var n_inside = 0u;
    for (var i = 0u; i < bends.count; i += 1u) {
        let x = bends.r[i];
        if x > lo && x < hi {
            inside[n_inside] = x;
            n_inside += 1u;
        }
    }
    let turns = roots_between(first, lo, hi, inside, n_inside);
    var splits = array<f32, 4>(0.0, 0.0, 0.0, 0.0);
    var n_splits = 0u;
    for (var i = 0u; i < turns.count; i += 1u) {
        let x = turns.r[i];
        if x > lo && x < hi {
            splits[n_splits] = x;
            n_splits += 1u;
        }
    }
    let roots = roots_between(c, lo, hi, splits, n_splits);
    for (var i = 0u; i < roots.count; i += 1u) {
        let t = t_c + roots.r[i];
        if t > t_min && t < t_max {
            return t;
        }
    }
    return NO_HIT;
}

// The nearest hit in (t_min, t_max) of the ray and the shape, or NO_HIT.
fn intersect_shape(ray: Ray, shape: Shape, t_min: f32, t_max: f32) -> f32 {
    if HAS_IMPLICITS && shape.kind == SHAPE_IMPLICIT {
        return intersect_implicit(ray, shape, t_min, t_max);
    }
    let local = shape_local_ray(ray, shape);
    let o = local.origin;
    let d = local.direction;
    if HAS_PLANES && shape.kind == SHAPE_PLANE {
        return intersect_plane(o, d, shape.bound, shape.p0.xy, t_min, t_max);
    }
    if HAS_QUADRICS && shape.kind == SHAPE_QUADRIC {
        let q = Quadric(shape.p0, shape.p1, shape.p2.xy);
        if QUADRIC_FORM == QUADRIC_STABLE {
            return intersect_quadric_stable(o, d, q, shape, t_min, t_max);
        }
        return intersect_quadric_lecture(o, d, q, shape, t_min, t_max);
    }
    if HAS_TORI && shape.kind == SHAPE_TORUS {
        if TORUS_FORM == TORUS_BRACKETED {
            return intersect_torus_bracketed(o, d, shape.p0.x, shape.p0.y, t_min, t_max);
        }
        if TORUS_FORM == TORUS_POLISHED {
            return intersect_torus_polished(o, d, shape.p0.x, shape.p0.y, t_min, t_max);
        }
        return intersect_torus_closed(o, d, shape.p0.x, shape.p0.y, t_min, t_max);
    }
    return NO_HIT;
}

// How many shapes a ray tests after the walk: every shape by brute force, the shapes
// outside the tree through the BVH. (A loop over every shape that skipped those in the
// tree cost as much as testing them on lavapipe, which runs both sides of a branch.)
fn walked_shape_count() -> u32 {
    return select(frame.shape_count, frame.free_shape_count, ACCEL == ACCEL_BVH);
}

// The `k`th of them.
fn walked_shape(k: u32) -> u32 {
    if ACCEL == ACCEL_BVH {
        return bvh_primitives[frame.free_shape_first + k];
    }
    return k;
}

// `hit`, or a shape closer: every shape by brute force; through the BVH, only those
// without a box (the others were in the tree).
fn closest_shape(ray: Ray, t_min: f32, hit_in: Hit) -> Hit {
    var hit = hit_in;
    let count = select(0u, walked_shape_count(), HAS_SHAPES);
    for (var k = 0u; k < count; k += 1u) {
        let i = walked_shape(k);
        let t = intersect_shape(ray, shapes[i], t_min, hit.t);
        if t < hit.t {
            hit = Hit(t, HIT_SHAPE, i, 0.0, 0.0);
        }
    }
    return hit;
}

// Whether a shape lies on the ray in (0, t_max): the shapes `closest_shape` tests.
fn occluded_by_shape(ray: Ray, t_max: f32) -> bool {
    let count = select(0u, walked_shape_count(), HAS_SHAPES);
    for (var k = 0u; k < count; k += 1u) {
        if intersect_shape(ray, shapes[walked_shape(k)], 0.0, t_max) < t_max {
            return true;
        }
    }
    return false;
}

// The gradient of the shape's function at `p`, in its coordinates.
fn shape_gradient(shape: Shape, p: vec3<f32>) -> vec3<f32> {
    if HAS_IMPLICITS && shape.kind == SHAPE_IMPLICIT {
        return implicit_gradient(shape, shape.center + p);
    }
    if shape.kind == SHAPE_QUADRIC {
        let g = vec3<f32>(
            2.0 * shape.p0.x * p.x + shape.p0.w * p.y + shape.p1.x * p.z + shape.p1.z,
            2.0 * shape.p0.y * p.y + shape.p0.w * p.x + shape.p1.y * p.z + shape.p1.w,
            2.0 * shape.p0.z * p.z + shape.p1.x * p.x + shape.p1.y * p.y + shape.p2.x,
        );
        return g;
    }
    if shape.kind == SHAPE_TORUS {
        let major = shape.p0.x;
        let k = dot(p, p) + major * major - shape.p0.y * shape.p0.y;
        let radial = 4.0 * k - 8.0 * major * major;
        return vec3<f32>(radial * p.x, radial * p.y, 4.0 * k * p.z);
    }
    return vec3<f32>(0.0, 0.0, 1.0);
}

// The shape's function at `p`, in its coordinates (0 on a plane's z = 0 at p.z = 0).
fn shape_value(shape: Shape, p: vec3<f32>) -> f32 {
    if HAS_IMPLICITS && shape.kind == SHAPE_IMPLICIT {
        return implicit_value(shape.bound, shape.center + p);
    }
    if shape.kind == SHAPE_QUADRIC {
        return quadric_value(Quadric(shape.p0, shape.p1, shape.p2.xy), p);
    }
    if shape.kind == SHAPE_TORUS {
        let major = shape.p0.x;
        let k = dot(p, p) + major * major - shape.p0.y * shape.p0.y;
        return k * k - 4.0 * major * major * (p.x * p.x + p.y * p.y);
    }
    return p.z;
}

// The hit point and the normal from the surface's gradient, facing the ray. With the
// scale-aware offset the point o + t d, whose error grows with the ray's length, is
// moved onto the surface first (docs/design.md §17.4): projected onto a plane, one
// Newton step along the gradient onto a quadric or torus, from coordinates near the
// shape where f32 resolves the surface finely.
fn shape_surface(ray: Ray, hit: Hit) -> Surface {
    let shape = shapes[hit.index];
    var position = ray.origin + hit.t * ray.direction;
    let f = position - shape.center;
    var local = vec3<f32>(dot(f, shape.axis_x), dot(f, shape.axis_y), dot(f, shape.axis_z));
    // The gradient at the point, and with the scale-aware offset at the point moved:
    // one call in a loop, as every call of it is a copy of the shape's code once the
    // driver inlines it (docs/design.md §17.6).
    var g = vec3<f32>(0.0);
    for (var round = 0u; round < 2u; round += 1u) {
        g = shape_gradient(shape, local);
        if round == 1u || OFFSET_METHOD != OFFSET_SCALE_AWARE {
            break;
        }
        let gg = dot(g, g);
        if gg > 0.0 {
            local -= (shape_value(shape, local) / gg) * g;
            position = shape.center + local.x * shape.axis_x + local.y * shape.axis_y + local.z * shape.axis_z;
        }
    }
    let gradient = g.x * shape.axis_x + g.y * shape.axis_y + g.z * shape.axis_z;
    let length_squared = dot(gradient, gradient);
    var outward = -ray.direction;
    if length_squared > 0.0 {
        outward = gradient / sqrt(length_squared);
    }
    let n = face_forward(outward, ray.direction);
    return Surface(position, n, n, dot(outward, ray.direction) < 0.0, shape.material);
}
