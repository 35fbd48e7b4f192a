// raysandbox's built-in ray tracer, written against the shader contract of
// shaders/prelude.wgsl (which defines the scene buffers, `frame`, `Ray` and
// `camera_ray`): Whitted ray tracing (docs/design.md §7). One camera ray per pixel, the
// closest hit over every sphere and triangle; diffuse surfaces are shaded with Lambert,
// an optional Blinn-Phong highlight and one shadow ray per light; mirrors and glass
// spawn reflected and refracted rays, followed without recursion on a bounded stack up
// to DEPTH bounces; the background on a miss.
//
// `src/reference/mod.rs` is a copy of this file (and of `camera_ray`) in f64: the same
// functions under the same names, with the same loops. Change the two together, so that
// a failing GPU-vs-CPU test can be read side by side.
//
// WGSL float rules this file respects (docs/design.md §2): no infinities or NaNs are relied
// on ("no hit" is a large finite distance), every sqrt and division is guarded, and
// every acceptance test is written so that a NaN operand rejects the hit.

// What the fragment stage writes, fixed when the pipeline is built (no runtime branch):
// 0 = the shaded image, 1 = the hit mask (white where the camera ray hit something),
// 2 = the hit distance t, its f32 bits packed into the four 8-bit channels of a
// non-sRGB target (NO_HIT for a miss), for accuracy measurements.
//
// Every `override` here is set by the renderer (`pipeline_constants` in src/renderer.rs):
// a shader that declares any of them must declare them all, and the `OUTPUT_*`,
// `SPHERE_*`, `TRIANGLE_*` and `OFFSET_*` values are the discriminants of the Rust enums
// (tests/suite/shader_layout.rs checks both).
override OUTPUT: u32 = OUTPUT_SHADED;
const OUTPUT_SHADED: u32 = 0u;
const OUTPUT_HIT_MASK: u32 = 1u;
const OUTPUT_DISTANCE: u32 = 2u;
// 3 = white where the hit distance or the shaded colour is NaN or infinite, tested on
// the bits, which a compiler that assumes finite floats cannot fold away.
const OUTPUT_NON_FINITE: u32 = 3u;
// 4 = the shaded image, and the ray inspector's log of one pixel (shaders/inspect.wgsl's
// INSPECT).
const OUTPUT_INSPECT: u32 = 4u;

// The accuracy knobs (docs/design.md §6.5): pipeline-overridable constants, so the variant
// not chosen is folded away when the pipeline is built and costs nothing.
// SPHERE_FORM: the lecture's quadratic formula or the stable form.
// TRIANGLE_FORM: Cramer's rule (lecture), Moller-Trumbore or watertight.
// OFFSET_METHOD: a fixed epsilon along the normal, or scale-aware (Wachter & Binder).
// SAMPLES_PER_AXIS: n gives n x n camera rays per pixel on a stratified, jittered grid.
// PROGRESSIVE: the viewer accumulates frames (jitter, and a running mean with the
// previous frame); off, that code is not in the pipeline at all, so a render that does
// not accumulate pays nothing for it.
// THIN_LENS: camera rays start on the lens (`camera_ray_lens`, docs/design.md §1.8), one
// stratified lens sample per camera sample; off, the camera is today's pinhole.
override SAMPLES_PER_AXIS: u32 = 1u;
override PROGRESSIVE: bool = false;
override THIN_LENS: bool = false;
// DEPTH: bounces through mirrors and glass (0: direct lighting only), at most MAX_DEPTH.
// FRESNEL: Schlick's approximation or the exact dielectric equations.
override DEPTH: u32 = 5u;
override FRESNEL: u32 = FRESNEL_SCHLICK;
const FRESNEL_SCHLICK: u32 = 0u;
const FRESNEL_EXACT: u32 = 1u;
// ACCEL: every object for every ray (the lecture's loop), or the BVH (docs/design.md §9).
override ACCEL: u32 = ACCEL_BVH;
const ACCEL_NONE: u32 = 0u;
const ACCEL_BVH: u32 = 1u;
override SPHERE_FORM: u32 = SPHERE_LECTURE;
override TRIANGLE_FORM: u32 = TRIANGLE_CRAMER;
override OFFSET_METHOD: u32 = OFFSET_FIXED;
// What the scene uses (src/features.rs, docs/design.md §10): each `HAS_*` that is false
// folds its code away when the pipeline is built, so that a scene's pipeline contains
// only what the scene needs. All true is the generic pipeline, right for every scene.
// Mirrors have none: their reflection is glass's too, and without mirrors or glass the
// renderer builds DEPTH = 0, which folds the bounce code away.
override HAS_SPHERES: bool = true;
override HAS_TRIANGLES: bool = true;
override HAS_GLASS: bool = true;
override HAS_CHECKER: bool = true;
override HAS_HIGHLIGHTS: bool = true;
override HAS_POINT_LIGHTS: bool = true;
override HAS_DIRECTIONAL_LIGHTS: bool = true;
override HAS_PLANES: bool = true;
override HAS_QUADRICS: bool = true;
override HAS_TORI: bool = true;
override HAS_IMPLICITS: bool = true;
// Any plane, quadric, torus or implicit: the shapes' loop.
override HAS_SHAPES: bool = HAS_PLANES || HAS_QUADRICS || HAS_TORI || HAS_IMPLICITS;
// IMPLICIT_METHOD: sphere tracing, over-relaxed, or bracketing refined by bisection or
// regula falsi; IMPLICIT_STEPS its steps; GRADIENT_STEP the normals' difference step
// (shaders/implicits.wgsl).
override IMPLICIT_METHOD: u32 = IMPLICIT_SPHERE_TRACE;
override IMPLICIT_STEPS: u32 = 128u;
override GRADIENT_STEP: u32 = GRADIENT_FIXED;
// Over-relaxation's factor (Keinert et al. 2014 find 1.2 to 1.6 safe in practice; the
// fallback makes any value below 2 safe) and where sphere tracing stops.
override IMPLICIT_OMEGA: f32 = 1.6;
override IMPLICIT_EPSILON: f32 = 1.0e-5;
// QUADRIC_FORM: the textbook quadratic or the stable form (shaders/shapes.wgsl).
// TORUS_FORM: the quartic's closed form, the closed form polished, or bracketed.
override QUADRIC_FORM: u32 = QUADRIC_LECTURE;
override TORUS_FORM: u32 = TORUS_CLOSED;
const SPHERE_LECTURE: u32 = 0u;
const SPHERE_STABLE: u32 = 1u;
const TRIANGLE_CRAMER: u32 = 0u;
const TRIANGLE_MOLLER_TRUMBORE: u32 = 1u;
const TRIANGLE_WATERTIGHT: u32 = 2u;
const OFFSET_FIXED: u32 = 0u;
const OFFSET_SCALE_AWARE: u32 = 1u;

// "No hit": larger than any distance in a scene, finite because WGSL may assume that
// there are no infinities.
const NO_HIT: f32 = 3.0e38;

// How far a shadow ray starts above the surface, along the geometric normal. A fixed
// world-space epsilon: right for scenes of size ~1 near the origin (the lecture's model);
// docs/design.md §4.2 explains where it fails.
const SHADOW_EPSILON: f32 = 1.0e-4;

const HIT_NONE: u32 = 0u;
const HIT_SPHERE: u32 = 1u;
const HIT_TRIANGLE: u32 = 2u;
const HIT_SHAPE: u32 = 3u;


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
    // Whether the ray arrives on the side the outward normal points to (a sphere's
    // outside; for a triangle the side of (b - a) x (c - a)): glass is being entered.
    entering: bool,
    material: u32,
}

// Rays against spheres and triangles, closest hit and shadow test.
#include "intersect.wgsl"
// Rays against planes, quadrics and tori.
#include "shapes.wgsl"
#include "implicits.wgsl"
#include "scene_functions.wgsl"
// The ray inspector's log: nothing in a pipeline without INSPECT.
#include "inspect.wgsl"

// Flips `n` to the side the ray comes from: surfaces are two-sided.
fn face_forward(n: vec3<f32>, direction: vec3<f32>) -> vec3<f32> {
    return select(n, -n, dot(n, direction) > 0.0);
}

// The hit point and its normals. The lecture's hit point is o + t d, whose rounding
// error grows with the ray's origin and length; the scale-aware offset method needs it
// to be within a few ulps of the surface's own coordinates (docs/design.md §4.3), so with
// OFFSET_SCALE_AWARE it is recomputed from the surface instead: from the barycentrics
// on a triangle, projected back onto a sphere.
fn surface_at(ray: Ray, hit: Hit) -> Surface {
    if HAS_SHAPES && hit.kind == HIT_SHAPE {
        return shape_surface(ray, hit);
    }
    var position = ray.origin + hit.t * ray.direction;
    if HAS_SPHERES && (!HAS_TRIANGLES || hit.kind == HIT_SPHERE) {
        let sphere = spheres[hit.index];
        var outward = (position - sphere.center) / sphere.radius;
        if OFFSET_METHOD == OFFSET_SCALE_AWARE {
            outward = normalize(position - sphere.center);
            position = sphere.center + sphere.radius * outward;
        }
        let n = face_forward(outward, ray.direction);
        return Surface(position, n, n, dot(outward, ray.direction) < 0.0, sphere.material);
    }
    let triangle = triangles[hit.index];
    let outward = normalize(cross(triangle.b - triangle.a, triangle.c - triangle.a));
    let geometric = face_forward(outward, ray.direction);
    let alpha = 1.0 - hit.beta - hit.gamma;
    if OFFSET_METHOD == OFFSET_SCALE_AWARE {
        position = alpha * triangle.a + hit.beta * triangle.b + hit.gamma * triangle.c;
    }
    // Barycentric interpolation of the vertex normals (lecture slide 44), falling back to
    // the geometric normal where there are none (all zero) or they cancel out.
    let interpolated = alpha * triangle.normal_a + hit.beta * triangle.normal_b + hit.gamma * triangle.normal_c;
    let length_squared = dot(interpolated, interpolated);
    var shading = geometric;
    if length_squared > 0.0 {
        shading = face_forward(interpolated / sqrt(length_squared), ray.direction);
    }
    return Surface(position, geometric, shading, dot(outward, ray.direction) < 0.0, triangle.material);
}

// How far behind the surface the checker is evaluated, in squares: a floor that lies on
// a square boundary (y = 0, the usual place) would otherwise flicker between two rows of
// squares with the rounding of each hit point.
const CHECKER_NUDGE: f32 = 1.0e-3;

// The diffuse colour at the surface: the material's, or the 3D checker's two colours
// alternating in cubes of `checker_size` (docs/design.md §7.5).
fn albedo_at(material: Material, surface: Surface) -> vec3<f32> {
    if !HAS_CHECKER || !(material.checker_size > 0.0) {
        return material.color;
    }
    let outward = select(-surface.geometric_normal, surface.geometric_normal, surface.entering);
    let cell = floor((surface.position - CHECKER_NUDGE * material.checker_size * outward) / material.checker_size);
    let parity = i32(cell.x) + i32(cell.y) + i32(cell.z);
    return select(material.color, material.checker_color, (parity & 1) != 0);
}

// Where a secondary ray leaving `position` (on a surface with normal `n`, facing the side
// the ray leaves from) starts, by the method OFFSET_METHOD selects.
fn offset_origin(position: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    if OFFSET_METHOD == OFFSET_SCALE_AWARE {
        return offset_scale_aware(position, n);
    }
    return position + SHADOW_EPSILON * n;
}

// Wachter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection" (Ray
// Tracing Gems ch. 6): move each coordinate a fixed number of ulps along the normal, so
// the offset grows with the coordinate's magnitude; near the origin, where ulps vanish,
// a small fixed offset instead.
const OFFSET_ORIGIN: f32 = 1.0 / 32.0;
const OFFSET_FLOAT_SCALE: f32 = 1.0 / 65536.0;
const OFFSET_INT_SCALE: f32 = 256.0;

fn offset_scale_aware(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let of_i = vec3<i32>(OFFSET_INT_SCALE * n);
    let p_i = vec3<f32>(
        bitcast<f32>(bitcast<i32>(p.x) + select(of_i.x, -of_i.x, p.x < 0.0)),
        bitcast<f32>(bitcast<i32>(p.y) + select(of_i.y, -of_i.y, p.y < 0.0)),
        bitcast<f32>(bitcast<i32>(p.z) + select(of_i.z, -of_i.z, p.z < 0.0)),
    );
    return vec3<f32>(
        select(p_i.x, p.x + OFFSET_FLOAT_SCALE * n.x, abs(p.x) < OFFSET_ORIGIN),
        select(p_i.y, p.y + OFFSET_FLOAT_SCALE * n.y, abs(p.y) < OFFSET_ORIGIN),
        select(p_i.z, p.z + OFFSET_FLOAT_SCALE * n.z, abs(p.z) < OFFSET_ORIGIN),
    );
}

// The light that reaches the surface straight from the lights: for a diffuse material
// its albedo times (ambient + the sum over lights of radiance * cos, when the shadow ray
// reaches the light); for every material the Blinn-Phong highlight of each light it
// sees, weighted by `specular`. A point light falls off as 1 / distance^2. Mirrors and
// glass block shadow rays (docs/design.md §7.4).
fn direct_light(ray: Ray, surface: Surface, material: Material) -> vec3<f32> {
    let diffuse = material.kind == MATERIAL_DIFFUSE;
    if !diffuse && !(HAS_HIGHLIGHTS && material.specular > 0.0) {
        return vec3<f32>(0.0);
    }
    var light_sum = frame.ambient;
    var highlight = vec3<f32>(0.0);
    for (var i = 0u; i < frame.light_count; i += 1u) {
        let light = lights[i];
        var to_light: vec3<f32>;
        var distance: f32;
        var radiance: vec3<f32>;
        if HAS_POINT_LIGHTS && (!HAS_DIRECTIONAL_LIGHTS || light.kind == LIGHT_POINT) {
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
        var n_dot_h = 0.0;
        if HAS_HIGHLIGHTS && material.specular > 0.0 {
            // The half vector is never zero here: to_light is on the camera's side.
            n_dot_h = dot(surface.shading_normal, normalize(to_light - ray.direction));
        }
        // A mirror or glass gathers only the highlight: no shadow ray where it is zero.
        if !diffuse && !(n_dot_h > 0.0) {
            continue;
        }
        let shadow = Ray(offset_origin(surface.position, surface.geometric_normal), to_light);
        let record = inspect_begin(RAY_SHADOW, inspect_current, 0u, shadow, vec3<f32>(0.0));
        let blocked = occluded(shadow, distance);
        inspect_shadow(record, i, distance, blocked, select(radiance * cosine, vec3<f32>(0.0), blocked));
        if blocked {
            continue;
        }
        light_sum += radiance * cosine;
        if HAS_HIGHLIGHTS && n_dot_h > 0.0 {
            highlight += material.specular * pow(n_dot_h, material.shininess) * radiance;
        }
    }
    if diffuse {
        return albedo_at(material, surface) * light_sum + highlight;
    }
    return highlight;
}

// The mirror direction of `d` about the unit normal `n`.
fn reflect_direction(d: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return d - 2.0 * dot(d, n) * n;
}

// Snell's law for the unit direction `d` arriving at the unit normal `n` that faces it,
// with eta = n_from / n_to: the refracted direction (unit) and cos of the transmitted
// angle, or total internal reflection.
struct Refraction {
    direction: vec3<f32>,
    cos_t: f32,
    total: bool,
}

fn refract_direction(d: vec3<f32>, n: vec3<f32>, eta: f32) -> Refraction {
    let cos_i = -dot(d, n);
    let sin2_t = eta * eta * max(0.0, 1.0 - cos_i * cos_i);
    if !(sin2_t < 1.0) {
        return Refraction(vec3<f32>(0.0), 0.0, true);
    }
    let cos_t = sqrt(1.0 - sin2_t);
    return Refraction(normalize(eta * d + (eta * cos_i - cos_t) * n), cos_t, false);
}

// The share of light reflected at a dielectric interface, cos_i and cos_t the cosines
// of the incident and transmitted angles, eta = n_from / n_to; by the method FRESNEL
// selects (docs/design.md §7.3).
fn fresnel_reflectance(cos_i: f32, cos_t: f32, eta: f32) -> f32 {
    if FRESNEL == FRESNEL_EXACT {
        return fresnel_exact(cos_i, cos_t, eta);
    }
    return fresnel_schlick(cos_i, cos_t, eta);
}

// The Fresnel equations for unpolarised light: the mean of the s and p reflectances.
fn fresnel_exact(cos_i: f32, cos_t: f32, eta: f32) -> f32 {
    let r_s = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_p = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (r_s * r_s + r_p * r_p);
}

// Schlick's approximation: R0 + (1 - R0) (1 - cos)^5, with the cosine on the side of
// the lower index (the transmitted one when light leaves the denser medium), which keeps
// it right at both sides of an interface.
fn fresnel_schlick(cos_i: f32, cos_t: f32, eta: f32) -> f32 {
    let r0 = (eta - 1.0) / (eta + 1.0);
    let cosine = select(cos_i, cos_t, eta > 1.0);
    let m = 1.0 - cosine;
    return r0 * r0 + (1.0 - r0 * r0) * (m * m * m * m * m);
}

// One ray of the Whitted tree: where it goes, how much of the pixel's colour it
// carries, and how many bounces led to it.
struct Branch {
    ray: Ray,
    weight: vec3<f32>,
    depth: u32,
    // For the ray inspector (shaders/inspect.wgsl): the record of the ray whose hit
    // spawned this one, and RAY_REFLECTED or RAY_REFRACTED.
    parent: u32,
    kind: u32,
}

// The most bounces, and the size of the stack of deferred branches: a branch is deferred
// only where glass splits, one bounce deeper than the last deferred one still pending,
// so at most one per depth 1..=MAX_DEPTH is pending at a time.
const MAX_DEPTH: u32 = 16u;

// What a mirror or glass hit of `branch` spawns, one bounce deeper: the branch followed
// next (the reflection of a mirror, the refraction of glass, the reflection on total
// internal reflection) and, where glass splits, its reflection, deferred. Each carries
// the branch's weight times the tint and its Fresnel share.
struct Children {
    next: Branch,
    deferred: Branch,
    splits: bool,
}

fn children(branch: Branch, surface: Surface, material: Material, record: u32) -> Children {
    let ray = branch.ray;
    let weight = branch.weight * material.color;
    let depth = branch.depth + 1u;
    let n = surface.shading_normal;
    let reflected = Ray(offset_origin(surface.position, surface.geometric_normal), reflect_direction(ray.direction, n));
    var reflectance = 1.0;
    var refraction = Refraction(vec3<f32>(0.0), 0.0, true);
    if HAS_GLASS && material.kind == MATERIAL_GLASS {
        // The index ratio n_from / n_to, inverted on the way out.
        let eta = select(material.ior, 1.0 / material.ior, surface.entering);
        refraction = refract_direction(ray.direction, n, eta);
        if !refraction.total {
            reflectance = fresnel_reflectance(-dot(ray.direction, n), refraction.cos_t, eta);
            inspect_fresnel(record, reflectance);
        }
    }
    if !(reflectance < 1.0) {
        let mirrored = Branch(reflected, weight, depth, record, RAY_REFLECTED);
        return Children(mirrored, Branch(reflected, vec3<f32>(0.0), depth, record, RAY_REFLECTED), false);
    }
    let refracted = Ray(offset_origin(surface.position, -surface.geometric_normal), refraction.direction);
    return Children(
        Branch(refracted, weight * (1.0 - reflectance), depth, record, RAY_REFRACTED),
        Branch(reflected, weight * reflectance, depth, record, RAY_REFLECTED),
        reflectance > 0.0,
    );
}

// The colour of one camera ray (linear RGB; the sRGB target encodes it): Whitted's tree
// of reflected and refracted rays, depth first, without recursion. Every hit adds its
// emission and direct light times its branch's weight; a mirror or glass hit continues
// with its `children`. A branch at DEPTH bounces spawns nothing: what it would have
// gathered is black. The renderer builds a scene without mirrors or glass with
// DEPTH = 0, where the camera ray is traced alone and the loop folds away when the
// pipeline is built (docs/design.md §7.1: on lavapipe the bounce code cost the diffuse
// default scene 1.5x even though no ray ever entered it); at DEPTH > 0 the camera ray
// is the loop's first branch, so that the tracing and shading code is in the pipeline
// once, not twice (§7.1: half the build, and a quarter off the showcase's frame).
fn trace(camera: Ray) -> vec3<f32> {
    if DEPTH > 0u {
        return ray_tree(Branch(camera, vec3<f32>(1.0), 0u, INSPECT_NONE, RAY_CAMERA));
    }
    let record = inspect_begin(RAY_CAMERA, INSPECT_NONE, 0u, camera, vec3<f32>(1.0));
    let hit = closest_hit(camera, 0.0, NO_HIT);
    inspect_hit(record, camera, hit);
    if hit.kind == HIT_NONE {
        inspect_contribution(record, frame.background);
        return frame.background;
    }
    let surface = surface_at(camera, hit);
    inspect_surface(record, surface);
    let material = materials[surface.material];
    inspect_current = record;
    let color = material.emission + direct_light(camera, surface, material);
    inspect_contribution(record, color);
    return color;
}

// The colour gathered by the camera ray and its descendants: depth first, the deferred
// reflections on a stack of at most DEPTH branches. At most 2^(DEPTH+1) - 1 branches in
// all, the camera ray included.
//
// Two copies that differ only in the size of their stack (WGSL has no generics, and a
// function's array cannot be sized by an override): on lavapipe a stack of MAX_DEPTH
// entries made the showcase at depth 5 1.35x slower than one of 5 (docs/design.md §7.1),
// so depths up to SMALL_STACK use the small one and the other folds away when the
// pipeline is built. tests/suite/shader_layout.rs checks that the two bodies are the same.
const SMALL_STACK: u32 = 5u;

fn ray_tree(camera: Branch) -> vec3<f32> {
    if DEPTH <= SMALL_STACK {
        return ray_tree_small(camera);
    }
    return ray_tree_large(camera);
}

fn ray_tree_small(camera: Branch) -> vec3<f32> {
    var stack: array<Branch, SMALL_STACK>;
    var pending = 0u;
    var branch = camera;
    // The camera ray's colour, and its descendants' (summed apart, as they were when
    // the camera ray was traced outside the loop).
    var head = vec3<f32>(0.0);
    var color = vec3<f32>(0.0);
    let depth_limit = min(DEPTH, MAX_DEPTH);
    let max_branches = (2u << depth_limit) - 1u;
    for (var step = 0u; step < max_branches; step += 1u) {
        let ray = branch.ray;
        let record = inspect_begin(branch.kind, branch.parent, branch.depth, ray, branch.weight);
        let hit = closest_hit(ray, 0.0, NO_HIT);
        inspect_hit(record, ray, hit);
        // Whether `branch` became one of its children.
        var followed = false;
        var gathered: vec3<f32>;
        if hit.kind == HIT_NONE {
            gathered = branch.weight * frame.background;
            inspect_contribution(record, gathered);
        } else {
            let surface = surface_at(ray, hit);
            inspect_surface(record, surface);
            let material = materials[surface.material];
            inspect_current = record;
            gathered = branch.weight * (material.emission + direct_light(ray, surface, material));
            inspect_contribution(record, gathered);
            if branch.depth < depth_limit && material.kind != MATERIAL_DIFFUSE {
                let spawned = children(branch, surface, material, record);
                if spawned.splits {
                    stack[pending] = spawned.deferred;
                    pending += 1u;
                }
                branch = spawned.next;
                followed = true;
            }
        }
        if step == 0u {
            head = gathered;
        } else {
            color += gathered;
        }
        if !followed {
            if pending == 0u {
                break;
            }
            pending -= 1u;
            branch = stack[pending];
        }
    }
    return head + color;
}

fn ray_tree_large(camera: Branch) -> vec3<f32> {
    var stack: array<Branch, MAX_DEPTH>;
    var pending = 0u;
    var branch = camera;
    // The camera ray's colour, and its descendants' (summed apart, as they were when
    // the camera ray was traced outside the loop).
    var head = vec3<f32>(0.0);
    var color = vec3<f32>(0.0);
    let depth_limit = min(DEPTH, MAX_DEPTH);
    let max_branches = (2u << depth_limit) - 1u;
    for (var step = 0u; step < max_branches; step += 1u) {
        let ray = branch.ray;
        let record = inspect_begin(branch.kind, branch.parent, branch.depth, ray, branch.weight);
        let hit = closest_hit(ray, 0.0, NO_HIT);
        inspect_hit(record, ray, hit);
        // Whether `branch` became one of its children.
        var followed = false;
        var gathered: vec3<f32>;
        if hit.kind == HIT_NONE {
            gathered = branch.weight * frame.background;
            inspect_contribution(record, gathered);
        } else {
            let surface = surface_at(ray, hit);
            inspect_surface(record, surface);
            let material = materials[surface.material];
            inspect_current = record;
            gathered = branch.weight * (material.emission + direct_light(ray, surface, material));
            inspect_contribution(record, gathered);
            if branch.depth < depth_limit && material.kind != MATERIAL_DIFFUSE {
                let spawned = children(branch, surface, material, record);
                if spawned.splits {
                    stack[pending] = spawned.deferred;
                    pending += 1u;
                }
                branch = spawned.next;
                followed = true;
            }
        }
        if step == 0u {
            head = gathered;
        } else {
            color += gathered;
        }
        if !followed {
            if pending == 0u {
                break;
            }
            pending -= 1u;
            branch = stack[pending];
        }
    }
    return head + color;
}

fn is_non_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) == 0x7f800000u;
}

// PCG hash (Jarzynski & Olano, JCGT 2020): a well-mixed u32 from a u32. Mirrored in
// src/reference/mod.rs, so the CPU samples the same positions.
const PCG_MULTIPLIER: u32 = 747796405u;
const PCG_INCREMENT: u32 = 2891336453u;
const PCG_OUTPUT_MULTIPLIER: u32 = 277803737u;

fn pcg(v: u32) -> u32 {
    let state = v * PCG_MULTIPLIER + PCG_INCREMENT;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * PCG_OUTPUT_MULTIPLIER;
    return (word >> 22u) ^ word;
}

// A number in [0, 1) from 24 hash bits (exact in f32).
fn random01(seed: u32) -> f32 {
    return f32(pcg(seed) >> 8u) / 16777216.0;
}

// Decorrelates a sample's y jitter from its x jitter.
const JITTER_Y_SEED: u32 = 0x68bc21ebu;

// Decorrelate a sample's lens position from its jitter (and x from y).
const LENS_X_SEED: u32 = 0x9e3779b9u;
const LENS_Y_SEED: u32 = 0x85ebca6bu;
// Seeds the pixel's shift between pixel strata and lens strata (see `lens_sample`).
const LENS_SHIFT_SEED: u32 = 0x27d4eb2fu;

// The seed of sample k of the pixel in this frame.
fn sample_seed(pixel: vec2<f32>, k: u32) -> u32 {
    return pcg(u32(pixel.x) ^ pcg(u32(pixel.y) ^ pcg(k ^ pcg(frame.frame_index))));
}

// Sample k of the pixel: stratum (k % n, k / n) of an n x n grid, jittered inside it;
// offsets in pixels from the pixel centre. A new jitter every frame.
fn sample_offset(pixel: vec2<f32>, k: u32) -> vec2<f32> {
    let n = SAMPLES_PER_AXIS;
    let seed = sample_seed(pixel, k);
    let jitter = vec2<f32>(random01(seed), random01(seed ^ JITTER_Y_SEED));
    return (vec2<f32>(f32(k % n), f32(k / n)) + jitter) / f32(n) - 0.5;
}

// The lens position of sample k, in [0, 1)^2: stratum (j % n, j / n) of the lens's own
// n x n grid, at a random point inside it. The lens strata are the pixel strata shifted
// by a random amount per pixel and frame, j = (k + shift) mod n^2: with j = k, sample k's
// lens point would always fall in the part of the lens that matches its part of the
// pixel, and a defocused image would converge to the wrong blur; with the random shift
// every pairing is equally likely, so the mean is right, and each 2D set stays
// stratified.
fn lens_sample(pixel: vec2<f32>, k: u32) -> vec2<f32> {
    let n = SAMPLES_PER_AXIS;
    let count = n * n;
    let shift = pcg(sample_seed(pixel, 0u) ^ LENS_SHIFT_SEED) % count;
    let j = (k + shift) % count;
    let seed = sample_seed(pixel, k);
    let jitter = vec2<f32>(random01(seed ^ LENS_X_SEED), random01(seed ^ LENS_Y_SEED));
    return (vec2<f32>(f32(j % n), f32(j / n)) + jitter) / f32(n);
}

// The camera ray of sample k through `pixel` (already jittered): the pinhole ray, or with
// THIN_LENS a ray from the lens.
fn sample_ray(pixel: vec2<f32>, centre: vec2<f32>, k: u32) -> Ray {
    if THIN_LENS {
        return camera_ray_lens(pixel, lens_sample(centre, k));
    }
    return camera_ray(pixel);
}

// The pixel's colour: one ray through its centre, or the mean of SAMPLES_PER_AXIS^2
// stratified rays (or one jittered ray while the viewer accumulates).
fn pixel_color(pixel: vec2<f32>) -> vec3<f32> {
    // Accumulated frames after the first jitter their one sample.
    if SAMPLES_PER_AXIS == 1u && !(PROGRESSIVE && frame.accumulated != 0u) {
        return trace(sample_ray(pixel, pixel, 0u));
    }
    var sum = vec3<f32>(0.0);
    let count = SAMPLES_PER_AXIS * SAMPLES_PER_AXIS;
    for (var k = 0u; k < count; k += 1u) {
        sum += trace(sample_ray(pixel + sample_offset(pixel, k), pixel, k));
    }
    return sum / f32(count);
}

fn main_image(pixel: vec2<f32>) -> vec4<f32> {
    // The centre ray: sample 0's lens position with THIN_LENS, so that the hit mask and
    // the non-finite check see the rays the image is made of.
    let ray = sample_ray(pixel, pixel, 0u);
    if OUTPUT == OUTPUT_HIT_MASK {
        let hit = closest_hit(ray, 0.0, NO_HIT);
        return vec4<f32>(vec3<f32>(select(0.0, 1.0, hit.kind != HIT_NONE)), 1.0);
    }
    if OUTPUT == OUTPUT_NON_FINITE {
        let t = closest_hit(ray, 0.0, NO_HIT).t;
        let c = trace(ray);
        let bad = is_non_finite(t) || is_non_finite(c.x) || is_non_finite(c.y) || is_non_finite(c.z);
        return vec4<f32>(vec3<f32>(select(0.0, 1.0, bad)), 1.0);
    }
    if OUTPUT == OUTPUT_DISTANCE {
        // Exact: a unorm8 target stores k / 255 as the byte k.
        return unpack4x8unorm(bitcast<u32>(closest_hit(ray, 0.0, NO_HIT).t));
    }
    inspect_pixel(pixel);
    var color = pixel_color(pixel);
    // Progressive accumulation: the running mean over the frames so far.
    if PROGRESSIVE && frame.accumulated > 0u {
        let previous = textureLoad(previous_frame, vec2<i32>(pixel), 0).rgb;
        color = mix(previous, color, 1.0 / f32(frame.accumulated + 1u));
    }
    return vec4<f32>(color, 1.0);
}
