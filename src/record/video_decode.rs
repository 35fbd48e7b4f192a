//! Reads an MP4 that [`super::video::Mp4`] wrote back into images: how the tests (and
//! anyone checking a recording) see the frames a player shows.

use std::path::Path;

use image::RgbaImage;
use openh264::OpenH264API;
use openh264::decoder::{DecodedYUV, Decoder, DecoderConfig};
use openh264::formats::YUVSource;

/// A decoded video.
pub struct DecodedVideo {
    /// Width and height in pixels, as the track says.
    pub size: [u32; 2],
    /// Ticks per second of the track's clock.
    pub timescale: u32,
    /// Each sample's duration in ticks.
    pub durations: Vec<u32>,
    /// The frames in order.
    pub frames: Vec<RgbaImage>,
}

/// Decodes the first video track of the MP4 at `path`.
pub fn decode_mp4(path: &Path) -> Result<DecodedVideo, String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::open(path).map_err(|e| fail(&e))?;
    let length = file.metadata().map_err(|e| fail(&e))?.len();
    let mut reader =
        mp4::Mp4Reader::read_header(std::io::BufReader::new(file), length).map_err(|e| fail(&e))?;
    let (id, track) = reader
        .tracks()
        .iter()
        .find(|(_, t)| matches!(t.track_type(), Ok(mp4::TrackType::Video)))
        .map(|(id, t)| (*id, t))
        .ok_or_else(|| fail(&"no video track"))?;
    let size = [u32::from(track.width()), u32::from(track.height())];
    let timescale = track.timescale();
    let count = track.sample_count();
    // The decoder reads Annex B: start codes before the parameter sets and each unit.
    let mut stream = Vec::new();
    for set in [track.sequence_parameter_set(), track.picture_parameter_set()] {
        stream.extend_from_slice(&[0, 0, 0, 1]);
        stream.extend_from_slice(set.map_err(|e| fail(&e))?);
    }
    let mut decoder = Decoder::with_api_config(OpenH264API::from_source(), DecoderConfig::new())
        .map_err(|e| fail(&format!("cannot start the decoder: {e}")))?;
    let (mut durations, mut frames) = (Vec::new(), Vec::new());
    for sample_id in 1..=count {
        let sample = reader
            .read_sample(id, sample_id)
            .map_err(|e| fail(&e))?
            .ok_or_else(|| fail(&format!("sample {sample_id} is missing")))?;
        durations.push(sample.duration);
        let mut units: &[u8] = &sample.bytes;
        while units.len() >= 4 {
            let n = u32::from_be_bytes([units[0], units[1], units[2], units[3]]) as usize;
            let unit =
                units.get(4..4 + n).ok_or_else(|| fail(&format!("sample {sample_id} is cut short")))?;
            stream.extend_from_slice(&[0, 0, 0, 1]);
            stream.extend_from_slice(unit);
            units = &units[4 + n..];
        }
        let decoded = decoder.decode(&stream).map_err(|e| fail(&format!("sample {sample_id}: {e}")))?;
        stream.clear();
        if let Some(yuv) = decoded {
            frames.push(rgba_of(&yuv));
        }
    }
    for yuv in decoder.flush_remaining().map_err(|e| fail(&e))? {
        frames.push(rgba_of(&yuv));
    }
    Ok(DecodedVideo { size, timescale, durations, frames })
}

fn rgba_of(yuv: &DecodedYUV<'_>) -> RgbaImage {
    let (w, h) = yuv.dimensions();
    let mut pixels = vec![0; w * h * 4];
    yuv.write_rgba8(&mut pixels);
    RgbaImage::from_raw(w as u32, h as u32, pixels).expect("w * h pixels")
}
