//! What specialising the pipeline for the scene buys (docs/design.md §10): frame time
//! and pipeline build time of the pipeline specialised for each scene against the
//! generic one with every feature compiled in, on a spheres-only scene, the Whitted
//! showcase and a mesh scene. `raysandbox bench specialise`.

use std::time::{Duration, Instant};

use crate::features::Features;
use crate::fixtures::{torus_scene, whitted_scene};
use crate::gpu::{Gpu, OFFSCREEN_FORMAT, Offscreen};
use crate::renderer::{FrameParams, Output, RenderError, Renderer};
use crate::scene::Scene;
use crate::stats::median;

/// The image size of the frame times.
pub const SPECIALISE_SIZE: [u32; 2] = [640, 360];

/// Pipeline builds timed per variant; the report gives their median.
const BUILDS: usize = 5;

/// The triangles of the mesh scene's torus.
const MESH_TRIANGLES: usize = 20_000;

/// One scene, specialised against generic.
#[derive(Clone, Debug)]
pub struct SpecialiseRow {
    /// The scene's name in the report.
    pub scene: String,
    /// What its specialised pipeline contains.
    pub features: Features,
    /// Median milliseconds per frame of each [`Variant`].
    pub frame_ms: [f64; 3],
    /// Median pipeline build milliseconds of each [`Variant`].
    pub build_ms: [f64; 3],
}

/// The pipelines compared: everything compiled in; only the bounce code left out of a
/// scene without mirrors or glass (what raysandbox built before `HAS_*`, docs/design.md
/// §7.1); specialised for the scene.
const VARIANTS: [&str; 3] = ["generic", "bounces only", "specialised"];

fn variant_features(variant: usize, scene: Features) -> Option<Features> {
    match variant {
        0 => Some(Features::ALL),
        1 => Some(Features { mirrors: scene.mirrors, glass: scene.glass, ..Features::ALL }),
        _ => None,
    }
}

/// The scenes measured: one with spheres only, the showcase with every material, a mesh.
pub fn specialise_scenes() -> Vec<(String, Scene)> {
    let spheres =
        crate::loader::from_toml(include_str!("../../examples/scenes/spheres.toml"), "spheres.toml")
            .expect("the spheres example is valid (tests/suite/golden.rs renders it)");
    vec![
        ("spheres (examples/scenes/spheres.toml)".into(), spheres),
        ("showcase (examples/scenes/whitted.toml)".into(), whitted_scene()),
        (format!("torus of {MESH_TRIANGLES} triangles"), torus_scene(MESH_TRIANGLES)),
    ]
}

fn renderer_for(gpu: &Gpu, scene: &Scene, variant: usize) -> Result<Renderer, RenderError> {
    let mut renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, scene, Output::Shaded)?;
    renderer.set_forced_features(&gpu.device, variant_features(variant, Features::of(scene)))?;
    Ok(renderer)
}

/// Measures each scene: the frame times round-robin between the pipelines (one frame of
/// each per round, so that the machine's drift affects them alike), then [`BUILDS`]
/// pipeline builds of each, alternating.
pub fn specialise_bench(gpu: &Gpu, frames: usize) -> Result<Vec<SpecialiseRow>, RenderError> {
    let target = Offscreen::new(&gpu.device, SPECIALISE_SIZE)?;
    let mut rows = Vec::new();
    for (name, scene) in specialise_scenes() {
        let frame = FrameParams::new(&scene.camera, SPECIALISE_SIZE)?;
        let renderers =
            (0..VARIANTS.len()).map(|v| renderer_for(gpu, &scene, v)).collect::<Result<Vec<_>, _>>()?;
        for renderer in &renderers {
            target.render(gpu, renderer, &frame)?;
        }
        let samples = super::shared::frame_times(gpu, &target, &renderers, &frame, frames)?;
        // A build is the pipeline's own build time plus its first frame: lavapipe
        // compiles a fragment shader to machine code when it first draws with it.
        let mut builds = vec![Vec::new(); VARIANTS.len()];
        for _ in 0..BUILDS {
            for (variant, builds) in builds.iter_mut().enumerate() {
                let renderer = renderer_for(gpu, &scene, variant)?;
                let start = Instant::now();
                target.render(gpu, &renderer, &frame)?;
                builds.push(renderer.pipeline_build().build_time + start.elapsed());
            }
        }
        let ms = |d: &Vec<Duration>| median(d.iter().copied()).unwrap_or_default().as_secs_f64() * 1e3;
        rows.push(SpecialiseRow {
            scene: name,
            features: Features::of(&scene),
            frame_ms: [0, 1, 2].map(|v| ms(&samples[v])),
            build_ms: [0, 1, 2].map(|v| ms(&builds[v])),
        });
    }
    Ok(rows)
}

/// The rows as a Markdown table, with the ratios generic / specialised.
pub fn specialise_markdown(rows: &[SpecialiseRow], adapter: &str) -> String {
    use std::fmt::Write;
    let [w, h] = SPECIALISE_SIZE;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Pipelines specialised for the scene against the generic one (every feature compiled \
         in) and against leaving out only the bounce code of a scene without mirrors or glass \
         (what raysandbox did before), {w}x{h}, default knobs (BVH), on {adapter}: median \
         frame time, and median build time of {BUILDS} pipelines (naga validation, wgpu, the \
         driver's compile and the first frame, where lavapipe compiles the fragment shader \
         to machine code). Ratios are generic / specialised, measured in one run."
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "| scene | compiled in | ms/frame: {} | frame ratio | build ms: {} | build ratio |",
        VARIANTS.join(" / "),
        VARIANTS.join(" / ")
    );
    let _ = writeln!(out, "|---|---|---:|---:|---:|---:|");
    for row in rows {
        let [fg, fb, fs] = row.frame_ms;
        let [bg, bb, bs] = row.build_ms;
        let _ = writeln!(
            out,
            "| {} | {} | {fg:.2} / {fb:.2} / {fs:.2} | {:.2} | {bg:.0} / {bb:.0} / {bs:.0} | {:.2} |",
            row.scene,
            row.features.names().join(", "),
            fg / fs,
            bg / bs
        );
    }
    out
}
