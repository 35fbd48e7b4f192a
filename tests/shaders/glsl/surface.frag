// GLSL Sandbox's default surface (src/site.rs): centred on the origin, 1 tall and as
// wide as the image's aspect ratio. Green where a pixel's surfacePosition is the centre
// of its own part of that surface, worked out here from that definition.
void main() {
    vec2 expected = (gl_FragCoord.xy / resolution - 0.5) * vec2(resolution.x / resolution.y, 1.0);
    bool ok = all(lessThan(abs(surfacePosition - expected), vec2(1e-5)))
        && surfaceSize == vec2(resolution.x / resolution.y, 1.0);
    gl_FragColor = ok ? vec4(0.0, 1.0, 0.0, 1.0) : vec4(1.0, 0.0, 0.0, 1.0);
}
