//! `raysandbox bench`: milliseconds per frame and rays per second of the GPU renderer and
//! of the f64 CPU reference, side by side, measured in one run on the same scene.
//!
//! Figures on a shared machine are noisy; the report gives medians over many frames and
//! the GPU/CPU ratio, which is what stays comparable between runs.

use std::fmt;
use std::time::{Duration, Instant};

use crate::gpu::{Gpu, OFFSCREEN_FORMAT, Offscreen};
use crate::reference;
use crate::renderer::{FrameParams, Output, RenderError, Renderer};
use crate::scene::Scene;

/// Timings of one renderer.
#[derive(Clone, Debug)]
pub struct Timing {
    /// Frames timed (after warm-up).
    pub frames: usize,
    /// Median wall time of one frame.
    pub median: Duration,
    /// Fastest frame.
    pub min: Duration,
}

impl Timing {
    fn from_samples(mut samples: Vec<Duration>) -> Timing {
        samples.sort();
        Timing { frames: samples.len(), median: samples[samples.len() / 2], min: samples[0] }
    }

    /// Median milliseconds per frame.
    pub fn ms(&self) -> f64 {
        self.median.as_secs_f64() * 1e3
    }
}

/// The result of [`frame_bench`].
#[derive(Clone, Debug)]
pub struct FrameReport {
    /// Adapter name, backend and type.
    pub adapter: String,
    /// Image size.
    pub resolution: [u32; 2],
    /// Camera plus shadow rays per frame, as counted by the reference renderer (the GPU
    /// traces the same rays up to f32 differences at shadow boundaries).
    pub rays_per_frame: u64,
    /// The GPU renderer: render and wait for completion, no readback.
    pub gpu: Timing,
    /// The CPU reference renderer.
    pub cpu: Timing,
    /// Threads the CPU reference ran on.
    pub cpu_threads: usize,
}

/// Times `gpu_frames` GPU frames and `cpu_frames` reference frames of `scene`.
pub fn frame_bench(
    gpu: &Gpu,
    scene: &Scene,
    resolution: [u32; 2],
    gpu_frames: usize,
    cpu_frames: usize,
) -> Result<FrameReport, RenderError> {
    let frame = FrameParams::new(&scene.camera, resolution)?;
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, scene, Output::Shaded)?;
    let target = Offscreen::new(&gpu.device, resolution)?;
    // Warm-up: the first frames pay for pipeline compilation and buffer residency.
    for _ in 0..3 {
        target.render(gpu, &renderer, &frame)?;
    }
    let gpu_samples = (0..gpu_frames.max(1))
        .map(|_| {
            let start = Instant::now();
            target.render(gpu, &renderer, &frame)?;
            Ok(start.elapsed())
        })
        .collect::<Result<_, RenderError>>()?;

    let mut rays_per_frame = 0;
    let cpu_samples = (0..cpu_frames.max(1))
        .map(|_| {
            let start = Instant::now();
            let image = reference::render(scene, &frame);
            let elapsed = start.elapsed();
            rays_per_frame = image.rays;
            elapsed
        })
        .collect();

    Ok(FrameReport {
        adapter: gpu.adapter_summary(),
        resolution,
        rays_per_frame,
        gpu: Timing::from_samples(gpu_samples),
        cpu: Timing::from_samples(cpu_samples),
        cpu_threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
    })
}

impl fmt::Display for FrameReport {
    /// A Markdown table.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [w, h] = self.resolution;
        writeln!(
            f,
            "Default scene at {w}x{h}, {} rays per frame (camera + shadow rays).",
            self.rays_per_frame
        )?;
        writeln!(f)?;
        writeln!(f, "| renderer | frames | ms/frame (median) | ms/frame (min) | Mrays/s |")?;
        writeln!(f, "|---|---:|---:|---:|---:|")?;
        let mrays = |t: &Timing| self.rays_per_frame as f64 / t.median.as_secs_f64() / 1e6;
        for (name, t) in [
            (format!("GPU: {}", self.adapter), &self.gpu),
            (format!("CPU reference, f64, {} threads", self.cpu_threads), &self.cpu),
        ] {
            writeln!(
                f,
                "| {name} | {} | {:.2} | {:.2} | {:.1} |",
                t.frames,
                t.ms(),
                t.min.as_secs_f64() * 1e3,
                mrays(t)
            )?;
        }
        writeln!(f)?;
        write!(f, "GPU is {:.1}x faster than the CPU reference.", self.cpu.ms() / self.gpu.ms())
    }
}

// ---------------------------------------------------------------------------------------
// `raysandbox bench accuracy`: every accuracy variant on scenes that include the extremes,
// time and error side by side.

use glam::DVec3;

use crate::accuracy::{Accuracy, OffsetMethod, SphereForm, TriangleForm};
use crate::camera::{Camera, Film};
use crate::compare::{compare, mask_from_image};
use crate::gpu::{render_distances, render_image};
use crate::scene::{Light, LightKind, Material, Sphere, Triangle, icosphere};

/// One scene the accuracy benchmark measures.
pub struct AccuracyCase {
    /// Short name for tables.
    pub name: &'static str,
    /// The scene (its `accuracy` is replaced per variant).
    pub scene: Scene,
    /// Image size.
    pub resolution: [u32; 2],
}

/// The yardstick's knobs: the f64 reference with the robust variants.
pub const REFERENCE_ACCURACY: Accuracy = Accuracy {
    sphere: SphereForm::Stable,
    triangle: TriangleForm::Watertight,
    offset: OffsetMethod::ScaleAware,
    samples: 1,
    progressive: false,
};

/// A plain test scene: grey diffuse objects, blue background, a directional light.
pub fn test_scene(camera: Camera, spheres: Vec<Sphere>, triangles: Vec<Triangle>) -> Scene {
    Scene {
        camera,
        accuracy: Accuracy::default(),
        background: DVec3::new(0.0, 0.0, 1.0),
        ambient: DVec3::splat(0.1),
        materials: vec![Material { color: DVec3::splat(0.8) }],
        spheres,
        triangles,
        lights: vec![Light {
            kind: LightKind::Directional { direction: DVec3::new(-0.3, -1.0, -0.5).normalize() },
            color: DVec3::ONE,
            intensity: 1.0,
        }],
    }
}

fn look(from: DVec3, to: DVec3, film: Film) -> Camera {
    Camera { from, to, up: DVec3::Y, film }
}

/// A radius-1 sphere `distance` away, framed to fill most of the image.
pub fn far_sphere_scene(distance: f64) -> Scene {
    let film = Film { width: 2.4 / distance, height: 2.4 / distance, distance: 1.0 };
    test_scene(
        look(DVec3::ZERO, DVec3::new(0.0, 0.0, -1.0), film),
        vec![Sphere { center: DVec3::new(0.0, 0.0, -distance), radius: 1.0, material: 0 }],
        vec![],
    )
}

/// A unit quad of two triangles seen head-on: its shared diagonal runs through pixel
/// centres of an odd-sized image.
pub fn quad_scene() -> Scene {
    let q = [
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(-1.0, 1.0, 0.0),
    ];
    let tri = |a, b, c| Triangle { vertices: [a, b, c], normals: None, material: 0 };
    test_scene(
        look(DVec3::new(0.0, 0.0, 2.0), DVec3::ZERO, Film { width: 0.5, height: 0.5, distance: 1.0 }),
        vec![],
        vec![tri(q[0], q[1], q[2]), tri(q[0], q[2], q[3])],
    )
}

/// A closed icosphere of 5120 triangles.
pub fn icosphere_scene() -> Scene {
    test_scene(
        look(DVec3::new(0.3, 0.2, 3.0), DVec3::ZERO, Film { width: 0.6, height: 0.6, distance: 1.0 }),
        vec![],
        icosphere(4, 0),
    )
}

/// A sphere on a ground quad, `scale` times the unit size, at `origin`.
pub fn acne_scene(scale: f64, origin: DVec3) -> Scene {
    let p = |x: f64, y: f64, z: f64| origin + scale * DVec3::new(x, y, z);
    let tri = |a, b, c| Triangle { vertices: [a, b, c], normals: None, material: 0 };
    let mut s = test_scene(
        look(p(0.0, 1.5, 5.0), p(0.0, 0.5, 0.0), Film::default()),
        vec![Sphere { center: p(0.0, 1.0, 0.0), radius: scale, material: 0 }],
        vec![
            tri(p(-20.0, 0.0, -20.0), p(20.0, 0.0, 20.0), p(20.0, 0.0, -20.0)),
            tri(p(-20.0, 0.0, -20.0), p(-20.0, 0.0, 20.0), p(20.0, 0.0, 20.0)),
        ],
    );
    s.background = DVec3::ZERO;
    s
}

/// The benchmark's scenes: the built-in one and the extremes.
pub fn accuracy_cases() -> Vec<AccuracyCase> {
    vec![
        AccuracyCase { name: "default", scene: Scene::builtin(), resolution: [320, 180] },
        AccuracyCase { name: "sphere at 1e3", scene: far_sphere_scene(1e3), resolution: [128, 128] },
        AccuracyCase { name: "sphere at 1e4", scene: far_sphere_scene(1e4), resolution: [128, 128] },
        AccuracyCase { name: "quad diagonal", scene: quad_scene(), resolution: [101, 101] },
        AccuracyCase { name: "icosphere 5120", scene: icosphere_scene(), resolution: [96, 96] },
        AccuracyCase {
            name: "acne 1e4 at 1e5",
            scene: acne_scene(1e4, DVec3::splat(1e5)),
            resolution: [160, 90],
        },
    ]
}

/// Every combination of the knobs.
pub fn all_variants() -> Vec<Accuracy> {
    let mut out = Vec::new();
    for sphere in SphereForm::ALL {
        for triangle in TriangleForm::ALL {
            for offset in OffsetMethod::ALL {
                out.push(Accuracy { sphere, triangle, offset, samples: 1, progressive: false });
            }
        }
    }
    out
}

/// Samples-per-pixel variants (with the robust forms), measured where a frame is cheap
/// enough to take 16 samples.
pub const SAMPLE_VARIANTS: [u32; 2] = [4, 16];

/// Samples per pixel of the f64 reference the samples-per-pixel rows' image error is
/// measured against: close to the pixel's true mean colour.
pub const REFERENCE_SAMPLES: u32 = 64;

fn variants_for(case: &AccuracyCase) -> Vec<Accuracy> {
    let mut variants = all_variants();
    if case.name != "icosphere 5120" {
        variants.extend(SAMPLE_VARIANTS.map(|samples| Accuracy { samples, ..REFERENCE_ACCURACY }));
    }
    variants
}

/// One variant on one scene.
#[derive(Clone, Debug)]
pub struct AccuracyRow {
    /// The scene's name.
    pub case: &'static str,
    /// The knobs.
    pub accuracy: Accuracy,
    /// Median GPU milliseconds per frame.
    pub ms: f64,
    /// Million rays per second (rays counted by the reference).
    pub mrays: f64,
    /// Share of pixels whose hit/miss differs from the f64 reference, in percent.
    pub hit_disagreement: f64,
    /// The same for the f32 CPU mode (exactly rounded f32): equal to the GPU's when the
    /// GPU's mistakes are f32's own.
    pub cpu_f32_hit_disagreement: f64,
    /// Median |Δt|/t over pixels both hit.
    pub dt_median: f64,
    /// Largest |Δt|/t over pixels both hit.
    pub dt_max: f64,
    /// Mean absolute image error against the f64 reference, 0..1.
    pub image_error: f64,
}

/// Measures every variant on every case. The variants of a case are timed round-robin,
/// one frame each per round, so that the machine's drift affects them alike.
pub fn accuracy_bench(gpu: &Gpu, frames: usize) -> Result<Vec<AccuracyRow>, RenderError> {
    let mut rows = Vec::new();
    for case in accuracy_cases() {
        let truth_scene = Scene { accuracy: REFERENCE_ACCURACY, ..case.scene.clone() };
        let frame = FrameParams::new(&case.scene.camera, case.resolution)?;
        let truth = reference::render(&truth_scene, &frame);
        let truth_image = truth.to_rgba8();
        // The samples-per-pixel rows are compared with a 64-sample reference: what more
        // samples buy is a colour closer to the pixel's mean.
        let supersampled = Scene {
            accuracy: Accuracy { samples: REFERENCE_SAMPLES, ..REFERENCE_ACCURACY },
            ..case.scene.clone()
        };
        let supersampled_image = reference::render(&supersampled, &frame).to_rgba8();
        let variants = variants_for(&case);
        let scenes: Vec<Scene> =
            variants.iter().map(|&accuracy| Scene { accuracy, ..case.scene.clone() }).collect();
        let renderers = scenes
            .iter()
            .map(|s| Renderer::new(&gpu.device, OFFSCREEN_FORMAT, s, Output::Shaded))
            .collect::<Result<Vec<_>, _>>()?;
        let target = Offscreen::new(&gpu.device, case.resolution)?;
        for renderer in &renderers {
            target.render(gpu, renderer, &frame)?;
        }
        let mut samples = vec![Vec::new(); variants.len()];
        for _ in 0..frames.max(1) {
            for (renderer, samples) in renderers.iter().zip(&mut samples) {
                let start = Instant::now();
                target.render(gpu, renderer, &frame)?;
                samples.push(start.elapsed());
            }
        }
        for (k, (scene, renderer)) in scenes.iter().zip(&renderers).enumerate() {
            let mut times = samples[k].clone();
            times.sort();
            let ms = times[times.len() / 2].as_secs_f64() * 1e3;
            let image = render_image(gpu, renderer, &frame)?;
            let mask_renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, scene, Output::HitMask)?;
            let mask = mask_from_image(&render_image(gpu, &mask_renderer, &frame)?);
            let distance_renderer =
                Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, scene, Output::Distance)?;
            let t = render_distances(gpu, &distance_renderer, &frame)?;
            let wrong = mask.iter().zip(&truth.hit).filter(|(a, b)| a != b).count();
            let (cpu32, _) = reference::hits_f32(scene, &frame);
            let cpu32_wrong = cpu32.iter().zip(&truth.hit).filter(|(a, b)| a != b).count();
            let mut dt: Vec<f64> = t
                .iter()
                .zip(&truth.t)
                .zip(mask.iter().zip(&truth.hit))
                .filter(|(_, (a, b))| **a && **b)
                .map(|((g, r), _)| ((f64::from(*g) - r) / r).abs())
                .collect();
            dt.sort_by(f64::total_cmp);
            rows.push(AccuracyRow {
                case: case.name,
                accuracy: scene.accuracy,
                ms,
                // The reference counts 1-sample rays; n samples trace about n times as many.
                mrays: truth.rays as f64 * f64::from(scene.accuracy.samples) / (ms * 1e-3) / 1e6,
                hit_disagreement: 100.0 * wrong as f64 / mask.len() as f64,
                cpu_f32_hit_disagreement: 100.0 * cpu32_wrong as f64 / mask.len() as f64,
                dt_median: dt.get(dt.len() / 2).copied().unwrap_or(0.0),
                dt_max: dt.last().copied().unwrap_or(0.0),
                image_error: if scene.accuracy.samples > 1 {
                    compare(&supersampled_image, &image).mean
                } else {
                    compare(&truth_image, &image).mean
                },
            });
        }
    }
    Ok(rows)
}

/// The rows as a Markdown table, with the targets evaluated below it.
pub fn accuracy_markdown(rows: &[AccuracyRow], adapter: &str) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ =
        writeln!(out, "Accuracy variants on {adapter}, against the f64 reference ({REFERENCE_ACCURACY}).");
    let _ = writeln!(
        out,
        "Rows with more than 1 spp: image error against the f64 reference at {REFERENCE_SAMPLES} spp \
         (hit/miss and t are of the pixel-centre ray)."
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "| scene | sphere | triangle | offset | spp | ms/frame | Mrays/s | hit/miss wrong % | f32 CPU hit/miss wrong % | median dt/t | max dt/t | image error |"
    );
    let _ = writeln!(out, "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {:.2} | {:.1} | {:.3} | {:.3} | {:.1e} | {:.1e} | {:.4} |",
            r.case,
            r.accuracy.sphere,
            r.accuracy.triangle,
            r.accuracy.offset,
            r.accuracy.samples,
            r.ms,
            r.mrays,
            r.hit_disagreement,
            r.cpu_f32_hit_disagreement,
            r.dt_median,
            r.dt_max,
            r.image_error
        );
    }
    let _ = writeln!(out);
    let _ = write!(out, "{}", accuracy_targets(rows));
    out
}

/// The targets, computed from the rows.
pub fn accuracy_targets(rows: &[AccuracyRow]) -> String {
    let find = |case: &str, a: Accuracy| rows.iter().find(|r| r.case == case && r.accuracy == a);
    let base = Accuracy::default();
    let mut out = String::new();
    let stable = Accuracy { sphere: SphereForm::Stable, ..base };
    if let (Some(l), Some(s)) = (find("default", base), find("default", stable)) {
        out += &format!(
            "- stable sphere form on the default scene: {:.2} ms vs {:.2} ms, {:+.1}% (target <= +10%)\n",
            s.ms,
            l.ms,
            100.0 * (s.ms / l.ms - 1.0)
        );
    }
    if let (Some(l), Some(s)) = (find("sphere at 1e4", base), find("sphere at 1e4", stable)) {
        let ratio = if s.hit_disagreement > 0.0 {
            format!("{:.0}x", l.hit_disagreement / s.hit_disagreement)
        } else {
            "infinitely".to_string()
        };
        out += &format!(
            "- hit/miss disagreement at distance 1e4: lecture {:.3}%, stable {:.3}%: {ratio} lower (target >= 100x)\n",
            l.hit_disagreement, s.hit_disagreement
        );
    }
    let watertight = Accuracy { triangle: TriangleForm::Watertight, ..base };
    for case in ["default", "icosphere 5120"] {
        if let (Some(c), Some(w)) = (find(case, base), find(case, watertight)) {
            out += &format!(
                "- watertight on {case}: {:.2} ms vs Cramer {:.2} ms, {:+.1}% (target <= +20%)\n",
                w.ms,
                c.ms,
                100.0 * (w.ms / c.ms - 1.0)
            );
        }
    }
    out
}

/// The rows as CSV.
pub fn accuracy_csv(rows: &[AccuracyRow]) -> String {
    let mut out = "scene,sphere,triangle,offset,samples,ms_per_frame,mrays_per_s,hit_miss_wrong_percent,cpu_f32_hit_miss_wrong_percent,median_dt_over_t,max_dt_over_t,image_error\n".to_string();
    for r in rows {
        out += &format!(
            "{},{},{},{},{},{:.4},{:.3},{:.5},{:.5},{:.3e},{:.3e},{:.6}\n",
            r.case,
            r.accuracy.sphere,
            r.accuracy.triangle,
            r.accuracy.offset,
            r.accuracy.samples,
            r.ms,
            r.mrays,
            r.hit_disagreement,
            r.cpu_f32_hit_disagreement,
            r.dt_median,
            r.dt_max,
            r.image_error
        );
    }
    out
}

/// A PNG scatter plot, one labelled point per variant: its cost relative to the
/// lecture/Cramer/fixed baseline (the mean over scenes of its time over the baseline's,
/// so no scene dominates) against its mean image error (both log scale): the error that
/// every knob moves, hit/miss mistakes, cracks and acne as well as sampling.
pub fn accuracy_plot(rows: &[AccuracyRow], path: &std::path::Path) -> Result<(), String> {
    use plotters::prelude::*;
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
    let mut variants = all_variants();
    variants.extend(SAMPLE_VARIANTS.map(|samples| Accuracy { samples, ..REFERENCE_ACCURACY }));
    let points: Vec<(f64, f64, String)> = variants
        .iter()
        .filter_map(|v| {
            let mine: Vec<&AccuracyRow> = rows.iter().filter(|r| r.accuracy == *v).collect();
            if mine.is_empty() {
                return None;
            }
            let ms = mine
                .iter()
                .map(|r| {
                    let base = rows.iter().find(|b| b.case == r.case && b.accuracy == Accuracy::default());
                    r.ms / base.map_or(r.ms, |b| b.ms)
                })
                .sum::<f64>()
                / mine.len() as f64;
            let error = mine.iter().map(|r| r.image_error).sum::<f64>() / mine.len() as f64;
            let spp = if v.samples > 1 { format!("/{}spp", v.samples) } else { String::new() };
            let label = format!("{}/{}/{}{spp}", v.sphere, short(v.triangle), v.offset);
            Some((ms, error.max(1e-5), label))
        })
        .collect();
    let (w, h) = (960u32, 640u32);
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        // Room on the right for the slowest point's label.
        let x_max = points.iter().map(|p| p.0).fold(0.0, f64::max) * 1.6;
        let x_min = points.iter().map(|p| p.0).fold(f64::MAX, f64::min) * 0.95;
        let y_max = points.iter().map(|p| p.1).fold(1e-4, f64::max) * 3.0;
        let y_min = points.iter().map(|p| p.1).fold(1.0, f64::min) / 3.0;
        let mut chart = ChartBuilder::on(&root)
            .caption("accuracy variants: time against error", ("sans-serif", 24))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d((x_min..x_max).log_scale(), (y_min..y_max).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("time relative to lecture/cramer/fixed (mean over the scenes)")
            .y_desc("mean image error against the f64 reference")
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(points.iter().enumerate().map(|(k, (x, y, label))| {
                // Staggered labels: variants with equal error sit on one line.
                let dy = -7 + 15 * (k as i32 % 4) - 20;
                EmptyElement::at((*x, *y))
                    + Circle::new((0, 0), 5, BLUE.filled())
                    + Text::new(label.clone(), (7, dy), ("sans-serif", 13))
            }))
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    image::RgbImage::from_raw(w, h, buffer).expect("w * h * 3 bytes").save(path).map_err(|e| e.to_string())
}

fn short(t: TriangleForm) -> &'static str {
    match t {
        TriangleForm::Cramer => "cramer",
        TriangleForm::MollerTrumbore => "mt",
        TriangleForm::Watertight => "watertight",
    }
}
