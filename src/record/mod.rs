//! `raysandbox record`: a shader, a scene or a multipass program drawn frame by frame at a
//! fixed step, offline, into a PNG sequence, an animated GIF, an MP4 video or a
//! command's standard input (docs/headless.md, "Recording"). Frame `k` is drawn at `start + k / fps`, with
//! `iFrame = k` and `iTimeDelta = 1 / fps`, each frame reading the one before as its back
//! buffer: what a player at that frame rate shows, whatever the machine's speed. The
//! frames are read back on the render thread and written by the sink on its own thread
//! ([`sinks`]), so encoding overlaps the next frame's drawing.

pub mod animated_gif;
pub mod sinks;
pub mod video;
pub mod video_decode;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use image::RgbaImage;

use crate::camera::Camera;
use crate::camera::keys::CameraKey;
use crate::gpu::{Gpu, OFFSCREEN_FORMAT};
use crate::renderer::{FrameParams, Output, RenderError, Renderer};
use crate::shader::ComposedShader;
use crate::snapshot::SetupError;
use crate::snapshot::setup::Prepared;

pub use animated_gif::{Gif, GifOptions};
pub use sinks::{FrameSink, Pipe, PngSequence, SinkError};
pub use video::Mp4;

/// Where the frames go.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A folder of `frame_00000.png`, `frame_00001.png`, ….
    PngSequence(PathBuf),
    /// An animated GIF.
    Gif(PathBuf),
    /// An H.264 video in an MP4 file.
    Mp4(PathBuf),
    /// Raw RGBA rows, top row first, one frame after the other, into a shell command's
    /// standard input.
    Pipe(String),
}

impl Target {
    /// The target `--out PATH` names: a `.gif` or `.mp4` file, or (no extension, or an
    /// existing folder) a folder for a PNG sequence. Other extensions are refused by name.
    pub fn for_path(path: &Path) -> Result<Target, String> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase) {
            Some(e) if e == "gif" => Ok(Target::Gif(path.to_path_buf())),
            Some(e) if e == "mp4" => Ok(Target::Mp4(path.to_path_buf())),
            _ if path.is_dir() => Ok(Target::PngSequence(path.to_path_buf())),
            None => Ok(Target::PngSequence(path.to_path_buf())),
            Some(other) => Err(format!(
                "--out {}: `.{other}` is not a format `record` writes (a folder for PNGs, .gif or .mp4; \
                 for other formats, --pipe to an encoder such as ffmpeg)",
                path.display()
            )),
        }
    }
}

impl Target {
    /// Whether the target holds frames of `size` (a video's sides must be even): asked
    /// before anything is drawn or made.
    pub fn check_size(&self, size: [u32; 2]) -> Result<(), String> {
        match self {
            Target::Mp4(path) => Mp4::check_size(size).map_err(|e| format!("{}: {e}", path.display())),
            Target::PngSequence(_) | Target::Gif(_) | Target::Pipe(_) => Ok(()),
        }
    }
}

/// Which frames are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Frames per second: the step between frames is `1 / fps` seconds.
    pub fps: f64,
    /// How many frames. (The clock at frame 0 is the prepared frame's `time`.)
    pub frames: u32,
    /// A turntable: the camera turned this many degrees about `to`, around its `up`,
    /// over the recording (frame k by `orbit · k / frames`).
    pub orbit: Option<f64>,
}

impl Timing {
    /// `frames` frames, or `duration` seconds' worth at `fps` (rounded to the nearest
    /// frame, at least one); `frames` wins when both are given.
    pub fn new(fps: f64, frames: Option<u32>, duration: Option<f64>) -> Result<Timing, String> {
        if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
            return Err(format!("--fps {fps}: frames per second must be above 0 and at most 1000"));
        }
        let frames = match (frames, duration) {
            (Some(n), _) => n,
            (None, Some(d)) if d.is_finite() && d > 0.0 => ((d * fps).round() as u32).max(1),
            (None, Some(d)) => return Err(format!("--duration {d}: the duration must be above 0 seconds")),
            (None, None) => (2.0 * fps).round().max(1.0) as u32,
        };
        if frames == 0 || frames > 1_000_000 {
            return Err(format!("{frames} frames: record 1 to 1,000,000"));
        }
        Ok(Timing { fps, frames, orbit: None })
    }
}

/// Why a recording stopped short or did not start.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error(transparent)]
    Setup(#[from] SetupError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Sink(#[from] SinkError),
    #[error("--orbit turns the scene's camera; a multipass shader has none")]
    Orbit,
}

/// How a recording ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Recorded {
    /// Frames written.
    pub frames: u32,
    /// Whether `cancel` stopped it before the last frame.
    pub cancelled: bool,
}

/// Draws `timing`'s frames of `prepared` on `gpu` into the sink `open` makes, calling
/// `progress` with each frame written. The pipelines are built before `open` is called,
/// so a shader that does not build leaves no file. Stops after the frame in progress
/// when `cancel` is set; the sink is finished either way, so what it wrote is a valid
/// file.
pub fn record(
    gpu: &Gpu,
    prepared: Prepared,
    timing: Timing,
    alpha: bool,
    open: impl FnOnce() -> Result<Box<dyn FrameSink>, SinkError>,
    cancel: &AtomicBool,
    mut progress: impl FnMut(u32),
) -> Result<Recorded, RecordError> {
    let mut drawer = Drawer::new(gpu, prepared, timing)?;
    let sink = open()?;
    let (frames_out, frames_in) = mpsc::sync_channel::<(u32, RgbaImage)>(2);
    let writer = std::thread::Builder::new()
        .name("record sink".into())
        .spawn(move || -> Result<u32, SinkError> {
            let mut sink = sink;
            let mut written = 0;
            for (k, image) in frames_in {
                if let Err(e) = sink.write(k, &image) {
                    // The frames before it are kept in a valid file; the error is the news.
                    let _ = sink.finish();
                    return Err(e);
                }
                written += 1;
            }
            sink.finish()?;
            Ok(written)
        })
        .map_err(|e| SinkError::Io(format!("cannot start the writer thread: {e}")))?;
    let mut sent = 0;
    let drawn = drawer.draw(gpu, timing, |k, mut image| {
        if !alpha {
            crate::snapshot::make_opaque(&mut image);
        }
        if frames_out.send((k, image)).is_err() {
            // The writer stopped on an error: it says which when joined.
            return false;
        }
        sent += 1;
        progress(sent);
        !cancel.load(Ordering::SeqCst)
    });
    drop(frames_out);
    let written = writer.join().map_err(|_| SinkError::Io("the writer thread panicked".into()))??;
    drawn?;
    Ok(Recorded { frames: written, cancelled: written < timing.frames })
}

/// `camera` turned by `degrees` about its `to`, around its `up`: `--orbit`'s turntable.
pub fn orbited(camera: &Camera, degrees: f64) -> Camera {
    let turn = glam::DQuat::from_axis_angle(camera.up.normalize(), degrees.to_radians());
    Camera { from: camera.to + turn * (camera.from - camera.to), ..*camera }
}

/// What draws the frames, built before any file is made.
enum Drawer {
    /// A shader (or the built-in ray tracer) over the scene, seen by its camera (on its
    /// path when it has keys).
    Single { renderer: Box<Renderer>, first: FrameParams, camera: Camera, keys: Vec<CameraKey> },
    /// A multipass program.
    Passes { graph: Box<crate::multipass::runner::PassGraph>, first: FrameParams },
}

impl Drawer {
    fn new(gpu: &Gpu, prepared: Prepared, timing: Timing) -> Result<Drawer, RecordError> {
        let first = prepared.frame;
        if let Some(passes) = prepared.passes {
            if timing.orbit.is_some() {
                return Err(RecordError::Orbit);
            }
            let graph = crate::multipass::runner::PassGraph::new(gpu, passes).map_err(SetupError::from)?;
            for warning in prepared.warnings.iter().chain(graph.warnings()) {
                log::warn!("{warning}");
            }
            return Ok(Drawer::Passes { graph: Box::new(graph), first });
        }
        let shader = prepared.shader.unwrap_or_else(ComposedShader::builtin);
        let renderer =
            Renderer::with_shader(&gpu.device, OFFSCREEN_FORMAT, &prepared.scene, Output::Shaded, shader)
                .map_err(SetupError::from)?;
        if let Some(bytes) = &prepared.params {
            renderer.set_params(&gpu.queue, bytes);
        }
        let (camera, keys) = (prepared.scene.camera, prepared.scene.camera_keys);
        Ok(Drawer::Single { renderer: Box::new(renderer), first, camera, keys })
    }

    /// Draws the frames and hands each to `each`, which says whether to go on.
    fn draw(
        &mut self,
        gpu: &Gpu,
        timing: Timing,
        each: impl FnMut(u32, RgbaImage) -> bool,
    ) -> Result<(), RenderError> {
        match self {
            Drawer::Passes { graph, first } => {
                crate::multipass::runner::draw_sequence(gpu, graph, first, timing.frames, timing.fps, each)
            }
            Drawer::Single { renderer, first, camera, keys } => {
                let frame_at = |k: u32| {
                    let mut frame = crate::gpu::sequence_frame_at(first, k, timing.fps);
                    let mut seen = *camera;
                    if !keys.is_empty() {
                        // The f32 clock the frame gets, as `render --time` takes it.
                        seen = crate::camera::keys::camera_at(keys, f64::from(frame.time));
                    }
                    if let Some(degrees) = timing.orbit {
                        seen = orbited(&seen, degrees * f64::from(k) / f64::from(timing.frames));
                    }
                    // A path's keys and a turn about `up` make valid cameras (the scene
                    // checked its keys); the first frame's view is kept otherwise.
                    if let Ok(view) = FrameParams::new(&seen, frame.resolution) {
                        (frame.basis, frame.film, frame.lens) = (view.basis, view.film, view.lens);
                    }
                    frame
                };
                crate::gpu::draw_sequence(gpu, renderer, timing.frames, frame_at, each)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_output_path_picks_the_format() {
        assert_eq!(Target::for_path(Path::new("a.gif")), Ok(Target::Gif("a.gif".into())));
        assert_eq!(Target::for_path(Path::new("A.GIF")), Ok(Target::Gif("A.GIF".into())));
        assert_eq!(Target::for_path(Path::new("frames")), Ok(Target::PngSequence("frames".into())));
        assert_eq!(Target::for_path(Path::new("v.MP4")), Ok(Target::Mp4("v.MP4".into())));
        let refused = Target::for_path(Path::new("out.webm")).unwrap_err();
        assert!(refused.contains("`.webm`") && refused.contains("--pipe"), "{refused}");
    }

    /// A quarter turn about +y moves an eye on +z to +x, keeping its distance and `to`.
    #[test]
    fn the_orbit_turns_the_eye_about_to() {
        use glam::DVec3;
        let camera = Camera {
            from: DVec3::new(1.0, 2.0, 5.0),
            to: DVec3::new(1.0, 0.0, 0.0),
            up: DVec3::Y,
            film: crate::camera::Film::default(),
            lens: crate::camera::Lens::default(),
        };
        let turned = orbited(&camera, 90.0);
        assert!((turned.from - DVec3::new(6.0, 2.0, 0.0)).length() < 1e-12, "{}", turned.from);
        assert_eq!((turned.to, turned.up), (camera.to, camera.up));
        assert!((orbited(&camera, 360.0).from - camera.from).length() < 1e-12);
    }

    #[test]
    fn the_timing_counts_frames_from_the_duration_or_takes_them() {
        assert_eq!(Timing::new(30.0, None, Some(2.0)).unwrap().frames, 60);
        assert_eq!(Timing::new(24.0, None, Some(0.01)).unwrap().frames, 1);
        assert_eq!(Timing::new(30.0, Some(7), Some(2.0)).unwrap().frames, 7);
        assert_eq!(Timing::new(30.0, None, None).unwrap().frames, 60);
        assert!(Timing::new(0.0, None, None).unwrap_err().contains("--fps 0"));
        assert!(Timing::new(30.0, None, Some(-1.0)).unwrap_err().contains("--duration -1"));
        assert!(Timing::new(30.0, Some(0), None).is_err());
    }
}
