// A plus its bloom, tone-mapped (x / (1 + x)), with a little grain.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    vec3 sharp = texture(iChannel0, uv).rgb;
    vec3 bloom = texture(iChannel1, uv).rgb;
    float bloom_on = 1.0 - state(iChannel2).y;
    vec3 color = sharp + 1.5 * bloom_on * bloom;
    color = color / (1.0 + color);
    float grain = texture(iChannel3, fragCoord / 64.0).r - 0.5;
    fragColor = vec4(pow(color, vec3(1.0 / 2.2)) + 0.02 * grain, 1.0);
}
