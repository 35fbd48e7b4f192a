// `raysandbox bench limit`, memory: how fast a pixel's dependent loads are through each
// way a shader can read a table. Each pixel chases ITERATIONS indices through a table of
// vec4<u32> (every entry names the next), reading it from a storage buffer (SOURCE 0),
// a texture by textureLoad (1), or a storage buffer one u32 at a time (2: four loads of
// one component instead of one of four). COHERENT pixels start eight at a time at the
// same entry (neighbouring lanes load the same address, as primary rays' first nodes
// do); incoherent ones start anywhere. The sum of what was read is written, so that no
// load is dead code.

override ITERATIONS: u32 = 64u;
override SOURCE: u32 = 0u;
override COHERENT: bool = true;
// log2 of the texture's width; the table has `arrayLength` entries either way.
const WIDTH_BITS: u32 = 10u;

@group(0) @binding(0) var<storage, read> table: array<vec4<u32>>;
@group(0) @binding(1) var table_texture: texture_2d<u32>;
@group(0) @binding(2) var<storage, read> words: array<u32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

fn entry(i: u32) -> vec4<u32> {
    if SOURCE == 1u {
        return textureLoad(table_texture, vec2<u32>(i & ((1u << WIDTH_BITS) - 1u), i >> WIDTH_BITS), 0);
    }
    if SOURCE == 2u {
        return vec4<u32>(words[4u * i], words[4u * i + 1u], words[4u * i + 2u], words[4u * i + 3u]);
    }
    return table[i];
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<u32>(position.xy);
    let n = arrayLength(&table);
    var i = (pixel.x * 7919u + pixel.y * 104729u) % n;
    if COHERENT {
        i = ((pixel.x / 8u) * 7919u + pixel.y * 104729u) % n;
    }
    var sum = 0u;
    for (var k = 0u; k < ITERATIONS; k++) {
        let e = entry(i);
        sum += e.y + e.z + e.w;
        i = e.x % n;
    }
    return vec4<f32>(f32(sum & 255u) / 255.0, 0.0, 0.0, 1.0);
}
