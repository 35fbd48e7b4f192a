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

/// Timestamp slots: the trace, or the passes of a multipass shader, one each.
const SLOTS: usize = 5;

/// GPU time of the trace pass (or of each pass of a multipass shader), read back from
/// timestamp queries a frame or more later.
pub struct GpuTimer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f32,
    /// Nanoseconds of each slot in the last reading, then of them all, as f64 bits; 0
    /// until one was read.
    last_ns: Arc<[AtomicU64; SLOTS + 1]>,
    /// Set while `readback` is mapped or being mapped.
    busy: Arc<AtomicBool>,
    /// When the last timed trace was recorded.
    last_timed: Option<Instant>,
    /// Whether the trace being recorded is timed.
    timing: bool,
    /// The slots of the trace being timed: 1, or a multipass frame's passes.
    passes: usize,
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
            count: 2 * SLOTS as u32,
        });
        let buffer = |label, usage| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16 * SLOTS as u64,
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
            last_ns: Arc::new(std::array::from_fn(|_| AtomicU64::new(0))),
            busy: Arc::new(AtomicBool::new(false)),
            last_timed: None,
            timing: false,
            passes: 0,
        })
    }

    /// Milliseconds of the last timed trace (a multipass frame's passes together), once
    /// one has been read.
    pub fn ms(&self) -> Option<f64> {
        self.slot_ms(SLOTS)
    }

    /// Milliseconds of pass `k` (in the order they run) of the last timed multipass frame.
    pub fn pass_ms(&self, k: usize) -> Option<f64> {
        (k < SLOTS).then(|| self.slot_ms(k)).flatten()
    }

    fn slot_ms(&self, slot: usize) -> Option<f64> {
        let ns = f64::from_bits(self.last_ns[slot].load(Ordering::Relaxed));
        (ns > 0.0).then_some(ns / 1e6)
    }

    /// Whether this trace is timed: the previous reading is done and [`TIMING_INTERVAL`]
    /// has passed.
    fn start(&mut self, passes: usize) -> bool {
        self.timing = !self.busy.load(Ordering::Acquire)
            && self.last_timed.is_none_or(|at| at.elapsed() > TIMING_INTERVAL);
        if self.timing {
            self.last_timed = Some(Instant::now());
            self.passes = passes;
        }
        self.timing
    }

    /// For a trace about to be recorded: the timestamp writes, if this one is timed.
    pub fn begin(&mut self) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        if !self.start(1) {
            return None;
        }
        Some(wgpu::RenderPassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        })
    }

    /// For a multipass frame of `passes` passes about to be recorded: the query set
    /// whose slot `k` pass `k` writes (indices `2k`, `2k + 1`), if it is timed.
    pub fn begin_passes(&mut self, passes: usize) -> Option<&wgpu::QuerySet> {
        (passes <= SLOTS && self.start(passes)).then_some(&self.queries)
    }

    /// After the timed pass: copies the queries where they can be read.
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        if self.timing {
            // Only the slots written: resolving one never written is undefined.
            encoder.resolve_query_set(&self.queries, 0..2 * self.passes as u32, &self.resolve, 0);
            encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, 16 * SLOTS as u64);
        }
    }

    /// After the submit that resolved the queries: map and read them when ready.
    pub fn submitted(&mut self) {
        if !std::mem::take(&mut self.timing) {
            return;
        }
        self.busy.store(true, Ordering::Release);
        let readback = self.readback.clone();
        let (last_ns, busy, period, passes) =
            (self.last_ns.clone(), self.busy.clone(), self.period_ns, self.passes);
        self.readback.slice(..).map_async(wgpu::MapMode::Read, move |result| {
            if result.is_ok() {
                if let Ok(view) = readback.slice(..).get_mapped_range() {
                    let ticks: [u64; 2 * SLOTS] = bytemuck::pod_read_unaligned(&view[..16 * SLOTS]);
                    let ns = |slot: usize| {
                        ticks[2 * slot + 1].saturating_sub(ticks[2 * slot]) as f64 * f64::from(period)
                    };
                    let each: Vec<f64> = (0..passes).map(ns).collect();
                    for (k, ns) in each.iter().enumerate() {
                        last_ns[k].store(ns.to_bits(), Ordering::Relaxed);
                    }
                    last_ns[SLOTS].store(each.iter().sum::<f64>().to_bits(), Ordering::Relaxed);
                }
                readback.unmap();
            }
            busy.store(false, Ordering::Release);
        });
    }
}

/// Primary rays of a trace of `size` at `samples` per pixel.
pub fn primary_rays(size: [u32; 2], samples: u32) -> u64 {
    u64::from(size[0]) * u64::from(size[1]) * u64::from(samples)
}

/// Millions of rays a second: `rays` in `ms` milliseconds.
pub fn mrays_per_s(rays: u64, ms: f64) -> f64 {
    rays as f64 / (ms * 1e3)
}
