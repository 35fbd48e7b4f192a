// The blended distance function of examples/scenes/implicit.toml, written for this
// project: three balls and a bar melted together by a smooth union, resting on the
// floor near (1.4, 0, 1.6). Each part is a true distance and the blend keeps the
// gradient's length at most 1, so the scene's `lipschitz = 1` holds and sphere tracing
// cannot step through it.

// How far across a seam the union rounds it.
const MELT: f32 = 0.18;

fn ball(p: vec3<f32>, centre: vec3<f32>, radius: f32) -> f32 {
    return length(p - centre) - radius;
}

// The segment from a to b, thickened to radius r.
fn bar(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, r: f32) -> f32 {
    let ab = b - a;
    let s = clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
    return length(p - (a + s * ab)) - r;
}

// The union of two distances, rounded where they are within k of each other: min(a, b)
// lowered by a parabola in their difference, by k / 4 where they are equal.
fn melt(a: f32, b: f32, k: f32) -> f32 {
    let h = max(k - abs(a - b), 0.0) / k;
    return min(a, b) - 0.25 * k * h * h;
}

fn blob(p: vec3<f32>) -> f32 {
    var centres = array<vec3<f32>, 3>(
        vec3<f32>(1.05, 0.32, 1.5),
        vec3<f32>(1.55, 0.45, 1.85),
        vec3<f32>(1.75, 0.3, 1.3),
    );
    var radii = array<f32, 3>(0.3, 0.38, 0.26);
    var d = bar(p, vec3<f32>(1.0, 0.25, 1.9), vec3<f32>(1.8, 0.9, 1.5), 0.09);
    for (var i = 0; i < 3; i++) {
        d = melt(d, ball(p, centres[i], radii[i]), MELT);
    }
    return d;
}
