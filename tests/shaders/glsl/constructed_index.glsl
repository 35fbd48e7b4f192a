// Indexing a constructed array with an index known only at run time.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    int i = int(fragCoord.x) % 3;
    vec3 colour = vec3[](vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0), vec3(0.0, 0.0, 1.0))[i];
    float level = float[3](0.25, 0.5, 1.0)[i];
    fragColor = vec4(colour * level, 1.0);
}
