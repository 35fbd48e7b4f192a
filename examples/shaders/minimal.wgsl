// The smallest shader raysandbox runs: a gradient over the image.
//
//     raysandbox --shader examples/shaders/minimal.wgsl
//
// Everything in shaders/prelude.wgsl is in scope; a shader defines `main_image`, called
// for every pixel with its centre in pixels from the top-left corner.

fn main_image(pixel: vec2<f32>) -> vec4<f32> {
    let uv = pixel / frame.resolution;
    return vec4<f32>(uv.x, uv.y, 0.5, 1.0);
}
