// Shadertoy's channels as raysandbox gives them (shaders/glsl/common.glsl,
// shaders/glsl/shadertoy.glsl): iChannel0 is the back buffer, the size of the image;
// the other channels have no texture, read black and are 1x1. Green when each is so.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    bool ok = vec2(textureSize(iChannel0, 0)) == iResolution.xy
        && iChannelResolution[0] == vec3(iResolution.xy, 1.0)
        && iChannelResolution[1] == vec3(1.0)
        && textureSize(iChannel2, 0) == ivec2(1)
        && texture(iChannel1, vec2(0.5)) == vec4(0.0)
        && texelFetch(iChannel3, ivec2(0), 0) == vec4(0.0);
    fragColor = ok ? vec4(0.0, 1.0, 0.0, 1.0) : vec4(1.0, 0.0, 0.0, 1.0);
}
