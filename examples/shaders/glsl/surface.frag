// A checker on surfacePosition, squares 0.25 surface units wide: drag to pan it, drag
// with another button to zoom it.
varying vec2 surfacePosition;
uniform vec2 surfaceSize;

void main() {
	vec2 cell = floor(surfacePosition * 4.0);
	float white = mod(cell.x + cell.y, 2.0);
	gl_FragColor = vec4(vec3(white), 1.0);
}
