//! The report of `raysandbox bench accuracy`: the rows of
//! [`super::accuracy::accuracy_bench`] as a Markdown table (with the costs and gains the
//! knobs are meant to stay within), as CSV, and as a time-against-error plot.

use crate::accuracy::{Accuracy, SphereForm, TriangleForm};
use crate::fixtures::REFERENCE_ACCURACY;

use super::accuracy::{AccuracyRow, REFERENCE_SAMPLES, SAMPLE_VARIANTS, all_variants};
use super::significant;

/// The rows as a Markdown table, with [`accuracy_targets`] below it.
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
            "| {} | {} | {} | {} | {} | {:.2} | {} | {:.3} | {:.3} | {:.1e} | {:.1e} | {:.4} |",
            r.case,
            r.accuracy.sphere,
            r.accuracy.triangle,
            r.accuracy.offset,
            r.accuracy.samples,
            r.ms,
            significant(r.mrays, 3),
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

/// What the robust variants cost and buy, computed from the rows, each next to the bound
/// the project holds it to: the stable sphere form and the watertight triangle test cost
/// little time on the default scene, and the stable form makes far fewer hit/miss
/// mistakes on a distant sphere.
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

/// A PNG scatter plot, one numbered point per variant (the legend names them): its cost relative to the
/// lecture/Cramer/fixed baseline (the mean over scenes of its time over the baseline's,
/// so no scene dominates) against its mean image error (both log scale): the error that
/// every knob moves, hit/miss mistakes, cracks and acne as well as sampling.
pub fn accuracy_plot(rows: &[AccuracyRow], path: &std::path::Path) -> Result<(), String> {
    use plotters::prelude::*;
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
    super::shared::png(path, (1040, 640), |root| {
        // Points carry numbers, the legend on the right their variants: variants of
        // nearly equal time and error sit on top of each other, where names would not
        // be readable.
        let (plot, legend) = root.split_horizontally(760);
        let x_max = points.iter().map(|p| p.0).fold(0.0, f64::max) * 1.3;
        let x_min = points.iter().map(|p| p.0).fold(f64::MAX, f64::min) * 0.9;
        let y_max = points.iter().map(|p| p.1).fold(1e-4, f64::max) * 3.0;
        let y_min = points.iter().map(|p| p.1).fold(1.0, f64::min) / 3.0;
        let mut chart = ChartBuilder::on(&plot)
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
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(points.iter().enumerate().map(|(k, (x, y, _))| {
                // Staggered numbers, so that coinciding points stay tellable apart.
                let (dx, dy) = (7 + 16 * (k as i32 % 3), -18 + 12 * (k as i32 / 3 % 2));
                EmptyElement::at((*x, *y))
                    + Circle::new((0, 0), 5, BLUE.filled())
                    + Text::new(format!("{}", k + 1), (dx, dy), ("sans-serif", 14))
            }))
            .map_err(|e| e.to_string())?;
        for (k, (_, _, label)) in points.iter().enumerate() {
            legend
                .draw(&Text::new(
                    format!("{:>2}  {label}", k + 1),
                    (10, 70 + 22 * k as i32),
                    ("sans-serif", 15),
                ))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

fn short(t: TriangleForm) -> &'static str {
    match t {
        TriangleForm::Cramer => "cramer",
        TriangleForm::MollerTrumbore => "mt",
        TriangleForm::Watertight => "watertight",
    }
}
