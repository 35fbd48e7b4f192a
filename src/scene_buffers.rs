//! The scene on the GPU: the storage buffers holding src/gpu_scene.rs's flattened
//! scene, and the bind group that ties them (and the frame's uniforms) to the pipeline.

use wgpu::util::DeviceExt;

use crate::frame::RenderError;
use crate::gpu_scene::{
    GpuBvh, GpuBvhNode, GpuLight, GpuMaterial, GpuSceneData, GpuShape, GpuSphere, GpuTriangle,
};
use crate::scene::Material;

/// The scene's GPU buffers and the bind group that ties them to the pipeline.
pub(crate) struct SceneBuffers {
    pub(crate) data: GpuSceneData,
    pub(crate) bind_group: wgpu::BindGroup,
    // The buffers are owned by the bind group too; kept here so that the materials can
    // be rewritten in place, and they are dropped with the scene. Spheres, triangles,
    // materials, lights, BVH nodes, BVH primitives, shapes.
    buffers: [wgpu::Buffer; 7],
    /// The tree, shared with the next scene while the geometry stays the same.
    pub(crate) bvh: std::sync::Arc<GpuBvh>,
}

impl SceneBuffers {
    /// Writes new materials into the material buffer, when their count is unchanged.
    pub(crate) fn set_materials(&mut self, queue: &wgpu::Queue, materials: &[Material]) -> bool {
        if materials.len() != self.data.materials.len() || materials.is_empty() {
            return false;
        }
        self.data.materials = materials.iter().map(GpuMaterial::from_material).collect();
        queue.write_buffer(&self.buffers[2], 0, bytemuck::cast_slice(&self.data.materials));
        true
    }
}

/// Uploads the scene arrays, each padded to at least one element (a binding may not be
/// empty; the shader reads only `*_count` entries).
pub(crate) fn upload_scene(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    frame_buffer: &wgpu::Buffer,
    data: GpuSceneData,
    bvh: std::sync::Arc<GpuBvh>,
) -> Result<SceneBuffers, RenderError> {
    let limit = device.limits().max_storage_buffer_binding_size;
    let storage = |label: &'static str, bytes: &[u8], element: usize| -> Result<wgpu::Buffer, RenderError> {
        let padding = vec![0u8; element];
        let contents = if bytes.is_empty() { &padding[..] } else { bytes };
        if contents.len() as u64 > limit {
            return Err(RenderError::SceneTooLarge { what: label, bytes: contents.len() as u64, limit });
        }
        Ok(device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        }))
    };
    let spheres = storage("spheres", bytemuck::cast_slice(&data.spheres), size_of::<GpuSphere>())?;
    let triangles = storage("triangles", bytemuck::cast_slice(&data.triangles), size_of::<GpuTriangle>())?;
    let materials = storage("materials", bytemuck::cast_slice(&data.materials), size_of::<GpuMaterial>())?;
    let lights = storage("lights", bytemuck::cast_slice(&data.lights), size_of::<GpuLight>())?;
    let nodes = storage("BVH nodes", bytemuck::cast_slice(&bvh.nodes), size_of::<GpuBvhNode>())?;
    let primitives =
        storage("BVH primitives", bytemuck::cast_slice(&bvh.gpu_primitives()), size_of::<u32>())?;
    let shapes = storage("shapes", bytemuck::cast_slice(&data.shapes), size_of::<GpuShape>())?;
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("raytrace scene bind group"),
        layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: frame_buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: spheres.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: triangles.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: materials.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 4, resource: lights.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 5, resource: nodes.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 6, resource: primitives.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 7, resource: shapes.as_entire_binding() },
        ],
    });
    Ok(SceneBuffers {
        data,
        bind_group,
        buffers: [spheres, triangles, materials, lights, nodes, primitives, shapes],
        bvh,
    })
}
