// Pure blue at t = 3.5 s, red at any other time.
uniform float time;
void main() {
	bool now = abs(time - 3.5) < 0.001;
	gl_FragColor = now ? vec4(0.0, 0.0, 1.0, 1.0) : vec4(1.0, 0.0, 0.0, 1.0);
}
