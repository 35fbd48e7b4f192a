// Shadertoy style: a ray-marched torus over a floor, lit by one light.
float map(vec3 p) {
    vec2 q = vec2(length(p.xz) - 1.0, p.y - 1.0);
    float torus = length(q) - 0.35;
    return min(torus, p.y);
}

vec3 normal(vec3 p) {
    const vec2 e = vec2(1e-3, 0.0);
    return normalize(vec3(map(p + e.xyy) - map(p - e.xyy),
                          map(p + e.yxy) - map(p - e.yxy),
                          map(p + e.yyx) - map(p - e.yyx)));
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    vec3 ro = vec3(0.0, 2.2, -3.5);
    vec3 rd = normalize(vec3(uv, 1.6) + vec3(0.0, -0.45, 0.0));
    float t = 0.0;
    bool hit = false;
    for (int i = 0; i < 128; i++) {
        float d = map(ro + t * rd);
        if (d < 1e-3) { hit = true; break; }
        t += d;
        if (t > 20.0) break;
    }
    vec3 color = vec3(0.1, 0.12, 0.2);
    if (hit) {
        vec3 p = ro + t * rd;
        vec3 n = normal(p);
        vec3 l = normalize(vec3(0.5 * sin(iTime), 1.0, -0.6));
        color = vec3(0.9, 0.7, 0.4) * (0.2 + 0.8 * max(dot(n, l), 0.0));
    }
    fragColor = vec4(pow(color, vec3(0.4545)), 1.0);
}
