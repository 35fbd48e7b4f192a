//! The command line: the viewer (no subcommand), `raysandbox render`, `record`
//! (src/record_cli.rs), `snapshot`, `check`, `bench` and `import`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};

use raysandbox::accuracy::{Knob, KnobArgs};
use raysandbox::bench;
use raysandbox::dialect::Dialect;
use raysandbox::gpu::Gpu;
use raysandbox::scene::Scene;

/// A shader sandbox for ray tracing in WGSL. Without a subcommand, opens the viewer.
#[derive(Parser)]
#[command(version, about, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    view: ViewArgs,
}

/// Options of the viewer window.
#[derive(clap::Args)]
struct ViewArgs {
    /// Scene file (TOML) to open; the built-in scene when omitted.
    scene: Option<PathBuf>,
    /// A fragment shader: WGSL written against the contract in shaders/prelude.wgsl,
    /// or GLSL from GLSL Sandbox or Shadertoy (.frag, .glsl); the built-in ray tracer
    /// when omitted. Hot-reloads when saved.
    #[arg(long)]
    shader: Option<PathBuf>,
    /// The shader's language, when its extension and text do not tell.
    #[arg(long, value_enum)]
    dialect: Option<Dialect>,
    /// Present without waiting for vertical sync (for measuring frame times).
    #[arg(long)]
    no_vsync: bool,
    /// Start with progressive accumulation on: jittered frames averaged while the view
    /// is still.
    #[arg(long)]
    accumulate: bool,
    #[command(flatten)]
    knobs: KnobArgs,
    /// The editor (Ctrl+E) compiles the text this many milliseconds after the last
    /// keystroke.
    #[arg(long, default_value_t = 500, value_parser = clap::value_parser!(u64).range(0..=60_000))]
    compile_pause: u64,
    /// Write the viewer's events to standard output as JSON lines (first frame,
    /// traces, reloads and their errors, saves, exit): see docs/viewer.md, "Event stream".
    #[arg(long)]
    events: bool,
    /// Initial window size in logical pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "960x540", value_parser = parse_size)]
    size: [u32; 2],
}

/// The command line's knobs over `scene`'s, with the decisions of `auto` for the rest.
fn apply_knobs(knobs: &KnobArgs, scene: &mut Scene) -> Vec<raysandbox::auto::Decision> {
    let geometry = raysandbox::auto::GeometryFacts::of(scene);
    raysandbox::auto::apply_knobs(scene, &knobs.chosen(), &geometry)
}

fn parse_size(text: &str) -> Result<[u32; 2], String> {
    let parse = |s: &str| s.trim().parse::<u32>().ok().filter(|v| *v > 0);
    match text.split_once(['x', 'X']) {
        Some((w, h)) => match (parse(w), parse(h)) {
            (Some(w), Some(h)) => Ok([w, h]),
            _ => Err(format!("`{text}`: width and height must be positive integers")),
        },
        None => Err(format!("`{text}`: expected WIDTHxHEIGHT, e.g. 960x540")),
    }
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a PNG file on the GPU.
    Render(RenderArgs),
    /// Record frames at a fixed step, offline: a PNG sequence, an animated GIF, or raw
    /// frames piped to a command (an encoder such as ffmpeg).
    Record(crate::record_cli::RecordArgs),
    /// Screenshot tests: render every case of DIR/snapshots.toml headless and compare it
    /// with DIR/golden/<case>.png; exits non-zero if any case fails or has no golden.
    Snapshot(SnapshotArgs),
    /// Validate a scene file and print what its shader will contain, each accuracy knob
    /// with where it came from, and the facts of the scene that bear on it.
    Check(CheckArgs),
    /// Measure ms/frame and rays/s of the GPU renderer and the CPU reference.
    Bench(BenchArgs),
    /// Print one pixel's ray tree: every ray's origin, direction, hit, t, hit point,
    /// normals, barycentrics, discriminant, Fresnel weight, offset and colour, as the
    /// GPU computed them in f32 beside the f64 reference.
    Inspect(crate::inspect_cli::InspectArgs),
    /// Write a Shadertoy JSON export as files, one per tab, and a pass manifest
    /// (DIR/passes.toml) naming them and every channel. Writes nothing if any exists.
    Import(ImportArgs),
}

/// The options of `raysandbox import`.
#[derive(clap::Args)]
struct ImportArgs {
    /// The export: Shadertoy's JSON, the API's `{"Shader": ...}` or the older form.
    json: PathBuf,
    /// The directory to write into (made if missing).
    dir: PathBuf,
}

/// The options of `raysandbox render`.
#[derive(clap::Args)]
struct RenderArgs {
    /// Scene file (TOML); the built-in scene when omitted.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Where to write the PNG.
    #[arg(long)]
    out: PathBuf,
    /// A fragment shader, WGSL (see shaders/prelude.wgsl) or GLSL from GLSL Sandbox
    /// or Shadertoy (.frag, .glsl), or a multipass shader: Shadertoy's JSON export
    /// (.json) or a pass manifest (.toml); the built-in ray tracer when omitted.
    #[arg(long)]
    shader: Option<PathBuf>,
    /// Image width in pixels [default: 640, or derived from --height and the film's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    width: Option<u32>,
    /// Image height in pixels [default: derived from the width and the film's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    height: Option<u32>,
    /// Render with the f64 CPU reference renderer instead of the GPU.
    #[arg(long)]
    reference: bool,
    /// The shader's language, when its extension and text do not tell (.wgsl is
    /// WGSL; .frag/.glsl are GLSL Sandbox or Shadertoy by what they define).
    #[arg(long, value_enum)]
    dialect: Option<Dialect>,
    /// The clock, in seconds.
    #[arg(long, default_value_t = 0.0)]
    time: f32,
    /// Draw this many frames, 1/60 s apart from --time, each reading the one before
    /// as its previous frame (the back buffer); the last is written.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    frames: u32,
    /// The mouse, in pixels from the top-left of the image, held down since the first
    /// frame (each dialect sees it its own way: y up for GLSL).
    #[arg(long, value_parser = crate::cli_values::parse_mouse)]
    mouse: Option<[f32; 2]>,
    /// Keep the alpha the shader returns in the PNG; without it the PNG is opaque,
    /// as the window (and GLSL Sandbox and Shadertoy) show the image.
    #[arg(long)]
    alpha: bool,
    #[command(flatten)]
    knobs: KnobArgs,
}

/// The options of `raysandbox snapshot`.
#[derive(clap::Args)]
struct SnapshotArgs {
    /// The directory holding snapshots.toml and golden/.
    dir: PathBuf,
    /// Write the goldens of failing and new cases (and say which).
    #[arg(long)]
    bless: bool,
    /// Run only the cases whose name contains this.
    #[arg(long)]
    filter: Option<String>,
    /// Also write a JUnit XML report here, for CI systems.
    #[arg(long)]
    junit: Option<PathBuf>,
    /// Every case must match its golden byte for byte, whatever its tolerance: for
    /// goldens made on the machine that checks them (other CPUs and GPUs round
    /// differently; see docs/headless.md, "Determinism and adapters").
    #[arg(long)]
    exact: bool,
}

/// The options of `raysandbox check`.
#[derive(clap::Args)]
struct CheckArgs {
    /// Scene file (TOML), or a multipass shader (a pass manifest or Shadertoy's JSON):
    /// every pass is composed and validated, and its channels listed.
    scene: PathBuf,
    #[command(flatten)]
    knobs: KnobArgs,
}

/// The benchmarks of `raysandbox bench` (without one: the GPU renderer against the CPU
/// reference).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum BenchName {
    Viewer,
    Reload,
    Editor,
    Accuracy,
    Scale,
    Specialise,
    Auto,
    Passes,
    Shapes,
    Record,
    Startup,
    Limit,
    Walk,
}

/// The options of `raysandbox bench`.
#[derive(clap::Args)]
struct BenchArgs {
    /// `viewer` measures the window instead: frame times with the panel hidden and
    /// shown against a bare offscreen render, and frames where only the panel changes.
    /// `reload` measures save-to-new-pixels latency of hot reload over --frames saves
    /// (at least 20).
    /// `accuracy` runs every accuracy variant on scenes with the extremes and writes a
    /// Markdown report, a CSV and a PNG plot (see --report).
    /// `scale` times tori of 1 to 1M triangles at 640x360, BVH against brute force, and
    /// writes scale.md, scale.csv and scale.png (see --report).
    /// `walk` times the BVH walk alone on a 99k-triangle sphere filling the image and
    /// covering a third (a section of `scale`), and writes walk.md.
    /// `specialise` times pipelines specialised for the scene against the generic one
    /// on three scenes and writes specialise.md (see --report).
    /// `auto` runs the sweeps behind the `auto` knobs' thresholds and writes auto.md.
    /// `editor` measures the in-window editor on a 500-line shader: frames idle and
    /// while typing, and a keystroke and pause to new pixels.
    /// `passes` times a multipass shader's frame (--shader) against its passes drawn
    /// alone, headless, and writes passes.md.
    /// `shapes` runs every quadric and torus form on the implicit-surface scenes, and every
    /// root finder of the scene's own implicit functions (also a section of `accuracy`),
    /// and writes shapes.md and implicits.png.
    /// `record` times `raysandbox record` at 640x360 into each output over --frames
    /// frames, beside drawing and encoding alone, and writes record.md.
    #[arg(value_enum)]
    what: Option<BenchName>,
    /// Scene file (TOML); the built-in scene when omitted.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// For `bench passes`: the multipass shader (a manifest or Shadertoy's JSON)
    /// [default: examples/shaders/multipass/glow/passes.toml].
    #[arg(long)]
    shader: Option<PathBuf>,
    /// For `bench passes`: also time its frames in the window, against the headless ones.
    #[arg(long)]
    window: bool,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640, value_parser = clap::value_parser!(u32).range(1..))]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 360, value_parser = clap::value_parser!(u32).range(1..))]
    height: u32,
    /// GPU frames to time.
    #[arg(long, default_value_t = 50)]
    frames: usize,
    /// CPU reference frames to time.
    #[arg(long, default_value_t = 5)]
    cpu_frames: usize,
    /// A directory to write the benchmark's Markdown report into, headed by the command
    /// that made it (docs/reports/ holds the checked-in ones): frames.md, viewer.md, record.md,
    /// reload.md, editor.md, accuracy.md (with accuracy.csv and the plots), scale.md
    /// (with scale.csv and scale.png), shapes.md (with implicits.png), specialise.md or
    /// auto.md.
    #[arg(long)]
    report: Option<PathBuf>,
    /// For `bench viewer`: run it this many times, each in a fresh process, and
    /// count the runs whose window frames are slow against their paired offscreen
    /// renders (fails if any is).
    #[arg(long)]
    runs: Option<usize>,
}

/// The image size of the accumulation rows of `bench accuracy`: the f64 reference
/// takes 1,024 samples for each of its pixels.
const CONVERGENCE_SIZE: [u32; 2] = [160, 90];

/// Runs the command line.
pub fn run() -> Result<()> {
    let cli = Cli::parse();
    let Some(command) = cli.command else {
        let ViewArgs { scene, shader, dialect, no_vsync, size, knobs, accumulate, events, compile_pause } =
            cli.view;
        return crate::viewer::run(crate::viewer::ViewerOptions {
            scene_path: scene,
            shader_path: shader,
            dialect,
            compile_pause: std::time::Duration::from_millis(compile_pause),
            knobs: knobs.chosen(),
            vsync: !no_vsync,
            size,
            accumulate,
            events,
            bench: None,
        });
    };
    match command {
        Command::Render(args) => render(args),
        Command::Record(args) => crate::record_cli::record(args),
        Command::Snapshot(args) => snapshot(args),
        Command::Check(args) => check(args),
        Command::Bench(args) => run_bench(args),
        Command::Import(ImportArgs { json, dir }) => import(&json, &dir),
        Command::Inspect(args) => crate::inspect_cli::inspect(args),
    }
}

/// `raysandbox render`: one image of a scene or a shader, on the GPU or the reference.
fn render(args: RenderArgs) -> Result<()> {
    let RenderArgs {
        scene,
        shader,
        out,
        width,
        height,
        reference,
        dialect,
        time,
        frames,
        mouse,
        alpha,
        knobs,
    } = args;
    if out.extension().is_none_or(|e| !e.eq_ignore_ascii_case("png")) {
        bail!("--out {}: the output must be a .png file", out.display());
    }
    if reference && shader.is_some() {
        bail!("--reference renders the built-in ray tracer only; it cannot run --shader");
    }
    let setup = raysandbox::snapshot::Setup {
        shader,
        dialect,
        scene,
        width,
        height,
        time,
        frames,
        mouse,
        knobs: knobs.chosen(),
        alpha,
    };
    // Composed first: a bad scene or shader fails before the GPU starts.
    let prepared = setup.prepare()?;
    let multipass = prepared.passes.is_some();
    if prepared.shader.is_none() && !multipass {
        for line in check_lines(&prepared.scene, &prepared.decisions, &knobs) {
            log::info!("{line}");
        }
    }
    // A GLSL shader has no camera: the film's aspect says nothing about its pixels.
    if !multipass
        && prepared.shader.as_ref().is_none_or(|s| !s.dialect.is_glsl())
        && let Some(warning) = non_square_pixels(&prepared.scene, prepared.frame.resolution)
    {
        log::warn!("{warning}");
    }
    let resolution = prepared.frame.resolution;
    let image = if reference {
        // A function the interpreter refuses would be drawn as no surface: say so instead.
        raysandbox::reference::reference_support(&prepared.scene)
            .map_err(|reason| anyhow::anyhow!("the f64 reference cannot draw this scene: {reason}"))?;
        raysandbox::reference::render(&prepared.scene, &prepared.frame).to_rgba8()
    } else {
        let gpu = Gpu::headless()?;
        log::info!("rendering on {}", gpu.adapter_summary());
        prepared.render_frames(&gpu, frames, alpha)?
    };
    image
        .save_with_format(&out, image::ImageFormat::Png)
        .with_context(|| format!("cannot write {}", out.display()))?;
    eprintln!("wrote {} ({}x{})", out.display(), resolution[0], resolution[1]);
    Ok(())
}

/// `raysandbox snapshot`: every case of a snapshot list against its golden.
fn snapshot(args: SnapshotArgs) -> Result<()> {
    let SnapshotArgs { dir, bless, filter, junit, exact } = args;
    let gpu = Gpu::headless()?;
    println!("raysandbox snapshot {}: rendering on {}", dir.display(), gpu.adapter_summary());
    let options = raysandbox::snapshot::Options { bless, filter, exact };
    let report = raysandbox::snapshot::run(&gpu, &dir, &options)?;
    println!("{}", report.summary());
    if let Some(path) = junit {
        std::fs::write(&path, raysandbox::snapshot::junit::to_xml(&report))
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if report.results.is_empty() {
        bail!("no case ran{}", options.filter.map(|f| format!(" (--filter {f})")).unwrap_or_default());
    }
    let failures = report.failures();
    if failures > 0 {
        bail!("{failures} of {} cases failed", report.results.len());
    }
    Ok(())
}

/// `raysandbox import`: a Shadertoy export as files and a manifest.
fn import(json: &Path, dir: &Path) -> Result<()> {
    let export = raysandbox::passes::shadertoy_json::load(json)?;
    for warning in &export.warnings {
        log::warn!("{warning}");
    }
    let manifest = raysandbox::passes::import::write(&export.graph, dir).map_err(anyhow::Error::msg)?;
    let tabs = export.graph.passes.len() + usize::from(export.graph.common.is_some());
    eprintln!("wrote {} and the {tabs} tabs it names", manifest.display());
    Ok(())
}

/// `raysandbox check`: a scene file validated, and what its shader will contain.
fn check(args: CheckArgs) -> Result<()> {
    let CheckArgs { scene: path, knobs } = args;
    if raysandbox::multipass::is_multipass(&path) {
        let opened = raysandbox::multipass::open(&path)?;
        let passes = raysandbox::multipass::check(&opened.graph)?;
        println!("{}: valid", path.display());
        for pass in &passes {
            let channels: Vec<String> = pass.channels.iter().map(|c| c.input.describe()).collect();
            println!("{}: channels {}", pass.kind.title(), channels.join(", "));
        }
        for warning in &opened.warnings {
            println!("warning: {warning}");
        }
        return Ok(());
    }
    let source = raysandbox::files::read_text(&path, raysandbox::scene::MAX_SCENE_FILE_BYTES)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let mut scene = raysandbox::loader::from_toml(&source, &path.display().to_string())?;
    let decisions = apply_knobs(&knobs, &mut scene);
    println!("{}: valid", path.display());
    for line in check_lines(&scene, &decisions, &knobs) {
        println!("{line}");
    }
    Ok(())
}

/// `raysandbox bench`: the benchmark named, or the GPU renderer against the reference.
fn run_bench(args: BenchArgs) -> Result<()> {
    let BenchArgs { what, scene, shader, window, width, height, frames, cpu_frames, report, runs } = args;
    match (what, runs) {
        (Some(BenchName::Passes), _) => bench_passes(shader, window, [width, height], frames, report),
        (Some(BenchName::Accuracy), _) => bench_accuracy(frames, report),
        (Some(BenchName::Scale), _) => bench_scale(frames, report),
        (Some(BenchName::Auto), _) => bench_auto(report),
        (Some(BenchName::Specialise), _) => bench_specialise(frames, report),
        (Some(BenchName::Shapes), _) => bench_shapes(frames, report),
        (Some(BenchName::Record), _) => bench_record(frames, report),
        (Some(BenchName::Startup), _) => bench_startup(report),
        (Some(BenchName::Limit), _) => bench_limit(frames, report),
        (Some(BenchName::Walk), _) => bench_walk(frames, report),
        (Some(BenchName::Viewer), Some(runs)) => {
            let mut args =
                vec![format!("--width={width}"), format!("--height={height}"), format!("--frames={frames}")];
            if let Some(scene) = scene {
                args.push(format!("--scene={}", scene.display()));
            }
            crate::repeat_bench::repeat_viewer_bench(runs, &args)
        }
        (Some(window @ (BenchName::Viewer | BenchName::Reload | BenchName::Editor)), _) => {
            crate::viewer::run(crate::viewer::ViewerOptions {
                scene_path: scene,
                shader_path: None,
                dialect: None,
                compile_pause: std::time::Duration::from_millis(500),
                knobs: Default::default(),
                vsync: false,
                size: [width, height],
                accumulate: false,
                events: false,
                bench: Some((
                    match window {
                        BenchName::Reload => crate::viewer::BenchKind::Reload(frames.clamp(20, 200)),
                        BenchName::Editor => crate::viewer::BenchKind::Editor,
                        _ => crate::viewer::BenchKind::Frames(frames),
                    },
                    report,
                )),
            })
        }
        (None, _) => {
            let scene = load_scene(scene.as_deref())?;
            let gpu = Gpu::headless()?;
            let result = bench::frame_bench(&gpu, &scene, [width, height], frames, cpu_frames)?;
            bench::publish(
                report.as_deref(),
                "frames.md",
                "The GPU renderer against the CPU reference",
                &result.to_string(),
            )
        }
    }
}

/// `bench passes`: a multipass shader's frame against its passes alone.
fn bench_passes(
    shader: Option<PathBuf>,
    window: bool,
    size: [u32; 2],
    frames: usize,
    report: Option<PathBuf>,
) -> Result<()> {
    let path = shader.unwrap_or_else(|| PathBuf::from("examples/shaders/multipass/glow/passes.toml"));
    if !raysandbox::multipass::is_multipass(&path) {
        bail!(
            "{}: `bench passes` times a multipass shader (a pass manifest or Shadertoy's JSON)",
            path.display()
        );
    }
    let opened = raysandbox::multipass::open(&path)?;
    let passes = raysandbox::multipass::compose(&opened.graph)?;
    let gpu = Gpu::headless()?;
    let mut graph = raysandbox::multipass::runner::PassGraph::new(&gpu, passes)?;
    let result = bench::passes::passes_bench(&gpu, &mut graph, size, frames)?;
    if window {
        drop(graph);
        drop(gpu);
        return crate::viewer::run(crate::viewer::ViewerOptions {
            scene_path: None,
            shader_path: Some(path),
            dialect: None,
            compile_pause: std::time::Duration::from_millis(500),
            knobs: Default::default(),
            vsync: false,
            size,
            accumulate: false,
            events: false,
            bench: Some((crate::viewer::BenchKind::Passes(frames, Box::new(result)), report)),
        });
    }
    bench::publish(
        report.as_deref(),
        "passes.md",
        &format!("A multipass shader's frame against its passes alone ({})", path.display()),
        &result.to_string(),
    )
}

/// `bench accuracy`: every accuracy variant, accumulation and bounces, with their report.
fn bench_accuracy(frames: usize, report: Option<PathBuf>) -> Result<()> {
    let gpu = Gpu::headless()?;
    let rows = bench::accuracy_bench(&gpu, frames.min(20))?;
    let convergence = bench::convergence_bench(&gpu, CONVERGENCE_SIZE)?;
    let bounces = bench::bounce_bench(&gpu, frames.min(20))?;
    let shapes = bench::shape_bench(&gpu, frames.min(20))?;
    let implicits = bench::implicit_bench(&gpu, frames.min(20))?;
    let markdown = format!(
        "{}\n{}\n{}\n{}\n## Implicit surfaces\n\n{}\n### The scene's own functions\n\n{}",
        bench::accuracy_markdown(&rows, &gpu.adapter_summary()),
        bench::auto_report::auto_markdown(&rows),
        bench::convergence_markdown(&convergence, CONVERGENCE_SIZE),
        bench::bounce_markdown(&bounces),
        bench::shapes_markdown(&shapes, &gpu.adapter_summary()),
        bench::implicits_markdown(&implicits, &gpu.adapter_summary())
    );
    bench::publish(report.as_deref(), "accuracy.md", "Accuracy against cost", &markdown)?;
    if let Some(dir) = report {
        std::fs::write(dir.join("accuracy.csv"), bench::accuracy_csv(&rows))?;
        bench::accuracy_plot(&rows, &dir.join("accuracy.png")).map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        bench::convergence_plot(&convergence, &dir.join("accumulation.png"))
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        bench::bounce_plot(&bounces, &dir.join("bounces.png")).map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        bench::implicits_plot(&implicits, &dir.join("implicits.png"))
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        eprintln!(
            "wrote accuracy.csv, accuracy.png, accumulation.png, bounces.png and implicits.png to {}",
            dir.display()
        );
    }
    Ok(())
}

/// `bench scale`: tori of 1 to 1M triangles, BVH against brute force.
fn bench_scale(frames: usize, report: Option<PathBuf>) -> Result<()> {
    let gpu = Gpu::headless()?;
    let rows = bench::scale_bench(&gpu, frames.clamp(1, 10), &bench::scale::SCALE_COUNTS)?;
    let walk = bench::walk_bench(&gpu, frames.clamp(1, 10))?;
    let shapes = bench::shape_scale_bench(&gpu, frames.clamp(1, 10), &bench::shape_scale::SHAPE_COUNTS)?;
    let markdown = format!(
        "{}\n## The walk's targets\n\n{}\n## Shapes\n\n{}",
        bench::scale_markdown(&rows, &gpu.adapter_summary()),
        bench::walk_markdown(&walk, &gpu.adapter_summary()),
        bench::shape_scale_markdown(&shapes, &gpu.adapter_summary())
    );
    bench::publish(report.as_deref(), "scale.md", "Growth with the triangle count", &markdown)?;
    if let Some(dir) = report {
        std::fs::write(dir.join("scale.csv"), bench::scale_csv(&rows))?;
        bench::scale_plot(&rows, &dir.join("scale.png")).map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        eprintln!("wrote scale.csv and scale.png to {}", dir.display());
    }
    Ok(())
}

/// `bench walk`: `bench scale`'s targets for the BVH walk alone (a 99k-triangle sphere
/// filling the image and covering a third), quick enough to compare changes to the walk.
fn bench_walk(frames: usize, report: Option<PathBuf>) -> Result<()> {
    let gpu = Gpu::headless()?;
    let rows = bench::walk_bench(&gpu, frames.clamp(1, 10))?;
    bench::publish(
        report.as_deref(),
        "walk.md",
        "The BVH walk",
        &bench::walk_markdown(&rows, &gpu.adapter_summary()),
    )
}

/// `bench auto`: the sweeps behind `auto`'s thresholds.
fn bench_auto(report: Option<PathBuf>) -> Result<()> {
    let gpu = Gpu::headless()?;
    let sweeps = bench::sweeps::sweeps(&gpu)?;
    let markdown = bench::sweeps::sweeps_markdown(&sweeps, &gpu.adapter_summary());
    bench::publish(report.as_deref(), "auto.md", "The sweeps behind auto", &markdown)
}

/// `bench shapes`: every quadric and torus form, and every implicit root finder, against
/// the f64 roots.
fn bench_shapes(frames: usize, report: Option<PathBuf>) -> Result<()> {
    let gpu = Gpu::headless()?;
    let rows = bench::shape_bench(&gpu, frames.min(20))?;
    let implicits = bench::implicit_bench(&gpu, frames.min(20))?;
    let markdown = format!(
        "{}\n## The scene's own implicit functions\n\n{}",
        bench::shapes_markdown(&rows, &gpu.adapter_summary()),
        bench::implicits_markdown(&implicits, &gpu.adapter_summary())
    );
    bench::publish(report.as_deref(), "shapes.md", "Implicit surfaces", &markdown)?;
    if let Some(dir) = report {
        bench::implicits_plot(&implicits, &dir.join("implicits.png"))
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        eprintln!("wrote implicits.png to {}", dir.display());
    }
    Ok(())
}

/// `bench record`: `raysandbox record`'s speed per output, drawing against encoding.
fn bench_record(frames: usize, report: Option<PathBuf>) -> Result<()> {
    let gpu = Gpu::headless()?;
    let frames = frames.clamp(1, 200) as u32;
    let rows = bench::record::record_bench(&gpu, frames)?;
    let readback_ms = bench::record::readback_ms(&gpu, 20)?;
    let markdown = bench::record::record_markdown(&rows, frames, readback_ms, &gpu.adapter_summary());
    bench::publish(report.as_deref(), "record.md", "Recording", &markdown)
}

/// `bench limit`: the adapter's peak test rates and the tracer's share of them.
fn bench_limit(frames: usize, report: Option<PathBuf>) -> Result<()> {
    let gpu = Gpu::headless()?;
    let frames = frames.clamp(1, 10);
    let peak = bench::limit::peak(&gpu, frames)?;
    let mut rows = Vec::new();
    let builtin = raysandbox::loader::builtin();
    let torus = raysandbox::fixtures::torus_scene(100_000);
    for (case, mut scene) in
        [("Whitted showcase (built-in)", builtin), ("100k-triangle torus (bench scale)", torus)]
    {
        // Both through the tree, so that the reference counts the walk the GPU makes.
        scene.accuracy.accel = raysandbox::accuracy::Accel::Bvh;
        rows.push(bench::limit::achieved(&gpu, case, &scene, frames)?);
    }
    let loads = bench::loads::load_rates(&gpu, frames)?;
    let markdown = format!(
        "{}\n## Memory\n\n{}",
        bench::limit::limit_markdown(&peak, &rows, &gpu.adapter_summary()),
        bench::loads::loads_markdown(&loads)
    );
    bench::publish(report.as_deref(), "limit.md", "The machine's limit", &markdown)
}

/// `bench startup`: pipeline build times per example scene, and a whole 1080p render.
fn bench_startup(report: Option<PathBuf>) -> Result<()> {
    let gpu = Gpu::headless()?;
    let rows = bench::startup::startup_bench(&gpu)?;
    let exe = std::env::current_exe().context("cannot find this program to time a render")?;
    let out = std::env::temp_dir().join(format!("raysandbox-startup-{}.png", std::process::id()));
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/default.toml");
    let (scene, out_arg) = (scene.to_string_lossy().into_owned(), out.to_string_lossy().into_owned());
    let args = ["render", "--scene", &scene, "--width", "1920", "--height", "1080", "--out", &out_arg];
    let render_ms = bench::startup::process_ms(&exe, &args, 3);
    let _ = std::fs::remove_file(&out);
    let markdown = bench::startup::startup_markdown(&rows, render_ms, &gpu.adapter_summary());
    bench::publish(report.as_deref(), "startup.md", "Start-up", &markdown)
}

/// `bench specialise`: specialised pipelines against the generic one.
fn bench_specialise(frames: usize, report: Option<PathBuf>) -> Result<()> {
    let gpu = Gpu::headless()?;
    let rows = bench::specialise_bench(&gpu, frames.clamp(1, 50))?;
    let markdown = bench::specialise_markdown(&rows, &gpu.adapter_summary());
    bench::publish(report.as_deref(), "specialise.md", "Specialised pipelines", &markdown)
}

/// `raysandbox check`'s lines for `scene` after the command line's `knobs`.
fn check_lines(scene: &Scene, decisions: &[raysandbox::auto::Decision], knobs: &KnobArgs) -> Vec<String> {
    let chosen = knobs.chosen();
    raysandbox::check::check_lines(scene, decisions, |knob| {
        Knob::from_name(knob).is_some_and(|k| chosen.is_chosen(k))
    })
}

fn load_scene(path: Option<&Path>) -> Result<Scene> {
    Ok(match path {
        Some(path) => raysandbox::loader::load(path)?,
        None => raysandbox::loader::builtin(),
    })
}

/// The warning for a `resolution` that does not match the film's aspect ratio (pixels
/// that are not square), or `None` when it matches within 1%.
fn non_square_pixels(scene: &Scene, [w, h]: [u32; 2]) -> Option<String> {
    let aspect = scene.camera.film.width / scene.camera.film.height;
    let pixel_aspect = (f64::from(w) / f64::from(h)) / aspect;
    ((pixel_aspect - 1.0).abs() > 0.01).then(|| {
        format!("{w}x{h} does not match the film's aspect ratio {aspect:.4}: pixels will not be square")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_size_is_two_positive_integers() {
        assert_eq!(parse_size("960x540"), Ok([960, 540]));
        assert_eq!(parse_size("1X2"), Ok([1, 2]));
        for bad in ["960", "0x540", "960x0", "-1x5", "axb", "1.5x2"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
        assert!(parse_size("960").unwrap_err().contains("expected WIDTHxHEIGHT"));
        assert!(parse_size("0x1").unwrap_err().contains("positive integers"));
    }

    /// Within 1% of the film's aspect ratio is square; beyond it, either way, is not.
    #[test]
    fn pixels_are_square_within_one_percent_of_the_films_aspect() {
        let mut scene = raysandbox::loader::builtin();
        scene.camera.film.width = 2.0;
        scene.camera.film.height = 1.0;
        assert_eq!(non_square_pixels(&scene, [200, 100]), None);
        assert_eq!(non_square_pixels(&scene, [201, 100]), None, "0.5% off");
        assert_eq!(non_square_pixels(&scene, [199, 100]), None, "0.5% off");
        assert_eq!(
            non_square_pixels(&scene, [203, 100]).as_deref(),
            Some("203x100 does not match the film's aspect ratio 2.0000: pixels will not be square")
        );
        assert!(non_square_pixels(&scene, [197, 100]).is_some(), "1.5% narrow");
        assert!(non_square_pixels(&scene, [100, 200]).is_some());
        assert!(non_square_pixels(&scene, [400, 100]).is_some());
    }
}
