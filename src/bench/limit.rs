//! `raysandbox bench limit`: how close the tracer runs to what this adapter can do. The
//! peak rate of ray-box and ray-triangle tests comes from a shader that tests one ray
//! against registers in a loop (shaders/limit.wgsl), coherent and incoherent, timed at
//! two loop lengths so that the fixed cost of a frame cancels. The tracer's achieved
//! rate is the tests its frame makes, counted by the reference's twin of the walk
//! (src/reference/counters.rs), over the GPU's time for that frame.

use std::fmt::Write as _;
use std::time::Instant;

use crate::bench::scale::{SCALE_SIZE, time_frames};
use crate::frame::FrameParams;
use crate::gpu::{Gpu, Offscreen};
use crate::reference::counters::{TestCounts, counting};
use crate::renderer::RenderError;
use crate::scene::Scene;

/// Tests a pixel makes in the long and the short run of the peak shader.
const LONG: u32 = 512;
const SHORT: u32 = 64;

/// The peak rates, in tests a second.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Peak {
    pub box_coherent: f64,
    pub box_incoherent: f64,
    pub triangle_coherent: f64,
    pub triangle_incoherent: f64,
}

/// The tracer on one scene.
#[derive(Clone, Debug)]
pub struct Achieved {
    pub case: &'static str,
    /// GPU milliseconds a frame (median).
    pub ms: f64,
    pub counts: TestCounts,
}

impl Achieved {
    fn rate(&self, tests: u64) -> f64 {
        tests as f64 / (self.ms * 1e-3)
    }
}

/// Milliseconds of one frame of the peak shader at [`SCALE_SIZE`] (median of `frames`).
fn peak_ms(gpu: &Gpu, target: &Offscreen, test: u32, coherent: bool, iterations: u32, frames: usize) -> f64 {
    let module = gpu.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("limit.wgsl"),
        source: wgpu::ShaderSource::Wgsl(crate::builtin_shaders::text(
            "limit.wgsl",
            include_str!("../../shaders/limit.wgsl"),
        )),
    });
    let layout = gpu.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("limit layout"),
        bind_group_layouts: &[],
        immediate_size: 0,
    });
    let constants = [
        ("ITERATIONS", f64::from(iterations)),
        ("TEST", f64::from(test)),
        ("COHERENT", f64::from(u8::from(coherent))),
    ];
    let pipeline = crate::pipeline::fullscreen_pipeline(
        &gpu.device,
        "limit",
        &module,
        &layout,
        target.format(),
        &constants,
    );
    time_fullscreen(gpu, target, &pipeline, None, frames)
}

/// The median milliseconds of `frames` draws of `pipeline`'s fullscreen triangle into
/// `target` (after one that pays for the driver's compile), with `bind_group` at group 0.
pub(super) fn time_fullscreen(
    gpu: &Gpu,
    target: &Offscreen,
    pipeline: &wgpu::RenderPipeline,
    bind_group: Option<&wgpu::BindGroup>,
    frames: usize,
) -> f64 {
    let draw = || {
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("limit") });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("limit"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target.view(),
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            if let Some(group) = bind_group {
                pass.set_bind_group(0, group, &[]);
            }
            pass.draw(0..3, 0..1);
        }
        gpu.queue.submit([encoder.finish()]);
        let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
    };
    draw();
    let mut times: Vec<f64> = (0..frames.max(1))
        .map(|_| {
            let start = Instant::now();
            draw();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// The peak rates: pixels × (LONG − SHORT) tests over the difference of the two runs.
pub fn peak(gpu: &Gpu, frames: usize) -> Result<Peak, RenderError> {
    let target = Offscreen::new(&gpu.device, SCALE_SIZE)?;
    let pixels = f64::from(SCALE_SIZE[0]) * f64::from(SCALE_SIZE[1]);
    let rate = |test, coherent| {
        let long = peak_ms(gpu, &target, test, coherent, LONG, frames);
        let short = peak_ms(gpu, &target, test, coherent, SHORT, frames);
        pixels * f64::from(LONG - SHORT) / ((long - short).max(1e-6) * 1e-3)
    };
    Ok(Peak {
        box_coherent: rate(0, true),
        box_incoherent: rate(0, false),
        triangle_coherent: rate(1, true),
        triangle_incoherent: rate(1, false),
    })
}

/// The tracer on `scene` at [`SCALE_SIZE`]: its GPU frame time and the tests the
/// reference's walk counts for the same frame.
pub fn achieved(
    gpu: &Gpu,
    case: &'static str,
    scene: &Scene,
    frames: usize,
) -> Result<Achieved, RenderError> {
    let (ms, _) = time_frames(gpu, scene, frames)?;
    let frame = FrameParams::new(&scene.camera, SCALE_SIZE)?;
    let (_, counts) = counting(|| crate::reference::render(scene, &frame));
    log::info!("bench limit: {case}: {ms:.1} ms, {counts:?}");
    Ok(Achieved { case, ms, counts })
}

/// The peak and the tracer's rates as Markdown.
pub fn limit_markdown(peak: &Peak, rows: &[Achieved], adapter: &str) -> String {
    let m = |rate: f64| rate / 1e6;
    let [w, h] = SCALE_SIZE;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Peak test rates on {adapter} at {w}x{h} (shaders/limit.wgsl: one ray tested against a box \
         or a triangle in registers, {SHORT} and {LONG} times a pixel, the difference timed): \
         millions of tests a second."
    );
    let _ = writeln!(out);
    let _ = writeln!(out, "| test | coherent rays | incoherent rays |");
    let _ = writeln!(out, "|---|---:|---:|");
    let _ = writeln!(out, "| ray-box (slab) | {:.0} | {:.0} |", m(peak.box_coherent), m(peak.box_incoherent));
    let _ = writeln!(
        out,
        "| ray-triangle (Möller–Trumbore) | {:.0} | {:.0} |",
        m(peak.triangle_coherent),
        m(peak.triangle_incoherent)
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "The tracer's achieved rates: the box and primitive tests of a frame (primary, shadow and \
         bounce rays, counted by the reference's twin of the walk) over its GPU time, and the \
         fraction of the coherent peak."
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "| scene | ms/frame | rays walked | box tests | primitive tests | M box tests a second | of peak | M primitive tests a second | of triangle peak |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let (boxes, prims) = (r.rate(r.counts.boxes), r.rate(r.counts.primitives));
        let _ = writeln!(
            out,
            "| {} | {:.1} | {} | {} | {} | {:.1} | {:.1}% | {:.1} | {:.1}% |",
            r.case,
            r.ms,
            r.counts.rays,
            r.counts.boxes,
            r.counts.primitives,
            m(boxes),
            100.0 * boxes / peak.box_coherent,
            m(prims),
            100.0 * prims / peak.triangle_coherent
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fraction_is_the_achieved_rate_over_the_peak() {
        let peak =
            Peak { box_coherent: 1e9, box_incoherent: 5e8, triangle_coherent: 2e8, triangle_incoherent: 1e8 };
        let counts = TestCounts { rays: 10, boxes: 10_000_000, primitives: 2_000_000 };
        let row = Achieved { case: "c", ms: 100.0, counts };
        let table = limit_markdown(&peak, &[row], "lavapipe");
        // 1e7 box tests in 0.1 s: 100 M/s, 10% of 1000 M/s; 2e6 primitives: 20 M/s, 10% of 200.
        assert!(
            table.contains("| c | 100.0 | 10 | 10000000 | 2000000 | 100.0 | 10.0% | 20.0 | 10.0% |"),
            "{table}"
        );
        assert!(table.contains("| ray-box (slab) | 1000 | 500 |"), "{table}");
    }
}
