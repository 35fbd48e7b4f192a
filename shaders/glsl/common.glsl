#version 450
// The header of every GLSL shader (src/glsl/mod.rs puts it before the user's lines):
// the frame block (shaders/prelude.wgsl's `Frame`, field for field; checked by
// src/glsl/mod.rs's tests), the output and the built-ins naga lacks. The channels come
// next: shaders/glsl/back_buffer.glsl for a shader of one file, or a multipass pass's
// own header (src/multipass/channels.rs).
layout(set = 0, binding = 0, std430) readonly buffer RsFrame {
    vec3 rs_eye; uint rs_sphere_count;
    vec3 rs_u; uint rs_triangle_count;
    vec3 rs_v; uint rs_light_count;
    vec3 rs_w; float rs_film_distance;
    vec3 rs_background; float rs_film_width;
    vec3 rs_ambient; float rs_film_height;
    vec2 rs_resolution; float rs_time; uint rs_frame_index;
    vec4 rs_mouse;
    uint rs_mouse_buttons; uint rs_accumulated; float rs_aperture; float rs_focus;
    vec4 rs_date;
    vec4 rs_surface;
    vec4 rs_clicks;
    float rs_time_delta; uint rs_shape_count; uint rs_free_shape_first; uint rs_free_shape_count;
};
layout(location = 0) out vec4 rs_FragColor;
// Zero, unknown to naga's constant evaluation: `x / 0.0` divides by it.
float rs_zero;

// Single-argument matrix constructors, which naga builds wrongly from a vector
// (src/glsl/naga_gaps.rs): what GLSL allows there.
mat2 rs_mat2(float s) { return mat2(s); }
mat2 rs_mat2(int s) { return mat2(float(s)); }
mat2 rs_mat2(vec4 v) { return mat2(v.xy, v.zw); }
mat2 rs_mat2(mat2 m) { return m; }
mat2 rs_mat2(mat3 m) { return mat2(m); }
mat2 rs_mat2(mat4 m) { return mat2(m); }
mat3 rs_mat3(float s) { return mat3(s); }
mat3 rs_mat3(int s) { return mat3(float(s)); }
mat3 rs_mat3(mat2 m) { return mat3(m); }
mat3 rs_mat3(mat3 m) { return m; }
mat3 rs_mat3(mat4 m) { return mat3(m); }
mat4 rs_mat4(float s) { return mat4(s); }
mat4 rs_mat4(int s) { return mat4(float(s)); }
mat4 rs_mat4(mat2 m) { return mat4(m); }
mat4 rs_mat4(mat3 m) { return mat4(m); }
mat4 rs_mat4(mat4 m) { return m; }

// Built-ins naga's GLSL front end does not know.
mat2 rs_matrixCompMult(mat2 a, mat2 b) { return mat2(a[0] * b[0], a[1] * b[1]); }
mat3 rs_matrixCompMult(mat3 a, mat3 b) { return mat3(a[0] * b[0], a[1] * b[1], a[2] * b[2]); }
mat4 rs_matrixCompMult(mat4 a, mat4 b) { return mat4(a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]); }
float rs_modf(float x, out float i) { i = trunc(x); return x - i; }
vec2 rs_modf(vec2 x, out vec2 i) { i = trunc(x); return x - i; }
vec3 rs_modf(vec3 x, out vec3 i) { i = trunc(x); return x - i; }
vec4 rs_modf(vec4 x, out vec4 i) { i = trunc(x); return x - i; }
