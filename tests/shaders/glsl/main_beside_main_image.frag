// A Shadertoy shader as GLSL Sandbox users post it: `mainImage` with a `main` that
// calls it, and the site's uniforms under Shadertoy's names. GLSL Sandbox runs it by
// `main`; so does raysandbox. Green at the left, blue at the right.
uniform float time;
uniform vec2 resolution;
#define iTime time
#define iResolution resolution

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    fragColor = uv.x < 0.5 ? vec4(0.0, 1.0, 0.0, 1.0) : vec4(0.0, 0.0, 1.0, 1.0);
}

void main() {
    mainImage(gl_FragColor, gl_FragCoord.xy);
}
