// A blurred across.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(blur(iChannel0, fragCoord, vec2(1.0, 0.0)), 1.0);
}
