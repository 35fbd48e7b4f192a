// Built-ins whose constant argument is outside their domain (src/glsl/naga_gaps.rs):
// naga's constant evaluator refuses them, WebGL compiles them. The values are whatever
// the GPU computes (NaN on most), so only that they compile and run is tested: green,
// with blue from a value computed beside them (asin(0.5) = pi / 6).
uniform float time;
float halfpi = asin(1.6);
const float root = sqrt(-1.0);

void main() {
    float logged = log(0.0) + acos(-2.0) + pow(-8.0, 1.0 / 3.0);
    // Used, so that no compiler drops them, in a test no value of theirs passes.
    bool never = halfpi == 12345.0 || root == 12345.0 || logged == 12345.0;
    gl_FragColor = never ? vec4(1.0, 0.0, 0.0, 1.0) : vec4(0.0, 1.0, asin(0.5) * 3.0 / 3.14159265, 1.0);
}
