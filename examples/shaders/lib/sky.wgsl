// A sky gradient, shared by the example shaders through `#include "lib/sky.wgsl"`.

fn sky(direction: vec3<f32>) -> vec3<f32> {
    let up = clamp(0.5 * (direction.y + 1.0), 0.0, 1.0);
    return mix(vec3<f32>(0.9, 0.9, 0.95), vec3<f32>(0.25, 0.45, 0.85), up);
}
