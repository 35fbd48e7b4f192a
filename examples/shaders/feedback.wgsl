// A feedback effect through the previous frame (GLSL Sandbox's `backbuffer`): the mouse
// paints, and each frame fades and drifts what was drawn before.
//
//     raysandbox --shader examples/shaders/feedback.wgsl

fn main_image(pixel: vec2<f32>) -> vec4<f32> {
    let uv = pixel / frame.resolution;
    // Read the last frame a little below and towards the centre: trails drift and swirl.
    let drift = (vec2<f32>(0.5) - uv) * 0.004 + vec2<f32>(0.0, -0.002);
    let previous = textureSampleLevel(previous_frame, previous_sampler, uv + drift, 0.0).rgb;
    let to_mouse = length(pixel - frame.mouse.xy) / frame.resolution.y;
    let hue = vec3<f32>(0.5) + 0.5 * cos(frame.time + vec3<f32>(0.0, 2.1, 4.2));
    let brush = smoothstep(0.04, 0.0, to_mouse) * hue;
    return vec4<f32>(previous * 0.985 + brush, 1.0);
}
