// Shadertoy style feedback through iChannel0 (the previous frame here): adds 1/255 a
// frame; iFrame counts the frames.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec4 last = texture(iChannel0, fragCoord / iResolution.xy);
    fragColor = vec4(last.rgb + 1.0 / 255.0, float(iFrame) / 255.0);
}
