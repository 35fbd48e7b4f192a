// A Shadertoy shader as downloaded: a UTF-8 byte-order mark first, CRLF lines.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(0.0, 1.0, 0.0, 1.0);
}
