// `out` and `inout` arguments that are a component, an element or a field of a
// variable. naga 30's GLSL front end passes them as pointers into the variable, and its
// SPIR-V writer panics on that ("Expression [N] is not cached!"): the regression shader
// of the guard and of src/out_arguments.rs. Green when GLSL's copy-in, copy-out
// happened for each.
struct Pair { float a; vec2 b; };

void bump(inout float x) { x += 0.5; }
void set(out float x, float v) { x = v; }
void grow(inout vec2 v) { v *= 2.0; }
float twice(inout float x) { x *= 2.0; return x; }

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec4 c = vec4(0.0);
    bump(c.x);
    set(c.w, 1.0);
    float a[3] = float[3](1.0, 2.0, 3.0);
    int i = int(fragCoord.x) * 0 + 1;
    bump(a[i]);
    mat2 m = mat2(1.0);
    grow(m[1]);
    Pair p = Pair(0.25, vec2(1.0));
    set(p.a, 4.0);
    float sum = twice(a[0]) + twice(p.b.y);
    bool ok = c.x == 0.5 && c.w == 1.0 && a[1] == 2.5 && m[1].y == 2.0 && p.a == 4.0
        && a[0] == 2.0 && p.b.y == 2.0 && sum == 4.0;
    fragColor = ok ? vec4(0.0, 1.0, 0.0, 1.0) : vec4(1.0, 0.0, a[1] / 4.0, 1.0);
}
