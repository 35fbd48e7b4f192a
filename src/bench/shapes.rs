//! `raysandbox bench shapes` (and the shapes section of `bench accuracy`): every quadric
//! and torus form on [`crate::fixtures::shape_cases`], its GPU time beside its error
//! against the f64 reference's roots (the robust forms in f64), docs/design.md §17.

use super::accuracy::{AccuracyRow, measure_case};
use crate::accuracy::{Accuracy, QuadricForm, TorusForm};
use crate::fixtures::{REFERENCE_ACCURACY, shape_cases};
use crate::gpu::Gpu;
use crate::renderer::RenderError;

/// Every quadric form with every torus form, the other knobs the reference's.
pub fn shape_variants() -> Vec<Accuracy> {
    let mut out = Vec::new();
    for quadric in QuadricForm::ALL {
        for torus in TorusForm::ALL {
            out.push(Accuracy { quadric, torus, ..REFERENCE_ACCURACY });
        }
    }
    out
}

/// Measures every shape variant on every shape case.
pub fn shape_bench(gpu: &Gpu, frames: usize) -> Result<Vec<AccuracyRow>, RenderError> {
    let mut rows = Vec::new();
    for case in shape_cases() {
        rows.extend(measure_case(gpu, &case, &shape_variants(), frames)?);
    }
    Ok(rows)
}

/// The rows as a Markdown table: the forms, the frame time, the hit/miss pixels and the
/// distance error against the f64 roots, the image error.
pub fn shapes_markdown(rows: &[AccuracyRow], adapter: &str) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Quadric and torus forms on {adapter}, against the f64 reference ({REFERENCE_ACCURACY}): \
         median GPU frame time, the share of pixels whose hit or miss differs from the \
         reference (the GPU's and the exactly rounded f32 CPU mode's), |Δt|/t of the camera \
         rays both hit, and the mean image error."
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "| scene | quadric | torus | ms/frame | hit/miss wrong % | f32 CPU hit/miss wrong % | median dt/t | max dt/t | image error |"
    );
    let _ = writeln!(out, "|---|---|---|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.2} | {:.3} | {:.3} | {:.1e} | {:.1e} | {:.4} |",
            r.case,
            r.accuracy.quadric,
            r.accuracy.torus,
            r.ms,
            r.hit_disagreement,
            r.cpu_f32_hit_disagreement,
            r.dt_median,
            r.dt_max,
            r.image_error
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_variants_cover_every_form_and_keep_the_other_knobs() {
        let variants = shape_variants();
        assert_eq!(variants.len(), QuadricForm::ALL.len() * TorusForm::ALL.len());
        for quadric in QuadricForm::ALL {
            for torus in TorusForm::ALL {
                assert!(variants.iter().any(|v| (v.quadric, v.torus) == (quadric, torus)));
            }
        }
        assert!(variants.iter().all(|v| Accuracy {
            quadric: v.quadric,
            torus: v.torus,
            ..REFERENCE_ACCURACY
        } == *v));
    }

    #[test]
    fn the_table_has_a_row_per_measurement() {
        let row = AccuracyRow {
            case: "torus at 1e4, edge-on",
            accuracy: Accuracy { torus: TorusForm::Closed, ..REFERENCE_ACCURACY },
            ms: 1.5,
            mrays: 0.0,
            hit_disagreement: 39.58,
            cpu_f32_hit_disagreement: 39.58,
            dt_median: 0.0,
            dt_max: 0.0,
            image_error: 0.2,
        };
        let table = shapes_markdown(&[row], "lavapipe");
        assert!(
            table.contains("| torus at 1e4, edge-on | stable | closed | 1.50 | 39.580 | 39.580 |"),
            "{table}"
        );
        assert_eq!(table.lines().filter(|l| l.starts_with("| torus")).count(), 1);
    }
}
