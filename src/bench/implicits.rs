//! The implicit root finders of `raysandbox bench shapes` (and of `bench accuracy`):
//! every method at a few step counts on [`crate::fixtures_implicit::implicit_cases`],
//! its GPU time beside its error against the f64 reference's roots, and the gradient
//! step on the far ball (docs/design.md §17.6).

use super::accuracy::{AccuracyRow, measure_case};
use crate::accuracy::{Accuracy, GradientStep, ImplicitMethod};
use crate::fixtures::REFERENCE_ACCURACY;
use crate::fixtures_implicit::implicit_cases;
use crate::gpu::Gpu;
use crate::renderer::RenderError;

/// The step counts measured.
pub const IMPLICIT_STEPS: [u32; 3] = [16, 64, 256];

/// Every method at every step count, the gradient step scale-aware; on the far ball
/// both gradient steps (bisection, 64 steps) instead.
pub fn implicit_variants(case: &str) -> Vec<Accuracy> {
    if case == "ball at 1e5" {
        return GradientStep::ALL
            .map(|gradient| Accuracy {
                implicit: ImplicitMethod::Bisection,
                steps: 64,
                gradient,
                ..REFERENCE_ACCURACY
            })
            .to_vec();
    }
    let mut out = Vec::new();
    for implicit in ImplicitMethod::ALL {
        for steps in IMPLICIT_STEPS {
            out.push(Accuracy { implicit, steps, ..REFERENCE_ACCURACY });
        }
    }
    out
}

/// Measures every variant on every case.
pub fn implicit_bench(gpu: &Gpu, frames: usize) -> Result<Vec<AccuracyRow>, RenderError> {
    let mut rows = Vec::new();
    for case in implicit_cases() {
        rows.extend(measure_case(gpu, &case, &implicit_variants(case.name), frames)?);
    }
    Ok(rows)
}

/// The rows as a Markdown table.
pub fn implicits_markdown(rows: &[AccuracyRow], adapter: &str) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "The root finders of the scene's own implicit functions on {adapter}, against the f64 \
         reference's roots (its interpreter, a bracketed search to the last bit): median GPU \
         frame time, the share of pixels whose hit or miss differs from the reference, |Δt|/t \
         of the camera rays both hit, and the mean image error."
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "| scene | method | steps | gradient | ms/frame | hit/miss wrong % | median dt/t | max dt/t | image error |"
    );
    let _ = writeln!(out, "|---|---|---:|---|---:|---:|---:|---:|---:|");
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {:.2} | {:.3} | {:.1e} | {:.1e} | {:.4} |",
            r.case,
            r.accuracy.implicit,
            r.accuracy.steps,
            r.accuracy.gradient,
            r.ms,
            r.hit_disagreement,
            r.dt_median,
            r.dt_max,
            r.image_error
        );
    }
    out
}

/// A PNG plot of the trade per scene: frame time against the share of pixels wrong,
/// one line per method through its step counts.
pub fn implicits_plot(rows: &[AccuracyRow], path: &std::path::Path) -> Result<(), String> {
    use plotters::prelude::*;
    let cases: Vec<&str> = {
        let mut names: Vec<&str> = rows.iter().map(|r| r.case).collect();
        names.dedup();
        names.into_iter().filter(|c| *c != "ball at 1e5").collect()
    };
    let colours = [BLUE, RED, GREEN, MAGENTA];
    super::shared::png(path, (1200, 420), |root| {
        let panels = root.split_evenly((1, cases.len().max(1)));
        for (panel, case) in panels.iter().zip(&cases) {
            let mine: Vec<&AccuracyRow> = rows.iter().filter(|r| r.case == *case).collect();
            let x_max = mine.iter().map(|r| r.ms).fold(0.0, f64::max) * 1.2 + 1e-3;
            let y_max = mine.iter().map(|r| r.hit_disagreement).fold(0.0, f64::max).max(0.1) * 1.2;
            let mut chart = ChartBuilder::on(panel)
                .caption(*case, ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..x_max, 0.0..y_max)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc("ms/frame")
                .y_desc("hit/miss wrong %")
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| e.to_string())?;
            for (method, colour) in ImplicitMethod::ALL.into_iter().zip(colours) {
                let points: Vec<(f64, f64)> = mine
                    .iter()
                    .filter(|r| r.accuracy.implicit == method)
                    .map(|r| (r.ms, r.hit_disagreement))
                    .collect();
                chart
                    .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label(method.to_string())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                    });
                chart
                    .draw_series(points.into_iter().map(|p| Circle::new(p, 3, colour.filled())))
                    .map_err(|e| e.to_string())?;
            }
            chart
                .configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE)
                .label_font(("sans-serif", 12))
                .draw()
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_variants_cover_every_method_and_step_count_and_the_far_ball_both_gradients() {
        let variants = implicit_variants("blob");
        assert_eq!(variants.len(), ImplicitMethod::ALL.len() * IMPLICIT_STEPS.len());
        for method in ImplicitMethod::ALL {
            for steps in IMPLICIT_STEPS {
                assert!(variants.iter().any(|v| (v.implicit, v.steps) == (method, steps)));
            }
        }
        let far = implicit_variants("ball at 1e5");
        assert_eq!(far.iter().map(|v| v.gradient).collect::<Vec<_>>(), GradientStep::ALL);
    }
}
