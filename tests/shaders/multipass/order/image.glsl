// B's two counters as red and green, a frame in 255.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec4 b = texture(iChannel0, fragCoord / iResolution.xy);
    fragColor = vec4(b.x / 255.0, (b.y - 100.0) / 255.0, fragCoord.x / iResolution.x, 1.0);
}
