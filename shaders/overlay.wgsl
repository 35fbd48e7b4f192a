// Puts egui's last painting, kept in a texture of the window's size (premultiplied
// alpha, cleared to transparent where egui drew nothing), over the window: the panel's
// cost when only the image changes (src/viewer/overlay_cache.rs). The pipeline blends
// with (one, one minus source alpha), egui's own blending, so the window shows what
// painting egui directly would have shown.

@group(0) @binding(0) var overlay: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(overlay, vec2<i32>(position.xy), 0);
}
