// Shadertoy's predefined HW_PERFORMANCE: 1 on a desktop machine.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
#if HW_PERFORMANCE == 0
    fragColor = vec4(1.0, 0.0, 0.0, 1.0);
#else
    fragColor = vec4(0.0, 1.0, 0.0, 1.0);
#endif
}
