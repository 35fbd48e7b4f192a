//! The sweeps behind `auto`'s thresholds (src/auto.rs): each fast variant's error
//! against the one fact of the scene that drives it, on the GPU against the f64
//! reference with the robust knobs. `raysandbox bench auto` prints them and the
//! thresholds they give; tests/suite/auto.rs runs them and checks the thresholds.
//!
//! - the lecture sphere form's hit/miss disagreement against the sphere's distance in
//!   radii (a radius-1 sphere framed to fill the image);
//! - the fixed offset's acne against the coordinates' magnitude (the acne scene, moved
//!   out from the origin);
//! - Möller–Trumbore's dropped pixels against the triangle's size (the quad, scaled);
//! - the lecture quadric form against the distance in sizes (a unit sphere written as a
//!   quadric, framed as the sphere is);
//! - Ferrari's closed-form torus against the distance in outer radii (edge-on);
//! - over-relaxed sphere tracing against the distance in sizes (a ball's distance
//!   function, against the f64 sphere it is).

use glam::DVec3;

use crate::accuracy::{
    Accel, Accuracy, ImplicitMethod, OffsetMethod, QuadricForm, SphereForm, TorusForm, TriangleForm,
};
use crate::auto::{
    BUDGET, CLOSED_TORUS_MAX_RATIO, FIXED_OFFSET_MAX_COORDINATE, LECTURE_QUADRIC_MAX_RATIO,
    LECTURE_SPHERE_MAX_RATIO, MOLLER_TRUMBORE_MIN_EDGE, sphere_trace_max_ratio,
};
use crate::camera::{Camera, Film, Lens};
use crate::compare::mask_from_image;
use crate::fixtures::{REFERENCE_ACCURACY, acne_scene, far_sphere_scene, quad_scene};
use crate::gpu::{Gpu, OFFSCREEN_FORMAT, render_image};
use crate::reference;
use crate::renderer::{FrameParams, Output, RenderError, Renderer};
use crate::scene::Scene;

/// The image of every sweep point: odd, so that the quad's diagonal runs through pixel
/// centres, and small enough for a test.
pub const SWEEP_SIZE: [u32; 2] = [121, 121];

/// One point of a sweep.
#[derive(Clone, Copy, Debug)]
pub struct SweepPoint {
    /// The fact: distance in radii, coordinate magnitude, or triangle size.
    pub x: f64,
    /// The share of the object's pixels the fast variant gets wrong.
    pub error: f64,
}

/// A sweep: what it varies, the fast variant, and its points.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub name: &'static str,
    pub fact: &'static str,
    pub variant: &'static str,
    /// `auto`'s threshold on the fact, and whether the fast variant is kept below it
    /// (true) or above it (false).
    pub threshold: f64,
    pub fast_below: bool,
    pub points: Vec<SweepPoint>,
}

impl Sweep {
    /// Whether the threshold is where the sweep says: every point on the fast side of it
    /// within [`BUDGET`], and a point past it over budget (so the threshold is not far
    /// too cautious either: the first over-budget point lies within a factor of `slack`).
    pub fn threshold_holds(&self, slack: f64) -> Result<(), String> {
        let fast_side = |x: f64| if self.fast_below { x <= self.threshold } else { x >= self.threshold };
        for p in &self.points {
            if fast_side(p.x) && p.error > BUDGET {
                return Err(format!(
                    "{}: {} is {:.3}% wrong at {:.3e}, on the fast side of the threshold {:.3e}",
                    self.name,
                    self.variant,
                    p.error * 100.0,
                    p.x,
                    self.threshold
                ));
            }
        }
        let over = self.points.iter().filter(|p| !fast_side(p.x) && p.error > BUDGET);
        let nearest = over
            .map(|p| if self.fast_below { p.x / self.threshold } else { self.threshold / p.x })
            .fold(f64::INFINITY, f64::min);
        if nearest > slack {
            return Err(format!(
                "{}: no point within a factor {slack} past the threshold {:.3e} is over budget: it is too cautious",
                self.name, self.threshold
            ));
        }
        Ok(())
    }
}

/// Share of the pixels either mask hits where the two differ.
fn mask_error(gpu: &[bool], truth: &[bool]) -> f64 {
    let hits = truth.iter().zip(gpu).filter(|(t, g)| **t || **g).count().max(1);
    let wrong = truth.iter().zip(gpu).filter(|(t, g)| t != g).count();
    wrong as f64 / hits as f64
}

fn gpu_mask(gpu: &Gpu, scene: &Scene) -> Result<Vec<bool>, RenderError> {
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, scene, Output::HitMask)?;
    let frame = FrameParams::new(&scene.camera, SWEEP_SIZE)?;
    Ok(mask_from_image(&render_image(gpu, &renderer, &frame)?))
}

fn truth_mask(scene: &Scene) -> Result<Vec<bool>, RenderError> {
    let frame = FrameParams::new(&scene.camera, SWEEP_SIZE)?;
    Ok(reference::render(&Scene { accuracy: REFERENCE_ACCURACY, ..scene.clone() }, &frame).hit)
}

fn with(scene: Scene, accuracy: Accuracy) -> Scene {
    Scene { accuracy: Accuracy { accel: Accel::None, ..accuracy }, ..scene }
}

/// 10^(from + k·step) for k = 0..=n.
fn decades(from: f64, step: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| 10f64.powf(from + k as f64 * step)).collect()
}

/// The lecture sphere form against the distance in radii, 10 to 10^4 in quarter decades.
pub fn sphere_sweep(gpu: &Gpu) -> Result<Sweep, RenderError> {
    let mut points = Vec::new();
    for ratio in decades(1.0, 0.25, 12) {
        let scene = far_sphere_scene(ratio);
        let lecture = with(scene.clone(), Accuracy { sphere: SphereForm::Lecture, ..REFERENCE_ACCURACY });
        points.push(SweepPoint {
            x: ratio,
            error: mask_error(&gpu_mask(gpu, &lecture)?, &truth_mask(&scene)?),
        });
    }
    Ok(Sweep {
        name: "sphere",
        fact: "distance from the eye in radii",
        variant: "lecture",
        threshold: LECTURE_SPHERE_MAX_RATIO,
        fast_below: true,
        points,
    })
}

/// The acne scene at `magnitude` from the origin, sized with it (a tenth of it, at least
/// 1), so that the geometry stays resolvable in f32 and only the offset is tested.
fn acne_at(magnitude: f64) -> Scene {
    acne_scene((magnitude / 10.0).max(1.0), DVec3::new(magnitude, 0.0, 0.0))
}

/// The fixed offset against the coordinates' magnitude, 1 to 10^5 in half decades: the
/// share of the lit surface's pixels whose shading differs from the f64 reference (with
/// the scale-aware offset) by more than a tenth, less the same share for the scale-aware
/// offset on the GPU (which the camera rays' own f32 rounding moves a little).
pub fn offset_sweep(gpu: &Gpu) -> Result<Sweep, RenderError> {
    let mut points = Vec::new();
    for magnitude in decades(0.0, 0.5, 10) {
        let scene = acne_at(magnitude);
        let frame = FrameParams::new(&scene.camera, SWEEP_SIZE)?;
        let truth = reference::render(&Scene { accuracy: REFERENCE_ACCURACY, ..scene.clone() }, &frame);
        let truth_image = truth.to_rgba8();
        let lit = truth.hit.iter().filter(|h| **h).count().max(1);
        let wrong = |offset| -> Result<f64, RenderError> {
            let scene = with(scene.clone(), Accuracy { offset, ..REFERENCE_ACCURACY });
            let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded)?;
            let image = render_image(gpu, &renderer, &frame)?;
            let differ = image
                .pixels()
                .zip(truth_image.pixels())
                .filter(|(a, b)| a.0.iter().zip(b.0).any(|(x, y)| x.abs_diff(y) > 25))
                .count();
            Ok(differ as f64 / lit as f64)
        };
        let error = (wrong(OffsetMethod::Fixed)? - wrong(OffsetMethod::ScaleAware)?).max(0.0);
        points.push(SweepPoint { x: magnitude, error });
    }
    Ok(Sweep {
        name: "offset",
        fact: "largest visible coordinate",
        variant: "fixed",
        threshold: FIXED_OFFSET_MAX_COORDINATE,
        fast_below: true,
        points,
    })
}

/// The quad scaled by `size`, seen head-on at the same framing.
fn quad_of(size: f64) -> Scene {
    let mut scene = quad_scene();
    for t in &mut scene.triangles {
        t.vertices = t.vertices.map(|v| v * size);
    }
    let film = Film { width: 0.5, height: 0.5, distance: 1.0 };
    scene.camera = Camera {
        from: DVec3::new(0.0, 0.0, 2.0 * size),
        to: DVec3::ZERO,
        up: DVec3::Y,
        film,
        lens: Lens::default(),
    };
    scene
}

/// Möller–Trumbore against the triangle size (the quad's edge), 10^-5 to 1 in half
/// decades: the share of the quad's pixels it drops or adds.
pub fn triangle_sweep(gpu: &Gpu) -> Result<Sweep, RenderError> {
    let mut points = Vec::new();
    for size in decades(-5.0, 0.5, 10) {
        let scene = quad_of(size);
        let mt =
            with(scene.clone(), Accuracy { triangle: TriangleForm::MollerTrumbore, ..REFERENCE_ACCURACY });
        // The quad's edge is twice `size`.
        points.push(SweepPoint {
            x: 2.0 * size,
            error: mask_error(&gpu_mask(gpu, &mt)?, &truth_mask(&scene)?),
        });
    }
    Ok(Sweep {
        name: "triangle",
        fact: "shortest edge",
        variant: "moller-trumbore",
        threshold: MOLLER_TRUMBORE_MIN_EDGE,
        fast_below: false,
        points,
    })
}

/// The lecture quadric form against the distance in sizes, 10 to 10^4 in quarter
/// decades: far_sphere_scene's sphere written as an ellipsoid of radii 1.
pub fn quadric_sweep(gpu: &Gpu) -> Result<Sweep, RenderError> {
    use crate::scene::{NamedQuadric, Shape, shapes::basis_about};
    let mut points = Vec::new();
    for ratio in decades(1.0, 0.25, 12) {
        let mut scene = far_sphere_scene(ratio);
        let sphere = scene.spheres.remove(0);
        scene.shapes.push(Shape {
            kind: NamedQuadric::Ellipsoid { radii: [1.0; 3] }.surface(),
            center: sphere.center,
            axes: basis_about(DVec3::Z),
            material: 0,
        });
        let lecture = with(scene.clone(), Accuracy { quadric: QuadricForm::Lecture, ..REFERENCE_ACCURACY });
        points.push(SweepPoint {
            x: ratio,
            error: mask_error(&gpu_mask(gpu, &lecture)?, &truth_mask(&scene)?),
        });
    }
    Ok(Sweep {
        name: "quadric",
        fact: "distance from the eye in sizes",
        variant: "lecture",
        threshold: LECTURE_QUADRIC_MAX_RATIO,
        fast_below: true,
        points,
    })
}

/// The closed-form torus against the distance in outer radii, 10^0.25 to 10^3.5 in
/// quarter decades: far_torus_scene's torus (outer radius 2.5), edge-on.
pub fn torus_sweep(gpu: &Gpu) -> Result<Sweep, RenderError> {
    let mut points = Vec::new();
    for ratio in decades(0.25, 0.25, 13) {
        let scene = crate::fixtures::far_torus_scene(2.5 * ratio);
        let closed = with(scene.clone(), Accuracy { torus: TorusForm::Closed, ..REFERENCE_ACCURACY });
        points
            .push(SweepPoint { x: ratio, error: mask_error(&gpu_mask(gpu, &closed)?, &truth_mask(&scene)?) });
    }
    Ok(Sweep {
        name: "torus",
        fact: "distance from the eye in outer radii",
        variant: "closed",
        threshold: CLOSED_TORUS_MAX_RATIO,
        fast_below: true,
        points,
    })
}

/// Over-relaxed sphere tracing (the default ε, 1e-5) against the distance in sizes,
/// as `auto` measures it ((the eye's distance to the box + its half diagonal) over its
/// smallest half side), 10^0.5 to 10^3.5 in quarter decades: the ball `|p| - 1` in a
/// box of half side 1.1, framed as far_sphere_scene frames its sphere, against that
/// sphere in the f64 reference.
pub fn implicit_sweep(gpu: &Gpu) -> Result<Sweep, RenderError> {
    const HALF: f64 = 1.1;
    let ball = "fn f(p: vec3<f32>) -> f32 { return length(p) - 1.0; }";
    let mut points = Vec::new();
    for ratio in decades(0.5, 0.25, 12) {
        // ratio = (distance - HALF + HALF √3) / HALF.
        let distance = ratio * HALF + HALF - HALF * 3f64.sqrt();
        let mut sphere = far_sphere_scene(distance);
        sphere.camera.from = DVec3::new(0.0, 0.0, distance);
        sphere.camera.to = DVec3::new(0.0, 0.0, distance - 1.0);
        sphere.spheres[0].center = DVec3::ZERO;
        let view = [sphere.camera.from, sphere.camera.to];
        let mut implicit = crate::fixtures_implicit::implicit_scene(
            "ball",
            ball,
            "f",
            [DVec3::splat(-HALF), DVec3::splat(HALF)],
            Some(1.0),
            view,
        );
        implicit.camera = sphere.camera;
        let implicit =
            with(implicit, Accuracy { implicit: ImplicitMethod::OverRelaxed, ..REFERENCE_ACCURACY });
        points.push(SweepPoint {
            x: ratio,
            error: mask_error(&gpu_mask(gpu, &implicit)?, &truth_mask(&sphere)?),
        });
    }
    use crate::knob_kind::KnobKind;
    let epsilon = crate::knob_kind::Epsilon::constant(crate::knob_kind::DEFAULT_EPSILON_DIGITS);
    Ok(Sweep {
        name: "implicit",
        fact: "distance from the eye in sizes",
        variant: "over-relaxed",
        threshold: sphere_trace_max_ratio(epsilon),
        fast_below: true,
        points,
    })
}

/// Every sweep.
pub fn sweeps(gpu: &Gpu) -> Result<Vec<Sweep>, RenderError> {
    Ok(vec![
        sphere_sweep(gpu)?,
        offset_sweep(gpu)?,
        triangle_sweep(gpu)?,
        quadric_sweep(gpu)?,
        torus_sweep(gpu)?,
        implicit_sweep(gpu)?,
    ])
}

/// The sweeps as Markdown: one table each, and whether its threshold holds.
pub fn sweeps_markdown(sweeps: &[Sweep], adapter: &str) -> String {
    use std::fmt::Write;
    let [w, h] = SWEEP_SIZE;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "The sweeps behind `auto` (src/auto.rs), {w}x{h}, on {adapter}: the fast variant's share of \
         wrong pixels against the f64 reference with the robust knobs, budget {:.1}%.",
        BUDGET * 100.0
    );
    for sweep in sweeps {
        let _ = writeln!(out);
        let side = if sweep.fast_below { "up to" } else { "from" };
        let verdict = match sweep.threshold_holds(10.0) {
            Ok(()) => "holds".to_string(),
            Err(e) => format!("does not hold: {e}"),
        };
        let _ = writeln!(
            out,
            "**{}**: `{}` {side} {} = {:.3e} ({verdict}).",
            sweep.name, sweep.variant, sweep.fact, sweep.threshold
        );
        let _ = writeln!(out);
        let _ = writeln!(out, "| {} | {} wrong % |", sweep.fact, sweep.variant);
        let _ = writeln!(out, "|---:|---:|");
        for p in &sweep.points {
            let _ = writeln!(out, "| {:.3e} | {:.3} |", p.x, p.error * 100.0);
        }
    }
    out
}
