//! `raysandbox bench limit`, memory: the rate of a pixel's dependent table loads through a
//! storage buffer, a texture and a storage buffer read a word at a time
//! (shaders/loads.wgsl), coherent and incoherent, timed at two chase lengths so that the
//! fixed cost of a frame cancels. The BVH walk is a chase of this kind (a node names its
//! children), so these rates say what the walk's node and triangle loads cost.

use std::fmt::Write as _;

use crate::bench::limit::time_fullscreen;
use crate::bench::scale::SCALE_SIZE;
use crate::gpu::{Gpu, Offscreen};
use crate::renderer::RenderError;

/// Entries of the tables: 64 KiB of vec4<u32> (in the CPU's caches) and 4 MiB (as
/// large as a 100k-triangle tree's nodes).
pub const TABLE_ENTRIES: [u32; 2] = [1 << 12, 1 << 18];
/// The texture's width (shaders/loads.wgsl's WIDTH_BITS).
const WIDTH: u32 = 1 << 10;
/// Loads a pixel makes in the long and the short run.
const LONG: u32 = 128;
const SHORT: u32 = 16;

/// How the table is read: the shader's SOURCE.
pub const SOURCES: [(&str, u32); 3] =
    [("storage buffer, vec4 loads", 0), ("texture, textureLoad", 1), ("storage buffer, u32 loads", 2)];

/// One way of reading one table: 16-byte entries loaded a second.
#[derive(Clone, Debug)]
pub struct LoadRate {
    pub source: &'static str,
    /// Bytes of the table.
    pub bytes: usize,
    pub coherent: f64,
    pub incoherent: f64,
}

/// A table of `entries` (a power of two): entry k names the entry a fixed odd stride on
/// (a single cycle through all of them, so every chase runs the whole length) and
/// carries three more words.
fn table(entries: u32) -> Vec<[u32; 4]> {
    (0..entries).map(|k| [k.wrapping_add(40_503) % entries, k, k ^ 0x5555, k.rotate_left(7)]).collect()
}

/// Measures every source, coherent and incoherent, on every table size.
pub fn load_rates(gpu: &Gpu, frames: usize) -> Result<Vec<LoadRate>, RenderError> {
    let mut rows = Vec::new();
    for entries in TABLE_ENTRIES {
        rows.extend(table_rates(gpu, frames, entries)?);
    }
    Ok(rows)
}

/// The table of `entries` in a storage buffer and in a texture, bound as
/// shaders/loads.wgsl declares them: the layout and the group.
fn bind_table(gpu: &Gpu, bytes: &[u8], entries: u32) -> (wgpu::BindGroupLayout, wgpu::BindGroup) {
    use wgpu::util::DeviceExt as _;
    let device = &gpu.device;
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("loads table"),
        contents: bytes,
        usage: wgpu::BufferUsages::STORAGE,
    });
    let texture = device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some("loads texture"),
            size: wgpu::Extent3d { width: WIDTH, height: entries / WIDTH, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Uint,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytes,
    );
    let storage = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("loads"),
        entries: &[
            storage(0),
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Uint,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            storage(2),
        ],
    });
    let view = texture.create_view(&Default::default());
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("loads"),
        layout: &layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&view) },
            wgpu::BindGroupEntry { binding: 2, resource: buffer.as_entire_binding() },
        ],
    });
    (layout, group)
}

/// Every source on one table of `entries`.
fn table_rates(gpu: &Gpu, frames: usize, entries: u32) -> Result<Vec<LoadRate>, RenderError> {
    let device = &gpu.device;
    let data = table(entries);
    let bytes: &[u8] = bytemuck::cast_slice(&data);
    let (layout, group) = bind_table(gpu, bytes, entries);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("loads.wgsl"),
        source: wgpu::ShaderSource::Wgsl(crate::builtin_shaders::text(
            "loads.wgsl",
            include_str!("../../shaders/loads.wgsl"),
        )),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("loads layout"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let target = Offscreen::new(device, SCALE_SIZE)?;
    let pixels = f64::from(SCALE_SIZE[0]) * f64::from(SCALE_SIZE[1]);
    let ms = |source: u32, coherent: bool, iterations: u32| {
        let constants = [
            ("ITERATIONS", f64::from(iterations)),
            ("SOURCE", f64::from(source)),
            ("COHERENT", f64::from(u8::from(coherent))),
        ];
        let pipeline = crate::pipeline::fullscreen_pipeline(
            device,
            "loads",
            &module,
            &pipeline_layout,
            target.format(),
            &constants,
        );
        time_fullscreen(gpu, &target, &pipeline, Some(&group), frames)
    };
    let rate = |source, coherent| {
        let long = ms(source, coherent, LONG);
        let short = ms(source, coherent, SHORT);
        pixels * f64::from(LONG - SHORT) / ((long - short).max(1e-6) * 1e-3)
    };
    Ok(SOURCES
        .iter()
        .map(|&(name, source)| LoadRate {
            source: name,
            bytes: bytes.len(),
            coherent: rate(source, true),
            incoherent: rate(source, false),
        })
        .collect())
}

/// The rates as Markdown.
pub fn loads_markdown(rows: &[LoadRate]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Dependent loads of 16-byte entries from a table (shaders/loads.wgsl: every entry names \
         the next, {SHORT} and {LONG} loads a pixel, the difference timed): millions of entries a \
         second."
    );
    let _ = writeln!(out);
    let _ = writeln!(out, "| table | read through | coherent pixels | incoherent pixels |");
    let _ = writeln!(out, "|---:|---|---:|---:|");
    for r in rows {
        let size = if r.bytes >= 1 << 20 {
            format!("{} MiB", r.bytes >> 20)
        } else {
            format!("{} KiB", r.bytes >> 10)
        };
        let _ =
            writeln!(out, "| {size} | {} | {:.0} | {:.0} |", r.source, r.coherent / 1e6, r.incoherent / 1e6);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every chase runs the whole length: from any entry, following the links visits
    /// every entry once before it comes back.
    #[test]
    fn every_table_is_one_cycle() {
        for entries in TABLE_ENTRIES {
            let table = table(entries);
            let mut seen = vec![false; entries as usize];
            let mut i = 0usize;
            for _ in 0..entries {
                assert!(!seen[i], "entry {i} comes back early in a table of {entries}");
                seen[i] = true;
                i = table[i][0] as usize;
            }
            assert_eq!(i, 0);
        }
    }

    /// The shader is valid WGSL with every source, and the texture holds the table.
    #[test]
    fn the_shader_validates_and_the_texture_fits_the_table() {
        let source = include_str!("../../shaders/loads.wgsl");
        let module =
            naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap();
        assert!(source.contains(&format!("const WIDTH_BITS: u32 = {}u;", WIDTH.trailing_zeros())));
        for entries in TABLE_ENTRIES {
            assert_eq!(entries % WIDTH, 0);
        }
    }
}
