//! `raysandbox bench startup`: where the built-in tracer's pipeline build goes, for each
//! example scene (naga's parsing and validation, the SPIR-V check under the panic guard,
//! wgpu's own translation and the driver's compile), and a whole headless `render` of
//! default.toml at 1920×1080 timed as the user runs it, a process from start to PNG.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::gpu::{Gpu, OFFSCREEN_FORMAT};
use crate::pipeline::BuildStages;
use crate::renderer::{Output, Renderer};
use crate::shader::ComposedShader;
use crate::snapshot::{Setup, SetupError};

/// One scene's pipeline build.
#[derive(Clone, Debug)]
pub struct StartupRow {
    /// The file's name.
    pub scene: String,
    /// What the pipeline was specialised for.
    pub features: String,
    pub stages: BuildStages,
    pub total: Duration,
}

/// The example scenes, by name.
fn example_scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|entries| entries.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    scenes.retain(|p| p.extension().is_some_and(|e| e == "toml"));
    scenes.sort();
    scenes
}

/// Builds the built-in tracer's pipeline for every example scene, as `render` does
/// (its knobs decided by `auto`), each in a renderer of its own.
pub fn startup_bench(gpu: &Gpu) -> Result<Vec<StartupRow>, SetupError> {
    let mut rows = Vec::new();
    for path in example_scenes() {
        let prepared = Setup::scene(&path).prepare()?;
        let shader = ComposedShader::builtin();
        let renderer =
            Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &prepared.scene, Output::Shaded, shader)?;
        let build = renderer.pipeline_build();
        let scene = path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
        log::info!("bench startup: {scene} in {:.0} ms", build.build_time.as_secs_f64() * 1e3);
        let features = build.features.names().join(", ");
        rows.push(StartupRow { scene, features, stages: build.stages, total: build.build_time });
    }
    Ok(rows)
}

/// The median wall time of `runs` runs of `exe` with `args`, in milliseconds; `None`
/// when it could not run or failed.
pub fn process_ms(exe: &Path, args: &[&str], runs: usize) -> Option<f64> {
    let mut times = Vec::new();
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        let status = std::process::Command::new(exe).args(args).output().ok()?.status;
        if !status.success() {
            return None;
        }
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Some(times[times.len() / 2])
}

/// The rows as a Markdown table, then the whole render's time.
pub fn startup_markdown(rows: &[StartupRow], render_ms: Option<f64>, adapter: &str) -> String {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "The built-in tracer's pipeline built for each example scene on {adapter}, in one process, \
         each in a renderer of its own (ms). naga: parsing, validating and reflecting the shader; \
         SPIR-V check: naga's SPIR-V writer run once under the panic guard; wgpu + driver: wgpu's \
         validation and SPIR-V, then the driver's compile of the pipeline."
    );
    let _ = writeln!(out);
    let _ = writeln!(out, "| scene | specialised for | naga | SPIR-V check | wgpu + driver | total |");
    let _ = writeln!(out, "|---|---|---:|---:|---:|---:|");
    for r in rows {
        let BuildStages { naga, spirv_check, wgpu } = r.stages;
        let _ = writeln!(
            out,
            "| {} | {} | {:.1} | {:.1} | {:.1} | {:.1} |",
            r.scene,
            r.features,
            ms(naga),
            ms(spirv_check),
            ms(wgpu),
            ms(r.total)
        );
    }
    let _ = writeln!(out);
    match render_ms {
        Some(t) => {
            let _ = writeln!(
                out,
                "`raysandbox render --scene examples/scenes/default.toml --width 1920 --height 1080`, a whole \
                 process from start to PNG (median of 3): {t:.0} ms (target under 400)."
            );
        }
        None => {
            let _ = writeln!(out, "The whole `render` of default.toml could not be timed.");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_a_row_a_scene_and_the_whole_render() {
        let stages = BuildStages {
            naga: Duration::from_millis(10),
            spirv_check: Duration::from_millis(20),
            wgpu: Duration::from_millis(300),
        };
        let row =
            StartupRow { scene: "a.toml".into(), features: "spheres".into(), stages, total: stages.wgpu * 2 };
        let table = startup_markdown(&[row], Some(512.4), "lavapipe");
        assert!(table.contains("| a.toml | spheres | 10.0 | 20.0 | 300.0 | 600.0 |"), "{table}");
        assert!(table.contains("512 ms"), "{table}");
        assert!(example_scenes().iter().any(|p| p.ends_with("default.toml")));
    }
}
