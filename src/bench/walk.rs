//! The BVH walk's targets in `raysandbox bench scale`: a sphere of 99,224 triangles
//! ([`crate::fixtures::mesh_sphere_scene`]) filling the 640x360 image and covering a
//! third of it, one point light with shadows. Beside each frame time, the rays and the
//! tests the walk makes, counted by the reference's twin of the walk
//! (src/reference/counters.rs), so that a change to the walk shows whether it saved
//! tests or time a test.

use std::fmt::Write as _;

use crate::bench::scale::{SCALE_SIZE, time_frames};
use crate::fixtures::mesh_sphere_scene;
use crate::frame::FrameParams;
use crate::gpu::Gpu;
use crate::reference::counters::{TestCounts, counting};
use crate::renderer::RenderError;

/// Rings of the benchmark's sphere: 4 * 158 * 157 = 99,224 triangles.
pub const WALK_RINGS: usize = 158;

/// The views measured: what share of the image the mesh covers, and the frame rate
/// the walk must reach there (issue 31).
pub const WALK_VIEWS: [(&str, f64, f64); 2] =
    [("fills the image", 1.0, 15.0), ("a third of the image", 1.0 / 3.0, 25.0)];

/// One view of the mesh.
#[derive(Clone, Debug)]
pub struct WalkRow {
    pub view: &'static str,
    pub triangles: usize,
    /// Median GPU milliseconds a frame.
    pub ms: f64,
    pub target_fps: f64,
    /// What the reference's walk tested for the same frame.
    pub counts: TestCounts,
}

impl WalkRow {
    pub fn fps(&self) -> f64 {
        1e3 / self.ms
    }
}

/// Times `frames` frames of each view and counts its tests.
pub fn walk_bench(gpu: &Gpu, frames: usize) -> Result<Vec<WalkRow>, RenderError> {
    WALK_VIEWS
        .iter()
        .map(|&(view, coverage, target_fps)| {
            let scene = mesh_sphere_scene(WALK_RINGS, coverage);
            let (ms, _) = time_frames(gpu, &scene, frames)?;
            let frame = FrameParams::new(&scene.camera, SCALE_SIZE)?;
            let (_, counts) = counting(|| crate::reference::render(&scene, &frame));
            log::info!("bench scale: mesh {view}: {ms:.1} ms, {counts:?}");
            Ok(WalkRow { view, triangles: scene.triangles.len(), ms, target_fps, counts })
        })
        .collect()
}

/// The views as Markdown, with the targets.
pub fn walk_markdown(rows: &[WalkRow], adapter: &str) -> String {
    let [w, h] = SCALE_SIZE;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "The walk's targets: a sphere of {} triangles seen head on at {w}x{h}, 1 sample, one point \
         light with shadows, robust forms, on {adapter}. Rays walked (primary and shadow) and the tests \
         a ray makes are counted by the reference's twin of the walk.",
        rows.first().map_or(0, |r| r.triangles)
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "| mesh | ms/frame | fps | target fps | Mrays/s walked | box tests a ray | triangle tests a ray |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let rays = r.counts.rays.max(1) as f64;
        let _ = writeln!(
            out,
            "| {} | {:.1} | {:.1} | {:.0} ({}) | {:.2} | {:.1} | {:.1} |",
            r.view,
            r.ms,
            r.fps(),
            r.target_fps,
            if r.fps() >= r.target_fps { "met" } else { "not met" },
            rays / (r.ms * 1e3),
            r.counts.boxes as f64 / rays,
            r.counts.primitives as f64 / rays
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use crate::fixtures::mesh_sphere;

    #[test]
    fn the_benchmark_sphere_has_the_count_it_promises_and_lies_on_the_unit_sphere() {
        let triangles = mesh_sphere(WALK_RINGS, 0);
        assert_eq!(triangles.len(), 99_224);
        for t in &triangles {
            for v in t.vertices {
                assert!((v.length() - 1.0).abs() < 1e-12, "{v}");
            }
            let [a, b, c] = t.vertices;
            assert!((b - a).cross(c - a).length() > 1e-9, "a degenerate triangle: {t:?}");
        }
    }

    /// The share of the film's pixels whose primary ray meets the unit sphere, on a
    /// coarse grid of film positions.
    fn covered(camera: &Camera) -> f64 {
        let (n, m) = (160, 90);
        let mut hits = 0;
        for j in 0..m {
            for i in 0..n {
                let x = ((i as f64 + 0.5) / n as f64 - 0.5) * camera.film.width;
                let y = (0.5 - (j as f64 + 0.5) / m as f64) * camera.film.height;
                let d = glam::DVec3::new(x, y, -camera.film.distance).normalize();
                // The camera looks down -z from (0, 0, from.z); the ray meets the sphere
                // where the discriminant of |o + t d|^2 = 1 is positive.
                let o = camera.from;
                let b = o.dot(d);
                if b * b - (o.length_squared() - 1.0) > 0.0 {
                    hits += 1;
                }
            }
        }
        hits as f64 / (n * m) as f64
    }

    #[test]
    fn the_views_cover_what_they_say() {
        let full = mesh_sphere_scene(WALK_RINGS, 1.0);
        assert_eq!(covered(&full.camera), 1.0);
        let third = covered(&mesh_sphere_scene(WALK_RINGS, 1.0 / 3.0).camera);
        assert!((third - 1.0 / 3.0).abs() < 0.01, "{third}");
    }
}
