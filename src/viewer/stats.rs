//! Frame statistics for the panel's status lines, and the GPU timer that measures the
//! trace pass with timestamp queries.

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use raysandbox::gpu::Gpu;

/// Frame statistics for the status section.
#[derive(Default)]
pub struct Stats {
    frame_starts: VecDeque<Instant>,
    /// CPU time of the last frame, in milliseconds.
    pub cpu_ms: f64,
    pub traces: u64,
    pub frames: u64,
    pub trace_size: [u32; 2],
}

impl Stats {
    /// Records a frame that started at `start` (and traced, if `trace` is its size).
    pub fn frame_done(&mut self, start: Instant, trace: Option<[u32; 2]>) {
        self.frames += 1;
        self.frame_starts.push_back(start);
        while self.frame_starts.len() > 60 {
            self.frame_starts.pop_front();
        }
        self.cpu_ms = start.elapsed().as_secs_f64() * 1e3;
        if let Some(size) = trace {
            self.traces += 1;
            self.trace_size = size;
        }
    }

    /// Frames per second over the second before the latest frame: the viewer draws only
    /// on change, so an average over idle time would mean nothing.
    pub fn fps(&self) -> Option<f64> {
        let last = *self.frame_starts.back()?;
        let recent = self.frame_starts.iter().filter(|t| last.duration_since(**t) < Duration::from_secs(1));
        let (count, first) = recent.fold((0, last), |(n, first), t| (n + 1, first.min(*t)));
        let span = last.duration_since(first).as_secs_f64();
        (count > 1 && span > 0.0).then(|| (count - 1) as f64 / span)
    }
}

/// Where the CPU time of one window frame went, in milliseconds: each stage from the
/// end of the one before. The GPU's own time is not in here: it is the trace timer's,
/// and a benchmark that waits for the GPU measures the rest.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct FrameStages {
    /// egui: input, the panel's layout, applying what it asked, tessellation.
    pub panel: f64,
    /// Waiting for the surface's next texture.
    pub acquire: f64,
    /// Recording the trace (if any) and the compositing into the command encoder.
    pub record: f64,
    /// Submitting the command buffers.
    pub submit: f64,
    /// Presenting the surface texture.
    pub present: f64,
}

/// Measures the stages of a frame as it runs.
pub struct Laps {
    last: Instant,
    pub stages: FrameStages,
}

impl Laps {
    pub fn start() -> Laps {
        Laps { last: Instant::now(), stages: FrameStages::default() }
    }

    /// Milliseconds since the previous lap (or the start), and starts the next.
    pub fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let ms = (now - self.last).as_secs_f64() * 1e3;
        self.last = now;
        ms
    }
}

/// How often the trace is timed: resolving, copying and mapping the queries every frame
/// would cost more than the status line is worth.
const TIMING_INTERVAL: Duration = Duration::from_millis(250);

/// GPU time of the trace pass, read back from timestamp queries a frame or more later.
pub struct GpuTimer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f32,
    /// Nanoseconds of the last trace, as f64 bits; 0 until one was read.
    last_ns: Arc<AtomicU64>,
    /// Set while `readback` is mapped or being mapped.
    busy: Arc<AtomicBool>,
    /// When the last timed trace was recorded.
    last_timed: Option<Instant>,
    /// Whether the trace being recorded is timed.
    timing: bool,
}

impl GpuTimer {
    /// A timer, where the adapter has timestamp queries.
    pub fn new(gpu: &Gpu) -> Option<GpuTimer> {
        if !gpu.device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let queries = gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("trace timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let buffer = |label, usage| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(GpuTimer {
            queries,
            resolve: buffer(
                "trace timestamps resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "trace timestamps readback",
                wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            ),
            period_ns: gpu.queue.get_timestamp_period(),
            last_ns: Arc::new(AtomicU64::new(0)),
            busy: Arc::new(AtomicBool::new(false)),
            last_timed: None,
            timing: false,
        })
    }

    /// Milliseconds of the last timed trace, once one has been read.
    pub fn ms(&self) -> Option<f64> {
        let ns = f64::from_bits(self.last_ns.load(Ordering::Relaxed));
        (ns > 0.0).then_some(ns / 1e6)
    }

    /// For a trace about to be recorded: the timestamp writes, if this one is timed
    /// (the previous reading is done and [`TIMING_INTERVAL`] has passed).
    pub fn begin(&mut self) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.timing = !self.busy.load(Ordering::Acquire)
            && self.last_timed.is_none_or(|at| at.elapsed() > TIMING_INTERVAL);
        if !self.timing {
            return None;
        }
        self.last_timed = Some(Instant::now());
        Some(wgpu::RenderPassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        })
    }

    /// After the timed pass: copies the queries where they can be read.
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        if self.timing {
            encoder.resolve_query_set(&self.queries, 0..2, &self.resolve, 0);
            encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, 16);
        }
    }

    /// After the submit that resolved the queries: map and read them when ready.
    pub fn submitted(&mut self) {
        if !std::mem::take(&mut self.timing) {
            return;
        }
        self.busy.store(true, Ordering::Release);
        let readback = self.readback.clone();
        let (last_ns, busy, period) = (self.last_ns.clone(), self.busy.clone(), self.period_ns);
        self.readback.slice(..).map_async(wgpu::MapMode::Read, move |result| {
            if result.is_ok() {
                if let Ok(view) = readback.slice(..).get_mapped_range() {
                    let ticks: [u64; 2] = bytemuck::pod_read_unaligned(&view[..16]);
                    let ns = ticks[1].saturating_sub(ticks[0]) as f64 * f64::from(period);
                    last_ns.store(ns.to_bits(), Ordering::Relaxed);
                }
                readback.unmap();
            }
            busy.store(false, Ordering::Release);
        });
    }
}
