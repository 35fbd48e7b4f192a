// Shared by every pass: the texel under this fragment of a channel.
vec4 here(int channel, vec2 fragCoord) {
    return texelFetch(channel, ivec2(fragCoord), 0);
}
