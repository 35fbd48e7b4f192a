//! `raysandbox bench accuracy`: every accuracy variant on the scenes of
//! [`crate::fixtures::accuracy_cases`], which include the extremes, with its GPU time and
//! its error against the f64 reference side by side. [`super::accuracy_report`] turns
//! the rows into a table, a CSV and a plot.

use crate::accuracy::{Accuracy, OffsetMethod, SphereForm, TriangleForm};
use crate::compare::{compare, mask_from_image};
use crate::fixtures::{AccuracyCase, REFERENCE_ACCURACY, accuracy_cases};
use crate::gpu::{Gpu, OFFSCREEN_FORMAT, Offscreen, render_distances, render_image};
use crate::reference;
use crate::renderer::{FrameParams, Output, RenderError, Renderer};
use crate::scene::Scene;
use crate::stats::{median, percentile};

/// Every combination of the knobs.
pub fn all_variants() -> Vec<Accuracy> {
    let mut out = Vec::new();
    for sphere in SphereForm::ALL {
        for triangle in TriangleForm::ALL {
            for offset in OffsetMethod::ALL {
                out.push(Accuracy { sphere, triangle, offset, ..Accuracy::default() });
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

/// Measures every variant on every case.
pub fn accuracy_bench(gpu: &Gpu, frames: usize) -> Result<Vec<AccuracyRow>, RenderError> {
    let mut rows = Vec::new();
    for case in accuracy_cases() {
        rows.extend(measure_case(gpu, &case, &variants_for(&case), frames)?);
    }
    Ok(rows)
}

/// Measures `variants` of one case against the f64 reference with the robust knobs
/// ([`REFERENCE_ACCURACY`]). The variants are timed round-robin, one frame each per
/// round, so that the machine's drift affects them alike.
pub fn measure_case(
    gpu: &Gpu,
    case: &AccuracyCase,
    variants: &[Accuracy],
    frames: usize,
) -> Result<Vec<AccuracyRow>, RenderError> {
    let mut rows = Vec::new();
    let truth_scene = Scene { accuracy: REFERENCE_ACCURACY, ..case.scene.clone() };
    let frame = FrameParams::new(&case.scene.camera, case.resolution)?;
    let truth = reference::render(&truth_scene, &frame);
    let truth_image = truth.to_rgba8();
    // The samples-per-pixel rows are compared with a 64-sample reference: what more
    // samples buy is a colour closer to the pixel's mean.
    let supersampled_image = variants.iter().any(|a| a.samples > 1).then(|| {
        let supersampled = Scene {
            accuracy: Accuracy { samples: REFERENCE_SAMPLES, ..REFERENCE_ACCURACY },
            ..case.scene.clone()
        };
        reference::render(&supersampled, &frame).to_rgba8()
    });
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
    let samples = super::shared::frame_times(gpu, &target, &renderers, &frame, frames)?;
    for (k, (scene, renderer)) in scenes.iter().zip(&renderers).enumerate() {
        let ms = median(samples[k].iter().copied()).unwrap_or_default().as_secs_f64() * 1e3;
        let image = render_image(gpu, renderer, &frame)?;
        let mask_renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, scene, Output::HitMask)?;
        let mask = mask_from_image(&render_image(gpu, &mask_renderer, &frame)?);
        let distance_renderer =
            Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, scene, Output::Distance)?;
        let t = render_distances(gpu, &distance_renderer, &frame)?;
        let wrong = mask.iter().zip(&truth.hit).filter(|(a, b)| a != b).count();
        let (cpu32, _) = reference::hits_f32(scene, &frame);
        let cpu32_wrong = cpu32.iter().zip(&truth.hit).filter(|(a, b)| a != b).count();
        let dt: Vec<f64> = t
            .iter()
            .zip(&truth.t)
            .zip(mask.iter().zip(&truth.hit))
            .filter(|(_, (a, b))| **a && **b)
            .map(|((g, r), _)| ((f64::from(*g) - r) / r).abs())
            .collect();
        rows.push(AccuracyRow {
            case: case.name,
            accuracy: scene.accuracy,
            ms,
            // The reference counts 1-sample rays; n samples trace about n times as many.
            mrays: truth.rays as f64 * f64::from(scene.accuracy.samples) / (ms * 1e-3) / 1e6,
            hit_disagreement: 100.0 * wrong as f64 / mask.len() as f64,
            cpu_f32_hit_disagreement: 100.0 * cpu32_wrong as f64 / mask.len() as f64,
            dt_median: median(dt.iter().copied()).unwrap_or(0.0),
            dt_max: percentile(dt.iter().copied(), 1.0).unwrap_or(0.0),
            image_error: match &supersampled_image {
                Some(supersampled) if scene.accuracy.samples > 1 => compare(supersampled, &image).mean,
                _ => compare(&truth_image, &image).mean,
            },
        });
    }
    Ok(rows)
}
