// Matrix constructors of one vector (the code golfers' rotation) and the built-ins
// naga lacks, matrixCompMult and modf (src/glsl/naga_gaps.rs). Green when each gives
// what GLSL defines.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    mat2 r = mat2(vec4(1.0, 2.0, 3.0, 4.0));
    mat2 rot = mat2(cos(0.0 + vec4(0.0, 11.0, 33.0, 0.0)));
    mat3 m = mat3(mat2(2.0));
    mat2 product = matrixCompMult(mat2(1.0, 2.0, 3.0, 4.0), mat2(2.0));
    float whole;
    float part = modf(2.75, whole);
    vec2 wholes;
    vec2 parts = modf(vec2(1.5, -2.25), wholes);
    // Towards zero for a negative float too, and element by element for mat3 and mat4.
    float negative_whole;
    float negative_part = modf(-2.75, negative_whole);
    mat3 product3 = matrixCompMult(mat3(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0), mat3(2.0));
    mat4 product4 = matrixCompMult(mat4(3.0), mat4(vec4(1.0), vec4(2.0), vec4(3.0), vec4(4.0)));
    bool ok = r[0] == vec2(1.0, 2.0) && r[1] == vec2(3.0, 4.0) && rot[0].x == 1.0
        && m[2][2] == 1.0 && m[0][0] == 2.0 && product[1][1] == 8.0 && product[0][1] == 0.0
        && whole == 2.0 && part == 0.75 && wholes == vec2(1.0, -2.0) && parts == vec2(0.5, -0.25)
        && negative_whole == -2.0 && negative_part == -0.75
        && product3[0] == vec3(2.0, 0.0, 0.0) && product3[2] == vec3(0.0, 0.0, 18.0)
        && product4[3] == vec4(0.0, 0.0, 0.0, 12.0) && product4[0] == vec4(3.0, 0.0, 0.0, 0.0);
    fragColor = ok ? vec4(0.0, 1.0, 0.0, 1.0) : vec4(1.0, 0.0, 0.0, 1.0);
}
