//! `raysandbox bench passes`: a multipass shader's frame against the sum of its passes
//! drawn alone, headless, measured in one run: what the graph itself costs (its passes
//! one after another in one submit, the bind groups, the frame block) over the work of
//! its shaders.
//!
//! Every figure is a wall time of a submit and its wait, as the other benchmarks time
//! frames; a pass drawn alone pays that submit and wait once more than it does inside
//! the frame, so the report gives the cost of an empty submit beside the sums and takes
//! it off: overhead = frame − (sum of passes − (passes − 1) × empty submit).

use std::fmt;
use std::time::{Duration, Instant};

use crate::frame::{FrameParams, RenderError};
use crate::gpu::{Gpu, Offscreen};
use crate::keyboard::Keyboard;
use crate::multipass::runner::PassGraph;
use crate::passes::PassKind;
use crate::pipeline::DISPLAY_ENCODED_FORMAT;
use crate::stats::median;

/// The result of [`passes_bench`].
#[derive(Clone, Debug)]
pub struct PassesReport {
    pub adapter: String,
    pub size: [u32; 2],
    /// Rounds timed (after warm-up), each a frame, every pass alone and an empty submit.
    pub rounds: usize,
    /// Median milliseconds of a whole frame.
    pub frame_ms: f64,
    /// Median milliseconds of each pass drawn alone, in the order they run.
    pub passes_ms: Vec<(PassKind, f64)>,
    /// Median milliseconds of a submit of an empty command buffer and its wait.
    pub empty_ms: f64,
    /// Median milliseconds of a whole frame among as many drawn one after another (the
    /// rounds put the passes alone between frames: another state of the caches).
    pub in_a_row_ms: f64,
}

impl PassesReport {
    /// The sum of the passes alone.
    pub fn sum_ms(&self) -> f64 {
        self.passes_ms.iter().map(|(_, ms)| ms).sum()
    }

    /// The graph's own cost: the frame less its passes, each pass's extra submit taken off.
    pub fn overhead_ms(&self) -> f64 {
        let extra_submits = self.passes_ms.len().saturating_sub(1) as f64;
        self.frame_ms - (self.sum_ms() - extra_submits * self.empty_ms)
    }
}

impl fmt::Display for PassesReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [w, h] = self.size;
        writeln!(
            f,
            "{} passes at {w}x{h} on {}, medians of {} rounds:\n",
            self.passes_ms.len(),
            self.adapter,
            self.rounds
        )?;
        writeln!(f, "| drawn | ms |")?;
        writeln!(f, "|---|---:|")?;
        writeln!(f, "| the whole frame | {:.3} |", self.frame_ms)?;
        for (kind, ms) in &self.passes_ms {
            writeln!(f, "| {} alone | {ms:.3} |", kind.title())?;
        }
        writeln!(f, "| the passes alone, summed | {:.3} |", self.sum_ms())?;
        writeln!(f, "| an empty submit and its wait | {:.3} |", self.empty_ms)?;
        writeln!(f, "| the whole frame, frames in a row | {:.3} |", self.in_a_row_ms)?;
        writeln!(f)?;
        let overhead = self.overhead_ms();
        writeln!(
            f,
            "The graph's own cost: {overhead:.3} ms a frame ({:.1}% of the frame): the frame less the \
             passes alone, less the {} extra submits they paid.",
            100.0 * overhead / self.frame_ms.max(1e-9),
            self.passes_ms.len().saturating_sub(1)
        )
    }
}

/// Times `graph` at `size` over `rounds` rounds (after three frames of warm-up), the
/// frame, each pass alone and an empty submit taking turns within a round.
pub fn passes_bench(
    gpu: &Gpu,
    graph: &mut PassGraph,
    size: [u32; 2],
    rounds: usize,
) -> Result<PassesReport, RenderError> {
    let target = Offscreen::with_format(&gpu.device, size, DISPLAY_ENCODED_FORMAT)?;
    let scene = crate::loader::builtin();
    let first = FrameParams::new(&scene.camera, size)?;
    let keyboard = Keyboard::default();
    let submit = |record: &mut dyn FnMut(&mut wgpu::CommandEncoder)| -> Duration {
        let start = Instant::now();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        record(&mut encoder);
        gpu.queue.submit([encoder.finish()]);
        gpu.wait_idle();
        start.elapsed()
    };
    let kinds = graph.kinds();
    let (mut frames, mut empty) = (Vec::new(), Vec::new());
    let mut alone = vec![Vec::new(); kinds.len()];
    for round in 0..rounds.max(1) + 3 {
        let frame = crate::gpu::sequence_frame(&first, round as u32);
        let whole = submit(&mut |e| graph.encode(gpu, e, target.view(), &frame, &keyboard, None));
        let each: Vec<Duration> = (0..kinds.len())
            .map(|k| submit(&mut |e| graph.encode_one(gpu, e, target.view(), &frame, k)))
            .collect();
        let nothing = submit(&mut |_| {});
        if round >= 3 {
            frames.push(whole);
            for (samples, d) in alone.iter_mut().zip(each) {
                samples.push(d);
            }
            empty.push(nothing);
        }
    }
    let in_a_row: Vec<Duration> = (0..frames.len())
        .map(|k| {
            let frame = crate::gpu::sequence_frame(&first, (rounds + 3 + k) as u32);
            submit(&mut |e| graph.encode(gpu, e, target.view(), &frame, &keyboard, None))
        })
        .collect();
    let ms = |samples: &[Duration]| median(samples.iter().copied()).unwrap_or_default().as_secs_f64() * 1e3;
    Ok(PassesReport {
        adapter: gpu.adapter_summary(),
        size,
        rounds: frames.len(),
        frame_ms: ms(&frames),
        passes_ms: kinds.into_iter().zip(alone.iter().map(|s| ms(s))).collect(),
        empty_ms: ms(&empty),
        in_a_row_ms: ms(&in_a_row),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_overhead_takes_the_extra_submits_off() {
        let report = PassesReport {
            adapter: "a".into(),
            size: [2, 2],
            rounds: 1,
            frame_ms: 10.0,
            passes_ms: vec![(PassKind::BufferA, 4.0), (PassKind::Image, 5.0)],
            empty_ms: 0.5,
            in_a_row_ms: 9.0,
        };
        assert_eq!(report.sum_ms(), 9.0);
        assert_eq!(report.overhead_ms(), 10.0 - (9.0 - 0.5));
        let text = report.to_string();
        assert!(
            text.contains("| Buffer A alone | 4.000 |") && text.contains("1.500 ms a frame (15.0%"),
            "{text}"
        );
    }
}
