// White in the pixel under the mouse, black elsewhere.
precision highp float;
uniform vec2 mouse;
uniform vec2 resolution;

void main() {
	vec2 under = floor(mouse * resolution);
	bool here = all(equal(floor(gl_FragCoord.xy), under));
	gl_FragColor = here ? vec4(1.0) : vec4(0.0, 0.0, 0.0, 1.0);
}
