//! The trade of bounces: frame time and image error of the Whitted showcase at depths
//! 0 to 8, each with Schlick's and the exact Fresnel weights, against the f64 reference
//! at the most bounces (depth 16) with the exact weights. Part of `raysandbox bench
//! accuracy`. Every row uses the robust intersection forms and offsets, so that depth
//! and Fresnel are the only knobs that move.

use crate::accuracy::{Accuracy, Fresnel, MAX_DEPTH};
use crate::compare::compare;
use crate::fixtures::{REFERENCE_ACCURACY, whitted_scene};
use crate::gpu::{Gpu, OFFSCREEN_FORMAT, Offscreen, render_image};
use crate::reference;
use crate::renderer::{FrameParams, Output, RenderError, Renderer};
use crate::scene::Scene;
use crate::stats::median;

/// The depths measured, and the truth's.
pub const BOUNCE_DEPTHS: [u32; 10] = [0, 1, 2, 3, 4, 5, 6, 7, 8, MAX_DEPTH];

/// The image size: the showcase's aspect, small enough for the f64 reference at depth 16.
pub const BOUNCE_SIZE: [u32; 2] = [320, 180];

/// One depth and Fresnel method.
#[derive(Clone, Debug)]
pub struct BounceRow {
    /// Bounces.
    pub depth: u32,
    /// Fresnel weights.
    pub fresnel: Fresnel,
    /// Median GPU milliseconds per frame.
    pub ms: f64,
    /// Mean absolute image error against the f64 reference at depth 16, exact Fresnel.
    pub image_error: f64,
}

/// Measures every depth and Fresnel method on the showcase, round-robin (one frame of
/// each per round, so that the machine's drift affects them alike).
pub fn bounce_bench(gpu: &Gpu, frames: usize) -> Result<Vec<BounceRow>, RenderError> {
    let showcase = whitted_scene();
    let frame = FrameParams::new(&showcase.camera, BOUNCE_SIZE)?;
    let knobs = |depth, fresnel| Accuracy { depth, fresnel, ..REFERENCE_ACCURACY };
    let truth =
        reference::render(&Scene { accuracy: knobs(MAX_DEPTH, Fresnel::Exact), ..showcase.clone() }, &frame)
            .to_rgba8();
    let variants: Vec<(u32, Fresnel)> =
        BOUNCE_DEPTHS.iter().flat_map(|&d| Fresnel::ALL.map(|f| (d, f))).collect();
    let renderers = variants
        .iter()
        .map(|&(depth, fresnel)| {
            let scene = Scene { accuracy: knobs(depth, fresnel), ..showcase.clone() };
            Renderer::new(&gpu.device, OFFSCREEN_FORMAT, &scene, Output::Shaded)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let target = Offscreen::new(&gpu.device, BOUNCE_SIZE)?;
    for renderer in &renderers {
        target.render(gpu, renderer, &frame)?;
    }
    let samples = super::shared::frame_times(gpu, &target, &renderers, &frame, frames)?;
    variants
        .iter()
        .zip(&renderers)
        .zip(&samples)
        .map(|((&(depth, fresnel), renderer), samples)| {
            let image = render_image(gpu, renderer, &frame)?;
            Ok(BounceRow {
                depth,
                fresnel,
                ms: median(samples.iter().copied()).unwrap_or_default().as_secs_f64() * 1e3,
                image_error: compare(&truth, &image).mean,
            })
        })
        .collect()
}

/// The rows as a Markdown table: one line per depth, both Fresnel methods side by side.
pub fn bounce_markdown(rows: &[BounceRow]) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let [w, h] = BOUNCE_SIZE;
    let _ = writeln!(
        out,
        "Bounces on the Whitted showcase (examples/scenes/whitted.toml), {w}x{h}, robust forms: \
         GPU time and mean image error against the f64 reference at depth {MAX_DEPTH} with the \
         exact Fresnel equations."
    );
    let _ = writeln!(out);
    let _ = writeln!(out, "| depth | Schlick ms/frame | Schlick error | exact ms/frame | exact error |");
    let _ = writeln!(out, "|---:|---:|---:|---:|---:|");
    for depth in BOUNCE_DEPTHS {
        let find = |f| rows.iter().find(|r| r.depth == depth && r.fresnel == f);
        if let (Some(s), Some(e)) = (find(Fresnel::Schlick), find(Fresnel::Exact)) {
            let _ = writeln!(
                out,
                "| {depth} | {:.2} | {:.5} | {:.2} | {:.5} |",
                s.ms, s.image_error, e.ms, e.image_error
            );
        }
    }
    out
}

/// A PNG of two panels against depth: the image error (log scale) and the frame time,
/// one line per Fresnel method.
pub fn bounce_plot(rows: &[BounceRow], path: &std::path::Path) -> Result<(), String> {
    use plotters::prelude::*;
    super::shared::png(path, (1040, 440), |root| {
        let (left, right) = root.split_horizontally(520);
        let x_range = -0.5..(f64::from(MAX_DEPTH) + 0.5);
        let series = |f: Fresnel, value: fn(&BounceRow) -> f64| -> Vec<(f64, f64)> {
            rows.iter().filter(|r| r.fresnel == f).map(|r| (f64::from(r.depth), value(r))).collect()
        };
        // An error of zero cannot be drawn on a log scale: such a point sits at the floor.
        let floor = 1e-6;
        let y_max = rows.iter().map(|r| r.image_error).fold(floor, f64::max) * 2.0;
        let mut errors = ChartBuilder::on(&left)
            .caption("image error against depth", ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x_range.clone(), (floor..y_max).log_scale())
            .map_err(|e| e.to_string())?;
        errors
            .configure_mesh()
            .x_desc("depth (bounces)")
            .y_desc("mean image error against depth 16, exact")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        let ms_max = rows.iter().map(|r| r.ms).fold(0.0, f64::max) * 1.2;
        let mut times = ChartBuilder::on(&right)
            .caption("frame time against depth", ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range, 0.0..ms_max)
            .map_err(|e| e.to_string())?;
        times
            .configure_mesh()
            .x_desc("depth (bounces)")
            .y_desc("GPU ms per frame")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        for (f, color) in [(Fresnel::Schlick, BLUE), (Fresnel::Exact, RED)] {
            let e: Vec<(f64, f64)> =
                series(f, |r| r.image_error).into_iter().map(|(x, y)| (x, y.max(floor))).collect();
            errors
                .draw_series(LineSeries::new(e.clone(), color))
                .map_err(|e| e.to_string())?
                .label(f.to_string())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color));
            errors
                .draw_series(e.iter().map(|p| Circle::new(*p, 4, color.filled())))
                .map_err(|e| e.to_string())?;
            let t = series(f, |r| r.ms);
            times
                .draw_series(LineSeries::new(t.clone(), color))
                .map_err(|e| e.to_string())?
                .label(f.to_string())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color));
            times
                .draw_series(t.iter().map(|p| Circle::new(*p, 4, color.filled())))
                .map_err(|e| e.to_string())?;
        }
        errors
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 14))
            .background_style(WHITE)
            .border_style(BLACK.mix(0.3))
            .draw()
            .map_err(|e| e.to_string())?;
        times
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 14))
            .background_style(WHITE)
            .border_style(BLACK.mix(0.3))
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}
