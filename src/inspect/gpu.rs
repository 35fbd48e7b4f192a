//! The GPU's column of the ray inspector: the built-in tracer's debug pipeline
//! ([`Output::Inspect`], shaders/inspect.wgsl) draws the frame and writes one pixel's
//! rays into its log, which is read back here. The values are the GPU's own, from the
//! pipeline that draws the image: nothing is recomputed on the CPU.

use crate::frame::{FrameParams, Output, RenderError};
use crate::gpu::{Gpu, OFFSCREEN_FORMAT, Offscreen};
use crate::gpu_scene::{GpuInspectHeader, GpuInspectRay, INSPECT_LOG_BYTES, INSPECT_MAX_RAYS};
use crate::renderer::Renderer;
use crate::scene::Scene;

/// What the debug pipeline wrote for one pixel.
#[derive(Clone, Debug)]
pub struct GpuInspected {
    pub header: GpuInspectHeader,
    /// The rays recorded, `header.count` of them.
    pub rays: Vec<GpuInspectRay>,
    /// The frame the debug pipeline drew, sRGB-encoded.
    pub image: image::RgbaImage,
}

/// The debug pipeline's renderer for `scene` ([`Output::Inspect`]): keep it to inspect
/// more pixels of the same scene and knobs without building it again.
pub fn inspect_renderer(gpu: &Gpu, scene: &Scene) -> Result<Renderer, RenderError> {
    Renderer::new(&gpu.device, OFFSCREEN_FORMAT, scene, Output::Inspect)
}

/// Draws `scene` from `frame` with the debug pipeline and reads back `pixel`'s rays
/// (column, row from the top). An error where the pixel is outside the image.
pub fn gpu_inspect(
    gpu: &Gpu,
    scene: &Scene,
    frame: &FrameParams,
    pixel: [u32; 2],
) -> Result<GpuInspected, RenderError> {
    gpu_inspect_with(gpu, &inspect_renderer(gpu, scene)?, frame, pixel)
}

/// [`gpu_inspect`] with a debug renderer made by [`inspect_renderer`].
pub fn gpu_inspect_with(
    gpu: &Gpu,
    renderer: &Renderer,
    frame: &FrameParams,
    pixel: [u32; 2],
) -> Result<GpuInspected, RenderError> {
    let [width, height] = frame.resolution;
    if pixel[0] >= width || pixel[1] >= height {
        return Err(RenderError::Pipeline(format!(
            "pixel {},{} is outside the {width}x{height} image",
            pixel[0], pixel[1]
        )));
    }
    let log = renderer.inspect_log().ok_or_else(|| {
        RenderError::Pipeline(
            "this shader writes no inspect log: only the built-in ray tracer does".to_string(),
        )
    })?;
    let header = GpuInspectHeader { pixel, ..Default::default() };
    gpu.queue.write_buffer(log, 0, bytemuck::bytes_of(&header));
    let target = Offscreen::new(&gpu.device, frame.resolution)?;
    let image = target.render_to_image(gpu, renderer, frame)?;
    let bytes = read_buffer(gpu, log)?;
    let (head, rest) = bytes.split_at(size_of::<GpuInspectHeader>());
    let header: GpuInspectHeader = bytemuck::pod_read_unaligned(head);
    let count = (header.count as usize).min(INSPECT_MAX_RAYS);
    let rays =
        rest.chunks_exact(size_of::<GpuInspectRay>()).take(count).map(bytemuck::pod_read_unaligned).collect();
    Ok(GpuInspected { header, rays, image })
}

/// The bytes of `buffer` (the log, [`INSPECT_LOG_BYTES`] long), copied out and mapped.
fn read_buffer(gpu: &Gpu, buffer: &wgpu::Buffer) -> Result<Vec<u8>, RenderError> {
    let size = INSPECT_LOG_BYTES as u64;
    let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("inspect log readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("inspect log copy") });
    encoder.copy_buffer_to_buffer(buffer, 0, &readback, 0, size);
    let submission = gpu.queue.submit([encoder.finish()]);
    let slice = readback.slice(..);
    crate::gpu::map_for_reading(gpu, &slice, submission)?;
    let bytes = slice.get_mapped_range().map_err(|e| RenderError::Readback(e.to_string()))?.to_vec();
    readback.unmap();
    Ok(bytes)
}
