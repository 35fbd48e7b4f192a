// GLSL Sandbox style: red grows to the right, green upwards (gl_FragCoord is bottom-left).
#ifdef GL_ES
precision mediump float;
#endif

uniform float time;
uniform vec2 mouse;
uniform vec2 resolution;

void main( void ) {
	vec2 position = gl_FragCoord.xy / resolution.xy;
	gl_FragColor = vec4( position.x, position.y, 0.0, 1.0 );
}
