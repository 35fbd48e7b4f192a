// GLSL Sandbox's inputs, set by rs_setup at the start of every invocation.
float time;
vec2 mouse;
vec2 resolution;
vec2 surfaceSize;
vec2 surfacePosition;

void rs_setup() {
    rs_zero = 0.0;
    time = rs_time;
    resolution = rs_resolution;
    // Normalised, y up (rs_mouse.zw is normalised from the top-left).
    mouse = vec2(rs_mouse.z, 1.0 - rs_mouse.w);
    surfaceSize = rs_surface.zw;
    surfacePosition = rs_surface.xy + (gl_FragCoord.xy / rs_resolution - 0.5) * rs_surface.zw;
}
