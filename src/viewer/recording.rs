//! The viewer's record control: the current view recorded offline by `raysandbox
//! record`'s code ([`raysandbox::record::record`]) on a worker thread with its own
//! headless GPU device, never by grabbing the window, so the window stays responsive
//! and every frame is exact; the panel shows its progress.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::thread::JoinHandle;

use raysandbox::gpu::Gpu;
use raysandbox::record::{FrameSink, Gif, GifOptions, Mp4, PngSequence, Recorded, Timing};
use raysandbox::snapshot::setup::Prepared;

/// What the record control writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordFormat {
    Mp4,
    Gif,
    Png,
}

impl RecordFormat {
    pub const ALL: [RecordFormat; 3] = [RecordFormat::Mp4, RecordFormat::Gif, RecordFormat::Png];

    pub fn label(self) -> &'static str {
        match self {
            RecordFormat::Mp4 => "MP4 video",
            RecordFormat::Gif => "GIF",
            RecordFormat::Png => "PNG sequence",
        }
    }

    /// The stem and extension of the file (or folder) made in the working directory.
    fn name(self) -> (&'static str, &'static str) {
        match self {
            RecordFormat::Mp4 => ("raysandbox", "mp4"),
            RecordFormat::Gif => ("raysandbox", "gif"),
            RecordFormat::Png => ("raysandbox-frames", ""),
        }
    }

    /// The frame size recorded for an image area of `size`: H.264 needs even sides of
    /// at least 16 pixels.
    pub fn frame_size(self, size: [u32; 2]) -> [u32; 2] {
        match self {
            RecordFormat::Mp4 => size.map(|s| (s & !1).max(16)),
            RecordFormat::Gif | RecordFormat::Png => size.map(|s| s.max(1)),
        }
    }
}

/// The record control's settings, kept across recordings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordSettings {
    pub format: RecordFormat,
    /// How long, from 0 s; a camera path's length when it has one.
    pub seconds: f64,
    pub fps: f64,
}

impl Default for RecordSettings {
    fn default() -> RecordSettings {
        RecordSettings { format: RecordFormat::Mp4, seconds: 4.0, fps: 30.0 }
    }
}

/// A recording running on its worker.
pub struct Recording {
    /// Where it goes.
    pub path: PathBuf,
    /// Frames to record.
    pub total: u32,
    done: Arc<AtomicU32>,
    cancel: Arc<AtomicBool>,
    worker: Option<JoinHandle<Result<Recorded, String>>>,
}

/// How a recording ended.
pub enum Finished {
    Done { path: PathBuf, recorded: Recorded },
    Failed(String),
}

impl Recording {
    /// Starts recording `prepared` (its frame's size and clock) for `settings` into the
    /// first free `raysandbox-N.mp4` (or .gif, or `raysandbox-frames-N/`) in the working
    /// directory.
    pub fn start(prepared: Prepared, settings: RecordSettings) -> Result<Recording, String> {
        let timing = Timing::new(settings.fps, None, Some(settings.seconds))?;
        let (stem, ext) = settings.format.name();
        let path = super::save::free_path(stem, ext);
        let size = prepared.frame.resolution;
        let (fps, format, out) = (settings.fps, settings.format, path.clone());
        let done = Arc::new(AtomicU32::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let (counter, stop) = (done.clone(), cancel.clone());
        let worker = std::thread::Builder::new()
            .name("record".into())
            .spawn(move || -> Result<Recorded, String> {
                let gpu = Gpu::headless().map_err(|e| format!("{e:#}"))?;
                let open = || -> Result<Box<dyn FrameSink>, raysandbox::record::SinkError> {
                    Ok(match format {
                        RecordFormat::Mp4 => Box::new(Mp4::create(&out, size, fps)?),
                        RecordFormat::Gif => Box::new(Gif::create(&out, size, fps, GifOptions::default())?),
                        RecordFormat::Png => Box::new(PngSequence::create(&out)?),
                    })
                };
                raysandbox::record::record(&gpu, prepared, timing, false, open, &stop, |n| {
                    counter.store(n, Ordering::Relaxed)
                })
                .map_err(|e| format!("{e}"))
            })
            .map_err(|e| format!("cannot start the recording: {e}"))?;
        Ok(Recording { path, total: timing.frames, done, cancel, worker: Some(worker) })
    }

    /// Frames written so far.
    pub fn done(&self) -> u32 {
        self.done.load(Ordering::Relaxed)
    }

    /// Stops after the frame in progress; the file is finished and valid.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::SeqCst);
    }

    /// The end, once the worker has finished (without waiting for it).
    pub fn poll(&mut self) -> Option<Finished> {
        if !self.worker.as_ref().is_some_and(JoinHandle::is_finished) {
            return None;
        }
        let worker = self.worker.take()?;
        Some(match worker.join() {
            Ok(Ok(recorded)) => Finished::Done { path: self.path.clone(), recorded },
            Ok(Err(error)) => Finished::Failed(error),
            Err(_) => Finished::Failed("the recording's thread panicked".into()),
        })
    }
}

impl Drop for Recording {
    /// Closing the window mid-recording finishes the file with the frames so far.
    fn drop(&mut self) {
        self.cancel();
        if let Some(worker) = self.worker.take() {
            let _ = worker.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_video_gets_even_sides() {
        assert_eq!(RecordFormat::Mp4.frame_size([641, 359]), [640, 358]);
        assert_eq!(RecordFormat::Mp4.frame_size([9, 3]), [16, 16]);
        assert_eq!(RecordFormat::Gif.frame_size([641, 359]), [641, 359]);
    }
}
