// B_n = (A_n, C_(n-1), iChannelResolution[0].x, 0).
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(here(iChannel0, fragCoord).x, here(iChannel1, fragCoord).x, iChannelResolution[0].x, 0.0);
}
