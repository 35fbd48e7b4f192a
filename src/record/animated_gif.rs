//! `raysandbox record`'s animated GIF: each frame quantised to its own 256 colours by
//! NeuQuant (`color_quant`), optionally with Floyd–Steinberg dithering, and LZW-compressed
//! on worker threads, so that several frames are encoded at once; the frames reach the
//! file in order.

use std::collections::VecDeque;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, mpsc};
use std::thread::JoinHandle;

use image::RgbaImage;

use super::sinks::{FrameSink, SinkError};

/// How frames are quantised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GifOptions {
    /// Floyd–Steinberg error diffusion against the frame's palette: smooth gradients
    /// instead of bands, at some cost in file size.
    pub dither: bool,
    /// NeuQuant's sampling factor, 1 to 30: it learns the palette from one pixel in
    /// `speed`. 1 is the best palette and the slowest; see [`Gif::SPEED`].
    pub speed: i32,
    /// Threads that quantise and compress frames (at least one).
    pub workers: usize,
}

impl Default for GifOptions {
    /// No dithering, [`Gif::SPEED`], one worker a core (at most eight).
    fn default() -> GifOptions {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        GifOptions { dither: false, speed: Gif::SPEED, workers: cores.min(8) }
    }
}

/// A frame to quantise, and where its GIF frame goes.
struct Job {
    pixels: Vec<u8>,
    reply: mpsc::SyncSender<gif::Frame<'static>>,
}

/// An animated GIF that loops, each frame `1 / fps` apart (rounded to GIF's hundredths
/// of a second).
pub struct Gif {
    path: PathBuf,
    encoder: gif::Encoder<std::io::BufWriter<std::fs::File>>,
    jobs: Option<mpsc::Sender<Job>>,
    /// Frames handed to the workers, oldest first.
    pending: VecDeque<mpsc::Receiver<gif::Frame<'static>>>,
    workers: Vec<JoinHandle<()>>,
}

impl Gif {
    /// NeuQuant's sampling factor by default: the quickest. Learning the palette is
    /// most of a frame's encoding; measured on a 640×360 frame of the Whitted showcase
    /// (docs/headless.md), 30 learns in 5.7 ms against 17.6 ms at the `gif` crate's 10,
    /// for a mean colour error of 0.0032 against 0.0026 (both under one level), and on two
    /// cores that lavapipe shares, the encoder's time is the drawing's loss.
    pub const SPEED: i32 = 30;

    /// A GIF at `path` of frames of `size`, `1 / fps` apart.
    pub fn create(path: &Path, size: [u32; 2], fps: f64, options: GifOptions) -> Result<Gif, SinkError> {
        let io = |e: &dyn std::fmt::Display| SinkError::Io(format!("{}: {e}", path.display()));
        if !(1..=30).contains(&options.speed) {
            return Err(io(&format!("GIF speed {}: NeuQuant's sampling factor is 1 to 30", options.speed)));
        }
        let side = |v: u32| {
            u16::try_from(v).map_err(|_| io(&format!("{v} pixels: a GIF is at most 65,535 wide and high")))
        };
        let size = [side(size[0])?, side(size[1])?];
        let file = std::fs::File::create(path).map_err(|e| io(&format!("cannot write it: {e}")))?;
        let mut encoder =
            gif::Encoder::new(std::io::BufWriter::new(file), size[0], size[1], &[]).map_err(|e| io(&e))?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| io(&e))?;
        let delay = (100.0 / fps).round().clamp(1.0, f64::from(u16::MAX)) as u16;
        let (jobs, queue) = mpsc::channel::<Job>();
        let queue = Arc::new(Mutex::new(queue));
        let workers = (0..options.workers.max(1))
            .map(|n| {
                let queue = queue.clone();
                std::thread::Builder::new()
                    .name(format!("gif {n}"))
                    .spawn(move || work(&queue, size, delay, options))
                    .map_err(|e| io(&format!("cannot start a GIF worker: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Gif { path: path.to_path_buf(), encoder, jobs: Some(jobs), pending: VecDeque::new(), workers })
    }

    /// Writes the oldest pending frame once its worker has made it.
    fn write_oldest(&mut self) -> Result<(), SinkError> {
        let Some(reply) = self.pending.pop_front() else { return Ok(()) };
        let frame = reply.recv().map_err(|_| SinkError::Io("a GIF worker stopped".into()))?;
        self.encoder
            .write_lzw_pre_encoded_frame(&frame)
            .map_err(|e| SinkError::Io(format!("{}: {e}", self.path.display())))
    }
}

/// A worker: frames from `queue` until it closes, each quantised and compressed.
fn work(queue: &Mutex<mpsc::Receiver<Job>>, size: [u16; 2], delay: u16, options: GifOptions) {
    loop {
        // The lock is held only to take a job, not while working on it.
        let job = match queue.lock() {
            Ok(queue) => queue.recv(),
            Err(_) => return,
        };
        let Ok(Job { mut pixels, reply }) = job else { return };
        let mut frame = quantise(size, &mut pixels, options.speed, options.dither);
        frame.delay = delay;
        frame.make_lzw_pre_encoded();
        // The sink may have stopped on an error; then nobody waits for the frame.
        let _ = reply.send(frame);
    }
}

/// An RGBA frame as a GIF frame of at most 256 colours, NeuQuant's sampling factor
/// `speed` (1 to 30).
pub fn quantise(size: [u16; 2], pixels: &mut [u8], speed: i32, dither: bool) -> gif::Frame<'static> {
    if !dither {
        return gif::Frame::from_rgba_speed(size[0], size[1], pixels, speed);
    }
    let quant = color_quant::NeuQuant::new(speed, 256, pixels);
    let indices = diffused(usize::from(size[0]), pixels, &quant);
    let transparent = pixels.chunks_exact(4).find(|p| p[3] == 0).map(|p| quant.index_of(p) as u8);
    gif::Frame::from_palette_pixels(size[0], size[1], indices, quant.color_map_rgb(), transparent)
}

/// Floyd–Steinberg: each opaque pixel takes the palette colour nearest to it plus the
/// error its neighbours above and to the left passed on, and passes its own error on
/// (7/16 right, 3/16 below left, 5/16 below, 1/16 below right). Transparent pixels take
/// their own colour and pass nothing on.
fn diffused(width: usize, pixels: &[u8], quant: &color_quant::NeuQuant) -> Vec<u8> {
    let palette = quant.color_map_rgba();
    // This row's and the next row's carried error, with a pixel of margin each side.
    let (mut row, mut next) = (vec![[0f32; 3]; width + 2], vec![[0f32; 3]; width + 2]);
    let mut indices = Vec::with_capacity(pixels.len() / 4);
    for line in pixels.chunks_exact(width * 4) {
        for (x, p) in line.chunks_exact(4).enumerate() {
            if p[3] == 0 {
                indices.push(quant.index_of(p) as u8);
                continue;
            }
            let want: [f32; 3] = std::array::from_fn(|c| f32::from(p[c]) + row[x + 1][c]);
            let asked = [want[0], want[1], want[2]].map(|v| v.round().clamp(0.0, 255.0) as u8);
            let index = quant.index_of(&[asked[0], asked[1], asked[2], 255]);
            indices.push(index as u8);
            for c in 0..3 {
                let error = want[c] - f32::from(palette[index * 4 + c]);
                row[x + 2][c] += error * 7.0 / 16.0;
                next[x][c] += error * 3.0 / 16.0;
                next[x + 1][c] += error * 5.0 / 16.0;
                next[x + 2][c] += error / 16.0;
            }
        }
        std::mem::swap(&mut row, &mut next);
        next.fill([0.0; 3]);
    }
    indices
}

impl FrameSink for Gif {
    fn write(&mut self, _k: u32, image: &RgbaImage) -> Result<(), SinkError> {
        let (reply, frame) = mpsc::sync_channel(1);
        let job = Job { pixels: image.as_raw().clone(), reply };
        let jobs = self.jobs.as_ref().ok_or_else(|| SinkError::Io("the GIF is finished".into()))?;
        jobs.send(job).map_err(|_| SinkError::Io("the GIF workers stopped".into()))?;
        self.pending.push_back(frame);
        // Up to two frames a worker in flight: enough to keep them busy, few in memory.
        while self.pending.len() > 2 * self.workers.len() {
            self.write_oldest()?;
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<(), SinkError> {
        drop(self.jobs.take());
        while !self.pending.is_empty() {
            self.write_oldest()?;
        }
        for worker in std::mem::take(&mut self.workers) {
            worker.join().map_err(|_| SinkError::Io("a GIF worker panicked".into()))?;
        }
        let Gif { path, encoder, .. } = *self;
        let io = |e: &dyn std::fmt::Display| SinkError::Io(format!("{}: {e}", path.display()));
        // The trailer, then the buffered bytes to the file.
        let mut file = encoder.into_inner().map_err(|e| io(&e))?;
        file.flush().map_err(|e| io(&e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A gradient of far more than 256 colours.
    fn gradient(w: u32, h: u32) -> RgbaImage {
        RgbaImage::from_fn(w, h, |x, y| {
            image::Rgba([(x * 255 / (w - 1)) as u8, (y * 255 / (h - 1)) as u8, ((x + y) % 256) as u8, 255])
        })
    }

    fn colours(frame: &gif::Frame<'_>) -> Vec<[f32; 3]> {
        let palette = frame.palette.as_ref().unwrap();
        frame
            .buffer
            .iter()
            .map(|&i| std::array::from_fn(|c| f32::from(palette[usize::from(i) * 3 + c])))
            .collect()
    }

    /// Mean error of 8×8 block averages: what the eye sees from a distance.
    fn blurred_error(image: &RgbaImage, got: &[[f32; 3]]) -> f32 {
        let (w, h) = image.dimensions();
        let mut total = 0.0;
        for by in (0..h).step_by(8) {
            for bx in (0..w).step_by(8) {
                let (mut want, mut seen) = ([0f32; 3], [0f32; 3]);
                for y in by..by + 8 {
                    for x in bx..bx + 8 {
                        let (pixel, quantised) = (image.get_pixel(x, y).0, got[(y * w + x) as usize]);
                        for c in 0..3 {
                            want[c] += f32::from(pixel[c]);
                            seen[c] += quantised[c];
                        }
                    }
                }
                total += want.iter().zip(seen).map(|(a, b)| (a - b).abs()).sum::<f32>() / 64.0;
            }
        }
        total / (w * h / 64 * 3) as f32
    }

    /// Dithering trades per-pixel error for the right colour on average: 8×8 blocks of
    /// the dithered frame are closer to the gradient's than the banded frame's.
    #[test]
    fn dithering_keeps_a_gradient_right_on_average() {
        let image = gradient(256, 128);
        // NeuQuant at 10, the `gif` crate's balance (measured: 2.1 against 4.0 levels);
        // at 30, the default, the palette itself misses more of the gradient (3.0
        // against 5.0), which no diffusion mends.
        let banded = quantise([256, 128], &mut image.as_raw().clone(), 10, false);
        let dithered = quantise([256, 128], &mut image.as_raw().clone(), 10, true);
        let (banded, dithered) =
            (blurred_error(&image, &colours(&banded)), blurred_error(&image, &colours(&dithered)));
        assert!(dithered < 0.6 * banded, "dithered {dithered} against banded {banded} levels");
    }

    /// Frames are quantised on their own, so the file is the same whatever the number
    /// of workers, and each frame reaches it in order.
    #[test]
    fn the_workers_write_the_same_file_as_one() {
        let dir = tempfile::tempdir().unwrap();
        let frames: Vec<RgbaImage> = (0..7u32)
            .map(|k| {
                RgbaImage::from_fn(40, 20, |x, y| {
                    image::Rgba([(x * 6) as u8, (y * 12) as u8, (k * 30) as u8, 255])
                })
            })
            .collect();
        let write = |name: &str, workers: usize| {
            let path = dir.path().join(name);
            let options = GifOptions { dither: true, speed: 10, workers };
            let mut sink: Box<dyn FrameSink> = Box::new(Gif::create(&path, [40, 20], 10.0, options).unwrap());
            for (k, f) in frames.iter().enumerate() {
                sink.write(k as u32, f).unwrap();
            }
            sink.finish().unwrap();
            std::fs::read(path).unwrap()
        };
        let one = write("one.gif", 1);
        assert_eq!(write("three.gif", 3), one);
        let mut decoder = gif::DecodeOptions::new().read_info(std::io::Cursor::new(one)).unwrap();
        let mut blues = Vec::new();
        while let Some(frame) = decoder.read_next_frame().unwrap() {
            // Each frame has its own palette.
            let palette = frame.palette.as_ref().unwrap();
            blues.push(palette[usize::from(frame.buffer[0]) * 3 + 2]);
        }
        assert_eq!(blues.len(), 7);
        assert!(blues.windows(2).all(|w| w[0] < w[1]), "frames in order: {blues:?}");
    }
}
