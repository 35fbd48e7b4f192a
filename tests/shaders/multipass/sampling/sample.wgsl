// sample.glsl's 32 samples, read from channel 3 directly.
@group(1) @binding(6) var channel3: texture_2d<f32>;
@group(1) @binding(7) var channel3_sampler: sampler;

fn main_image(pixel: vec2<f32>) -> vec4<f32> {
    let uv = pixel / frame.resolution;
    var sum = vec4<f32>(0.0);
    for (var k = 0; k < 32; k++) {
        sum += textureSample(channel3, channel3_sampler, uv + vec2<f32>(f32(k) * 0.01, 0.0));
    }
    return sum / 32.0;
}
