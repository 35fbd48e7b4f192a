// A time-animated plasma with parameters the panel turns into widgets.
//
//     raysandbox --shader examples/shaders/animated.wgsl
//
// Space pauses the clock, N steps one frame, T resets it.

struct Params {
    speed: f32,         // @range 0.0 5.0 @default 1.0
    scale: f32,         // @range 1.0 40.0 @default 12.0
    tint: vec3<f32>,    // @color @default 1.0 0.6 0.2
    rings: u32,         // @toggle
}
@group(2) @binding(0) var<uniform> params: Params;

fn main_image(pixel: vec2<f32>) -> vec4<f32> {
    let uv = (pixel - 0.5 * frame.resolution) / frame.resolution.y;
    let t = frame.time * params.speed;
    var v = sin(uv.x * params.scale + t) + sin(uv.y * params.scale * 0.7 - 1.3 * t);
    if params.rings != 0u {
        v += sin(length(uv) * params.scale * 2.0 - 2.0 * t);
    }
    let wave = 0.5 + 0.5 * sin(v * 3.14159);
    return vec4<f32>(params.tint * wave, 1.0);
}
