// Shared by every pass of the glow example.

const float TAU = 6.28318530718;

// Inigo Quilez's cosine palette form: a + b cos(2 pi (c t + d)), written out here.
vec3 palette(float t, float which) {
    vec3 phase = which < 0.5 ? vec3(0.0, 0.33, 0.67) : vec3(0.5, 0.2, 0.25);
    return 0.5 + 0.5 * cos(TAU * (t + phase));
}

// The state Buffer D keeps in its first texel: x palette, y bloom off.
vec4 state(int channel) {
    return texelFetch(channel, ivec2(0), 0);
}

// A 9-tap Gaussian blur of `channel` along `direction` (texels two apart: 17 texels wide).
vec3 blur(int channel, vec2 fragCoord, vec2 direction) {
    vec2 texel = 1.0 / iResolution.xy;
    float weights[5] = float[5](0.227027, 0.1945946, 0.1216216, 0.054054, 0.016216);
    vec3 sum = texture(channel, fragCoord * texel).rgb * weights[0];
    for (int k = 1; k < 5; k++) {
        vec2 offset = 2.0 * float(k) * texel * direction;
        sum += texture(channel, fragCoord * texel + offset).rgb * weights[k];
        sum += texture(channel, fragCoord * texel - offset).rgb * weights[k];
    }
    return sum;
}
