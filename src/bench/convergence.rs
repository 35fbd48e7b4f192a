//! How progressive accumulation converges: the image error of the running mean after
//! 1, 4, 16, 64, 256 and 1,024 frames, against an f64 reference with 1,024 stratified
//! samples per pixel, with the time the frames took. Part of `raysandbox bench
//! accuracy`; the running mean is read back from its f32 target as it is, so nothing
//! but the sampling limits the error.

use std::time::Instant;

use crate::accumulation::render_accumulated;
use crate::accuracy::{Accuracy, MAX_SAMPLES};
use crate::camera::Lens;
use crate::fixtures::REFERENCE_ACCURACY;
use crate::gpu::{Gpu, OFFSCREEN_FORMAT};
use crate::reference::{self, ReferenceImage};
use crate::renderer::{FrameParams, Output, RenderError, Renderer};
use crate::scene::Scene;

use super::significant;

/// The frame counts measured.
pub const CONVERGENCE_FRAMES: [u32; 6] = [1, 4, 16, 64, 256, 1024];

/// The reference's samples per pixel: the most the reference takes (32 x 32 strata).
pub const CONVERGENCE_REFERENCE_SAMPLES: u32 = MAX_SAMPLES;

/// One frame count's result.
#[derive(Clone, Debug)]
pub struct ConvergenceRow {
    /// Frames in the running mean.
    pub frames: u32,
    /// Milliseconds for all of them, waiting for the GPU at the end.
    pub ms: f64,
    /// Mean absolute linear-RGB difference from the reference.
    pub error: f64,
}

/// The reference the accumulated images are measured against: `scene` with
/// [`CONVERGENCE_REFERENCE_SAMPLES`] samples per pixel.
pub fn convergence_reference(scene: &Scene, frame: &FrameParams) -> ReferenceImage {
    let accuracy =
        Accuracy { samples: CONVERGENCE_REFERENCE_SAMPLES, lens: scene.accuracy.lens, ..REFERENCE_ACCURACY };
    reference::render(&Scene { accuracy, ..scene.clone() }, frame)
}

/// Accumulates `scene` (its own knobs, one sample per frame) for each of `frames` and
/// measures the error against `truth` (from [`convergence_reference`]).
pub fn convergence(
    gpu: &Gpu,
    scene: &Scene,
    frame: &FrameParams,
    truth: &ReferenceImage,
    frames: &[u32],
) -> Result<Vec<ConvergenceRow>, RenderError> {
    let progressive =
        Scene { accuracy: Accuracy { progressive: true, samples: 1, ..scene.accuracy }, ..scene.clone() };
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &progressive, Output::Shaded)?;
    // The first frames pay for the driver's shader compile.
    render_accumulated(gpu, &renderer, frame, 2)?;
    frames
        .iter()
        .map(|&n| {
            let start = Instant::now();
            let image = render_accumulated(gpu, &renderer, frame, n)?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            Ok(ConvergenceRow { frames: n, ms, error: image.mean_error(truth) })
        })
        .collect()
}

/// The lens radius of the thin-lens rows: about 1/75 of the built-in scene's camera
/// distance, a visible but moderate depth of field.
pub const CONVERGENCE_APERTURE: f64 = 0.08;

/// One camera's convergence: its name and its rows.
#[derive(Clone, Debug)]
pub struct ConvergenceSeries {
    pub name: String,
    pub rows: Vec<ConvergenceRow>,
}

/// The benchmark: the built-in scene at `size` with the reference's knobs, through the
/// pinhole and through a thin lens focused on `to` (the green sphere).
pub fn convergence_bench(gpu: &Gpu, size: [u32; 2]) -> Result<Vec<ConvergenceSeries>, RenderError> {
    let mut pinhole = Scene { accuracy: REFERENCE_ACCURACY, ..crate::loader::diffuse() };
    pinhole.camera.film.height = pinhole.camera.film.width * f64::from(size[1]) / f64::from(size[0]);
    let mut lens = pinhole.clone();
    lens.camera.lens = Lens { aperture: CONVERGENCE_APERTURE, focus: None };
    lens.accuracy.lens = true;
    [("pinhole".to_string(), pinhole), (format!("thin lens, aperture {CONVERGENCE_APERTURE}"), lens)]
        .into_iter()
        .map(|(name, scene)| {
            let frame = FrameParams::new(&scene.camera, size)?;
            let truth = convergence_reference(&scene, &frame);
            Ok(ConvergenceSeries {
                name,
                rows: convergence(gpu, &scene, &frame, &truth, &CONVERGENCE_FRAMES)?,
            })
        })
        .collect()
}

/// The Markdown section of the report.
pub fn convergence_markdown(series: &[ConvergenceSeries], size: [u32; 2]) -> String {
    let mut out = format!(
        "## Progressive accumulation\n\nThe built-in scene at {}x{}, one jittered sample per frame, averaged in an f32 \
         target; image error is the mean absolute linear-RGB difference from the f64 reference with {} stratified \
         samples per pixel (through the same camera). Frame 0 samples the pixel centres (and, with the lens, one \
         lens point), later frames a random point of each pixel. Sampling noise falls as 1/sqrt(frames): each 4x \
         more frames should halve the error until the reference's own error is reached.\n",
        size[0], size[1], CONVERGENCE_REFERENCE_SAMPLES
    );
    for s in series {
        out.push_str(&format!(
            "\n### {}\n\n| frames | ms (all frames) | image error | error / previous row |\n|---:|---:|---:|---:|\n",
            s.name
        ));
        for (k, row) in s.rows.iter().enumerate() {
            let ratio =
                k.checked_sub(1).map_or("–".to_string(), |p| format!("{:.2}", row.error / s.rows[p].error));
            out.push_str(&format!(
                "| {} | {} | {} | {ratio} |\n",
                row.frames,
                significant(row.ms, 3),
                significant(row.error, 3)
            ));
        }
    }
    if let [pinhole, lens] = series {
        // The cost of the lens code: per frame, over the longest run of each.
        let per_frame =
            |s: &ConvergenceSeries| s.rows.last().map_or(f64::NAN, |r| r.ms / f64::from(r.frames));
        out.push_str(&format!(
            "\nThe lens code costs {:+.1}% per frame against the pinhole ({} ms against {} ms, over {} frames).\n",
            (per_frame(lens) / per_frame(pinhole) - 1.0) * 100.0,
            significant(per_frame(lens), 3),
            significant(per_frame(pinhole), 3),
            pinhole.rows.last().map_or(0, |r| r.frames)
        ));
    }
    out
}

/// A PNG plot of image error against frames (both log scale), a line per series, with
/// the 1/sqrt(frames) line through the first series' 64-frame point (or its middle one).
pub fn convergence_plot(series: &[ConvergenceSeries], path: &std::path::Path) -> Result<(), String> {
    use plotters::prelude::*;
    super::shared::png(path, (720, 480), |root| {
        let rows = &series.first().ok_or("no series")?.rows;
        let all = || series.iter().flat_map(|s| s.rows.iter());
        let first = rows.first().ok_or("no rows")?;
        let last = rows.last().ok_or("no rows")?;
        let y_max = all().map(|r| r.error).fold(0.0, f64::max) * 2.0;
        let y_min = all().map(|r| r.error).fold(f64::MAX, f64::min) / 2.0;
        let x_range = (f64::from(first.frames) / 1.5)..(f64::from(last.frames) * 1.5);
        let mut chart = ChartBuilder::on(root)
            .caption("progressive accumulation: error against frames", ("sans-serif", 22))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range.log_scale(), (y_min.max(1e-7)..y_max).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("frames accumulated")
            .y_desc("mean image error against the f64 reference")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        // Frame 0 is the pixel centre, not a random sample, so the line is drawn through
        // a later point rather than the first.
        let anchor = rows.iter().find(|r| r.frames == 64).unwrap_or(&rows[rows.len() / 2]);
        let ideal = |n: f64| anchor.error * (f64::from(anchor.frames) / n).sqrt();
        chart
            .draw_series(LineSeries::new(
                rows.iter().map(|r| (f64::from(r.frames), ideal(f64::from(r.frames)))),
                BLACK.mix(0.4),
            ))
            .map_err(|e| e.to_string())?
            .label("1/sqrt(frames)")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.4)));
        for (k, s) in series.iter().enumerate() {
            let color = [BLUE, RED, GREEN][k % 3];
            let points = || s.rows.iter().map(|r| (f64::from(r.frames), r.error));
            chart
                .draw_series(LineSeries::new(points(), color))
                .map_err(|e| e.to_string())?
                .label(format!("{}, f32 running mean", s.name))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color));
            chart
                .draw_series(points().map(|p| Circle::new(p, 4, color.filled())))
                .map_err(|e| e.to_string())?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 15))
            .background_style(WHITE)
            .border_style(BLACK.mix(0.3))
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}
