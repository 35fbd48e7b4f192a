//! Progressive accumulation: jittered frames averaged into a running mean that lives in
//! an f32 target, so that it keeps converging for thousands of frames (an 8-bit target
//! stops resolving a frame's 1/n share after a few dozen).
//!
//! A renderer built with `Accuracy::progressive` (for a shader that declares the
//! `PROGRESSIVE` constant) draws into [`ACCUMULATION_FORMAT`]: frame n reads the mean of
//! frames 0..n from its previous frame and writes the mean of 0..=n. The viewer does
//! this in its window; [`render_accumulated`] does it headless, for the accuracy report
//! and the tests, and [`read_linear`] reads such a target back.

use crate::gpu::Gpu;
use crate::reference::{ReferenceImage, linear_to_srgb8};
use crate::renderer::{FrameParams, RenderError, RenderExtras, Renderer};

/// The format of accumulating targets, defined beside the pipelines that draw into it.
pub use crate::pipeline::ACCUMULATION_FORMAT;

/// Linear RGBA in f32, as an accumulating target holds it.
#[derive(Clone, Debug)]
pub struct LinearImage {
    pub width: u32,
    pub height: u32,
    /// Row-major from the top-left.
    pub pixels: Vec<[f32; 4]>,
}

impl LinearImage {
    /// Clamped, sRGB-encoded 8-bit RGBA, as an sRGB texture would store it.
    pub fn to_rgba8(&self) -> image::RgbaImage {
        let bytes = self
            .pixels
            .iter()
            .flat_map(|p| [0, 1, 2].map(|c| linear_to_srgb8(f64::from(p[c]))).into_iter().chain([255]))
            .collect();
        image::RgbaImage::from_raw(self.width, self.height, bytes).expect("width * height pixels")
    }

    /// Mean absolute difference from `reference` over the RGB channels of every pixel,
    /// in linear colour, with no 8-bit rounding on either side.
    pub fn mean_error(&self, reference: &ReferenceImage) -> f64 {
        assert_eq!((self.width, self.height), (reference.width, reference.height), "same size");
        let sum: f64 = self
            .pixels
            .iter()
            .zip(&reference.color)
            .map(|(p, r)| {
                (f64::from(p[0]) - r.x).abs() + (f64::from(p[1]) - r.y).abs() + (f64::from(p[2]) - r.z).abs()
            })
            .sum();
        sum / (3.0 * self.pixels.len().max(1) as f64)
    }
}

/// Renders `frames` progressive frames of `frame` (each with its own jitter: frame
/// index k is frame k of the mean) and reads back their mean. The renderer must be
/// built with progressive accumulation.
pub fn render_accumulated(
    gpu: &Gpu,
    renderer: &Renderer,
    frame: &FrameParams,
    frames: u32,
) -> Result<LinearImage, RenderError> {
    draw_frames(gpu, renderer, frame, 0..frames.max(1))
}

/// Frame `n` of the progressive sequence (its jitter, its weight in the mean) drawn over
/// a black history instead of the mean of frames `0..n`: the shader writes `w * frame`
/// where over the mean it writes `(1 - w) * mean + w * frame`, so the two tell the
/// weight `w` apart from the frame (tests/suite/accumulation.rs).
pub fn render_over_black(
    gpu: &Gpu,
    renderer: &Renderer,
    frame: &FrameParams,
    n: u32,
) -> Result<LinearImage, RenderError> {
    draw_frames(gpu, renderer, frame, n..n + 1)
}

/// Draws progressive frames `frames` in turn, each over the one before; the first over
/// a black history (wgpu zero-initialises the targets). Reads back the last.
fn draw_frames(
    gpu: &Gpu,
    renderer: &Renderer,
    frame: &FrameParams,
    frames: std::ops::Range<u32>,
) -> Result<LinearImage, RenderError> {
    if renderer.target_format() != ACCUMULATION_FORMAT {
        return Err(RenderError::Pipeline(format!(
            "accumulation needs a renderer built with progressive accumulation (it draws {:?})",
            renderer.target_format()
        )));
    }
    let targets = [0, 1].map(|k| accumulation_target(&gpu.device, frame.resolution, k));
    let history = targets.each_ref().map(|(_, view)| renderer.history_bind_group(&gpu.device, view));
    let mut last = 0;
    for k in frames {
        let (read, write) = ((k as usize + 1) % 2, k as usize % 2);
        let params = FrameParams { accumulated: k, frame_index: k, ..*frame };
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("accumulated frame") });
        let extras = RenderExtras { history: Some(&history[read]), ..Default::default() };
        renderer.render_with(&gpu.queue, &mut encoder, &targets[write].1, &params, extras);
        // One submit per frame: each frame's uniforms take effect at its submit.
        gpu.queue.submit([encoder.finish()]);
        last = write;
    }
    read_linear(gpu, &targets[last].0)
}

fn accumulation_target(
    device: &wgpu::Device,
    size: [u32; 2],
    k: usize,
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(["accumulation target A", "accumulation target B"][k]),
        size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: ACCUMULATION_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&Default::default());
    (texture, view)
}

/// Reads an [`ACCUMULATION_FORMAT`] texture (with `COPY_SRC`) back, waiting for the GPU.
pub fn read_linear(gpu: &Gpu, texture: &wgpu::Texture) -> Result<LinearImage, RenderError> {
    if texture.format() != ACCUMULATION_FORMAT {
        return Err(RenderError::Readback(format!("{:?} is not an accumulation target", texture.format())));
    }
    let (width, height) = (texture.width(), texture.height());
    let row_bytes = width * 16;
    // Rows of a texture-to-buffer copy must start at multiples of 256 bytes.
    let padded = row_bytes.next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("accumulation readback"),
        size: u64::from(padded) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("accumulation readback") });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
    );
    gpu.queue.submit([encoder.finish()]);
    let slice = buffer.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    gpu.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Readback(e.to_string()))?;
    receiver
        .recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let mut pixels = Vec::with_capacity(width as usize * height as usize);
    {
        let mapped = slice.get_mapped_range().map_err(|e| RenderError::Readback(e.to_string()))?;
        for row in mapped.chunks_exact(padded as usize) {
            pixels.extend(
                row[..row_bytes as usize].chunks_exact(16).map(bytemuck::pod_read_unaligned::<[f32; 4]>),
            );
        }
    }
    buffer.unmap();
    Ok(LinearImage { width, height, pixels })
}
