// The channels of a shader of one file (src/glsl/mod.rs puts this after common.glsl):
// unit 0 is the back buffer, units 1 to 3 are black. A pass of a multipass shader gets
// its own channels instead (src/multipass/channels.rs), with the same functions.

// What the shader drew last frame, 8-bit RGBA, rows bottom-up as GL has them.
layout(set = 1, binding = 0) uniform texture2D rs_previous_frame;
layout(set = 1, binding = 1) uniform sampler rs_previous_sampler;

ivec2 rs_back_size() {
    return textureSize(sampler2D(rs_previous_frame, rs_previous_sampler), 0);
}

// Texel `p` of unit 0 (the back buffer), clamped to the edge; other units are black.
vec4 rs_texelFetch(int unit, ivec2 p, int lod) {
    if (unit != 0) {
        return vec4(0.0);
    }
    ivec2 last = rs_back_size() - 1;
    return texelFetch(sampler2D(rs_previous_frame, rs_previous_sampler), clamp(p, ivec2(0), last), 0);
}

// Nearest filtering, clamp to edge: what the sites' back buffers do.
vec4 rs_texture(int unit, vec2 uv) {
    return rs_texelFetch(unit, ivec2(floor(uv * vec2(rs_back_size()))), 0);
}

vec4 rs_texture(int unit, vec2 uv, float bias) {
    return rs_texture(unit, uv);
}

vec4 rs_textureLod(int unit, vec2 uv, float lod) {
    return rs_texture(unit, uv);
}

ivec2 rs_textureSize(int unit, int lod) {
    return unit == 0 ? rs_back_size() : ivec2(1);
}

vec4 rs_textureGrad(int unit, vec2 uv, vec2 dx, vec2 dy) {
    return rs_texture(unit, uv);
}

// iChannelResolution[unit]: the back buffer's size; black units are 1x1.
vec3 rs_channel_resolution(int unit) {
    return vec3(vec2(rs_textureSize(unit, 0)), 1.0);
}
