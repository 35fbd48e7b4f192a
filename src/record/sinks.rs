//! Where `raysandbox record`'s frames are written: each sink takes the frames in order
//! and, finished, leaves a complete file (a cancelled recording's too). The PNG sequence
//! and the pipe are here; the GIF and the video have files of their own.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use image::RgbaImage;

/// Why a frame could not be written.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    #[error("{0}")]
    Io(String),
}

/// Takes the frames of a recording in order.
pub trait FrameSink: Send {
    /// Writes frame `k`.
    fn write(&mut self, k: u32, image: &RgbaImage) -> Result<(), SinkError>;
    /// Completes the output after the last frame written.
    fn finish(self: Box<Self>) -> Result<(), SinkError>;
}

/// `frame_00000.png`, `frame_00001.png`, … in a folder (made if missing).
pub struct PngSequence {
    dir: PathBuf,
}

impl PngSequence {
    /// The sequence in `dir`.
    pub fn create(dir: &Path) -> Result<PngSequence, SinkError> {
        std::fs::create_dir_all(dir)
            .map_err(|e| SinkError::Io(format!("cannot make the folder {}: {e}", dir.display())))?;
        Ok(PngSequence { dir: dir.to_path_buf() })
    }

    /// The file of frame `k`.
    pub fn frame_path(dir: &Path, k: u32) -> PathBuf {
        dir.join(format!("frame_{k:05}.png"))
    }
}

impl FrameSink for PngSequence {
    fn write(&mut self, k: u32, image: &RgbaImage) -> Result<(), SinkError> {
        let path = PngSequence::frame_path(&self.dir, k);
        image
            .save_with_format(&path, image::ImageFormat::Png)
            .map_err(|e| SinkError::Io(format!("cannot write {}: {e}", path.display())))
    }

    fn finish(self: Box<Self>) -> Result<(), SinkError> {
        Ok(())
    }
}

/// Raw RGBA frames, top row first, into `sh -c COMMAND`'s standard input. The command
/// sees `WIDTH`, `HEIGHT` and `FPS` in its environment, so that
/// `ffmpeg -f rawvideo -pix_fmt rgba -s ${WIDTH}x${HEIGHT} -r $FPS -i - out.mp4` works.
pub struct Pipe {
    command: String,
    child: Child,
    stdin: Option<ChildStdin>,
}

impl Pipe {
    /// Starts `command` for frames of `size` at `fps`.
    pub fn spawn(command: &str, size: [u32; 2], fps: f64) -> Result<Pipe, SinkError> {
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(command)
            .env("WIDTH", size[0].to_string())
            .env("HEIGHT", size[1].to_string())
            .env("FPS", format!("{fps}"))
            .stdin(Stdio::piped())
            .spawn()
            .map_err(|e| SinkError::Io(format!("cannot start `{command}`: {e}")))?;
        let stdin = child.stdin.take();
        Ok(Pipe { command: command.to_string(), child, stdin })
    }
}

impl FrameSink for Pipe {
    fn write(&mut self, k: u32, image: &RgbaImage) -> Result<(), SinkError> {
        let stdin = self.stdin.as_mut().ok_or_else(|| SinkError::Io("the pipe is closed".into()))?;
        stdin
            .write_all(image.as_raw())
            .map_err(|e| SinkError::Io(format!("`{}` stopped reading at frame {k}: {e}", self.command)))
    }

    fn finish(mut self: Box<Self>) -> Result<(), SinkError> {
        // Closing its input tells the command the frames are over.
        drop(self.stdin.take());
        let status = self.child.wait().map_err(|e| SinkError::Io(format!("`{}`: {e}", self.command)))?;
        if status.success() {
            Ok(())
        } else {
            Err(SinkError::Io(format!("`{}` failed: {status}", self.command)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames() -> Vec<RgbaImage> {
        (0..3u8)
            .map(|k| RgbaImage::from_fn(8, 4, |x, y| image::Rgba([k * 80, x as u8 * 30, y as u8 * 60, 255])))
            .collect()
    }

    #[test]
    fn a_png_sequence_is_numbered_frames() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("seq");
        let mut sink: Box<dyn FrameSink> = Box::new(PngSequence::create(&out).unwrap());
        for (k, f) in frames().iter().enumerate() {
            sink.write(k as u32, f).unwrap();
        }
        sink.finish().unwrap();
        let back = image::open(PngSequence::frame_path(&out, 2)).unwrap().to_rgba8();
        assert_eq!(back, frames()[2]);
    }

    #[test]
    fn the_pipe_gets_every_byte_and_its_size_in_the_environment() {
        let dir = tempfile::tempdir().unwrap();
        let raw = dir.path().join("raw");
        let command = format!("echo $WIDTH $HEIGHT $FPS > '{0}.size'; cat > '{0}'", raw.display());
        let mut sink: Box<dyn FrameSink> = Box::new(Pipe::spawn(&command, [8, 4], 24.0).unwrap());
        for (k, f) in frames().iter().enumerate() {
            sink.write(k as u32, f).unwrap();
        }
        sink.finish().unwrap();
        let bytes = std::fs::read(&raw).unwrap();
        assert_eq!(bytes.len(), 3 * 8 * 4 * 4);
        assert_eq!(&bytes[2 * 128..], frames()[2].as_raw().as_slice());
        assert_eq!(std::fs::read_to_string(raw.with_extension("size")).unwrap().trim(), "8 4 24");
        let failing: Box<dyn FrameSink> = Box::new(Pipe::spawn("exit 3", [8, 4], 24.0).unwrap());
        let error = failing.finish().unwrap_err().to_string();
        assert!(error.contains("`exit 3` failed"), "{error}");
    }
}
