// Red: A is down. Green: a quarter for each frame on which A was new. Blue: toggled.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec4 a = texelFetch(iChannel0, ivec2(0), 0);
    fragColor = vec4(a.x, 0.25 * a.y, a.z, 1.0);
}
