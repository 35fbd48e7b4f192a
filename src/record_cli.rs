//! `raysandbox record`'s command line: the options, the progress bar and Ctrl+C around
//! [`raysandbox::record::record`].

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};

use raysandbox::accuracy::KnobArgs;
use raysandbox::dialect::Dialect;
use raysandbox::gpu::Gpu;
use raysandbox::record::{FrameSink, Gif, GifOptions, Mp4, Pipe, PngSequence, Target, Timing};

/// The options of `raysandbox record`.
#[derive(clap::Args)]
pub struct RecordArgs {
    /// Scene file (TOML); the built-in scene when omitted.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// A fragment shader in any dialect, or a multipass shader (as `render` takes);
    /// the built-in ray tracer when omitted.
    #[arg(long)]
    shader: Option<PathBuf>,
    /// The shader's language, when its extension and text do not tell.
    #[arg(long, value_enum)]
    dialect: Option<Dialect>,
    /// Where to write: a folder for a PNG sequence (frame_00000.png, …), a .gif file or
    /// an .mp4 file (H.264).
    #[arg(long, required_unless_present = "pipe", conflicts_with = "pipe")]
    out: Option<PathBuf>,
    /// Instead of --out: a shell command that reads raw RGBA frames (top row first) on
    /// its standard input, with WIDTH, HEIGHT and FPS in its environment, e.g.
    /// 'ffmpeg -f rawvideo -pix_fmt rgba -s ${WIDTH}x${HEIGHT} -r $FPS -i - out.mp4'.
    #[arg(long)]
    pipe: Option<String>,
    /// Image width in pixels [default: 640, or derived from --height and the film's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    width: Option<u32>,
    /// Image height in pixels [default: derived from the width and the film's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    height: Option<u32>,
    /// Frames per second: frame k is drawn at --start + k / fps.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// How many frames [default: two seconds' worth].
    #[arg(long, conflicts_with = "duration")]
    frames: Option<u32>,
    /// How many seconds, instead of --frames.
    #[arg(long)]
    duration: Option<f64>,
    /// The clock at the first frame, in seconds.
    #[arg(long, default_value_t = 0.0)]
    start: f32,
    /// A turntable: turn the camera this many degrees about its `to`, around its `up`,
    /// over the recording (360: once round).
    #[arg(long, allow_hyphen_values = true)]
    orbit: Option<f64>,
    /// The mouse, in pixels from the top-left, held down from the first frame.
    #[arg(long, value_parser = crate::cli_values::parse_mouse)]
    mouse: Option<[f32; 2]>,
    /// Keep the alpha the shader returns; without it the frames are opaque.
    #[arg(long)]
    alpha: bool,
    /// For a GIF: Floyd–Steinberg dithering against each frame's 256 colours (smooth
    /// gradients instead of bands; larger files).
    #[arg(long)]
    dither: bool,
    /// For a GIF: NeuQuant learns each frame's palette from one pixel in this many,
    /// 1 (the best palette, slowest) to 30 (quickest).
    #[arg(long, default_value_t = Gif::SPEED, value_parser = clap::value_parser!(i32).range(1..=30))]
    gif_speed: i32,
    #[command(flatten)]
    knobs: KnobArgs,
}

/// `raysandbox record`: every frame of a fixed-step clock into the chosen output.
pub fn record(args: RecordArgs) -> Result<()> {
    let RecordArgs {
        scene,
        shader,
        dialect,
        out,
        pipe,
        width,
        height,
        fps,
        frames,
        duration,
        start,
        orbit,
        mouse,
        alpha,
        dither,
        gif_speed,
        knobs,
    } = args;
    let timing = Timing { orbit, ..Timing::new(fps, frames, duration).map_err(anyhow::Error::msg)? };
    if orbit.is_some_and(|d| !d.is_finite()) {
        bail!("--orbit must be a number of degrees");
    }
    let target = match (&out, pipe) {
        (_, Some(command)) => Target::Pipe(command),
        (Some(path), None) => Target::for_path(path).map_err(anyhow::Error::msg)?,
        (None, None) => bail!("record needs --out or --pipe"),
    };
    let setup = raysandbox::snapshot::Setup {
        shader,
        dialect,
        scene,
        width,
        height,
        time: start,
        frames: 1,
        mouse,
        knobs: knobs.chosen(),
        alpha,
    };
    // Composed first: a bad scene or shader fails before any file is made.
    let mut prepared = setup.prepare()?;
    if matches!(target, Target::Mp4(_)) {
        prepared.frame.resolution = even_where_derived(prepared.frame.resolution, [width, height]);
    }
    let size = prepared.frame.resolution;
    target.check_size(size).map_err(anyhow::Error::msg)?;
    if dither && !matches!(target, Target::Gif(_)) {
        bail!("--dither is for GIFs (--out NAME.gif)");
    }
    let gpu = Gpu::headless()?;
    let open = || -> Result<Box<dyn FrameSink>, raysandbox::record::SinkError> {
        Ok(match &target {
            Target::PngSequence(dir) => Box::new(PngSequence::create(dir)?),
            Target::Gif(path) => {
                let options = GifOptions { dither, speed: gif_speed, ..GifOptions::default() };
                Box::new(Gif::create(path, size, fps, options)?)
            }
            Target::Mp4(path) => Box::new(Mp4::create(path, size, fps)?),
            Target::Pipe(command) => Box::new(Pipe::spawn(command, size, fps)?),
        })
    };
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    // A second Ctrl+C while the file is finished is the default: stop at once.
    let handler = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    if let Err(e) = handler {
        log::warn!("Ctrl+C will stop the recording without finishing the file: {e}");
    }
    let bar = progress_bar(timing.frames);
    let recorded = raysandbox::record::record(&gpu, prepared, timing, alpha, open, &cancel, |n| {
        bar.set_position(u64::from(n));
    });
    bar.finish_and_clear();
    let recorded = recorded.context("the recording stopped")?;
    let what = match &target {
        Target::PngSequence(dir) => format!("{} (PNG sequence)", dir.display()),
        Target::Gif(path) | Target::Mp4(path) => path.display().to_string(),
        Target::Pipe(command) => format!("`{command}`"),
    };
    let [w, h] = size;
    if recorded.cancelled {
        eprintln!(
            "cancelled: wrote {} of {} frames to {what} ({w}x{h}, {fps} fps)",
            recorded.frames, timing.frames
        );
        std::process::exit(130);
    }
    eprintln!("wrote {} frames to {what} ({w}x{h}, {fps} fps)", recorded.frames);
    Ok(())
}

/// `size` with each side that was not `asked` for (derived from the film's aspect) made
/// even, as H.264 needs; a side asked for is checked as given.
fn even_where_derived(size: [u32; 2], asked: [Option<u32>; 2]) -> [u32; 2] {
    let even = |s: u32, asked: Option<u32>| if asked.is_none() { (s & !1).max(2) } else { s };
    [even(size[0], asked[0]), even(size[1], asked[1])]
}

/// The terminal's progress bar: frames, frames per second, time spent and left.
fn progress_bar(frames: u32) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(u64::from(frames));
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:32} {pos}/{len} frames  {per_sec}  {elapsed} elapsed, {eta} left",
        )
        .expect("the template is valid"),
    );
    bar
}
