// File-scope initialisers that are not constant: GLSL runs them before main.
uniform vec2 resolution;
uniform float time;
float width = resolution.x;
vec2 half_size = resolution * 0.5, unit = vec2(1.0);
const float FAR = 1.0 / 0.0;

void main() {
	float far_ok = FAR > 1e30 ? 1.0 : 0.0;
	gl_FragColor = vec4(width / 1000.0, half_size.y / 1000.0, far_ok * unit.x, 1.0);
}
