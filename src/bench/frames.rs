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
use crate::stats::{median, percentile};

use super::significant;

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
    fn from_samples(samples: &[Duration]) -> Timing {
        Timing {
            frames: samples.len(),
            median: median(samples.iter().copied()).unwrap_or_default(),
            min: percentile(samples.iter().copied(), 0.0).unwrap_or_default(),
        }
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
        .collect::<Result<Vec<_>, RenderError>>()?;

    let mut rays_per_frame = 0;
    let cpu_samples: Vec<Duration> = (0..cpu_frames.max(1))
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
        gpu: Timing::from_samples(&gpu_samples),
        cpu: Timing::from_samples(&cpu_samples),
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
                "| {name} | {} | {:.2} | {:.2} | {} |",
                t.frames,
                t.ms(),
                t.min.as_secs_f64() * 1e3,
                significant(mrays(t), 3)
            )?;
        }
        writeln!(f)?;
        write!(f, "GPU is {:.1}x faster than the CPU reference.", self.cpu.ms() / self.gpu.ms())
    }
}
