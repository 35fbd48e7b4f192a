//! `raysandbox bench record`: frames per second of `raysandbox record` at 640×360 for the
//! Whitted showcase (the built-in scene) and a GLSL shader, per output, beside the rate
//! of drawing and reading back alone (into an output that keeps nothing), of the
//! output's encoding alone (the same frames, drawn before the clock starts), and the
//! time of one readback alone. The recording is as quick as the slower of drawing and
//! encoding when they overlap (the output runs on its own threads).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use image::RgbaImage;

use crate::gpu::{Gpu, Offscreen};
use crate::record::{
    FrameSink, Gif, GifOptions, Mp4, Pipe, PngSequence, RecordError, SinkError, Timing, record,
};
use crate::renderer::RenderError;
use crate::snapshot::Setup;

/// The outputs measured.
pub const OUTPUTS: [&str; 6] = ["png", "gif", "gif speed 10", "gif dithered", "mp4", "pipe"];

/// The frame size measured.
pub const RECORD_SIZE: [u32; 2] = [640, 360];

/// One case and output.
#[derive(Clone, Debug)]
pub struct RecordRow {
    pub case: &'static str,
    pub output: &'static str,
    /// Frames per second of the whole recording.
    pub total_fps: f64,
    /// Frames per second of drawing and reading back alone.
    pub draw_fps: f64,
    /// Frames per second of the output's encoding alone.
    pub encode_fps: f64,
}

/// An output that keeps nothing, or keeps the frames for the encoding's own timing.
struct Keep(Option<Arc<Mutex<Vec<RgbaImage>>>>);

impl FrameSink for Keep {
    fn write(&mut self, _k: u32, image: &RgbaImage) -> Result<(), SinkError> {
        if let Some(frames) = &self.0 {
            frames.lock().map_err(|_| SinkError::Io("poisoned".into()))?.push(image.clone());
        }
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), SinkError> {
        Ok(())
    }
}

fn open(output: &str, dir: &Path, fps: f64) -> Result<Box<dyn FrameSink>, SinkError> {
    Ok(match output {
        "png" => Box::new(PngSequence::create(&dir.join("png"))?),
        "gif" => Box::new(Gif::create(&dir.join("out.gif"), RECORD_SIZE, fps, GifOptions::default())?),
        "gif speed 10" => {
            let options = GifOptions { speed: 10, ..GifOptions::default() };
            Box::new(Gif::create(&dir.join("slow.gif"), RECORD_SIZE, fps, options)?)
        }
        "gif dithered" => {
            let options = GifOptions { dither: true, ..GifOptions::default() };
            Box::new(Gif::create(&dir.join("dithered.gif"), RECORD_SIZE, fps, options)?)
        }
        "mp4" => Box::new(Mp4::create(&dir.join("out.mp4"), RECORD_SIZE, fps)?),
        _ => Box::new(Pipe::spawn("cat > /dev/null", RECORD_SIZE, fps)?),
    })
}

/// Times `frames` frames of each case into each output.
pub fn record_bench(gpu: &Gpu, frames: u32) -> Result<Vec<RecordRow>, RecordError> {
    let root = env!("CARGO_MANIFEST_DIR");
    let cases: [(&'static str, Setup); 2] = [
        ("Whitted showcase", Setup::scene(Path::new(root).join("examples/scenes/default.toml"))),
        ("raymarch.glsl", Setup::shader(Path::new(root).join("examples/shaders/glsl/raymarch.glsl"))),
    ];
    let dir: PathBuf = std::env::temp_dir().join(format!("raysandbox-bench-record-{}", std::process::id()));
    let timing = Timing::new(30.0, Some(frames.max(1)), None).map_err(SinkError::Io)?;
    let cancel = AtomicBool::new(false);
    let mut rows = Vec::new();
    for (case, setup) in cases {
        let setup = setup.size(RECORD_SIZE[0], RECORD_SIZE[1]);
        let kept = Arc::new(Mutex::new(Vec::new()));
        let into = kept.clone();
        let start = Instant::now();
        record(gpu, setup.prepare()?, timing, false, || Ok(Box::new(Keep(Some(into)))), &cancel, |_| {})?;
        let draw_fps = f64::from(timing.frames) / start.elapsed().as_secs_f64();
        let kept = std::mem::take(&mut *kept.lock().map_err(|_| SinkError::Io("poisoned".into()))?);
        for output in OUTPUTS {
            let mut sink = open(output, &dir, timing.fps)?;
            let start = Instant::now();
            for (k, image) in kept.iter().enumerate() {
                sink.write(k as u32, image)?;
            }
            sink.finish()?;
            let encode_fps = kept.len() as f64 / start.elapsed().as_secs_f64();
            let start = Instant::now();
            record(gpu, setup.prepare()?, timing, false, || open(output, &dir, timing.fps), &cancel, |_| {})?;
            let total_fps = f64::from(timing.frames) / start.elapsed().as_secs_f64();
            log::info!("bench record: {case} to {output}: {total_fps:.2} fps");
            rows.push(RecordRow { case, output, total_fps, draw_fps, encode_fps });
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(rows)
}

/// Milliseconds to copy a frame of [`RECORD_SIZE`] to a buffer and read it back alone,
/// the median of `reads`.
pub fn readback_ms(gpu: &Gpu, reads: u32) -> Result<f64, RenderError> {
    let target = Offscreen::new(&gpu.device, RECORD_SIZE)?;
    let mut times = Vec::new();
    for _ in 0..reads.max(1) {
        let start = Instant::now();
        target.read_rows(gpu, false)?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// The rows as a Markdown table, after the readback's time alone.
pub fn record_markdown(rows: &[RecordRow], frames: u32, readback_ms: f64, adapter: &str) -> String {
    let [w, h] = RECORD_SIZE;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "`raysandbox record` at {w}x{h}, {frames} frames per run, on {adapter}: frames per second \
         of the recording, of drawing and reading back alone, and of the output's encoding \
         alone (the same frames). Each recording's time includes building its pipeline once. \
         The output runs on its own threads and frame k is read back while frame k + 1 draws, \
         so the recording goes at about the slower of the two, unless they share the CPU's cores (lavapipe draws on them too). Reading one frame back alone \
         (copy, map, unpad) takes {readback_ms:.2} ms (median of 20)."
    );
    let _ = writeln!(out);
    let _ = writeln!(out, "| case | output | record fps | draw + readback fps | encode fps | bottleneck |");
    let _ = writeln!(out, "|---|---|---:|---:|---:|---|");
    for r in rows {
        // Lavapipe draws on the same cores the encoder uses: when the recording is well
        // below both rates, the two are sharing the CPU rather than waiting on each other.
        let bottleneck = if r.encode_fps < r.draw_fps {
            "encode"
        } else if r.total_fps < 0.9 * r.draw_fps {
            "shared cores"
        } else {
            "draw"
        };
        let _ = writeln!(
            out,
            "| {} | {} | {:.2} | {:.2} | {:.2} | {bottleneck} |",
            r.case, r.output, r.total_fps, r.draw_fps, r.encode_fps
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_names_the_bottleneck() {
        let row = |total_fps, encode_fps| RecordRow {
            case: "c",
            output: "gif",
            total_fps,
            draw_fps: 5.0,
            encode_fps,
        };
        let table = record_markdown(&[row(2.0, 3.0), row(4.8, 9.0), row(3.0, 9.0)], 10, 1.5, "lavapipe");
        assert!(table.contains("| c | gif | 2.00 | 5.00 | 3.00 | encode |"), "{table}");
        assert!(table.contains("| 4.80 | 5.00 | 9.00 | draw |"), "{table}");
        assert!(table.contains("| 3.00 | 5.00 | 9.00 | shared cores |"), "{table}");
    }
}
