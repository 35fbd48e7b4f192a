// Shadertoy's inputs, set by rs_setup at the start of every invocation. What each
// channel reads is the channel header's (shaders/glsl/back_buffer.glsl for a shader of
// one file: iChannel0 is the previous frame, iChannel1..3 are black).
// Shadertoy's own macro: 1 on a desktop machine, 0 on a phone. Shaders test it with
// `#if HW_PERFORMANCE == 0` to choose cheaper settings.
#define HW_PERFORMANCE 1
vec3 iResolution;
float iTime;
float iTimeDelta;
int iFrame;
float iFrameRate;
vec4 iMouse;
vec4 iDate;
float iSampleRate;
vec3 iChannelResolution[4];
float iChannelTime[4];
const int iChannel0 = 0;
const int iChannel1 = 1;
const int iChannel2 = 2;
const int iChannel3 = 3;

void rs_setup() {
    rs_zero = 0.0;
    iResolution = vec3(rs_resolution, 1.0);
    iTime = rs_time;
    iTimeDelta = rs_time_delta;
    iFrame = int(rs_frame_index);
    iFrameRate = rs_time_delta > 0.0 ? 1.0 / rs_time_delta : 60.0;
    iMouse = rs_clicks;
    iDate = rs_date;
    iSampleRate = 44100.0;
    for (int k = 0; k < 4; k++) {
        iChannelResolution[k] = rs_channel_resolution(k);
        // The playback time of a video or a sound channel; no channel here is either.
        iChannelTime[k] = 0.0;
    }
}
