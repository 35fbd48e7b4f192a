//! `raysandbox bench`: the benchmarks behind the command line.
//!
//! - [`frames`]: milliseconds per frame and rays per second of the GPU renderer and of
//!   the f64 CPU reference, side by side, measured in one run on the same scene;
//! - [`accuracy`]: every accuracy variant on the scenes of [`crate::fixtures`], time
//!   and error against the f64 reference side by side;
//! - [`accuracy_report`]: that benchmark's Markdown table, CSV and plot.
//!
//! The viewer's own benchmarks (`bench viewer`, `bench reload`) drive the window and
//! live with it. Every benchmark takes its medians and percentiles from
//! [`crate::stats`].

pub mod accuracy;
pub mod accuracy_report;
pub mod frames;

pub use accuracy::{AccuracyRow, REFERENCE_SAMPLES, SAMPLE_VARIANTS, accuracy_bench, all_variants};
pub use accuracy_report::{accuracy_csv, accuracy_markdown, accuracy_plot, accuracy_targets};
pub use frames::{FrameReport, Timing, frame_bench};
