// The ray inspector's log (src/inspect/, docs/inspector.md), included by
// shaders/raytrace.wgsl. With INSPECT true (OUTPUT_INSPECT: the inspector's debug
// pipeline), the pixel
// named in `inspect_log.pixel` traces its centre ray once more, and every ray of that
// trace (the camera ray, each reflected and refracted ray, each shadow ray) writes what
// the tracer computed for it, in f32, into `inspect_log`: not recomputed anywhere. The
// image is drawn as without it. With INSPECT false every function here returns at
// once, the log is never touched, and the dead-code removal (src/dead_code.rs) takes it
// all out of the pipeline: the normal pipelines have neither the code nor the binding.
// src/reference/inspect_log.rs records the same rays in f64, at the same points.

override INSPECT: bool = OUTPUT == OUTPUT_INSPECT;

// The most rays one pixel's log holds; the rest are counted in `dropped`.
const INSPECT_MAX_RAYS: u32 = 256u;
// No ray: the camera ray's parent, and what the log functions get while not inspecting.
const INSPECT_NONE: u32 = 0xffffffffu;
const RAY_CAMERA: u32 = 0u;
const RAY_REFLECTED: u32 = 1u;
const RAY_REFRACTED: u32 = 2u;
const RAY_SHADOW: u32 = 3u;

// One ray. Keep in sync with `GpuInspectRay` in src/inspect/gpu.rs.
struct InspectRay {
    origin: vec3<f32>,
    kind: u32,
    direction: vec3<f32>,
    // The ray whose hit spawned this one, or INSPECT_NONE.
    parent: u32,
    // The hit point (the surface's, after OFFSET_SCALE_AWARE's reprojection).
    position: vec3<f32>,
    // The hit distance; NO_HIT for a miss. A shadow ray's is the light's distance.
    t: f32,
    geometric_normal: vec3<f32>,
    // HIT_* of the closest hit; a shadow ray's is 1 when something blocks it.
    hit_kind: u32,
    shading_normal: vec3<f32>,
    // The object hit; a shadow ray's light.
    hit_index: u32,
    // What the ray carries of the pixel's colour.
    weight: vec3<f32>,
    beta: f32,
    // The colour this ray adds to the pixel (its weight included); a shadow ray's is
    // the light's radiance times the cosine when it reaches the light.
    contribution: vec3<f32>,
    gamma: f32,
    // The origin minus the parent's hit point: the offset against self-intersection.
    offset: vec3<f32>,
    // A sphere hit's discriminant in the form SPHERE_FORM selects.
    discriminant: f32,
    depth: u32,
    // The Fresnel reflectance where this ray's hit split glass; -1 where none did.
    fresnel: f32,
    box_tests: u32,
    primitive_tests: u32,
    // An implicit surface's hit (implicit_found 1): the root finder's last interval
    // and the function evaluations it took (shaders/implicits.wgsl).
    implicit_interval: vec2<f32>,
    implicit_steps: u32,
    implicit_found: u32,
}

// Keep in sync with `GpuInspectLog` in src/inspect/gpu.rs.
struct InspectLog {
    // Written by the CPU: the pixel to inspect.
    pixel: vec2<u32>,
    count: u32,
    dropped: u32,
    // The camera ray's film position in camera coordinates (x, y, film distance).
    film: vec4<f32>,
    // The inspected ray's colour.
    color: vec4<f32>,
    rays: array<InspectRay, INSPECT_MAX_RAYS>,
}

@group(3) @binding(0) var<storage, read_write> inspect_log: InspectLog;

// Whether this invocation is tracing the inspected ray.
var<private> inspecting: bool = false;
// The tests of the walk in progress (shaders/intersect.wgsl adds to them).
var<private> inspect_boxes: u32 = 0u;
var<private> inspect_primitives: u32 = 0u;
// The ray whose shading is in progress: the parent of its shadow rays.
var<private> inspect_current: u32 = INSPECT_NONE;
// The nearest implicit root the ray in progress found, its root finder's last interval
// and evaluations; and the last bracket `implicit_refined` ended with.
var<private> inspect_implicit_t: f32 = NO_HIT;
var<private> inspect_implicit_interval: vec2<f32> = vec2<f32>(0.0);
var<private> inspect_implicit_steps: u32 = 0u;
var<private> inspect_bracket: vec3<f32> = vec3<f32>(0.0);

// Starts the record of a ray; returns its index, or INSPECT_NONE.
fn inspect_begin(kind: u32, parent: u32, depth: u32, ray: Ray, weight: vec3<f32>) -> u32 {
    if !INSPECT || !inspecting {
        return INSPECT_NONE;
    }
    let i = inspect_log.count;
    if i >= INSPECT_MAX_RAYS {
        inspect_log.dropped += 1u;
        return INSPECT_NONE;
    }
    inspect_log.count = i + 1u;
    var record: InspectRay;
    record.origin = ray.origin;
    record.direction = ray.direction;
    record.kind = kind;
    record.parent = parent;
    record.depth = depth;
    record.weight = weight;
    record.t = NO_HIT;
    record.fresnel = -1.0;
    if parent != INSPECT_NONE {
        record.offset = ray.origin - inspect_log.rays[parent].position;
        // A shadow ray belongs to its parent's bounce and carries its weight.
        if kind == RAY_SHADOW {
            record.depth = inspect_log.rays[parent].depth;
            record.weight = inspect_log.rays[parent].weight;
        }
    }
    inspect_log.rays[i] = record;
    inspect_boxes = 0u;
    inspect_primitives = 0u;
    inspect_implicit_t = NO_HIT;
    return i;
}

// An implicit surface's root finder returned `t` after `steps` evaluations, its last
// interval (a, b): kept when it is the nearest root of the ray so far.
fn inspect_implicit(t: f32, steps: u32, a: f32, b: f32) {
    if INSPECT && inspecting && t < inspect_implicit_t {
        inspect_implicit_t = t;
        inspect_implicit_interval = vec2<f32>(a, b);
        inspect_implicit_steps = steps;
    }
}

// `implicit_refined` ended with the bracket (a, b) after `steps` halvings.
fn inspect_refined(a: f32, b: f32, steps: u32) {
    if INSPECT && inspecting {
        inspect_bracket = vec3<f32>(a, b, f32(steps));
    }
}

// The closest hit of ray `i` and the tests its walk made.
fn inspect_hit(i: u32, ray: Ray, hit: Hit) {
    if !INSPECT || i == INSPECT_NONE {
        return;
    }
    inspect_log.rays[i].t = hit.t;
    inspect_log.rays[i].hit_kind = hit.kind;
    inspect_log.rays[i].hit_index = hit.index;
    inspect_log.rays[i].beta = hit.beta;
    inspect_log.rays[i].gamma = hit.gamma;
    inspect_log.rays[i].box_tests = inspect_boxes;
    inspect_log.rays[i].primitive_tests = inspect_primitives;
    if HAS_SPHERES && hit.kind == HIT_SPHERE {
        inspect_log.rays[i].discriminant = sphere_discriminant(ray, spheres[hit.index]);
    }
    if HAS_IMPLICITS && hit.kind == HIT_SHAPE && hit.t == inspect_implicit_t {
        inspect_log.rays[i].implicit_interval = inspect_implicit_interval;
        inspect_log.rays[i].implicit_steps = inspect_implicit_steps;
        inspect_log.rays[i].implicit_found = 1u;
    }
}

// A shadow ray's outcome: toward light `light` at `distance`, blocked or not.
fn inspect_shadow(i: u32, light: u32, distance: f32, blocked: bool, contribution: vec3<f32>) {
    if !INSPECT || i == INSPECT_NONE {
        return;
    }
    inspect_log.rays[i].t = distance;
    inspect_log.rays[i].hit_kind = select(0u, 1u, blocked);
    inspect_log.rays[i].hit_index = light;
    inspect_log.rays[i].box_tests = inspect_boxes;
    inspect_log.rays[i].primitive_tests = inspect_primitives;
    inspect_log.rays[i].contribution = contribution;
}

fn inspect_surface(i: u32, surface: Surface) {
    if !INSPECT || i == INSPECT_NONE {
        return;
    }
    inspect_log.rays[i].position = surface.position;
    inspect_log.rays[i].geometric_normal = surface.geometric_normal;
    inspect_log.rays[i].shading_normal = surface.shading_normal;
}

fn inspect_contribution(i: u32, contribution: vec3<f32>) {
    if !INSPECT || i == INSPECT_NONE {
        return;
    }
    inspect_log.rays[i].contribution = contribution;
}

fn inspect_fresnel(i: u32, reflectance: f32) {
    if !INSPECT || i == INSPECT_NONE {
        return;
    }
    inspect_log.rays[i].fresnel = reflectance;
}

// Counts box and primitive tests for the record of the walk in progress.
fn inspect_count(boxes: u32, primitives: u32) {
    if INSPECT && inspecting {
        inspect_boxes += boxes;
        inspect_primitives += primitives;
    }
}

// The inspected pixel traces its centre ray (sample 0's lens position) once more with
// the log on: `pixel` is the fragment's position.
fn inspect_pixel(pixel: vec2<f32>) {
    if !INSPECT || any(vec2<u32>(pixel) != inspect_log.pixel) {
        return;
    }
    let x = frame.film_width * (0.5 - pixel.x / frame.resolution.x);
    let y = frame.film_height * (pixel.y / frame.resolution.y - 0.5);
    inspect_log.film = vec4<f32>(x, y, frame.film_distance, 0.0);
    inspecting = true;
    let color = trace(sample_ray(pixel, pixel, 0u));
    inspecting = false;
    inspect_log.color = vec4<f32>(color, 1.0);
}
