// C_n = 100 + n.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(100.0 + float(iFrame));
}
