// The built-in ray tracer's intersection routines, included by shaders/raytrace.wgsl
// (whose constants, `Hit` and knobs they use): rays against spheres and triangles in
// every form the SPHERE_FORM and TRIANGLE_FORM knobs select, and the closest hit and
// the shadow-ray test, by brute force or through the BVH as ACCEL selects. Their f64
// and f32 twins are in src/reference/kernels.rs and src/reference/traversal.rs.

// What the tests need of a ray alone, worked out once per ray rather than once per
// triangle or box (docs/design.md §9.3): the watertight test's axis permutation
// (kx, ky, kz) and shear, and the reciprocal direction of the box test.
struct PreparedRay {
    origin: vec3<f32>,
    direction: vec3<f32>,
    kx: u32,
    ky: u32,
    kz: u32,
    // (-d.x / d.z, -d.y / d.z, 1 / d.z) of the permuted direction d.
    shear: vec3<f32>,
    inverse_direction: vec3<f32>,
}

// The smallest direction component the box test divides by: a zero component would
// make 0 * inf = NaN where the origin lies on a slab's plane.
const MIN_DIRECTION_COMPONENT: f32 = 1.0e-20;

fn prepare_ray(ray: Ray) -> PreparedRay {
    let kz = max_dimension(abs(ray.direction));
    let kx = (kz + 1u) % 3u;
    let ky = (kx + 1u) % 3u;
    let d = permute(ray.direction, kx, ky, kz);
    let shear = vec3<f32>(-d.x / d.z, -d.y / d.z, 1.0 / d.z);
    let tiny = abs(ray.direction) < vec3<f32>(MIN_DIRECTION_COMPONENT);
    let signed_tiny = select(vec3<f32>(-MIN_DIRECTION_COMPONENT), vec3<f32>(MIN_DIRECTION_COMPONENT), ray.direction >= vec3<f32>(0.0));
    let safe = select(ray.direction, signed_tiny, tiny);
    return PreparedRay(ray.origin, ray.direction, kx, ky, kz, shear, 1.0 / safe);
}

// The nearest root in (t_min, t_max) of the ray against the sphere, or NO_HIT, by the
// form SPHERE_FORM selects.
fn intersect_sphere(ray: Ray, sphere: Sphere, t_min: f32, t_max: f32) -> f32 {
    if SPHERE_FORM == SPHERE_STABLE {
        return intersect_sphere_stable(ray, sphere, t_min, t_max);
    }
    return intersect_sphere_lecture(ray, sphere, t_min, t_max);
}

// The discriminant the form SPHERE_FORM selects decides a hit by (for the ray
// inspector, shaders/inspect.wgsl): the lecture's b^2 - 4ac, or the stable form's
// r^2 - |f_perpendicular|^2. Positive for a hit.
fn sphere_discriminant(ray: Ray, sphere: Sphere) -> f32 {
    let f = ray.origin - sphere.center;
    let a = dot(ray.direction, ray.direction);
    if SPHERE_FORM == SPHERE_STABLE {
        let perpendicular = f + (-dot(f, ray.direction) / a) * ray.direction;
        return sphere.radius * sphere.radius - dot(perpendicular, perpendicular);
    }
    let b = 2.0 * dot(ray.direction, f);
    let c = dot(f, f) - sphere.radius * sphere.radius;
    return b * b - 4.0 * a * c;
}

// The lecture's ray-sphere intersection: (d.d) t^2 + 2 d.f t + (f.f - r^2) = 0 with
// f = o - c, solved with the quadratic formula. A tangent ray (discriminant 0) is a miss.
// Loses all precision when |f| >> r: b^2 and 4ac cancel.
fn intersect_sphere_lecture(ray: Ray, sphere: Sphere, t_min: f32, t_max: f32) -> f32 {
    let f = ray.origin - sphere.center;
    let a = dot(ray.direction, ray.direction);
    let b = 2.0 * dot(ray.direction, f);
    let c = dot(f, f) - sphere.radius * sphere.radius;
    let discriminant = b * b - 4.0 * a * c;
    if !(discriminant > 0.0) {
        return NO_HIT;
    }
    let root = sqrt(discriminant);
    let t0 = (-b - root) / (2.0 * a);
    if t0 > t_min && t0 < t_max {
        return t0;
    }
    // The far root: the ray starts inside the sphere.
    let t1 = (-b + root) / (2.0 * a);
    if t1 > t_min && t1 < t_max {
        return t1;
    }
    return NO_HIT;
}

// The stable form (Haines, Gunther, Akenine-Moller, Ray Tracing Gems ch. 7): the
// discriminant from the part of f perpendicular to the ray, which has no cancellation,
// and the roots as q / a and c / q with q = beta + sign(beta) sqrt(a disc) (Press et al.),
// which never subtracts nearly equal numbers.
fn intersect_sphere_stable(ray: Ray, sphere: Sphere, t_min: f32, t_max: f32) -> f32 {
    let f = ray.origin - sphere.center;
    let a = dot(ray.direction, ray.direction);
    let beta = -dot(f, ray.direction);
    let perpendicular = f + (beta / a) * ray.direction;
    let r2 = sphere.radius * sphere.radius;
    let discriminant = r2 - dot(perpendicular, perpendicular);
    if !(discriminant > 0.0) {
        return NO_HIT;
    }
    let c = dot(f, f) - r2;
    let q = beta + select(-1.0, 1.0, beta >= 0.0) * sqrt(a * discriminant);
    // q = 0 only for beta = 0 and a tangent ray, excluded above.
    let t_a = c / q;
    let t_b = q / a;
    let t0 = min(t_a, t_b);
    let t1 = max(t_a, t_b);
    if t0 > t_min && t0 < t_max {
        return t0;
    }
    if t1 > t_min && t1 < t_max {
        return t1;
    }
    return NO_HIT;
}

fn determinant(c0: vec3<f32>, c1: vec3<f32>, c2: vec3<f32>) -> f32 {
    return dot(c0, cross(c1, c2));
}

// (t, beta, gamma) of the ray against the triangle, t = NO_HIT for a miss, by the form
// TRIANGLE_FORM selects.
fn intersect_triangle(ray: PreparedRay, triangle: Triangle, t_min: f32, t_max: f32) -> vec3<f32> {
    let plain = Ray(ray.origin, ray.direction);
    if TRIANGLE_FORM == TRIANGLE_MOLLER_TRUMBORE {
        return intersect_triangle_moller_trumbore(plain, triangle, t_min, t_max);
    }
    if TRIANGLE_FORM == TRIANGLE_WATERTIGHT {
        return intersect_triangle_watertight(ray, triangle, t_min, t_max);
    }
    return intersect_triangle_cramer(plain, triangle, t_min, t_max);
}

// The lecture's ray-triangle intersection: Cramer's rule on
// [a-b, a-c, d] [beta gamma t]^T = a - o. A degenerate (zero-area) triangle has
// determinant 0 and never hits. The strict inequalities reject a ray exactly on an edge
// in both triangles that share it: a crack.
fn intersect_triangle_cramer(ray: Ray, triangle: Triangle, t_min: f32, t_max: f32) -> vec3<f32> {
    let a_b = triangle.a - triangle.b;
    let a_c = triangle.a - triangle.c;
    let a_o = triangle.a - ray.origin;
    let det = determinant(a_b, a_c, ray.direction);
    if det == 0.0 {
        return vec3<f32>(NO_HIT, 0.0, 0.0);
    }
    let beta = determinant(a_o, a_c, ray.direction) / det;
    let gamma = determinant(a_b, a_o, ray.direction) / det;
    let t = determinant(a_b, a_c, a_o) / det;
    if t > t_min && t < t_max && beta > 0.0 && gamma > 0.0 && beta + gamma < 1.0 {
        return vec3<f32>(t, beta, gamma);
    }
    return vec3<f32>(NO_HIT, 0.0, 0.0);
}

// The absolute determinant threshold of the original Moller-Trumbore paper. It silently
// drops small triangles (edges of 1e-3 and below): kept, so that the cost is measured.
const MOLLER_TRUMBORE_EPSILON: f32 = 1.0e-6;

// Moller & Trumbore (1997): the same determinants as Cramer's rule, fewer operations.
fn intersect_triangle_moller_trumbore(ray: Ray, triangle: Triangle, t_min: f32, t_max: f32) -> vec3<f32> {
    let e1 = triangle.b - triangle.a;
    let e2 = triangle.c - triangle.a;
    let p = cross(ray.direction, e2);
    let det = dot(e1, p);
    if !(abs(det) > MOLLER_TRUMBORE_EPSILON) {
        return vec3<f32>(NO_HIT, 0.0, 0.0);
    }
    let inv_det = 1.0 / det;
    let s = ray.origin - triangle.a;
    let beta = dot(s, p) * inv_det;
    let q = cross(s, e1);
    let gamma = dot(ray.direction, q) * inv_det;
    let t = dot(e2, q) * inv_det;
    if t > t_min && t < t_max && beta >= 0.0 && gamma >= 0.0 && beta + gamma <= 1.0 {
        return vec3<f32>(t, beta, gamma);
    }
    return vec3<f32>(NO_HIT, 0.0, 0.0);
}

fn max_dimension(v: vec3<f32>) -> u32 {
    if v.x > v.y {
        return select(2u, 0u, v.x > v.z);
    }
    return select(2u, 1u, v.y > v.z);
}

fn permute(v: vec3<f32>, kx: u32, ky: u32, kz: u32) -> vec3<f32> {
    return vec3<f32>(v[kx], v[ky], v[kz]);
}

// f32's machine epsilon, 2^-23.
const F32_EPSILON: f32 = 1.1920929e-7;

// gamma(n) of Higham / pbrt: a bound on the relative error of n f32 operations.
fn gamma_bound(n: f32) -> f32 {
    let epsilon = 0.5 * F32_EPSILON;
    return (n * epsilon) / (1.0 - n * epsilon);
}

// Watertight ray-triangle intersection (Woop, Benthin, Wald, JCGT 2013; as in pbrt-v4):
// shear the ray to +z, decide inside/outside by 2D edge functions that are exactly
// consistent between triangles sharing an edge, and accept t only above a conservative
// error bound. pbrt redoes edge functions of exactly 0 in f64; WGSL has no f64, so an
// edge hit counts for both triangles instead: no cracks, at worst a double hit. The
// permutation and shear depend on the ray alone and come from `prepare_ray`.
fn intersect_triangle_watertight(ray: PreparedRay, triangle: Triangle, t_min: f32, t_max: f32) -> vec3<f32> {
    let miss = vec3<f32>(NO_HIT, 0.0, 0.0);
    let kx = ray.kx;
    let ky = ray.ky;
    let kz = ray.kz;
    var p0 = permute(triangle.a - ray.origin, kx, ky, kz);
    var p1 = permute(triangle.b - ray.origin, kx, ky, kz);
    var p2 = permute(triangle.c - ray.origin, kx, ky, kz);
    let sx = ray.shear.x;
    let sy = ray.shear.y;
    let sz = ray.shear.z;
    p0 = vec3<f32>(p0.x + sx * p0.z, p0.y + sy * p0.z, p0.z);
    p1 = vec3<f32>(p1.x + sx * p1.z, p1.y + sy * p1.z, p1.z);
    p2 = vec3<f32>(p2.x + sx * p2.z, p2.y + sy * p2.z, p2.z);
    let e0 = p1.x * p2.y - p1.y * p2.x;
    let e1 = p2.x * p0.y - p2.y * p0.x;
    let e2 = p0.x * p1.y - p0.y * p1.x;
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return miss;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        return miss;
    }
    p0.z *= sz;
    p1.z *= sz;
    p2.z *= sz;
    let t_scaled = e0 * p0.z + e1 * p1.z + e2 * p2.z;
    // t = t_scaled / det must be positive. pbrt also rejects |t_scaled| > t_max * |det|
    // here, before dividing, but that product overflows f32 for t_max = NO_HIT once
    // |det| > 1.13 (docs/design.md §2.1), so t_max is compared with t below instead: the t that
    // is returned. t itself cannot overflow (for a finite 1/det): with the edge functions
    // of one sign it is a weighted mean of the p_i.z.
    if det < 0.0 && t_scaled >= 0.0 {
        return miss;
    }
    if det > 0.0 && t_scaled <= 0.0 {
        return miss;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    // Conservative bound on the error of t (pbrt-v4): reject hits too close to tell from 0.
    let max_zt = max(max(abs(p0.z), abs(p1.z)), abs(p2.z));
    let delta_z = gamma_bound(3.0) * max_zt;
    let max_xt = max(max(abs(p0.x), abs(p1.x)), abs(p2.x));
    let max_yt = max(max(abs(p0.y), abs(p1.y)), abs(p2.y));
    let delta_x = gamma_bound(5.0) * (max_xt + max_zt);
    let delta_y = gamma_bound(5.0) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma_bound(2.0) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = max(max(abs(e0), abs(e1)), abs(e2));
    let delta_t = 3.0 * (gamma_bound(3.0) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * abs(inv_det);
    if !(t > delta_t && t > t_min && t < t_max) {
        return miss;
    }
    return vec3<f32>(t, e1 * inv_det, e2 * inv_det);
}

// The closest hit in (t_min, t_max): spheres, triangles and shapes by brute force, or
// through the BVH and then the shapes without a box (shaders/shapes.wgsl).
fn closest_hit(ray: Ray, t_min: f32, t_max: f32) -> Hit {
    let prepared = prepare_ray(ray);
    var hit: Hit;
    if ACCEL == ACCEL_BVH {
        hit = closest_hit_bvh(prepared, t_min, t_max);
    } else {
        hit = closest_hit_brute(prepared, t_min, t_max);
    }
    return closest_shape(ray, t_min, hit);
}

// Whether anything lies on the ray strictly between t = 0 and t_max: a shadow ray.
fn occluded(ray: Ray, t_max: f32) -> bool {
    let prepared = prepare_ray(ray);
    var blocked: bool;
    if ACCEL == ACCEL_BVH {
        blocked = occluded_bvh(prepared, t_max);
    } else {
        blocked = occluded_brute(prepared, t_max);
    }
    return blocked || occluded_by_shape(ray, t_max);
}

// The lecture's loop: every object, keep the closest hit.
fn closest_hit_brute(ray: PreparedRay, t_min: f32, t_max: f32) -> Hit {
    var hit = Hit(t_max, HIT_NONE, 0u, 0.0, 0.0);
    let plain = Ray(ray.origin, ray.direction);
    // A kind the scene has none of is not in the pipeline (HAS_*, docs/design.md §10).
    let sphere_count = select(0u, frame.sphere_count, HAS_SPHERES);
    let triangle_count = select(0u, frame.triangle_count, HAS_TRIANGLES);
    inspect_count(0u, sphere_count + triangle_count);
    for (var i = 0u; i < sphere_count; i += 1u) {
        let t = intersect_sphere(plain, spheres[i], t_min, hit.t);
        if t < hit.t {
            hit = Hit(t, HIT_SPHERE, i, 0.0, 0.0);
        }
    }
    for (var i = 0u; i < triangle_count; i += 1u) {
        let tbg = intersect_triangle(ray, triangles[i], t_min, hit.t);
        if tbg.x < hit.t {
            hit = Hit(tbg.x, HIT_TRIANGLE, i, tbg.y, tbg.z);
        }
    }
    return hit;
}

// Every object on the shadow ray, until one is found.
fn occluded_brute(ray: PreparedRay, t_max: f32) -> bool {
    let plain = Ray(ray.origin, ray.direction);
    let sphere_count = select(0u, frame.sphere_count, HAS_SPHERES);
    let triangle_count = select(0u, frame.triangle_count, HAS_TRIANGLES);
    for (var i = 0u; i < sphere_count; i += 1u) {
        inspect_count(0u, 1u);
        if intersect_sphere(plain, spheres[i], 0.0, t_max) < t_max {
            return true;
        }
    }
    for (var i = 0u; i < triangle_count; i += 1u) {
        inspect_count(0u, 1u);
        if intersect_triangle(ray, triangles[i], 0.0, t_max).x < t_max {
            return true;
        }
    }
    return false;
}

// 1 + 2 gamma(3): the far slab distance is scaled up by this, so that the rounding of
// the slab test can never cull a box the ray touches (Ize 2013, "Robust BVH Ray
// Traversal"; pbrt-v4's Bounds3::IntersectP).
const BOX_ROBUST: f32 = 1.0000004;
// What `box_entry` returns for a box the ray misses: above every distance, NO_HIT too.
const BOX_MISS: f32 = 3.4e38;

// Where the ray enters the node's box within (t_min, t_max), or BOX_MISS: the slab test.
fn box_entry(ray: PreparedRay, node: BvhNode, t_min: f32, t_max: f32) -> f32 {
    let t0 = (node.min - ray.origin) * ray.inverse_direction;
    let t1 = (node.max - ray.origin) * ray.inverse_direction;
    let near = min(t0, t1);
    let far = max(t0, t1);
    let enter = max(max(near.x, near.y), max(near.z, t_min));
    let leave = min(min(far.x, far.y), min(far.z, t_max)) * BOX_ROBUST;
    return select(BOX_MISS, enter, enter <= leave);
}

// The hit of one BVH primitive if it is closer than `hit`, else `hit`.
fn closer_primitive(ray: PreparedRay, primitive: u32, t_min: f32, hit: Hit) -> Hit {
    if HAS_SHAPES && (primitive & BVH_SHAPE_BIT) != 0u {
        let i = primitive & ~BVH_SHAPE_BIT;
        let t = intersect_shape(Ray(ray.origin, ray.direction), shapes[i], t_min, hit.t);
        if t < hit.t {
            return Hit(t, HIT_SHAPE, i, 0.0, 0.0);
        }
        return hit;
    }
    if HAS_TRIANGLES && (!HAS_SPHERES || (primitive & BVH_TRIANGLE_BIT) != 0u) {
        let i = primitive & ~BVH_TRIANGLE_BIT;
        let tbg = intersect_triangle(ray, triangles[i], t_min, hit.t);
        if tbg.x < hit.t {
            return Hit(tbg.x, HIT_TRIANGLE, i, tbg.y, tbg.z);
        }
        return hit;
    }
    if !HAS_SPHERES {
        return hit;
    }
    let t = intersect_sphere(Ray(ray.origin, ray.direction), spheres[primitive], t_min, hit.t);
    if t < hit.t {
        return Hit(t, HIT_SPHERE, primitive, 0.0, 0.0);
    }
    return hit;
}

// Whether the tree holds nothing: its one node is the zero node a scene without spheres,
// triangles and bounded shapes gets (a real root is a leaf or has a right child).
fn bvh_is_empty() -> bool {
    let root = bvh_nodes[0];
    return root.count == 0u && root.left_or_first == 0u;
}

// The closest hit through the BVH: depth first, the nearer child first, the farther
// one on a stack of at most BVH_STACK_SIZE nodes (the tree's depth bound), boxes
// tested against the closest hit so far. The walk descends to a leaf in an inner loop
// and tests the leaf's primitives outside it ("while-while", Aila & Laine 2009), so
// that the lanes of a SIMD group run the primitive tests together.
fn closest_hit_bvh(ray: PreparedRay, t_min: f32, t_max: f32) -> Hit {
    var hit = Hit(t_max, HIT_NONE, 0u, 0.0, 0.0);
    inspect_count(select(1u, 0u, bvh_is_empty()), 0u);
    if bvh_is_empty() || box_entry(ray, bvh_nodes[0], t_min, t_max) == BOX_MISS {
        return hit;
    }
    var stack: array<u32, BVH_STACK_SIZE>;
    var top = 0u;
    var index = 0u;
    // Each step visits one node, and a walk visits each node at most once: the bound
    // never cuts a walk short, but ends one that is not walking a tree (docs/design.md
    // §9.3: lanes of a SIMD group that are switched off read zeros).
    var steps = arrayLength(&bvh_nodes);
    loop {
        // Down to a leaf, or to nothing left on this path.
        var first = 0u;
        var count = 0u;
        loop {
            if steps == 0u {
                break;
            }
            steps -= 1u;
            let node = bvh_nodes[index];
            if node.count > 0u {
                first = node.left_or_first;
                count = node.count;
                break;
            }
            let left = index + 1u;
            let right = node.left_or_first;
            if right <= index {
                // Not a tree (a zero node): a real right child comes after its parent.
                steps = 0u;
                break;
            }
            let t_left = box_entry(ray, bvh_nodes[left], t_min, hit.t);
            let t_right = box_entry(ray, bvh_nodes[right], t_min, hit.t);
            inspect_count(2u, 0u);
            if t_left != BOX_MISS && t_right != BOX_MISS {
                let left_first = t_left <= t_right;
                index = select(right, left, left_first);
                stack[top] = select(left, right, left_first);
                top += 1u;
            } else if t_left != BOX_MISS {
                index = left;
            } else if t_right != BOX_MISS {
                index = right;
            } else {
                break;
            }
        }
        inspect_count(0u, count);
        for (var k = first; k < first + count; k += 1u) {
            hit = closer_primitive(ray, bvh_primitives[k], t_min, hit);
        }
        if top == 0u || steps == 0u {
            break;
        }
        top -= 1u;
        index = stack[top];
    }
    return hit;
}

// Whether anything lies on the ray in (0, t_max), through the BVH: the first hit ends
// the walk. The same walk as `closest_hit_bvh`, in no particular order.
fn occluded_bvh(ray: PreparedRay, t_max: f32) -> bool {
    inspect_count(select(1u, 0u, bvh_is_empty()), 0u);
    if bvh_is_empty() || box_entry(ray, bvh_nodes[0], 0.0, t_max) == BOX_MISS {
        return false;
    }
    let none = Hit(t_max, HIT_NONE, 0u, 0.0, 0.0);
    var stack: array<u32, BVH_STACK_SIZE>;
    var top = 0u;
    var index = 0u;
    var steps = arrayLength(&bvh_nodes);
    loop {
        var first = 0u;
        var count = 0u;
        loop {
            if steps == 0u {
                break;
            }
            steps -= 1u;
            let node = bvh_nodes[index];
            if node.count > 0u {
                first = node.left_or_first;
                count = node.count;
                break;
            }
            let left = index + 1u;
            let right = node.left_or_first;
            if right <= index {
                steps = 0u;
                break;
            }
            let enter_left = box_entry(ray, bvh_nodes[left], 0.0, t_max) != BOX_MISS;
            let enter_right = box_entry(ray, bvh_nodes[right], 0.0, t_max) != BOX_MISS;
            inspect_count(2u, 0u);
            if enter_left && enter_right {
                index = left;
                stack[top] = right;
                top += 1u;
            } else if enter_left || enter_right {
                index = select(right, left, enter_left);
            } else {
                break;
            }
        }
        for (var k = first; k < first + count; k += 1u) {
            inspect_count(0u, 1u);
            if closer_primitive(ray, bvh_primitives[k], 0.0, none).t < t_max {
                return true;
            }
        }
        if top == 0u || steps == 0u {
            break;
        }
        top -= 1u;
        index = stack[top];
    }
    return false;
}
