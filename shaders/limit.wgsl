// `raysandbox bench limit`: the peak rate of ray-box and ray-triangle tests on this
// adapter, with no memory traffic. Each pixel tests one ray ITERATIONS times against a
// box or a triangle held in registers, moved a little every iteration so that no test
// can be hoisted out of the loop or folded, and writes how many hit, so that none is
// dead code. COHERENT rays all start at one point and point nearly the same way (as
// primary rays of neighbouring pixels do); incoherent ones point anywhere, by a hash of
// the pixel. The box test is the tracer's slab test, the triangle test Möller–Trumbore
// (shaders/intersect.wgsl).

override ITERATIONS: u32 = 256u;
// 0: ray-box tests; 1: ray-triangle tests.
override TEST: u32 = 0u;
override COHERENT: bool = true;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

fn hash(p: vec2<u32>) -> vec3<f32> {
    var h = p.x * 1664525u + p.y * 1013904223u;
    var out: vec3<f32>;
    for (var i = 0; i < 3; i++) {
        h = h ^ (h >> 16u);
        h = h * 0x7feb352du;
        h = h ^ (h >> 15u);
        out[i] = f32(h & 0xffffu) / 32768.0 - 1.0;
    }
    return out;
}

fn box_hit(origin: vec3<f32>, inverse_direction: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> bool {
    let t0 = (lo - origin) * inverse_direction;
    let t1 = (hi - origin) * inverse_direction;
    let near = max(max(min(t0.x, t1.x), min(t0.y, t1.y)), min(t0.z, t1.z));
    let far = min(min(max(t0.x, t1.x), max(t0.y, t1.y)), max(t0.z, t1.z));
    return near <= far && far >= 0.0;
}

fn triangle_hit(origin: vec3<f32>, direction: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> bool {
    let e1 = b - a;
    let e2 = c - a;
    let p = cross(direction, e2);
    let det = dot(e1, p);
    let inv = 1.0 / det;
    let s = origin - a;
    let u = dot(s, p) * inv;
    let q = cross(s, e1);
    let v = dot(direction, q) * inv;
    let t = dot(e2, q) * inv;
    return abs(det) > 1e-8 && u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0;
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<u32>(position.xy);
    var direction = vec3<f32>(0.001 * position.x, 0.001 * position.y, 1.0);
    if !COHERENT {
        direction = hash(pixel) + vec3<f32>(0.0, 0.0, 0.01);
    }
    let origin = vec3<f32>(0.0, 0.0, -3.0);
    let inverse_direction = 1.0 / direction;
    var hits = 0u;
    for (var i = 0u; i < ITERATIONS; i++) {
        let shift = vec3<f32>(f32(i) * 1e-4, f32(i & 7u) * 1e-3, 0.0);
        if TEST == 0u {
            hits += u32(box_hit(origin, inverse_direction, vec3<f32>(-1.0) + shift, vec3<f32>(1.0) + shift));
        } else {
            let a = vec3<f32>(-1.0, -1.0, 0.0) + shift;
            hits += u32(triangle_hit(origin, direction, a, vec3<f32>(1.0, -1.0, 0.0), vec3<f32>(0.0, 1.0, 0.0) + shift));
        }
    }
    return vec4<f32>(f32(hits) / f32(max(ITERATIONS, 1u)), 0.0, 0.0, 1.0);
}
