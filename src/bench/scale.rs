//! `raysandbox bench scale`: how the frame time grows with the triangle count, brute
//! force against the BVH (docs/design.md §9.4). Generated tori of N = 1 to 1M
//! triangles ([`crate::fixtures::torus_scene`]) at 640x360, one sample, one point light
//! with shadows; the build time and the GPU bytes per triangle beside each frame time.

use std::fmt::Write as _;
use std::time::Instant;

use crate::accuracy::Accel;
use crate::fixtures::torus_scene;
use crate::gpu::{Gpu, OFFSCREEN_FORMAT, Offscreen};
use crate::gpu_scene::{GpuBvhNode, GpuTriangle};
use crate::renderer::{FrameParams, Output, RenderError, Renderer};
use crate::stats::median;

use super::significant;

/// The triangle counts measured.
pub const SCALE_COUNTS: [usize; 7] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000];

/// The image size of the growth benchmark.
pub const SCALE_SIZE: [u32; 2] = [640, 360];

/// Brute force is measured up to this many triangles; beyond, one frame would take
/// minutes on lavapipe (its cost is linear: the table extrapolates nothing).
pub const BRUTE_FORCE_LIMIT: usize = 10_000;

/// One triangle count.
#[derive(Clone, Debug)]
pub struct ScaleRow {
    /// Triangles in the scene.
    pub triangles: usize,
    /// Median ms per BVH frame.
    pub bvh_ms: f64,
    /// Median ms per brute-force frame; `None` above [`BRUTE_FORCE_LIMIT`].
    pub brute_ms: Option<f64>,
    /// Milliseconds to build the tree on the CPU.
    pub build_ms: f64,
    /// BVH nodes.
    pub nodes: usize,
    /// Depth of the tree.
    pub depth: u32,
    /// GPU bytes per triangle: the triangle itself, plus its share of the tree.
    pub bytes_per_triangle: f64,
}

/// Times `frames` frames (after a warm-up frame) of each count and method.
pub fn scale_bench(gpu: &Gpu, frames: usize, counts: &[usize]) -> Result<Vec<ScaleRow>, RenderError> {
    let time = |scene: &crate::scene::Scene, frames: usize| time_frames(gpu, scene, frames);
    let mut rows = Vec::new();
    for &n in counts {
        let mut scene = torus_scene(n);
        scene.accuracy.accel = Accel::Bvh;
        let (bvh_ms, renderer) = time(&scene, frames)?;
        let bvh = renderer.bvh().clone();
        let brute_ms = if n <= BRUTE_FORCE_LIMIT {
            scene.accuracy.accel = Accel::None;
            // Slow frames are slow enough to time once.
            Some(time(&scene, if n >= 1_000 { 1 } else { frames })?.0)
        } else {
            None
        };
        let bytes = n * size_of::<GpuTriangle>() + bvh.bytes();
        log::info!("bench scale: {n} triangles, BVH {bvh_ms:.1} ms, brute force {brute_ms:?} ms");
        rows.push(ScaleRow {
            triangles: n,
            bvh_ms,
            brute_ms,
            build_ms: bvh.build_time.as_secs_f64() * 1e3,
            nodes: bvh.nodes.len(),
            depth: bvh.depth,
            bytes_per_triangle: bytes as f64 / n as f64,
        });
    }
    Ok(rows)
}

/// The median of `frames` shaded frames of `scene` at [`SCALE_SIZE`] (after a warm-up
/// frame), in ms, and the renderer that drew them.
pub(super) fn time_frames(
    gpu: &Gpu,
    scene: &crate::scene::Scene,
    frames: usize,
) -> Result<(f64, Renderer), RenderError> {
    let target = Offscreen::new(&gpu.device, SCALE_SIZE)?;
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, scene, Output::Shaded)?;
    let frame = FrameParams::new(&scene.camera, SCALE_SIZE)?;
    target.render(gpu, &renderer, &frame)?;
    let samples = (0..frames.max(1))
        .map(|_| {
            let start = Instant::now();
            target.render(gpu, &renderer, &frame)?;
            Ok(start.elapsed().as_secs_f64() * 1e3)
        })
        .collect::<Result<Vec<_>, RenderError>>()?;
    Ok((median(samples).unwrap_or(f64::NAN), renderer))
}

/// The triangle count from which the BVH is faster than brute force: the smallest
/// measured count at which it is, and from which on it stays so.
pub fn crossover(rows: &[ScaleRow]) -> Option<usize> {
    let measured: Vec<&ScaleRow> = rows.iter().filter(|r| r.brute_ms.is_some()).collect();
    let faster = |r: &&ScaleRow| r.bvh_ms < r.brute_ms.unwrap_or(f64::INFINITY);
    let first = measured.iter().rposition(|r| !faster(r)).map_or(0, |i| i + 1);
    measured.get(first).map(|r| r.triangles)
}

/// The Markdown table, the targets and the crossover.
pub fn scale_markdown(rows: &[ScaleRow], adapter: &str) -> String {
    let [w, h] = SCALE_SIZE;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Growth with the triangle count (`raysandbox bench scale`): tori of N triangles at {w}x{h}, \
         1 sample, one point light with shadows, robust forms, on {adapter}. Brute force is timed up \
         to {BRUTE_FORCE_LIMIT} triangles. Bytes per triangle: the {}-byte triangle plus its share \
         of the {}-byte nodes and 4-byte primitive references.",
        size_of::<GpuTriangle>(),
        size_of::<GpuBvhNode>()
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "| triangles | BVH ms/frame | BVH Mrays/s (primary) | brute force ms/frame | build ms | nodes | depth | GPU bytes/triangle |"
    );
    let _ = writeln!(out, "|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let brute = r.brute_ms.map_or("—".to_string(), |ms| significant(ms, 3));
        // One primary ray a pixel; the shadow rays come on top.
        let mrays = f64::from(w) * f64::from(h) / (r.bvh_ms * 1e3);
        let _ = writeln!(
            out,
            "| {} | {} | {mrays:.2} | {brute} | {} | {} | {} | {:.0} |",
            r.triangles,
            significant(r.bvh_ms, 3),
            significant(r.build_ms, 3),
            r.nodes,
            r.depth,
            r.bytes_per_triangle
        );
    }
    let _ = writeln!(out);
    let find = |n: usize| rows.iter().find(|r| r.triangles == n);
    if let (Some(small), Some(large)) = (find(1_000), find(100_000)) {
        let ratio = large.bvh_ms / small.bvh_ms;
        let _ = writeln!(
            out,
            "- BVH at 100k against 1k triangles: {ratio:.2}x (target at most 3x): {}.",
            if ratio <= 3.0 { "met" } else { "not met" }
        );
        let fps = 1e3 / large.bvh_ms;
        let _ = writeln!(
            out,
            "- 100k triangles at {w}x{h}: {fps:.1} fps (target at least 10): {}.",
            if fps >= 10.0 { "met" } else { "not met" }
        );
    }
    match crossover(rows) {
        Some(n) => {
            let _ =
                writeln!(out, "- Crossover: the BVH is faster from {n} triangles on; below, brute force is.");
        }
        None => {
            let _ = writeln!(out, "- Crossover: brute force was faster at every count measured.");
        }
    }
    out
}

/// The rows as CSV.
pub fn scale_csv(rows: &[ScaleRow]) -> String {
    let mut out = String::from("triangles,bvh_ms,brute_ms,build_ms,nodes,depth,bytes_per_triangle\n");
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{}",
            r.triangles,
            r.bvh_ms,
            r.brute_ms.map_or(String::new(), |ms| ms.to_string()),
            r.build_ms,
            r.nodes,
            r.depth,
            r.bytes_per_triangle
        );
    }
    out
}

/// A log-log PNG: frame times (BVH, brute force) and build time against N on the left,
/// GPU bytes per triangle against N on the right.
pub fn scale_plot(rows: &[ScaleRow], path: &std::path::Path) -> Result<(), String> {
    use plotters::prelude::*;
    super::shared::png(path, (1040, 440), |root| {
        let (left, right) = root.split_horizontally(620);
        let n_max = rows.iter().map(|r| r.triangles as f64).fold(1.0, f64::max) * 2.0;
        let values = rows.iter().flat_map(|r| [Some(r.bvh_ms), r.brute_ms, Some(r.build_ms)]).flatten();
        let positive: Vec<f64> = values.filter(|v| *v > 0.0).collect();
        let y_min = positive.iter().copied().fold(f64::MAX, f64::min).min(1.0) / 2.0;
        let y_max = positive.iter().copied().fold(1.0, f64::max) * 2.0;
        let mut times = ChartBuilder::on(&left)
            .caption("time against triangle count", ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((0.5..n_max).log_scale(), (y_min..y_max).log_scale())
            .map_err(|e| e.to_string())?;
        times
            .configure_mesh()
            .x_desc("triangles")
            .y_desc("milliseconds")
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        let lines: [(&str, RGBColor, Vec<(f64, f64)>); 3] = [
            ("BVH frame", BLUE, rows.iter().map(|r| (r.triangles as f64, r.bvh_ms)).collect()),
            (
                "brute-force frame",
                RED,
                rows.iter().filter_map(|r| r.brute_ms.map(|ms| (r.triangles as f64, ms))).collect(),
            ),
            (
                "BVH build (CPU)",
                GREEN,
                rows.iter().map(|r| (r.triangles as f64, r.build_ms.max(y_min))).collect(),
            ),
        ];
        for (name, color, points) in lines {
            times
                .draw_series(LineSeries::new(points.clone(), color))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color));
            times
                .draw_series(points.iter().map(|p| Circle::new(*p, 4, color.filled())))
                .map_err(|e| e.to_string())?;
        }
        times
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 14))
            .background_style(WHITE)
            .border_style(BLACK.mix(0.3))
            .draw()
            .map_err(|e| e.to_string())?;
        let b_max = rows.iter().map(|r| r.bytes_per_triangle).fold(0.0, f64::max) * 1.2;
        let mut bytes = ChartBuilder::on(&right)
            .caption("GPU bytes per triangle", ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d((0.5..n_max).log_scale(), 0.0..b_max)
            .map_err(|e| e.to_string())?;
        bytes
            .configure_mesh()
            .x_desc("triangles")
            .y_desc("bytes")
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        let points: Vec<(f64, f64)> =
            rows.iter().map(|r| (r.triangles as f64, r.bytes_per_triangle)).collect();
        bytes.draw_series(LineSeries::new(points.clone(), BLUE)).map_err(|e| e.to_string())?;
        bytes
            .draw_series(points.iter().map(|p| Circle::new(*p, 4, BLUE.filled())))
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(triangles: usize, bvh_ms: f64, brute_ms: Option<f64>) -> ScaleRow {
        ScaleRow { triangles, bvh_ms, brute_ms, build_ms: 0.0, nodes: 0, depth: 0, bytes_per_triangle: 0.0 }
    }

    #[test]
    fn the_crossover_is_where_the_bvh_stays_faster() {
        let rows = [
            row(1, 2.0, Some(1.0)),
            row(10, 2.0, Some(2.5)),
            row(100, 3.0, Some(2.0)),
            row(1000, 3.0, Some(9.0)),
        ];
        assert_eq!(crossover(&rows), Some(1000), "faster at 10 but not at 100: the crossover is 1000");
        assert_eq!(crossover(&rows[..1]), None);
        assert_eq!(crossover(&[row(1, 1.0, Some(2.0))]), Some(1));
    }

    #[test]
    fn the_torus_has_exactly_n_triangles() {
        for n in SCALE_COUNTS.into_iter().take(6) {
            assert_eq!(crate::fixtures::torus(n, 0).len(), n);
        }
    }
}
