//! `raysandbox record`'s video: H.264 by OpenH264 (the `openh264` crate, built from its
//! bundled source) in an MP4 file (the `mp4` crate). Chosen by measurement
//! (docs/reports/record.md): at 640×360 OpenH264 encodes about 100 frames a second on
//! one core here, rav1e's AV1 at its quickest preset 3.8 on two, and OpenH264 decodes
//! too, which the tests use to read the video back.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use image::RgbaImage;
use openh264::OpenH264API;
use openh264::encoder::{BitRate, Encoder, EncoderConfig, FrameRate, IntraFramePeriod, RateControlMode};
use openh264::formats::{RgbaSliceU8, YUVBuffer};

use super::sinks::{FrameSink, SinkError};

/// An H.264 video in an MP4 file, one sample per frame, `1 / fps` apart on a clock of
/// [`Mp4::TIMESCALE`] ticks a second.
pub struct Mp4 {
    path: PathBuf,
    size: [u32; 2],
    fps: f64,
    encoder: Encoder,
    /// Made at the first frame, when the encoder has said its parameter sets.
    writer: Option<mp4::Mp4Writer<BufWriter<File>>>,
    /// The file until the writer takes it.
    file: Option<BufWriter<File>>,
    frames: u64,
}

impl Mp4 {
    /// Ticks per second of the video's clock: frame k starts at `round(k · TIMESCALE /
    /// fps)`, exact for every whole frame rate up to 1,000 and for 29.97.
    pub const TIMESCALE: u32 = 90_000;
    /// Bits per pixel and frame asked of the encoder's rate control: 0.25 keeps a
    /// ray-traced image's edges and gradients (docs/headless.md gives the loss).
    pub const BITS_PER_PIXEL: f64 = 0.25;
    /// A key frame every this many seconds, so that players can seek.
    pub const KEY_EVERY_SECONDS: f64 = 2.0;

    /// An MP4 at `path` of frames of `size` at `fps`. H.264's 4:2:0 colour needs even
    /// sides, which are checked here, before any frame is drawn.
    pub fn create(path: &Path, size: [u32; 2], fps: f64) -> Result<Mp4, SinkError> {
        let io = |e: &dyn std::fmt::Display| SinkError::Io(format!("{}: {e}", path.display()));
        Mp4::check_size(size).map_err(|e| io(&e))?;
        let [w, h] = size;
        let bitrate = (f64::from(w) * f64::from(h) * fps * Mp4::BITS_PER_PIXEL).min(f64::from(u32::MAX));
        let config = EncoderConfig::new()
            .bitrate(BitRate::from_bps(bitrate as u32))
            .max_frame_rate(FrameRate::from_hz(fps as f32))
            // The rate control aims at the bit rate only when it knows the frame rate.
            // Every frame is kept (a skipped frame would shorten the video), which
            // OpenH264's quality and bit-rate modes refuse with a warning on the
            // terminal; its buffer-based mode keeps the same quality here without one.
            .skip_frames(false)
            .rate_control_mode(RateControlMode::Bufferbased)
            .intra_frame_period(IntraFramePeriod::from_num_frames(
                (fps * Mp4::KEY_EVERY_SECONDS).round().max(1.0) as u32,
            ));
        let encoder = Encoder::with_api_config(OpenH264API::from_source(), config)
            .map_err(|e| io(&format!("cannot start the H.264 encoder: {e}")))?;
        let file = File::create(path).map_err(|e| io(&format!("cannot write it: {e}")))?;
        Ok(Mp4 {
            path: path.to_path_buf(),
            size,
            fps,
            encoder,
            writer: None,
            file: Some(BufWriter::new(file)),
            frames: 0,
        })
    }

    /// Whether H.264 here holds frames of `size`: even sides (4:2:0 colour) from 16
    /// pixels to OpenH264's 3840 by 2160 (either way round).
    pub fn check_size(size: [u32; 2]) -> Result<(), String> {
        let [w, h] = size;
        let (long, short) = (w.max(h), w.min(h));
        if w % 2 == 1 || h % 2 == 1 || short < 16 || long > 3840 || short > 2160 {
            let even = |v: u32| (v & !1).max(16);
            return Err(format!(
                "{w}x{h}: an H.264 video needs even sides, at least 16 and at most 3840x2160 \
                 (try --width {} --height {})",
                even(w).min(3840),
                even(h).min(2160)
            ));
        }
        Ok(())
    }

    /// The tick at which frame `k` starts.
    pub fn start_of(k: u64, fps: f64) -> u64 {
        (k as f64 * f64::from(Mp4::TIMESCALE) / fps).round() as u64
    }

    fn io(&self, e: &dyn std::fmt::Display) -> SinkError {
        SinkError::Io(format!("{}: {e}", self.path.display()))
    }

    /// The MP4 writer with its one video track, from the first frame's parameter sets.
    fn start(&mut self, sps: &[u8], pps: &[u8]) -> Result<(), SinkError> {
        let file = self.file.take().ok_or_else(|| self.io(&"the file is gone"))?;
        let brand = |s: &str| s.parse::<mp4::FourCC>().expect("four letters");
        let config = mp4::Mp4Config {
            major_brand: brand("isom"),
            minor_version: 512,
            compatible_brands: ["isom", "iso2", "avc1", "mp41"].map(brand).to_vec(),
            timescale: Mp4::TIMESCALE,
        };
        let mut writer = mp4::Mp4Writer::write_start(file, &config).map_err(|e| self.io(&e))?;
        let avc = mp4::AvcConfig {
            width: self.size[0] as u16,
            height: self.size[1] as u16,
            seq_param_set: sps.to_vec(),
            pic_param_set: pps.to_vec(),
        };
        let track = mp4::TrackConfig {
            track_type: mp4::TrackType::Video,
            timescale: Mp4::TIMESCALE,
            language: "und".into(),
            media_conf: mp4::MediaConfig::AvcConfig(avc),
        };
        writer.add_track(&track).map_err(|e| self.io(&e))?;
        self.writer = Some(writer);
        Ok(())
    }
}

/// A NAL unit without its Annex B start code (`00 00 01` or `00 00 00 01`).
fn without_start_code(nal: &[u8]) -> &[u8] {
    match nal {
        [0, 0, 0, 1, rest @ ..] | [0, 0, 1, rest @ ..] => rest,
        other => other,
    }
}

/// H.264's NAL unit types that matter here.
const NAL_IDR: u8 = 5;
const NAL_SPS: u8 = 7;
const NAL_PPS: u8 = 8;

impl FrameSink for Mp4 {
    fn write(&mut self, k: u32, image: &RgbaImage) -> Result<(), SinkError> {
        let dims = (self.size[0] as usize, self.size[1] as usize);
        let yuv = YUVBuffer::from_rgba8_source(RgbaSliceU8::new(image.as_raw(), dims));
        let stream = self.encoder.encode(&yuv).map_err(|e| SinkError::Io(format!("frame {k}: {e}")))?;
        // MP4 keeps the parameter sets in the track's header and each NAL unit behind
        // its length (AVCC), where the encoder writes start codes (Annex B).
        let (mut sps, mut pps, mut sample, mut sync) = (None, None, Vec::new(), false);
        for l in 0..stream.num_layers() {
            let layer = stream.layer(l).expect("l < num_layers");
            for n in 0..layer.nal_count() {
                let nal = without_start_code(layer.nal_unit(n).expect("n < nal_count"));
                let Some(&header) = nal.first() else { continue };
                match header & 0x1f {
                    NAL_SPS => sps = Some(nal.to_vec()),
                    NAL_PPS => pps = Some(nal.to_vec()),
                    kind => {
                        sync |= kind == NAL_IDR;
                        sample.extend_from_slice(&(nal.len() as u32).to_be_bytes());
                        sample.extend_from_slice(nal);
                    }
                }
            }
        }
        if self.writer.is_none() {
            match (sps, pps) {
                (Some(sps), Some(pps)) => self.start(&sps, &pps)?,
                _ => return Err(self.io(&"the encoder's first frame has no parameter sets")),
            }
        }
        let (start, end) = (Mp4::start_of(self.frames, self.fps), Mp4::start_of(self.frames + 1, self.fps));
        let sample = mp4::Mp4Sample {
            start_time: start,
            duration: (end - start) as u32,
            rendering_offset: 0,
            is_sync: sync,
            bytes: bytes::Bytes::from(sample),
        };
        let path = self.path.clone();
        let writer = self.writer.as_mut().expect("started above");
        writer.write_sample(1, &sample).map_err(|e| SinkError::Io(format!("{}: {e}", path.display())))?;
        self.frames += 1;
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<(), SinkError> {
        match self.writer.take() {
            Some(mut writer) => {
                // The sample tables and the index of the frames: what makes it playable.
                writer.write_end().map_err(|e| self.io(&e))?;
                writer.into_writer().flush().map_err(|e| self.io(&e))
            }
            // No frame was written: there is no video to make; leave no empty file.
            None => {
                drop(self.file.take());
                std::fs::remove_file(&self.path).map_err(|e| self.io(&e))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_start_on_whole_ticks_that_add_up_to_the_duration() {
        assert_eq!(Mp4::start_of(30, 30.0), 90_000);
        assert_eq!(Mp4::start_of(1, 24.0), 3_750);
        // 29.97 fps: 1001 / 30000 s a frame is 3003 ticks.
        assert_eq!(Mp4::start_of(1, 30_000.0 / 1001.0), 3_003);
        assert_eq!(Mp4::start_of(1000, 30_000.0 / 1001.0), 3_003_000);
    }

    #[test]
    fn odd_or_tiny_sizes_are_refused_before_a_frame() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("v.mp4");
        let refused = Mp4::create(&path, [641, 360], 30.0).err().unwrap().to_string();
        assert!(refused.contains("641x360") && refused.contains("--width 640"), "{refused}");
        assert!(Mp4::create(&path, [8, 8], 30.0).is_err());
        assert!(Mp4::check_size([3840, 2160]).is_ok() && Mp4::check_size([2160, 3840]).is_ok());
        assert!(Mp4::check_size([3842, 2160]).is_err() && Mp4::check_size([2200, 2200]).is_err());
        assert!(!path.exists());
    }

    #[test]
    fn start_codes_are_taken_off_nal_units() {
        assert_eq!(without_start_code(&[0, 0, 0, 1, 0x67, 9]), &[0x67, 9]);
        assert_eq!(without_start_code(&[0, 0, 1, 0x68]), &[0x68]);
        assert_eq!(without_start_code(&[0x65, 1]), &[0x65, 1]);
    }
}
