// Global arrays initialised by constructors, sized and unsized (src/glsl/naga_gaps.rs):
// naga makes `[]` a runtime-sized array no variable may have. Green when every value
// is what the constructors say.
uint[] counts = uint[3](10u, 20u, 30u);
float halves[] = float[](0.25, 0.5, 0.75);
vec3 axes[2] = vec3[2](vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0));
const float signs[] = float[](1.0, -1.0);
float scale = iResolution.x / iResolution.x;

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    float local[] = float[](2.0, 4.0);
    bool ok = counts[1] == 20u && halves[2] == 0.75 && axes[1].y == 1.0 && signs[1] == -1.0
        && local[1] == 4.0 && scale == 1.0 && counts.length() == 3 && local.length() == 2;
    fragColor = ok ? vec4(0.0, 1.0, 0.0, 1.0) : vec4(1.0, 0.0, float(counts[1]) / 255.0, 1.0);
}
