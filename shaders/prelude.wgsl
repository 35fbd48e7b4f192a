// raysandbox's prelude: the contract every fragment shader is written against. The
// program puts this file before the user's shader; the user's shader defines
//
//     fn main_image(pixel: vec2<f32>) -> vec4<f32>
//
// which is called for every pixel with its centre in pixels from the top-left corner,
// and returns the colour (linear RGB; PNGs opaque unless --alpha). All below is in scope.
// Line numbers in error messages refer to the user's own files, not to this prelude.

// Per-frame values. Keep in sync with `FrameUniforms` in src/gpu_scene.rs (the layout is
// checked by the `gpu_structs_match_the_shader` test).
//   eye, u, v, w            the camera basis (docs/design.md §1.1): eye, right, up, backwards
//   film_*                  the film, world units
//   resolution              the target size in physical pixels
//   time, frame_index       seconds and frames since the start (pausable)
//   mouse                   (x, y) in pixels from the top-left, then (x, y) in 0..1
//   mouse_buttons           bit 0 left, bit 1 right, bit 2 middle
//   accumulated             frames already averaged into `previous_frame` (0: none)
//   aperture, focus         the thin lens (docs/design.md §1.8): lens radius (0: pinhole)
//                           and the eye's distance to the plane in focus, world units
//   *_count                 valid entries of the scene arrays below (`shape_count`
//                           after `time_delta`, then where the shapes outside the BVH
//                           are listed)
struct Frame {
    eye: vec3<f32>,
    sphere_count: u32,
    u: vec3<f32>,
    triangle_count: u32,
    v: vec3<f32>,
    light_count: u32,
    w: vec3<f32>,
    film_distance: f32,
    background: vec3<f32>,
    film_width: f32,
    ambient: vec3<f32>,
    film_height: f32,
    resolution: vec2<f32>,
    time: f32,
    frame_index: u32,
    mouse: vec4<f32>,
    mouse_buttons: u32,
    accumulated: u32,
    aperture: f32,
    focus: f32,
    // The local date: year, month (0-11), day (1-31), seconds since midnight (Shadertoy's iDate).
    date: vec4<f32>,
    // GLSL Sandbox's surface: centre (xy) and size (zw) in surface units.
    surface: vec4<f32>,
    // Shadertoy's iMouse: xy the position while the left button is held, zw where it
    // was pressed (z negative once released, w negative after the frame of the press); pixels, y up.
    clicks: vec4<f32>,
    // Seconds since the previous frame.
    time_delta: f32,
    shape_count: u32,
    // The shapes outside the BVH: `bvh_primitives[free_shape_first ..][.. free_shape_count]`
    // are their indices (src/gpu_scene.rs's `GpuBvh::gpu_primitives`).
    free_shape_first: u32,
    free_shape_count: u32,
}

// Keep in sync with `GpuSphere` in src/gpu_scene.rs.
struct Sphere {
    center: vec3<f32>,
    radius: f32,
    material: u32,
    _padding0: u32,
    _padding1: u32,
    _padding2: u32,
}

// Keep in sync with `GpuTriangle` in src/gpu_scene.rs. Normals of zero length mean "no
// vertex normals: shade with the geometric normal".
struct Triangle {
    a: vec3<f32>,
    material: u32,
    b: vec3<f32>,
    _padding0: u32,
    c: vec3<f32>,
    _padding1: u32,
    normal_a: vec3<f32>,
    _padding2: u32,
    normal_b: vec3<f32>,
    _padding3: u32,
    normal_c: vec3<f32>,
    _padding4: u32,
}

// Keep in sync with `GpuMaterial` in src/gpu_scene.rs (docs/design.md §7).
//   color          albedo (diffuse) or tint (mirror, glass), linear RGB
//   kind           MATERIAL_DIFFUSE, MATERIAL_MIRROR or MATERIAL_GLASS
//   checker_color  the odd squares' colour of the 3D checker; checker_size is the edge
//                  of a square in world units, 0 for no checker
//   emission       light the surface emits, linear RGB
//   ior            index of refraction inside glass (outside is 1)
//   specular       weight of the Blinn-Phong highlight, shininess its exponent
struct Material {
    color: vec3<f32>,
    kind: u32,
    checker_color: vec3<f32>,
    checker_size: f32,
    emission: vec3<f32>,
    ior: f32,
    specular: f32,
    shininess: f32,
    _padding0: u32,
    _padding1: u32,
}

// Material.kind: the discriminants of `MaterialKind` in src/scene/mod.rs (checked by
// tests/suite/shader_layout.rs).
const MATERIAL_DIFFUSE: u32 = 0u;
const MATERIAL_MIRROR: u32 = 1u;
const MATERIAL_GLASS: u32 = 2u;

// Keep in sync with `GpuLight` in src/gpu_scene.rs. `vector` is the position of a point
// light or the (unit) travel direction of a directional one; `radiance` is colour times
// intensity.
struct Light {
    vector: vec3<f32>,
    kind: u32,
    radiance: vec3<f32>,
    _padding: u32,
}

// Light.kind: src/gpu_scene.rs's LIGHT_POINT and LIGHT_DIRECTIONAL (checked by
// tests/suite/shader_layout.rs).
const LIGHT_POINT: u32 = 0u;
const LIGHT_DIRECTIONAL: u32 = 1u;

struct Ray {
    origin: vec3<f32>,
    direction: vec3<f32>,
}

// Keep in sync with `GpuShape` in src/gpu_scene.rs (docs/design.md §17): a plane,
// quadric or torus in its own coordinates, whose origin is `center` and whose axes are
// `axis_x`, `axis_y`, `axis_z` (orthonormal; z is a plane's normal and a torus's axis).
//   kind      SHAPE_PLANE, SHAPE_QUADRIC or SHAPE_TORUS
//   bound     a plane's: 0 none, 1 the rectangle |x| <= p0.x, |y| <= p0.y, 2 the disc of
//             radius p0.x; a quadric's: 1 when clipped to [clip_min, clip_max]
//   p0..p2    a torus's (major, minor) radii in p0.xy; a quadric's coefficients A..J of
//             A x^2 + B y^2 + C z^2 + D xy + E xz + F yz + G x + H y + I z + J in p0, p1, p2.xy
struct Shape {
    center: vec3<f32>,
    kind: u32,
    axis_x: vec3<f32>,
    material: u32,
    axis_y: vec3<f32>,
    bound: u32,
    axis_z: vec3<f32>,
    _padding0: u32,
    p0: vec4<f32>,
    p1: vec4<f32>,
    p2: vec4<f32>,
    clip_min: vec3<f32>,
    _padding1: u32,
    clip_max: vec3<f32>,
    _padding2: u32,
}

// Shape.kind: src/gpu_scene.rs's SHAPE_* (checked by tests/suite/shader_layout.rs).
const SHAPE_PLANE: u32 = 0u;
const SHAPE_QUADRIC: u32 = 1u;
const SHAPE_TORUS: u32 = 2u;
const SHAPE_IMPLICIT: u32 = 3u;

// Keep in sync with `GpuBvhNode` in src/gpu_scene.rs (docs/design.md §9): one node of
// the bounding volume hierarchy over spheres, triangles and bounded shapes, depth-first.
// A leaf has `count > 0` primitives, `bvh_primitives[left_or_first ..][.. count]`; an
// interior node has `count == 0`, its left child right after it and its right child at
// `left_or_first`. A primitive is a sphere index, a triangle index with BVH_TRIANGLE_BIT
// set, or a shape index with BVH_SHAPE_BIT set. The boxes are rounded outwards to f32.
// A scene with nothing in the tree has one zero node (count 0, no right child).
struct BvhNode {
    min: vec3<f32>,
    left_or_first: u32,
    max: vec3<f32>,
    count: u32,
}

// src/bvh.rs's TRIANGLE_BIT, SHAPE_BIT and MAX_TREE_DEPTH (checked by
// tests/suite/shader_layout.rs).
const BVH_TRIANGLE_BIT: u32 = 0x80000000u;
const BVH_SHAPE_BIT: u32 = 0x40000000u;
const BVH_STACK_SIZE: u32 = 32u;

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> spheres: array<Sphere>;
@group(0) @binding(2) var<storage, read> triangles: array<Triangle>;
@group(0) @binding(3) var<storage, read> materials: array<Material>;
@group(0) @binding(4) var<storage, read> lights: array<Light>;
// The BVH over spheres, triangles and bounded shapes: node 0 is the root (absent, one
// zero node, when the scene has none of them).
@group(0) @binding(5) var<storage, read> bvh_nodes: array<BvhNode>;
@group(0) @binding(6) var<storage, read> bvh_primitives: array<u32>;
// Planes, quadrics, tori and implicits, in the scene's order: those with a box are in
// the tree, the others (listed after the tree's primitives) are tested after the walk.
@group(0) @binding(7) var<storage, read> shapes: array<Shape>;

// The previous frame, GLSL Sandbox's `backbuffer`: what this shader drew last frame, the
// same size as the target (black in the first frame and in headless renders).
@group(1) @binding(0) var previous_frame: texture_2d<f32>;
@group(1) @binding(1) var previous_sampler: sampler;

// One triangle that covers the whole viewport: (-1, -1), (3, -1), (-1, 3).
@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

// The camera ray through `pixel`, in pixels from the top-left corner of the image
// (`(i + 0.5, j + 0.5)` is the centre of pixel (i, j)). docs/design.md §1.2-§1.4: the film is behind
// the pinhole, so x runs from +width/2 on the left to -width/2 on the right, and
// direction = (e - pixel) / |e - pixel| = -(x u + y v + z w) / |x u + y v + z w|,
// formed without adding `e` so that a far-away camera keeps its precision.
// This is always the pinhole ray; for the thin lens, call `camera_ray_lens` with a lens
// sample of your own.
fn camera_ray(pixel: vec2<f32>) -> Ray {
    let x = frame.film_width * (0.5 - pixel.x / frame.resolution.x);
    let y = frame.film_height * (pixel.y / frame.resolution.y - 0.5);
    let toward_pixel = x * frame.u + y * frame.v + frame.film_distance * frame.w;
    return Ray(frame.eye, -normalize(toward_pixel));
}

// Shirley & Chiu's concentric mapping of the unit square [0, 1)^2 onto the unit disc
// (docs/design.md §1.8): squares around the centre become rings, so stratified samples
// stay stratified. The centre maps to (0, 0) without dividing by zero.
fn concentric_disc(u: vec2<f32>) -> vec2<f32> {
    let a = 2.0 * u - 1.0;
    if a.x == 0.0 && a.y == 0.0 {
        return vec2<f32>(0.0);
    }
    let quarter = 0.7853981633974483;
    var r: f32;
    var phi: f32;
    if abs(a.x) > abs(a.y) {
        r = a.x;
        phi = quarter * (a.y / a.x);
    } else {
        r = a.y;
        phi = 2.0 * quarter - quarter * (a.x / a.y);
    }
    return r * vec2<f32>(cos(phi), sin(phi));
}

// The thin-lens camera ray (Kolb et al.; docs/design.md §1.8) through `pixel` for a lens
// sample in [0, 1)^2: from a point on the lens of radius `frame.aperture` through the
// point where the pinhole ray meets the plane in focus, `frame.focus` in front of the
// eye. Both points are offsets from the eye in the camera basis, so `eye` is added once
// and never subtracted. A zero aperture gives exactly `camera_ray(pixel)`.
fn camera_ray_lens(pixel: vec2<f32>, lens_sample: vec2<f32>) -> Ray {
    let pinhole = camera_ray(pixel);
    if !(frame.aperture > 0.0) {
        return pinhole;
    }
    let d = pinhole.direction;
    // dot(d, -w) > 0: the film is behind the eye, so every camera ray goes forward.
    let toward_focus = d * (frame.focus / dot(d, -frame.w));
    let disc = concentric_disc(lens_sample);
    let toward_lens = frame.aperture * (disc.x * frame.u + disc.y * frame.v);
    return Ray(frame.eye + toward_lens, normalize(toward_focus - toward_lens));
}

