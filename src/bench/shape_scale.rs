//! The shapes' half of `raysandbox bench scale`: how the frame time grows with the
//! number of analytic shapes ([`crate::fixtures::torus_field_scene`]: tori over an
//! endless floor, which stays outside the tree), brute force against the BVH, at the
//! triangles' image size.

use std::fmt::Write as _;

use crate::accuracy::Accel;
use crate::fixtures::torus_field_scene;
use crate::gpu::Gpu;
use crate::renderer::RenderError;

use super::scale::{SCALE_SIZE, time_frames};
use super::significant;

/// The torus counts measured.
pub const SHAPE_COUNTS: [usize; 4] = [1, 10, 100, 1_000];

/// One shape count.
#[derive(Clone, Debug)]
pub struct ShapeScaleRow {
    /// Tori in the scene (the floor besides).
    pub shapes: usize,
    /// Median ms per BVH frame.
    pub bvh_ms: f64,
    /// Median ms per brute-force frame.
    pub brute_ms: f64,
}

/// Times `frames` frames (after a warm-up frame) of each count, through the tree and by
/// brute force.
pub fn shape_scale_bench(
    gpu: &Gpu,
    frames: usize,
    counts: &[usize],
) -> Result<Vec<ShapeScaleRow>, RenderError> {
    let mut rows = Vec::new();
    for &n in counts {
        let mut scene = torus_field_scene(n);
        scene.accuracy.accel = Accel::Bvh;
        let bvh_ms = time_frames(gpu, &scene, frames)?.0;
        scene.accuracy.accel = Accel::None;
        // Slow frames are slow enough to time once.
        let brute_ms = time_frames(gpu, &scene, if n >= 100 { 1 } else { frames })?.0;
        log::info!("bench scale: {n} tori, BVH {bvh_ms:.1} ms, brute force {brute_ms:.1} ms");
        rows.push(ShapeScaleRow { shapes: n, bvh_ms, brute_ms });
    }
    Ok(rows)
}

/// The Markdown table.
pub fn shape_scale_markdown(rows: &[ShapeScaleRow], adapter: &str) -> String {
    let [w, h] = SCALE_SIZE;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Growth with the shape count: a field of N analytic tori (each turned its own way) over \
         an endless floor at {w}x{h}, 1 sample, one point light with shadows, the bracketed \
         torus solver, on {adapter}. Bounded shapes are BVH primitives; the floor is tested \
         by every ray after the walk."
    );
    let _ = writeln!(out);
    let _ = writeln!(out, "| tori | BVH ms/frame | brute force ms/frame | brute / BVH |");
    let _ = writeln!(out, "|---:|---:|---:|---:|");
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.2} |",
            r.shapes,
            significant(r.bvh_ms, 3),
            significant(r.brute_ms, 3),
            r.brute_ms / r.bvh_ms
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_a_row_per_count_and_the_ratio() {
        let rows = [ShapeScaleRow { shapes: 10, bvh_ms: 2.0, brute_ms: 5.0 }];
        let table = shape_scale_markdown(&rows, "lavapipe");
        assert!(table.contains("| 10 | 2.00 | 5.00 | 2.50 |"), "{table}");
    }

    #[test]
    fn the_field_has_the_tori_asked_for_and_one_free_floor() {
        for n in [1, 10, 100] {
            let scene = torus_field_scene(n);
            assert_eq!(scene.shapes.len(), n + 1);
            assert_eq!(crate::bvh::Bvh::of(&scene).free_shapes, [0]);
        }
    }
}
