// Trails: last frame's A, dimmed (by the same share a second at any frame rate), plus
// eight points on Lissajous paths (and one at the mouse while a button is down). Each
// point glows along the segment it travelled since the last frame, so the trail is
// unbroken at any frame rate.
vec2 path(float k, float t) {
    vec2 wave = vec2(sin(t * (0.7 + 0.11 * k) + k), cos(t * (0.9 + 0.07 * k) + 2.0 * k));
    return iResolution.xy * (0.5 + 0.38 * wave);
}

float segment(vec2 p, vec2 a, vec2 b, float radius) {
    vec2 ab = b - a;
    float h = clamp(dot(p - a, ab) / max(dot(ab, ab), 1e-6), 0.0, 1.0);
    float d = length(p - a - h * ab);
    return radius * radius / (d * d + radius * radius);
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    vec3 trail = texture(iChannel0, uv).rgb * pow(0.94, 60.0 * iTimeDelta);
    float which = state(iChannel1).x;
    float radius = 0.012 * iResolution.y;
    vec3 glow = vec3(0.0);
    for (int k = 0; k < 8; k++) {
        float f = float(k);
        vec2 from = path(f, iTime - iTimeDelta);
        vec2 to = path(f, iTime);
        glow += palette(f / 8.0 + 0.05 * iTime, which) * segment(fragCoord, from, to, radius);
    }
    if (iMouse.z > 0.0) {
        glow += vec3(1.0) * segment(fragCoord, iMouse.xy, iMouse.xy, 2.0 * radius);
    }
    fragColor = vec4(min(trail + glow, vec3(4.0)), 1.0);
}
