//! The CPU reference renderer: `shaders/raytrace.wgsl` (with `shaders/intersect.wgsl`)
//! copied into Rust, in f64.
//!
//! Every function here has a twin of the same name in the shader, with the same loops in
//! the same order, so that a GPU-vs-CPU difference can be traced by reading the two side
//! by side. Only the arithmetic differs: f64 here, f32 there. This is the yardstick for
//! every accuracy claim the project makes; do not "improve" it without changing the
//! shader the same way.

// `!(x > 0.0)` is deliberate throughout, as in the shader: it also rejects NaN, which
// `x <= 0.0` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use glam::DVec3;
use image::RgbaImage;

use crate::accuracy::{Accel, Accuracy, OffsetMethod, SphereForm, TriangleForm};
use crate::bvh::Bvh;
use crate::camera::{Basis, Film, Ray};
use crate::frame::FrameParams;
use crate::scene::{LightKind, Material, MaterialKind, Scene, Sphere, Triangle};

/// "No hit", as in the shader (there it must be finite; here it matches for symmetry).
pub const NO_HIT: f64 = 3.0e38;

/// The shader's `SHADOW_EPSILON`.
pub const SHADOW_EPSILON: f64 = 1.0e-4;

/// Which kind of object a [`Hit`] is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HitKind {
    /// Nothing was hit.
    None,
    /// `Scene::spheres[index]`.
    Sphere,
    /// `Scene::triangles[index]`.
    Triangle,
    /// `Scene::shapes[index]`: a plane, quadric or torus.
    Shape,
}

/// The shader's `Hit`: the closest hit so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray.
    pub t: f64,
    /// What was hit.
    pub kind: HitKind,
    /// Index of the object within its kind.
    pub index: usize,
    /// Barycentric coordinate of `b` (triangles).
    pub beta: f64,
    /// Barycentric coordinate of `c` (triangles).
    pub gamma: f64,
}

/// The shader's `Surface`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Hit point.
    pub position: DVec3,
    /// Geometric normal facing the incoming ray.
    pub geometric_normal: DVec3,
    /// Shading normal facing the incoming ray.
    pub shading_normal: DVec3,
    /// Whether the ray arrives on the outward side (glass is being entered).
    pub entering: bool,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

/// What the reference renders: linear colour, hit mask and hit distance per pixel.
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGB, row-major from the top-left.
    pub color: Vec<DVec3>,
    /// Whether the camera ray hit anything.
    pub hit: Vec<bool>,
    /// Distance to the closest hit ([`NO_HIT`] for a miss).
    pub t: Vec<f64>,
    /// Rays traced: camera rays plus shadow rays.
    pub rays: u64,
}

impl ReferenceImage {
    /// The image as the GPU would store it in an sRGB texture: clamped, sRGB-encoded,
    /// rounded to 8 bits.
    pub fn to_rgba8(&self) -> RgbaImage {
        let mut pixels = Vec::with_capacity(self.color.len() * 4);
        for c in &self.color {
            pixels.extend_from_slice(&[
                linear_to_srgb8(c.x),
                linear_to_srgb8(c.y),
                linear_to_srgb8(c.z),
                255,
            ]);
        }
        RgbaImage::from_raw(self.width, self.height, pixels).expect("width * height pixels")
    }
}

/// The sRGB transfer function, then 8-bit quantisation, as the GPU's `*UnormSrgb` store.
pub fn linear_to_srgb8(linear: f64) -> u8 {
    let c = if linear.is_nan() { 0.0 } else { linear.clamp(0.0, 1.0) };
    let encoded = if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (encoded * 255.0 + 0.5).floor() as u8
}

/// The scene as the shader sees it, in f64: counts, arrays and per-frame values.
struct Frame<'a> {
    accuracy: Accuracy,
    basis: Basis,
    film: Film,
    /// The lens radius and focus distance (`frame.aperture`, `frame.focus`).
    aperture: f64,
    focus: f64,
    resolution: [u32; 2],
    scene: &'a Scene,
    /// The tree the rays traverse (`accel = "bvh"`); `None` is brute force.
    bvh: Option<&'a Bvh>,
    /// The scene's own implicit functions, interpreted.
    implicits: implicits::Implicits<'a>,
}

impl<'a> Frame<'a> {
    /// The frame of an image of `scene` from `frame`'s camera, through `bvh`.
    fn new(scene: &'a Scene, frame: &FrameParams, bvh: Option<&'a Bvh>) -> Frame<'a> {
        Frame {
            accuracy: scene.accuracy,
            basis: frame.basis,
            film: frame.film,
            aperture: frame.lens.aperture,
            // As `FrameUniforms` sends an unresolved focus.
            focus: frame.lens.focus.unwrap_or(1.0),
            resolution: frame.resolution,
            scene,
            bvh,
            implicits: implicits::Implicits::of(scene),
        }
    }

    /// A frame for single rays into `scene`, by brute force (no image, no tree); `None`
    /// for a degenerate camera.
    fn for_rays(scene: &'a Scene) -> Option<Frame<'a>> {
        Some(Frame {
            accuracy: scene.accuracy,
            basis: scene.camera.basis().ok()?,
            film: scene.camera.film,
            aperture: scene.camera.lens.aperture,
            focus: scene.camera.focus_distance(),
            resolution: [1, 1],
            scene,
            bvh: None,
            implicits: implicits::Implicits::of(scene),
        })
    }
}

/// Renders `scene` from `frame`'s camera at `frame.resolution`, on all CPU cores.
pub fn render(scene: &Scene, frame: &FrameParams) -> ReferenceImage {
    let never = std::sync::atomic::AtomicBool::new(false);
    render_progressive(scene, frame, 1, &never, |_, _| {}).expect("never cancelled")
}

/// [`render`] in `bands` bands of rows from the top, each on all CPU cores: after each,
/// `progress` gets the image so far (rows not rendered yet are black misses) and how many
/// rows are done. `None` when `cancel` was set: checked between bands, so a cancelled
/// render stops within one band's time.
pub fn render_progressive(
    scene: &Scene,
    frame: &FrameParams,
    bands: u32,
    cancel: &std::sync::atomic::AtomicBool,
    mut progress: impl FnMut(&ReferenceImage, u32),
) -> Option<ReferenceImage> {
    let [width, height] = frame.resolution;
    // The same tree the GPU gets: `Bvh::build` is deterministic.
    let bvh = (scene.accuracy.accel == Accel::Bvh).then(|| Bvh::of(scene));
    let f = Frame::new(scene, frame, bvh.as_ref());
    let pixel_count = width as usize * height as usize;
    let mut image = ReferenceImage {
        width,
        height,
        color: vec![DVec3::ZERO; pixel_count],
        hit: vec![false; pixel_count],
        t: vec![NO_HIT; pixel_count],
        rays: 0,
    };
    let rows_per_band = height.div_ceil(bands.max(1)).max(1);
    let mut row = 0;
    while row < height {
        if cancel.load(std::sync::atomic::Ordering::Relaxed) {
            return None;
        }
        let end = (row + rows_per_band).min(height);
        let range = row as usize * width as usize..end as usize * width as usize;
        image.rays += render_pixels(
            &f,
            range.start,
            &mut image.color[range.clone()],
            &mut image.hit[range.clone()],
            &mut image.t[range],
        );
        row = end;
        progress(&image, row);
    }
    Some(image)
}

/// The ray inspector's f64 tree of one pixel: its centre ray (sample 0's lens position)
/// traced with the log on, as shaders/inspect.wgsl's `inspect_pixel` does on the GPU.
#[derive(Clone, Debug)]
pub struct Inspected {
    /// The camera ray's film position in camera coordinates (x, y, film distance).
    pub film: DVec3,
    /// The ray's colour.
    pub color: DVec3,
    pub rays: Vec<inspect_log::RayRecord>,
}

/// [`Inspected`] for `pixel` (column, row from the top) of `scene` from `frame`.
pub fn inspect(scene: &Scene, frame: &FrameParams, pixel: [u32; 2]) -> Inspected {
    let bvh = (scene.accuracy.accel == Accel::Bvh).then(|| Bvh::of(scene));
    let f = Frame::new(scene, frame, bvh.as_ref());
    let (x, y) = (f64::from(pixel[0]) + 0.5, f64::from(pixel[1]) + 0.5);
    // `camera_ray`'s film position.
    let (film_x, film_y) = frame.film.point(x, y, frame.resolution);
    let film = DVec3::new(film_x, film_y, frame.film.distance);
    let ray = sample_ray(&f, (x, y), (x, y), 0);
    let (traced, rays) = inspect_log::recording(|| trace(&f, &ray, &mut 0));
    Inspected { film, color: traced.color, rays }
}

/// Renders the pixels from index `first` on (row-major) into the slices, on all cores;
/// returns the rays traced.
fn render_pixels(f: &Frame, first: usize, color: &mut [DVec3], hit: &mut [bool], t: &mut [f64]) -> u64 {
    let width = f.resolution[0] as usize;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = color.len().div_ceil(threads).max(1);
    std::thread::scope(|s| {
        let workers: Vec<_> = color
            .chunks_mut(chunk)
            .zip(hit.chunks_mut(chunk))
            .zip(t.chunks_mut(chunk))
            .enumerate()
            .map(|(c, ((color, hit), t))| {
                s.spawn(move || {
                    let mut rays = 0u64;
                    for (k, ((color, hit), t)) in color.iter_mut().zip(hit).zip(t).enumerate() {
                        let index = first + c * chunk + k;
                        let (i, j) = ((index % width) as f64, (index / width) as f64);
                        let result = fs_main(f, i + 0.5, j + 0.5, &mut rays);
                        *color = result.color;
                        *hit = result.hit.kind != HitKind::None;
                        *t = result.hit.t;
                    }
                    rays
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().expect("reference worker panicked")).sum()
    })
}

fn camera_ray(frame: &Frame, pixel_x: f64, pixel_y: f64) -> Ray {
    frame.basis.ray_through(&frame.film, pixel_x, pixel_y, frame.resolution)
}

/// Twin of `concentric_disc` in the prelude (written once, in `camera.rs`).
pub use crate::camera::concentric_disc;

/// Twin of `camera_ray_lens` in the prelude.
fn camera_ray_lens(frame: &Frame, pixel_x: f64, pixel_y: f64, lens_sample: (f64, f64)) -> Ray {
    frame.basis.ray_through_lens(
        &frame.film,
        frame.aperture,
        frame.focus,
        (pixel_x, pixel_y),
        frame.resolution,
        lens_sample,
    )
}

/// Twin of `intersect_sphere` in the shader: the form chosen by `form`.
pub fn intersect_sphere(form: SphereForm, ray: &Ray, sphere: &Sphere, t_min: f64, t_max: f64) -> f64 {
    match form {
        SphereForm::Lecture => intersect_sphere_lecture(ray, sphere, t_min, t_max),
        SphereForm::Stable => intersect_sphere_stable(ray, sphere, t_min, t_max),
    }
}

/// The lecture's quadratic; twin of `intersect_sphere_lecture` in the shader.
pub fn intersect_sphere_lecture(ray: &Ray, sphere: &Sphere, t_min: f64, t_max: f64) -> f64 {
    kernels_f64::sphere_lecture(ray.origin, ray.direction, sphere.center, sphere.radius, t_min, t_max)
}

/// The stable form; twin of `intersect_sphere_stable` in the shader.
pub fn intersect_sphere_stable(ray: &Ray, sphere: &Sphere, t_min: f64, t_max: f64) -> f64 {
    kernels_f64::sphere_stable(ray.origin, ray.direction, sphere.center, sphere.radius, t_min, t_max)
}

/// Twin of `sphere_discriminant` in the shader: the discriminant of `hit`'s sphere in
/// the form the knobs select (0 for any other hit).
fn sphere_discriminant(frame: &Frame, ray: &Ray, hit: &Hit) -> f64 {
    let Some(sphere) = frame.scene.spheres.get(hit.index).filter(|_| hit.kind == HitKind::Sphere) else {
        return 0.0;
    };
    let f = ray.origin - sphere.center;
    let a = ray.direction.dot(ray.direction);
    match frame.accuracy.sphere {
        SphereForm::Stable => {
            let perpendicular = f + (-f.dot(ray.direction) / a) * ray.direction;
            sphere.radius * sphere.radius - perpendicular.dot(perpendicular)
        }
        SphereForm::Lecture => {
            let b = 2.0 * ray.direction.dot(f);
            let c = f.dot(f) - sphere.radius * sphere.radius;
            b * b - 4.0 * a * c
        }
    }
}

/// Twin of `intersect_triangle` in the shader: `(t, beta, gamma)` by the form chosen.
pub fn intersect_triangle(
    form: TriangleForm,
    ray: &Ray,
    triangle: &Triangle,
    t_min: f64,
    t_max: f64,
) -> DVec3 {
    match form {
        TriangleForm::Cramer => intersect_triangle_cramer(ray, triangle, t_min, t_max),
        TriangleForm::MollerTrumbore => intersect_triangle_moller_trumbore(ray, triangle, t_min, t_max),
        TriangleForm::Watertight => intersect_triangle_watertight(ray, triangle, t_min, t_max),
    }
}

/// The shader's `MOLLER_TRUMBORE_EPSILON`.
pub const MOLLER_TRUMBORE_EPSILON: f64 = 1.0e-6;

/// Möller–Trumbore; twin of `intersect_triangle_moller_trumbore` in the shader.
pub fn intersect_triangle_moller_trumbore(ray: &Ray, triangle: &Triangle, t_min: f64, t_max: f64) -> DVec3 {
    let [a, b, c] = triangle.vertices;
    DVec3::from(kernels_f64::triangle_moller_trumbore(ray.origin, ray.direction, a, b, c, t_min, t_max))
}

/// Watertight (Woop et al. 2013); twin of `intersect_triangle_watertight` in the shader.
pub fn intersect_triangle_watertight(ray: &Ray, triangle: &Triangle, t_min: f64, t_max: f64) -> DVec3 {
    let [a, b, c] = triangle.vertices;
    DVec3::from(kernels_f64::triangle_watertight(ray.origin, ray.direction, a, b, c, t_min, t_max))
}

/// Cramer's rule; twin of `intersect_triangle_cramer` in the shader. Returns
/// `(t, beta, gamma)`.
pub fn intersect_triangle_cramer(ray: &Ray, triangle: &Triangle, t_min: f64, t_max: f64) -> DVec3 {
    let [a, b, c] = triangle.vertices;
    DVec3::from(kernels_f64::triangle_cramer(ray.origin, ray.direction, a, b, c, t_min, t_max))
}

mod kernels;
pub use kernels::{kernels_f32, kernels_f64};

mod shape_kernels;
pub use shape_kernels::{shapes_f32, shapes_f64};

mod shapes;
pub use shapes::intersect_shape;

mod implicits;
pub use implicits::{SAMPLES as IMPLICIT_SAMPLES, reference_support};
#[cfg(test)]
mod shape_tests;
pub mod wgsl_eval;

mod whitted;
pub use whitted::{
    Refraction, fresnel_exact, fresnel_reflectance, fresnel_schlick, reflect_direction, refract_direction,
};
use whitted::{Traced, trace};

/// Counts of the walks' tests, for `bench limit`.
pub mod counters;
pub mod inspect_log;
mod traversal;
pub use traversal::{
    BOX_MISS_F32, BOX_ROBUST_F32, BOX_ROBUST_F64, F32Mode, MIN_DIRECTION_COMPONENT, box_entry, hits_f32,
};
use traversal::{closest_hit, occluded};

fn face_forward(n: DVec3, direction: DVec3) -> DVec3 {
    if n.dot(direction) > 0.0 { -n } else { n }
}

/// Twin of `surface_at` in the shader: with the scale-aware offset, the hit point from
/// the surface's own coordinates.
fn surface_at(frame: &Frame, ray: &Ray, hit: &Hit) -> Surface {
    let scene = frame.scene;
    let scale_aware = frame.accuracy.offset == OffsetMethod::ScaleAware;
    let mut position = ray.origin + hit.t * ray.direction;
    if hit.kind == HitKind::Sphere {
        let sphere = &scene.spheres[hit.index];
        let mut outward = (position - sphere.center) / sphere.radius;
        if scale_aware {
            outward = (position - sphere.center).normalize();
            position = sphere.center + sphere.radius * outward;
        }
        let n = face_forward(outward, ray.direction);
        return Surface {
            position,
            geometric_normal: n,
            shading_normal: n,
            entering: outward.dot(ray.direction) < 0.0,
            material: sphere.material,
        };
    }
    if hit.kind == HitKind::Shape {
        let shape = &scene.shapes[hit.index];
        if matches!(shape.kind, crate::scene::ShapeKind::Implicit { .. }) {
            return implicits::implicit_surface(&frame.implicits, shape, ray, position, scale_aware);
        }
        return shapes::shape_surface(shape, ray, position, scale_aware);
    }
    let triangle = &scene.triangles[hit.index];
    let [a, b, c] = triangle.vertices;
    let outward = (b - a).cross(c - a).normalize();
    let geometric = face_forward(outward, ray.direction);
    let alpha = 1.0 - hit.beta - hit.gamma;
    if scale_aware {
        position = alpha * a + hit.beta * b + hit.gamma * c;
    }
    let [normal_a, normal_b, normal_c] = triangle.normals.unwrap_or([DVec3::ZERO; 3]);
    let interpolated = alpha * normal_a + hit.beta * normal_b + hit.gamma * normal_c;
    let length_squared = interpolated.dot(interpolated);
    let mut shading = geometric;
    if length_squared > 0.0 {
        shading = face_forward(interpolated / length_squared.sqrt(), ray.direction);
    }
    Surface {
        position,
        geometric_normal: geometric,
        shading_normal: shading,
        entering: outward.dot(ray.direction) < 0.0,
        material: triangle.material,
    }
}

/// The shader's `CHECKER_NUDGE`: how far behind the surface, in squares, the checker is
/// evaluated.
pub const CHECKER_NUDGE: f64 = 1.0e-3;

/// Twin of `albedo_at` in the shader: the material's colour, or the checker's.
fn albedo_at(material: &Material, surface: &Surface) -> DVec3 {
    let Some(checker) = material.checker else {
        return material.color;
    };
    let outward = if surface.entering { surface.geometric_normal } else { -surface.geometric_normal };
    let cell = ((surface.position - CHECKER_NUDGE * checker.size * outward) / checker.size).floor();
    // As the shader's `i32(cell.x) + ...`: the conversion saturates, the sum wraps.
    let parity = (cell.x as i32).wrapping_add(cell.y as i32).wrapping_add(cell.z as i32);
    if parity & 1 != 0 { checker.color } else { material.color }
}

/// Twin of `offset_origin` in the shader.
pub fn offset_origin(method: OffsetMethod, position: DVec3, n: DVec3) -> DVec3 {
    match method {
        OffsetMethod::Fixed => position + SHADOW_EPSILON * n,
        OffsetMethod::ScaleAware => offset_scale_aware(position, n),
    }
}

/// The shader's `OFFSET_ORIGIN`: closer to 0 than this, a coordinate is offset by
/// [`OFFSET_FLOAT_SCALE`] instead of by ulps.
pub const OFFSET_ORIGIN: f64 = 1.0 / 32.0;

/// The shader's `OFFSET_FLOAT_SCALE`.
pub const OFFSET_FLOAT_SCALE: f64 = 1.0 / 65536.0;

/// The shader's `OFFSET_INT_SCALE`: ulps per unit of normal.
pub const OFFSET_INT_SCALE: f64 = 256.0;

/// Twin of `offset_scale_aware` in the shader, on f64's bits: the same number of ulps,
/// which in f64 is a far smaller distance, as a reference should have.
pub fn offset_scale_aware(p: DVec3, n: DVec3) -> DVec3 {
    let one = |p: f64, n: f64| {
        if p.abs() < OFFSET_ORIGIN {
            return p + OFFSET_FLOAT_SCALE * n;
        }
        let of = (OFFSET_INT_SCALE * n) as i64;
        f64::from_bits((p.to_bits() as i64 + if p < 0.0 { -of } else { of }) as u64)
    };
    DVec3::new(one(p.x, n.x), one(p.y, n.y), one(p.z, n.z))
}

/// Twin of `direct_light` in the shader: Lambert with shadow rays (diffuse), plus the
/// Blinn-Phong highlight of every material.
fn direct_light(frame: &Frame, ray: &Ray, surface: &Surface, material: &Material, rays: &mut u64) -> DVec3 {
    let diffuse = material.kind == MaterialKind::Diffuse;
    if !diffuse && !(material.specular > 0.0) {
        return DVec3::ZERO;
    }
    let mut light_sum = frame.scene.ambient;
    let mut highlight = DVec3::ZERO;
    for (index, light) in frame.scene.lights.iter().enumerate() {
        let (to_light, distance, radiance);
        match light.kind {
            LightKind::Point { position } => {
                let offset = position - surface.position;
                distance = offset.length();
                if !(distance > 0.0) {
                    continue;
                }
                to_light = offset / distance;
                radiance = light.color * light.intensity / (distance * distance);
            }
            LightKind::Directional { direction } => {
                to_light = -direction;
                distance = NO_HIT;
                radiance = light.color * light.intensity;
            }
        }
        let cosine = surface.shading_normal.dot(to_light);
        if !(cosine > 0.0 && surface.geometric_normal.dot(to_light) > 0.0) {
            continue;
        }
        let mut n_dot_h = 0.0;
        if material.specular > 0.0 {
            n_dot_h = surface.shading_normal.dot((to_light - ray.direction).normalize());
        }
        if !diffuse && !(n_dot_h > 0.0) {
            continue;
        }
        let shadow = Ray {
            origin: offset_origin(frame.accuracy.offset, surface.position, surface.geometric_normal),
            direction: to_light,
        };
        *rays += 1;
        let record =
            inspect_log::begin(inspect_log::RayKind::Shadow, inspect_log::current(), 0, &shadow, DVec3::ZERO);
        let blocked = occluded(frame, &shadow, distance);
        let reaching = if blocked { DVec3::ZERO } else { radiance * cosine };
        inspect_log::shadow(record, index, distance, blocked, reaching);
        if blocked {
            continue;
        }
        light_sum += radiance * cosine;
        if n_dot_h > 0.0 {
            highlight += material.specular * n_dot_h.powf(material.shininess) * radiance;
        }
    }
    if diffuse { albedo_at(material, surface) * light_sum + highlight } else { highlight }
}

/// The distance along `ray` to the closest surface of `scene` (with its knobs), or
/// `None` when it hits nothing: what the viewer's click-to-focus asks.
pub fn hit_distance(scene: &Scene, ray: &Ray) -> Option<f64> {
    closest_object(scene, ray).map(|hit| hit.t)
}

/// The closest hit of `ray` in `scene` (with its knobs): which object, how far; `None`
/// when it hits nothing. What the viewer's click-to-select asks. By brute force, for
/// every `accel`: for one ray that is quicker than building a tree, and it finds the
/// same hit.
pub fn closest_object(scene: &Scene, ray: &Ray) -> Option<Hit> {
    let frame = Frame::for_rays(scene)?;
    let hit = closest_hit(&frame, ray, 0.0, NO_HIT);
    (hit.kind != HitKind::None).then_some(hit)
}

/// Twin of `pcg` in the shader (wrapping u32 arithmetic, as WGSL's).
pub fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(PCG_MULTIPLIER).wrapping_add(PCG_INCREMENT);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(PCG_OUTPUT_MULTIPLIER);
    (word >> 22) ^ word
}

/// The shader's `PCG_MULTIPLIER`: the LCG step of [`pcg`].
pub const PCG_MULTIPLIER: u32 = 747796405;

/// The shader's `PCG_INCREMENT`.
pub const PCG_INCREMENT: u32 = 2891336453;

/// The shader's `PCG_OUTPUT_MULTIPLIER`: [`pcg`]'s output permutation.
pub const PCG_OUTPUT_MULTIPLIER: u32 = 277803737;

/// The shader's `JITTER_Y_SEED`: the y jitter of a sample hashes its seed xor this, so
/// that it does not repeat the x jitter.
pub const JITTER_Y_SEED: u32 = 0x68bc21eb;

fn random01(seed: u32) -> f64 {
    f64::from(pcg(seed) >> 8) / 16777216.0
}

/// The shader's `LENS_X_SEED`: a sample's lens position hashes its seed xor this (x) and
/// [`LENS_Y_SEED`] (y), so that it repeats neither its jitter nor the other axis.
pub const LENS_X_SEED: u32 = 0x9e3779b9;

/// The shader's `LENS_Y_SEED`.
pub const LENS_Y_SEED: u32 = 0x85ebca6b;

/// The shader's `LENS_SHIFT_SEED`: seeds the pixel's shift between its pixel strata and
/// its lens strata (see `lens_sample`).
pub const LENS_SHIFT_SEED: u32 = 0x27d4eb2f;

/// Twin of `sample_seed` in the shader, at frame 0 (the reference renders single frames).
fn sample_seed(pixel_x: f64, pixel_y: f64, k: u32) -> u32 {
    let frame_index = 0u32;
    pcg(pixel_x as u32 ^ pcg(pixel_y as u32 ^ pcg(k ^ pcg(frame_index))))
}

/// Twin of `sample_offset` in the shader.
fn sample_offset(n: u32, pixel_x: f64, pixel_y: f64, k: u32) -> (f64, f64) {
    let seed = sample_seed(pixel_x, pixel_y, k);
    let (jx, jy) = (random01(seed), random01(seed ^ JITTER_Y_SEED));
    ((f64::from(k % n) + jx) / f64::from(n) - 0.5, (f64::from(k / n) + jy) / f64::from(n) - 0.5)
}

/// Twin of `lens_sample` in the shader: sample `k`'s point on the lens square `[0, 1)²`,
/// in lens stratum `(k + shift) mod n²`, the shift random per pixel (and, on the GPU, per
/// frame), so that no pixel stratum is tied to one lens stratum.
fn lens_sample(n: u32, pixel_x: f64, pixel_y: f64, k: u32) -> (f64, f64) {
    let count = n * n;
    let shift = pcg(sample_seed(pixel_x, pixel_y, 0) ^ LENS_SHIFT_SEED) % count;
    let j = (k + shift) % count;
    let seed = sample_seed(pixel_x, pixel_y, k);
    let (jx, jy) = (random01(seed ^ LENS_X_SEED), random01(seed ^ LENS_Y_SEED));
    ((f64::from(j % n) + jx) / f64::from(n), (f64::from(j / n) + jy) / f64::from(n))
}

/// Twin of `sample_ray` in the shader: sample `k`'s camera ray through `pixel` (already
/// jittered), from the lens when `THIN_LENS` is compiled in; `centre` seeds the lens
/// sample.
fn sample_ray(frame: &Frame, pixel: (f64, f64), centre: (f64, f64), k: u32) -> Ray {
    if frame.accuracy.lens {
        let n = crate::accuracy::samples_per_axis(frame.accuracy.samples);
        return camera_ray_lens(frame, pixel.0, pixel.1, lens_sample(n, centre.0, centre.1, k));
    }
    camera_ray(frame, pixel.0, pixel.1)
}

/// Twin of `main_image`: the colour from `pixel_color`'s samples, the hit of the centre
/// ray, sample 0's ray at the pixel centre (what the shader's hit-mask and distance
/// outputs report).
fn fs_main(frame: &Frame, pixel_x: f64, pixel_y: f64, rays: &mut u64) -> Traced {
    let centre = trace(frame, &sample_ray(frame, (pixel_x, pixel_y), (pixel_x, pixel_y), 0), rays);
    let n = crate::accuracy::samples_per_axis(frame.accuracy.samples);
    if n == 1 {
        return centre;
    }
    let mut sum = DVec3::ZERO;
    for k in 0..n * n {
        let (dx, dy) = sample_offset(n, pixel_x, pixel_y, k);
        let ray = sample_ray(frame, (pixel_x + dx, pixel_y + dy), (pixel_x, pixel_y), k);
        sum += trace(frame, &ray, rays).color;
    }
    Traced { color: sum / f64::from(n * n), hit: centre.hit }
}

#[cfg(test)]
mod closed_form_tests;
#[cfg(test)]
mod sampling_tests;

#[cfg(test)]
mod tests {
    use glam::Vec3;

    /// The error view's reference: band by band from the top, the rows done growing to
    /// the height, the finished image the one-shot render's; and a cancel between bands
    /// ends it with nothing.
    #[test]
    fn a_progressive_render_grows_by_bands_equals_the_whole_and_cancels() {
        use std::sync::atomic::{AtomicBool, Ordering};
        let scene = crate::loader::diffuse();
        let frame = crate::frame::FrameParams::new(&scene.camera, [32, 18]).unwrap();
        let never = AtomicBool::new(false);
        let mut rows = Vec::new();
        let whole = super::render_progressive(&scene, &frame, 4, &never, |image, done| {
            let first_undone = done as usize * 32;
            if first_undone < image.hit.len() {
                assert!(
                    image.color[first_undone..].iter().all(|c| *c == glam::DVec3::ZERO),
                    "rows after {done} are not drawn yet"
                );
            }
            rows.push(done);
        })
        .unwrap();
        assert_eq!(rows, [5, 10, 15, 18]);
        let once = super::render(&scene, &frame);
        assert_eq!((whole.color, whole.hit, whole.t), (once.color, once.hit, once.t));
        let cancel = AtomicBool::new(false);
        let mut bands = 0;
        let cancelled = super::render_progressive(&scene, &frame, 4, &cancel, |_, _| {
            bands += 1;
            cancel.store(true, Ordering::Relaxed);
        });
        assert!(cancelled.is_none());
        assert_eq!(bands, 1, "the cancel is seen before the next band");
    }

    /// Sample k's lens point must not be tied to its pixel stratum k: tied, every sample
    /// would see the part of the lens that matches its part of the pixel, and a
    /// defocused image would converge to the wrong blur. With the random shift per pixel,
    /// a lens stratum equals the pixel stratum for about 1 sample in n² (here 1/16).
    #[test]
    fn lens_strata_are_paired_with_pixel_strata_at_random() {
        let n = 4;
        let (mut same, mut total) = (0, 0);
        for py in 0..100 {
            for px in 0..100 {
                for k in 0..n * n {
                    let (x, y) = lens_sample(n, f64::from(px) + 0.5, f64::from(py) + 0.5, k);
                    let j = (x * f64::from(n)) as u32 + n * (y * f64::from(n)) as u32;
                    same += u32::from(j == k);
                    total += 1;
                }
            }
        }
        let fraction = f64::from(same) / f64::from(total);
        assert!((0.04..0.09).contains(&fraction), "{fraction} of the samples share their stratum");
    }
    use super::*;

    fn ray(origin: [f64; 3], direction: [f64; 3]) -> Ray {
        Ray { origin: DVec3::from_array(origin), direction: DVec3::from_array(direction).normalize() }
    }

    /// PCG hash values computed independently from the definition in Jarzynski & Olano
    /// (JCGT 2020), which the shader's `pcg` implements too (its constants are checked
    /// equal in tests/suite/shader_layout.rs): a changed shift or constant on either side
    /// would move every jittered sample without any image test noticing.
    #[test]
    fn pcg_gives_the_papers_values() {
        assert_eq!(pcg(0), 129708002);
        assert_eq!(pcg(1), 2831084092);
        assert_eq!(pcg(2), 2055130248);
        assert_eq!(pcg(0xdeadbeef), 1730779506);
        assert_eq!(pcg(0xffffffff), 3861530882);
    }

    #[test]
    fn srgb_encoding_matches_known_values() {
        assert_eq!(linear_to_srgb8(0.0), 0);
        assert_eq!(linear_to_srgb8(1.0), 255);
        assert_eq!(linear_to_srgb8(0.5), 188);
        assert_eq!(linear_to_srgb8(0.216), 128);
        assert_eq!(linear_to_srgb8(2.0), 255);
        assert_eq!(linear_to_srgb8(-1.0), 0);
    }

    #[test]
    fn sphere_hit_from_outside_and_inside() {
        let sphere = Sphere { center: DVec3::ZERO, radius: 1.0, material: 0 };
        let t = intersect_sphere_lecture(&ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]), &sphere, 0.0, NO_HIT);
        assert!((t - 4.0).abs() < 1e-12);
        let t = intersect_sphere_lecture(&ray([0.0, 0.0, 0.5], [0.0, 0.0, -1.0]), &sphere, 0.0, NO_HIT);
        assert!((t - 1.5).abs() < 1e-12, "inside: far root, got {t}");
        let t = intersect_sphere_lecture(&ray([0.0, 2.0, 5.0], [0.0, 0.0, -1.0]), &sphere, 0.0, NO_HIT);
        assert_eq!(t, NO_HIT);
        // Behind the ray.
        let t = intersect_sphere_lecture(&ray([0.0, 0.0, 5.0], [0.0, 0.0, 1.0]), &sphere, 0.0, NO_HIT);
        assert_eq!(t, NO_HIT);
    }

    #[test]
    fn triangle_hit_gives_barycentrics() {
        let triangle = Triangle { vertices: [DVec3::ZERO, DVec3::X, DVec3::Y], normals: None, material: 0 };
        let tbg = intersect_triangle_cramer(&ray([0.25, 0.5, 2.0], [0.0, 0.0, -1.0]), &triangle, 0.0, NO_HIT);
        assert!((tbg - DVec3::new(2.0, 0.25, 0.5)).length() < 1e-12, "{tbg:?}");
        let miss =
            intersect_triangle_cramer(&ray([0.75, 0.5, 2.0], [0.0, 0.0, -1.0]), &triangle, 0.0, NO_HIT);
        assert_eq!(miss.x, NO_HIT);
    }

    #[test]
    fn degenerate_triangle_never_hits() {
        let triangle =
            Triangle { vertices: [DVec3::ZERO, DVec3::ONE, DVec3::splat(2.0)], normals: None, material: 0 };
        let tbg = intersect_triangle_cramer(&ray([1.0, 1.0, 5.0], [0.0, 0.0, -1.0]), &triangle, 0.0, NO_HIT);
        assert_eq!(tbg.x, NO_HIT);
        assert!(tbg.is_finite());
    }

    /// A small generator for the randomised kernel checks (no dependency, reproducible).
    struct Lcg(u64);

    impl Lcg {
        /// Uniform in [-1, 1).
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }

        fn vec3(&mut self, scale: f64) -> DVec3 {
            DVec3::new(self.next(), self.next(), self.next()) * scale
        }
    }

    /// Big triangles seen from close by have |det| far above 1.13, where the former
    /// pre-division test `t_scaled > t_max * det` overflowed f32 for `t_max = NO_HIT`
    /// (design.md §2.1). In the f32 kernel, the shader's arithmetic, they are hit at the
    /// right, finite distance, and barycentrics. (IEEE arithmetic gave the same answer
    /// despite the overflow; `intersection_bounds_are_only_compared` in
    /// tests/suite/shader_layout.rs is what catches such a product in the shader.)
    #[test]
    fn watertight_f32_hits_large_triangles_at_no_hit() {
        let cases: [(f32, f32); 4] = [(1.0e2, 10.0), (1.0e4, 10.0), (1.0e6, 0.5), (1.0e8, 3.0e3)];
        for (size, height) in cases {
            let a = Vec3::new(-size, -size, 0.0);
            let b = Vec3::new(size, -size, 0.0);
            let c = Vec3::new(0.0, size, 0.0);
            let o = Vec3::new(0.25 * size, -0.5 * size, height);
            let (t, beta, gamma) =
                kernels_f32::triangle_watertight(o, Vec3::NEG_Z, a, b, c, 0.0, kernels_f32::NO_HIT);
            assert!(
                t.is_finite() && beta.is_finite() && gamma.is_finite(),
                "size {size}: {t} {beta} {gamma}"
            );
            assert!((t - height).abs() <= 1e-5 * height, "size {size}: t = {t}, want {height}");
            assert!((beta - 0.5).abs() < 1e-5 && (gamma - 0.25).abs() < 1e-5, "size {size}: {beta} {gamma}");
            // Both sides of the triangle (det of either sign), and t_max at the hit.
            let (t, _, _) =
                kernels_f32::triangle_watertight(o, Vec3::NEG_Z, a, c, b, 0.0, kernels_f32::NO_HIT);
            assert!((t - height).abs() <= 1e-5 * height, "size {size}, reversed: t = {t}");
            let (t_below, _, _) = kernels_f32::triangle_watertight(o, Vec3::NEG_Z, a, b, c, 0.0, t);
            assert_eq!(t_below, kernels_f32::NO_HIT, "size {size}: t_max = t is a miss");
        }
    }

    /// Whether a hit is within `t_max` is decided on the `t` the kernel returns, not on a
    /// separately rounded product `t_max * det` (which can also overflow, §2.1): with
    /// `t_max` one ulp above the hit found at `t_max = NO_HIT` the same hit is returned,
    /// with `t_max` at it, a miss. `closest_hit` relies on this when it passes the best
    /// `t` so far as `t_max`. Random rays and triangles from 1e-2 to 1e6 in size, f32 and
    /// f64 kernels.
    #[test]
    fn watertight_t_max_is_decided_on_the_returned_t() {
        let mut rng = Lcg(0x5eed_0001);
        let (mut hits32, mut hits64) = (0, 0);
        for i in 0..200_000 {
            let scale = 10f64.powf(-2.0 + 8.0 * (0.5 + 0.5 * rng.next()));
            let [a, b, c] = [rng.vec3(scale), rng.vec3(scale), rng.vec3(scale)];
            let o = rng.vec3(4.0 * scale);
            // Aim at a point of the triangle's plane near it, so that about half are hits.
            let (u, v) = (0.5 + 0.7 * rng.next(), 0.5 * (0.5 + 0.7 * rng.next()));
            let d = (a + u * (b - a) + v * (c - a) - o).normalize();
            if !d.is_finite() {
                continue;
            }
            let (o32, d32) = (o.as_vec3(), d.as_vec3());
            let [a32, b32, c32] = [a.as_vec3(), b.as_vec3(), c.as_vec3()];
            let hit = kernels_f32::triangle_watertight(o32, d32, a32, b32, c32, 0.0, kernels_f32::NO_HIT);
            if hit.0 < kernels_f32::NO_HIT {
                hits32 += 1;
                let t = hit.0;
                let above = kernels_f32::triangle_watertight(o32, d32, a32, b32, c32, 0.0, t.next_up());
                assert_eq!(above, hit, "f32 case {i}: t_max one ulp above t = {t}");
                let at = kernels_f32::triangle_watertight(o32, d32, a32, b32, c32, 0.0, t);
                assert_eq!(at.0, kernels_f32::NO_HIT, "f32 case {i}: t_max = t = {t}");
            }
            let hit = kernels_f64::triangle_watertight(o, d, a, b, c, 0.0, NO_HIT);
            if hit.0 < NO_HIT {
                hits64 += 1;
                let t = hit.0;
                let above = kernels_f64::triangle_watertight(o, d, a, b, c, 0.0, t.next_up());
                assert_eq!(above, hit, "f64 case {i}: t_max one ulp above t = {t}");
                let at = kernels_f64::triangle_watertight(o, d, a, b, c, 0.0, t);
                assert_eq!(at.0, NO_HIT, "f64 case {i}: t_max = t = {t}");
            }
        }
        assert!(hits32 > 50_000 && hits64 > 50_000, "hits: f32 {hits32}, f64 {hits64}");
    }
}
