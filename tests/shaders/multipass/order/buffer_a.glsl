// A_n = A_(n-1) + (1, n, x, 0): after N frames (N, N(N-1)/2, N x, 0).
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = here(iChannel0, fragCoord) + vec4(1.0, float(iFrame), fragCoord.x, 0.0);
}
