// 32 samples of iChannel3 a pixel, through the channel header's rs_texture.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    vec4 sum = vec4(0.0);
    for (int k = 0; k < 32; k++) {
        sum += texture(iChannel3, uv + vec2(float(k) * 0.01, 0.0));
    }
    fragColor = sum / 32.0;
}
