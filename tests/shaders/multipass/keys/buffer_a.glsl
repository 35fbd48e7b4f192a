// (down now, frames on which the key was new, toggled): rows 0, 1 and 2 of key A (65).
const int KEY_A = 65;

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    float down = texelFetch(iChannel1, ivec2(KEY_A, 0), 0).x;
    float pressed = texelFetch(iChannel1, ivec2(KEY_A, 1), 0).x;
    float toggled = texelFetch(iChannel1, ivec2(KEY_A, 2), 0).x;
    float presses = texelFetch(iChannel0, ivec2(0), 0).y + pressed;
    fragColor = vec4(down, presses, toggled, 1.0);
}
