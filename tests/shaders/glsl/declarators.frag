// Several declarators after an array in one declaration, at file scope and in a
// function (src/glsl/naga_gaps.rs): naga gives the ones after the array the array's
// type. Green when each has its own.
uniform vec2 resolution;
mat3 birdMat[2], bdMat;
float weights[2], bias = 0.5, extra;

void main() {
    vec2 corners[2], centre = vec2(0.25, 0.75);
    bdMat = mat3(2.0);
    birdMat[1] = mat3(3.0);
    weights[1] = 0.125;
    corners[0] = centre;
    extra = bdMat[0].x * bias;
    bool ok = bdMat[0].x == 2.0 && birdMat[1][1].y == 3.0 && (bdMat * vec3(1.0)).z == 2.0
        && extra == 1.0 && weights[1] == 0.125 && corners[0].y == 0.75 && centre.x == 0.25;
    gl_FragColor = ok ? vec4(0.0, 1.0, 0.0, 1.0) : vec4(1.0, 0.0, 0.0, 1.0);
}
