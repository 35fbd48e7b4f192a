//! `auto` against every explicit variant, from the rows of `bench accuracy`: for each
//! case, the variant `auto` picks for its scene and camera (sphere, triangle and offset;
//! the rows are all BVH), whether another variant is both clearly cheaper and more
//! accurate (then `auto` is off the cost–error Pareto front), and how its time compares
//! with the cheapest variant that meets the error budget.

use crate::accuracy::Accel;
use crate::auto::{AutoKnobs, GeometryFacts, decide};
use crate::fixtures::accuracy_cases;

use super::accuracy::AccuracyRow;

/// Frame times closer than this (relative) are within the noise of one round-robin run
/// on the shared machine: variants with the same arithmetic differ by up to ~10%.
pub const TIME_NOISE: f64 = 0.10;

/// Image errors closer than this are the same: the 8-bit rounding of the two images.
pub const IMAGE_ERROR_NOISE: f64 = 0.0005;

/// A variant meets the budget when it gets at most this share of pixels hit/miss wrong
/// (in percent: `crate::auto::BUDGET`) and its image error is within
/// [`IMAGE_ERROR_NOISE`] of the case's best (acne and cracks show there).
fn meets_budget(row: &AccuracyRow, best_image_error: f64) -> bool {
    row.hit_disagreement <= crate::auto::BUDGET * 100.0
        && row.image_error <= best_image_error + IMAGE_ERROR_NOISE
}

/// One case's verdict.
#[derive(Clone, Debug)]
pub struct AutoVerdict {
    pub case: &'static str,
    /// `auto`'s row.
    pub pick: AccuracyRow,
    /// A row clearly cheaper and more accurate than `auto`'s, if there is one.
    pub dominated_by: Option<AccuracyRow>,
    /// The cheapest row that meets the budget.
    pub cheapest_in_budget: Option<AccuracyRow>,
}

impl AutoVerdict {
    /// `auto`'s time over the cheapest in-budget variant's.
    pub fn time_ratio(&self) -> Option<f64> {
        self.cheapest_in_budget.as_ref().map(|c| self.pick.ms / c.ms)
    }
}

/// The verdicts for every case that has `auto`'s row among `rows`.
pub fn auto_verdicts(rows: &[AccuracyRow]) -> Vec<AutoVerdict> {
    let mut out = Vec::new();
    for case in accuracy_cases() {
        let scene = &case.scene;
        let auto = AutoKnobs::ALL.without(crate::accuracy::Knob::Accel);
        let given = crate::accuracy::Accuracy { accel: Accel::Bvh, samples: 1, ..scene.accuracy };
        let (picked, _) = decide(scene, &scene.camera, given, auto, &GeometryFacts::of(scene));
        let same_knobs = |r: &&AccuracyRow| {
            r.case == case.name
                && r.accuracy.samples == 1
                && (r.accuracy.sphere, r.accuracy.triangle, r.accuracy.offset)
                    == (picked.sphere, picked.triangle, picked.offset)
        };
        let Some(pick) = rows.iter().find(same_knobs).cloned() else { continue };
        let variants: Vec<&AccuracyRow> =
            rows.iter().filter(|r| r.case == case.name && r.accuracy.samples == 1).collect();
        let best = variants.iter().map(|r| r.image_error).fold(f64::INFINITY, f64::min);
        let dominated_by = variants
            .iter()
            .find(|r| {
                r.ms < pick.ms * (1.0 - TIME_NOISE)
                    && r.image_error < pick.image_error - IMAGE_ERROR_NOISE
                    && r.hit_disagreement <= pick.hit_disagreement
            })
            .map(|r| (*r).clone());
        let cheapest_in_budget = variants
            .iter()
            .filter(|r| meets_budget(r, best))
            .min_by(|a, b| a.ms.total_cmp(&b.ms))
            .map(|r| (*r).clone());
        out.push(AutoVerdict { case: case.name, pick, dominated_by, cheapest_in_budget });
    }
    out
}

/// The verdicts as a Markdown table.
pub fn auto_markdown(rows: &[AccuracyRow]) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "`auto` against every variant (sphere, triangle, offset; 1 spp, BVH): its pick, whether a \
         variant is more than {:.0}% cheaper and more accurate (off the Pareto front), and its \
         time against the cheapest variant within the budget (hit/miss wrong <= {:.1}%, image \
         error within {IMAGE_ERROR_NOISE} of the best).",
        TIME_NOISE * 100.0,
        crate::auto::BUDGET * 100.0
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "| scene | auto's pick | ms | hit/miss % | image error | on the Pareto front | cheapest in budget | auto / cheapest |"
    );
    let _ = writeln!(out, "|---|---|---:|---:|---:|---|---|---:|");
    for v in auto_verdicts(rows) {
        let a = v.pick.accuracy;
        let front = match &v.dominated_by {
            None => "yes".to_string(),
            Some(d) => format!("no: {} {} {}", d.accuracy.sphere, d.accuracy.triangle, d.accuracy.offset),
        };
        let (cheapest, ratio) = match (&v.cheapest_in_budget, v.time_ratio()) {
            (Some(c), Some(r)) => (
                format!(
                    "{} {} {} ({:.2} ms)",
                    c.accuracy.sphere, c.accuracy.triangle, c.accuracy.offset, c.ms
                ),
                format!("{r:.2}"),
            ),
            _ => ("none".to_string(), "-".to_string()),
        };
        let _ = writeln!(
            out,
            "| {} | {} {} {} | {:.2} | {:.3} | {:.4} | {front} | {cheapest} | {ratio} |",
            v.case, a.sphere, a.triangle, a.offset, v.pick.ms, v.pick.hit_disagreement, v.pick.image_error
        );
    }
    out
}
