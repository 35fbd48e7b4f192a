// Draws the traced image, an offscreen texture at the render scale, into the image
// area of the window (the viewport) with bilinear filtering. The filtering is done
// here with textureLoad, so that the same pass shows an 8-bit sRGB trace and the f32
// target of progressive accumulation (f32 textures are not filterable everywhere).
// textureLoad of an sRGB texture yields linear colour and the sRGB surface encodes it
// again: when the image is as large as the area, every pixel is reproduced exactly.

// A GLSL shader's image has GL's rows, bottom-up: the blit flips it (src/glsl/mod.rs).
override FLIP_Y: bool = false;

@group(0) @binding(0) var image: texture_2d<f32>;

struct VertexOutput {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

// One triangle that covers the viewport; uv runs 0..1 across it, v downwards like the
// texture's rows.
@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VertexOutput {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: VertexOutput;
    out.position = vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
    out.uv = vec2<f32>(corner.x, 1.0 - corner.y);
    return out;
}

fn texel(p: vec2<i32>, size: vec2<i32>) -> vec4<f32> {
    return textureLoad(image, clamp(p, vec2<i32>(0), size - 1), 0);
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(image));
    // Texel centres sit at half-integers: at equal sizes `f` is 0 and the texel is exact.
    let uv = select(in.uv, vec2<f32>(in.uv.x, 1.0 - in.uv.y), FLIP_Y);
    let p = uv * vec2<f32>(size) - 0.5;
    let base = floor(p);
    let f = p - base;
    let i = vec2<i32>(base);
    let top = mix(texel(i, size), texel(i + vec2<i32>(1, 0), size), f.x);
    let bottom = mix(texel(i + vec2<i32>(0, 1), size), texel(i + vec2<i32>(1, 1), size), f.x);
    return mix(top, bottom, f.y);
}
