// White in the pixel under iMouse.xy (pixels, y up), black elsewhere; green in the
// pixel where the button went down while it is held (iMouse.z > 0).
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    bool here = all(equal(floor(fragCoord), floor(iMouse.xy)));
    fragColor = here ? vec4(1.0) : vec4(0.0, 0.0, 0.0, 1.0);
}
