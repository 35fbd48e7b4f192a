// raysandbox's built-in ray tracer, written against the shader contract of
// shaders/prelude.wgsl (which defines the scene buffers, `frame`, `Ray` and
// `camera_ray`): one camera ray per pixel, the closest hit over every sphere and
// triangle, Lambert shading with one shadow ray per light, the background on a miss.
//
// `src/reference.rs` is a copy of this file (and of `camera_ray`) in f64: the same
// functions under the same names, with the same loops. Change the two together, so that
// a failing GPU-vs-CPU test can be read side by side.
//
// WGSL float rules this file respects (DESIGN.md §3): no infinities or NaNs are relied
// on ("no hit" is a large finite distance), every sqrt and division is guarded, and
// every acceptance test is written so that a NaN operand rejects the hit.

// What the fragment stage writes, fixed when the pipeline is built (no runtime branch):
// 0 = the shaded image, 1 = the hit mask (white where the camera ray hit something).
override OUTPUT: u32 = 0u;
const OUTPUT_SHADED: u32 = 0u;
const OUTPUT_HIT_MASK: u32 = 1u;

// "No hit": larger than any distance in a scene, finite because WGSL may assume that
// there are no infinities.
const NO_HIT: f32 = 3.0e38;

// How far a shadow ray starts above the surface, along the geometric normal. A fixed
// world-space epsilon: right for scenes of size ~1 near the origin (the lecture's model);
// DESIGN.md §2 explains where it fails.
const SHADOW_EPSILON: f32 = 1.0e-4;

const HIT_NONE: u32 = 0u;
const HIT_SPHERE: u32 = 1u;
const HIT_TRIANGLE: u32 = 2u;


// The closest hit found so far: which object and where along the ray. The surface
// normal and colour are worked out once, for the winner, in `surface_at`.
struct Hit {
    t: f32,
    kind: u32,
    index: u32,
    beta: f32,
    gamma: f32,
}

struct Surface {
    position: vec3<f32>,
    // Geometric normal, turned to face the incoming ray.
    geometric_normal: vec3<f32>,
    // Shading normal (interpolated for triangles), also facing the incoming ray.
    shading_normal: vec3<f32>,
    albedo: vec3<f32>,
}

// The lecture's ray-sphere intersection: (d.d) t^2 + 2 d.f t + (f.f - r^2) = 0 with
// f = o - c, solved with the quadratic formula. Returns the nearest root in
// (t_min, t_max), or NO_HIT. A tangent ray (discriminant 0) is a miss.
fn intersect_sphere(ray: Ray, sphere: Sphere, t_min: f32, t_max: f32) -> f32 {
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

fn determinant(c0: vec3<f32>, c1: vec3<f32>, c2: vec3<f32>) -> f32 {
    return dot(c0, cross(c1, c2));
}

// The lecture's ray-triangle intersection: Cramer's rule on
// [a-b, a-c, d] [beta gamma t]^T = a - o. Returns (t, beta, gamma); t is NO_HIT for a
// miss. A degenerate (zero-area) triangle has determinant 0 and never hits.
fn intersect_triangle(ray: Ray, triangle: Triangle, t_min: f32, t_max: f32) -> vec3<f32> {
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

// The lecture's loop: every object, keep the closest hit.
fn closest_hit(ray: Ray, t_min: f32, t_max: f32) -> Hit {
    var hit = Hit(t_max, HIT_NONE, 0u, 0.0, 0.0);
    for (var i = 0u; i < frame.sphere_count; i += 1u) {
        let t = intersect_sphere(ray, spheres[i], t_min, hit.t);
        if t < hit.t {
            hit = Hit(t, HIT_SPHERE, i, 0.0, 0.0);
        }
    }
    for (var i = 0u; i < frame.triangle_count; i += 1u) {
        let tbg = intersect_triangle(ray, triangles[i], t_min, hit.t);
        if tbg.x < hit.t {
            hit = Hit(tbg.x, HIT_TRIANGLE, i, tbg.y, tbg.z);
        }
    }
    return hit;
}

// Whether anything lies on the ray strictly between t = 0 and t_max: a shadow ray.
fn occluded(ray: Ray, t_max: f32) -> bool {
    for (var i = 0u; i < frame.sphere_count; i += 1u) {
        if intersect_sphere(ray, spheres[i], 0.0, t_max) < t_max {
            return true;
        }
    }
    for (var i = 0u; i < frame.triangle_count; i += 1u) {
        if intersect_triangle(ray, triangles[i], 0.0, t_max).x < t_max {
            return true;
        }
    }
    return false;
}

// Flips `n` to the side the ray comes from: surfaces are two-sided.
fn face_forward(n: vec3<f32>, direction: vec3<f32>) -> vec3<f32> {
    return select(n, -n, dot(n, direction) > 0.0);
}

fn surface_at(ray: Ray, hit: Hit) -> Surface {
    let position = ray.origin + hit.t * ray.direction;
    if hit.kind == HIT_SPHERE {
        let sphere = spheres[hit.index];
        let n = face_forward((position - sphere.center) / sphere.radius, ray.direction);
        return Surface(position, n, n, materials[sphere.material].color);
    }
    let triangle = triangles[hit.index];
    let geometric = face_forward(normalize(cross(triangle.b - triangle.a, triangle.c - triangle.a)), ray.direction);
    // Barycentric interpolation of the vertex normals (lecture slide 44), falling back to
    // the geometric normal where there are none (all zero) or they cancel out.
    let alpha = 1.0 - hit.beta - hit.gamma;
    let interpolated = alpha * triangle.normal_a + hit.beta * triangle.normal_b + hit.gamma * triangle.normal_c;
    let length_squared = dot(interpolated, interpolated);
    var shading = geometric;
    if length_squared > 0.0 {
        shading = face_forward(interpolated / sqrt(length_squared), ray.direction);
    }
    return Surface(position, geometric, shading, materials[triangle.material].color);
}

// Lambert: albedo times (ambient + the sum over lights of radiance * cos, when the shadow
// ray reaches the light). A point light falls off as 1 / distance^2.
fn shade(ray: Ray, hit: Hit) -> vec3<f32> {
    let surface = surface_at(ray, hit);
    var light_sum = frame.ambient;
    for (var i = 0u; i < frame.light_count; i += 1u) {
        let light = lights[i];
        var to_light: vec3<f32>;
        var distance: f32;
        var radiance: vec3<f32>;
        if light.kind == LIGHT_POINT {
            let offset = light.vector - surface.position;
            distance = length(offset);
            if !(distance > 0.0) {
                continue;
            }
            to_light = offset / distance;
            radiance = light.radiance / (distance * distance);
        } else {
            to_light = -light.vector;
            distance = NO_HIT;
            radiance = light.radiance;
        }
        let cosine = dot(surface.shading_normal, to_light);
        // Lit only from the side the camera sees, and only where the shading normal faces
        // the light.
        if !(cosine > 0.0 && dot(surface.geometric_normal, to_light) > 0.0) {
            continue;
        }
        let shadow = Ray(surface.position + SHADOW_EPSILON * surface.geometric_normal, to_light);
        if !occluded(shadow, distance) {
            light_sum += radiance * cosine;
        }
    }
    return surface.albedo * light_sum;
}

// The colour of one camera ray (linear RGB; the sRGB target encodes it).
fn trace(ray: Ray) -> vec3<f32> {
    let hit = closest_hit(ray, 0.0, NO_HIT);
    if hit.kind == HIT_NONE {
        return frame.background;
    }
    return shade(ray, hit);
}

fn main_image(pixel: vec2<f32>) -> vec4<f32> {
    let ray = camera_ray(pixel);
    if OUTPUT == OUTPUT_HIT_MASK {
        let hit = closest_hit(ray, 0.0, NO_HIT);
        return vec4<f32>(vec3<f32>(select(0.0, 1.0, hit.kind != HIT_NONE)), 1.0);
    }
    return vec4<f32>(trace(ray), 1.0);
}
