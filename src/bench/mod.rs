//! `raysandbox bench`: the benchmarks behind the command line.
//!
//! - [`frames`]: milliseconds per frame and rays per second of the GPU renderer and of
//!   the f64 CPU reference, side by side, measured in one run on the same scene;
//! - [`accuracy`]: every accuracy variant on the scenes of [`crate::fixtures`], time
//!   and error against the f64 reference side by side;
//! - [`accuracy_report`]: that benchmark's Markdown table, CSV and plot;
//! - [`auto_report`]: `auto`'s pick per case against every explicit variant;
//! - [`convergence`]: progressive accumulation's error against the number of frames;
//! - [`bounces`]: the Whitted showcase's time and error against depth and Fresnel;
//! - [`shapes`], [`implicits`]: the quadric and torus forms, and the root finders of the
//!   scene's own implicit functions, against the f64 roots;
//! - [`scale`], [`shape_scale`]: frame time, build time and memory against the triangle
//!   count, and frame time against the count of analytic shapes, brute force against the
//!   BVH;
//! - [`specialise`]: pipelines specialised for the scene against the generic one;
//! - [`passes`]: a multipass shader's frame against its passes drawn alone;
//! - [`record`]: `raysandbox record`'s frames per second per output, drawing against
//!   encoding;
//! - [`sweeps`]: each fast variant's error against the fact that drives it, behind
//!   `auto`'s thresholds;
//! - `shared`: what they share: the PNG canvas of every plot and frame times taken in
//!   turns. (The Markdown reports are written by `src/cli.rs`'s `write_report`.)
//!
//! The viewer's own benchmarks (`bench viewer`, `bench reload`) drive the window and
//! live with it. Every benchmark takes its medians and percentiles from
//! [`crate::stats`].

pub mod accuracy;
pub mod accuracy_report;
pub mod auto_report;
pub mod bounces;
pub mod convergence;
pub mod frames;
pub mod implicits;
pub mod limit;
pub mod loads;
pub mod passes;
pub mod record;
pub mod scale;
pub mod shape_scale;
pub mod shapes;
mod shared;
pub mod specialise;
pub mod startup;
pub mod sweeps;
pub mod walk;

pub use accuracy::{AccuracyRow, REFERENCE_SAMPLES, SAMPLE_VARIANTS, accuracy_bench, all_variants};
pub use accuracy_report::{accuracy_csv, accuracy_markdown, accuracy_plot, accuracy_targets};
pub use bounces::{BounceRow, bounce_bench, bounce_markdown, bounce_plot};
pub use convergence::{
    ConvergenceRow, ConvergenceSeries, convergence_bench, convergence_markdown, convergence_plot,
};
pub use frames::{FrameReport, Timing, frame_bench};
pub use implicits::{implicit_bench, implicits_markdown, implicits_plot};
pub use scale::{ScaleRow, scale_bench, scale_csv, scale_markdown, scale_plot};
pub use shape_scale::{ShapeScaleRow, shape_scale_bench, shape_scale_markdown};
pub use shapes::{shape_bench, shape_variants, shapes_markdown};
pub use shared::{publish, write_report};
pub use specialise::{SpecialiseRow, specialise_bench, specialise_markdown};
pub use walk::{WalkRow, walk_bench, walk_markdown};

/// `x` with `digits` significant figures, for report tables: rates that span orders of
/// magnitude (0.0412 and 27.7 Mrays/s) keep their precision, where a fixed number of
/// decimals would print the small ones as 0.0. Integer digits are never dropped (27712
/// stays 27712); zero, NaN and infinities print as Rust prints them.
pub fn significant(x: f64, digits: u32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = digits.max(1) as usize;
    // Scientific notation rounds to the figures asked for, including across a power of
    // ten (9.996 becomes 1.00e1); its exponent then says how many decimals those are.
    let scientific = format!("{x:.*e}", digits - 1);
    let exponent: i64 = scientific.rsplit_once('e').and_then(|(_, e)| e.parse().ok()).unwrap_or(0);
    let decimals = (digits as i64 - 1 - exponent).max(0) as usize;
    if decimals == 0 {
        return format!("{x:.0}");
    }
    let rounded: f64 = scientific.parse().unwrap_or(x);
    format!("{rounded:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::significant;

    #[test]
    fn significant_keeps_small_rates_visible() {
        assert_eq!(significant(0.041_234, 3), "0.0412");
        assert_eq!(significant(0.000_123_4, 3), "0.000123");
        assert_eq!(significant(27.74, 3), "27.7");
        assert_eq!(significant(1.0, 3), "1.00");
        assert_eq!(significant(123.4, 3), "123");
        assert_eq!(significant(27_712.3, 3), "27712");
        assert_eq!(significant(-0.5, 2), "-0.50");
    }

    #[test]
    fn significant_rounds_across_a_power_of_ten() {
        // 0.09996 rounds up to 0.1000, which is shown with 3 figures, not 4.
        assert_eq!(significant(0.099_96, 3), "0.100");
        assert_eq!(significant(9.996, 3), "10.0");
    }

    #[test]
    fn significant_passes_zero_and_non_finite_through() {
        assert_eq!(significant(0.0, 3), "0");
        assert_eq!(significant(f64::NAN, 3), "NaN");
        assert_eq!(significant(f64::INFINITY, 3), "inf");
    }
}
