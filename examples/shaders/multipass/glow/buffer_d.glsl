// State, in the first texel: the keyboard's toggles of P (the palette) and B (the
// bloom), as 0 or 1. Row 2 of the keyboard texture flips at every press.
const int KEY_B = 66;
const int KEY_P = 80;

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    float palette_toggle = texelFetch(iChannel1, ivec2(KEY_P, 2), 0).x;
    float bloom_off = texelFetch(iChannel1, ivec2(KEY_B, 2), 0).x;
    fragColor = vec4(palette_toggle, bloom_off, 0.0, 1.0);
}
