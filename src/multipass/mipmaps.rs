//! Mipmaps of a buffer, made on the GPU after every frame's pass, as Shadertoy makes them
//! for a buffer that a channel reads with the `mipmap` filter: each level drawn from the
//! one above by a bilinear read at the centre of every 2x2 block, their mean.

use std::borrow::Cow;

/// The downsampling pipeline of one buffer format.
pub struct Downsampler {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

/// One buffer texture's levels: the bind group reading level `k` for drawing level
/// `k + 1`, and the view of level `k + 1`.
pub struct Chain {
    steps: Vec<(wgpu::BindGroup, wgpu::TextureView)>,
}

const SHADER: &str = "
@group(0) @binding(0) var above: texture_2d<f32>;
@group(0) @binding(1) var linear: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let size = max(vec2<f32>(textureDimensions(above)) / 2.0, vec2<f32>(1.0));
    return textureSampleLevel(above, linear, position.xy / floor(size), 0.0);
}
";

impl Downsampler {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Downsampler {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("buffer mipmaps"),
            source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(SHADER)),
        });
        let layout = crate::pipeline::texture_sampler_layout(device, "buffer mipmaps", true);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("buffer mipmaps"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = crate::pipeline::fullscreen_pipeline(
            device,
            "buffer mipmaps",
            &module,
            &pipeline_layout,
            format,
            &[],
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("buffer mipmaps"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Downsampler { pipeline, layout, sampler }
    }

    /// The steps that fill `texture`'s levels below the first.
    pub fn chain(&self, device: &wgpu::Device, texture: &wgpu::Texture) -> Chain {
        let level = |k: u32| {
            texture.create_view(&wgpu::TextureViewDescriptor {
                base_mip_level: k,
                mip_level_count: Some(1),
                ..Default::default()
            })
        };
        let steps = (1..texture.mip_level_count())
            .map(|k| {
                let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("buffer mipmap level"),
                    layout: &self.layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::TextureView(&level(k - 1)),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::Sampler(&self.sampler),
                        },
                    ],
                });
                (group, level(k))
            })
            .collect();
        Chain { steps }
    }

    /// Records the drawing of `chain`'s levels, each from the one above.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, chain: &Chain) {
        for (group, target) in &chain.steps {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("buffer mipmap level"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

/// The number of levels of a full chain for `size`.
pub fn levels([width, height]: [u32; 2]) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_full_chain_ends_at_one_pixel() {
        assert_eq!(super::levels([1, 1]), 1);
        assert_eq!(super::levels([8, 3]), 4);
        assert_eq!(super::levels([9, 2]), 4);
        assert_eq!(super::levels([640, 360]), 10);
    }
}
