// Adds 1/255 to what the pixel held last frame: (1,1,1)/255 on the first frame, white
// after 255 frames. The back buffer may have any name; this one spells it backBuffer.
#ifdef GL_ES
precision mediump float;
#endif
uniform vec2 resolution;
uniform sampler2D backBuffer;

void main() {
	vec4 last = texture2D(backBuffer, gl_FragCoord.xy / resolution);
	gl_FragColor = vec4(last.rgb + 1.0 / 255.0, 1.0);
}
