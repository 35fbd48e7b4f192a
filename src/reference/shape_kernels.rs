//! The intersection routines of planes, quadrics and tori (docs/design.md §17), written
//! once as a macro and compiled for f64 (the reference) and f32 (the f32 CPU mode). Each
//! is the twin of the shader function of the same name in `shaders/shapes.wgsl`, and
//! takes the ray in the shape's own coordinates (`to_local`).

/// The shape routines in one float type: see the module's comment.
macro_rules! shape_kernels {
    ($module:ident, $f:ident, $v:ident) => {
        /// Plane, quadric and torus routines in one float type.
        pub mod $module {
            #![allow(clippy::neg_cmp_op_on_partial_ord)]
            use glam::$v;

            /// "No hit", as in the shader.
            pub const NO_HIT: $f = 3.0e38;

            /// The most steps of the bracketed root search on one interval: enough to halve
            /// any interval to a last bit in f64.
            pub const MAX_ROOT_STEPS: u32 = 80;

            /// Twin of `shape_local_ray`: the ray's origin and direction in the coordinates
            /// with origin `center` and axes `axes`.
            pub fn to_local(o: $v, d: $v, center: $v, axes: [$v; 3]) -> ($v, $v) {
                let f = o - center;
                (
                    $v::new(f.dot(axes[0]), f.dot(axes[1]), f.dot(axes[2])),
                    $v::new(d.dot(axes[0]), d.dot(axes[1]), d.dot(axes[2])),
                )
            }

            /// Twin of `intersect_plane`: the plane z = 0, bounded by nothing (`bound` 0),
            /// by the rectangle |x| ≤ extent[0], |y| ≤ extent[1] (1) or by the disc of
            /// radius extent[0] (2).
            pub fn plane(o: $v, d: $v, bound: u32, extent: [$f; 2], t_min: $f, t_max: $f) -> $f {
                // A ray in the plane's direction never meets it.
                if d.z == 0.0 {
                    return NO_HIT;
                }
                let t = -o.z / d.z;
                if !(t > t_min && t < t_max) {
                    return NO_HIT;
                }
                let x = o.x + t * d.x;
                let y = o.y + t * d.y;
                let inside = match bound {
                    1 => x.abs() <= extent[0] && y.abs() <= extent[1],
                    2 => x * x + y * y <= extent[0] * extent[0],
                    _ => true,
                };
                if inside { t } else { NO_HIT }
            }

            /// The quadric's value at `p`.
            pub fn quadric_value(q: &[$f; 10], p: $v) -> $f {
                q[0] * p.x * p.x
                    + q[1] * p.y * p.y
                    + q[2] * p.z * p.z
                    + q[3] * p.x * p.y
                    + q[4] * p.x * p.z
                    + q[5] * p.y * p.z
                    + q[6] * p.x
                    + q[7] * p.y
                    + q[8] * p.z
                    + q[9]
            }

            /// Twin of `quadric_terms`: `(a, b, c)` of a t² + b t + c, the quadric along the ray.
            pub fn quadric_terms(q: &[$f; 10], o: $v, d: $v) -> ($f, $f, $f) {
                let a = q[0] * d.x * d.x
                    + q[1] * d.y * d.y
                    + q[2] * d.z * d.z
                    + q[3] * d.x * d.y
                    + q[4] * d.x * d.z
                    + q[5] * d.y * d.z;
                let b = 2.0 * (q[0] * o.x * d.x + q[1] * o.y * d.y + q[2] * o.z * d.z)
                    + q[3] * (o.x * d.y + o.y * d.x)
                    + q[4] * (o.x * d.z + o.z * d.x)
                    + q[5] * (o.y * d.z + o.z * d.y)
                    + q[6] * d.x
                    + q[7] * d.y
                    + q[8] * d.z;
                (a, b, quadric_value(q, o))
            }

            /// Twin of `inside_clip`: whether `p` is in the box, or there is none.
            pub fn inside_clip(p: $v, clip: Option<($v, $v)>) -> bool {
                match clip {
                    Some((lo, hi)) => p.cmpge(lo).all() && p.cmple(hi).all(),
                    None => true,
                }
            }

            /// Twin of `nearer_root`: the nearer of two roots in (t_min, t_max) whose point
            /// is inside the clip box, or NO_HIT.
            fn nearer_root(o: $v, d: $v, t0: $f, t1: $f, clip: Option<($v, $v)>, t_min: $f, t_max: $f) -> $f {
                let (near, far) = (t0.min(t1), t0.max(t1));
                if near > t_min && near < t_max && inside_clip(o + near * d, clip) {
                    return near;
                }
                if far > t_min && far < t_max && inside_clip(o + far * d, clip) {
                    return far;
                }
                NO_HIT
            }

            /// Twin of `intersect_quadric_lecture`: the textbook quadratic formula,
            /// (-b ∓ √(b² - 4ac)) / 2a. A ray with a = 0 (along a cylinder's or a
            /// paraboloid's axis) is a miss, and a small `a` loses the near root to
            /// cancellation.
            pub fn quadric_lecture(
                o: $v,
                d: $v,
                q: &[$f; 10],
                clip: Option<($v, $v)>,
                t_min: $f,
                t_max: $f,
            ) -> $f {
                let (a, b, c) = quadric_terms(q, o, d);
                let discriminant = b * b - 4.0 * a * c;
                if a == 0.0 || !(discriminant > 0.0) {
                    return NO_HIT;
                }
                let root = discriminant.sqrt();
                let t0 = (-b - root) / (2.0 * a);
                let t1 = (-b + root) / (2.0 * a);
                nearer_root(o, d, t0, t1, clip, t_min, t_max)
            }

            /// Twin of `intersect_quadric_stable`: the ray restarted at its closest
            /// approach to the shape's centre (so that a far eye does not cancel away the
            /// constant term), then Press et al.'s q = -(b + sign(b) √(b² - 4ac)) / 2 with
            /// roots q / a and c / q, which never subtracts nearly equal numbers and keeps
            /// the one root of a = 0.
            pub fn quadric_stable(
                o: $v,
                d: $v,
                q: &[$f; 10],
                clip: Option<($v, $v)>,
                t_min: $f,
                t_max: $f,
            ) -> $f {
                // d is a unit vector rotated: d·d is about 1, never 0.
                let t_c = -o.dot(d) / d.dot(d);
                let o_c = o + t_c * d;
                let (a, b, c) = quadric_terms(q, o_c, d);
                let discriminant = b * b - 4.0 * a * c;
                if !(discriminant > 0.0) {
                    return NO_HIT;
                }
                let sign = if b >= 0.0 { 1.0 } else { -1.0 };
                // Nonzero: discriminant > 0.
                let qq = -0.5 * (b + sign * discriminant.sqrt());
                let s0 = if a == 0.0 { NO_HIT } else { qq / a };
                let s1 = c / qq;
                nearer_root(o, d, t_c + s0, t_c + s1, clip, t_min, t_max)
            }

            /// The torus's function (|p|² + R² - r²)² - 4R²(x² + y²) at `p`.
            pub fn torus_value(major: $f, minor: $f, p: $v) -> $f {
                let k = p.dot(p) + major * major - minor * minor;
                k * k - 4.0 * major * major * (p.x * p.x + p.y * p.y)
            }

            /// The torus's function along the ray and its derivative at t.
            fn torus_along(major: $f, minor: $f, o: $v, d: $v, t: $f) -> ($f, $f) {
                let p = o + t * d;
                let k = p.dot(p) + major * major - minor * minor;
                let radial = 4.0 * k - 8.0 * major * major;
                let gradient = $v::new(radial * p.x, radial * p.y, 4.0 * k * p.z);
                (k * k - 4.0 * major * major * (p.x * p.x + p.y * p.y), gradient.dot(d))
            }

            /// Twin of `torus_quartic`: [c4, c3, c2, c1, c0] of the torus along the ray.
            pub fn torus_quartic(major: $f, minor: $f, o: $v, d: $v) -> [$f; 5] {
                let dd = d.dot(d);
                let n = o.dot(d);
                let k = o.dot(o) + major * major - minor * minor;
                let four_r2 = 4.0 * major * major;
                let d_xy = d.x * d.x + d.y * d.y;
                let o_xy = o.x * o.x + o.y * o.y;
                let od_xy = o.x * d.x + o.y * d.y;
                [
                    dd * dd,
                    4.0 * dd * n,
                    4.0 * n * n + 2.0 * dd * k - four_r2 * d_xy,
                    4.0 * n * k - 2.0 * four_r2 * od_xy,
                    k * k - four_r2 * o_xy,
                ]
            }

            /// The real cube root, as the shader writes it (WGSL has no cbrt).
            fn cube_root(x: $f) -> $f {
                x.abs().powf(1.0 / 3.0).copysign(x)
            }

            /// Twin of `solve_quadratic`: the real roots of x² + b x + c (monic), by the
            /// stable q form; a double root counts once.
            fn solve_quadratic(b: $f, c: $f) -> ([$f; 2], u32) {
                let discriminant = b * b - 4.0 * c;
                if !(discriminant >= 0.0) {
                    return ([NO_HIT; 2], 0);
                }
                let sign = if b >= 0.0 { 1.0 } else { -1.0 };
                let q = -0.5 * (b + sign * discriminant.sqrt());
                if q == 0.0 {
                    // b = 0 and c = 0: the double root 0.
                    return ([0.0, NO_HIT], 1);
                }
                ([q, c / q], 2)
            }

            /// Twin of `cubic_largest_root`: the largest real root of x³ + a x² + b x + c,
            /// Cardano's formula or the trigonometric one, polished by one Newton step.
            fn cubic_largest_root(a: $f, b: $f, c: $f) -> $f {
                let shift = a / 3.0;
                let p = b - a * shift;
                let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
                let discriminant = 0.25 * q * q + p * p * p / 27.0;
                let y = if discriminant > 0.0 {
                    let sign = if q >= 0.0 { 1.0 } else { -1.0 };
                    // |u| ≥ cbrt(√discriminant) > 0.
                    let u = cube_root(-0.5 * q - sign * discriminant.sqrt());
                    u - p / (3.0 * u)
                } else {
                    let rho = (-p / 3.0).max(0.0).sqrt();
                    if rho > 0.0 {
                        let cosine = (-0.5 * q / (rho * rho * rho)).clamp(-1.0, 1.0);
                        2.0 * rho * (cosine.acos() / 3.0).cos()
                    } else {
                        0.0
                    }
                };
                let x = y - shift;
                let f = ((x + a) * x + b) * x + c;
                let slope = (3.0 * x + 2.0 * a) * x + b;
                if slope != 0.0 { x - f / slope } else { x }
            }

            /// Twin of `solve_quartic`: the real roots of c4 t⁴ + ... + c0 (c4 > 0) by
            /// Ferrari's method: the depressed quartic y⁴ + p y² + q y + r factored into two
            /// quadratics with the resolvent cubic's largest root m; where m is not
            /// positive (q about 0), as a quadratic in y².
            pub fn solve_quartic(c: [$f; 5]) -> ([$f; 4], u32) {
                let mut roots = [NO_HIT; 4];
                let mut count = 0u32;
                let a = c[1] / c[0];
                let b = c[2] / c[0];
                let cc = c[3] / c[0];
                let dq = c[4] / c[0];
                let a2 = a * a;
                let p = b - 0.375 * a2;
                let q = cc - 0.5 * a * b + 0.125 * a2 * a;
                let r = dq - 0.25 * a * cc + 0.0625 * a2 * b - 0.01171875 * a2 * a2;
                let shift = -0.25 * a;
                let m = cubic_largest_root(p, 0.25 * p * p - r, -0.125 * q * q);
                if m > 0.0 {
                    let s = (2.0 * m).sqrt();
                    let half = 0.5 * p + m;
                    let skew = q / (2.0 * s);
                    for (linear, constant) in [(-s, half + skew), (s, half - skew)] {
                        let (ys, n) = solve_quadratic(linear, constant);
                        for &y in &ys[..n as usize] {
                            roots[count as usize] = y + shift;
                            count += 1;
                        }
                    }
                } else {
                    let (zs, n) = solve_quadratic(p, r);
                    for &z in &zs[..n as usize] {
                        if z >= 0.0 {
                            let y = z.sqrt();
                            roots[count as usize] = y + shift;
                            roots[count as usize + 1] = -y + shift;
                            count += 2;
                        }
                    }
                }
                (roots, count)
            }

            /// The smallest of `roots[..count]` in (t_min, t_max).
            fn smallest_in(roots: &[$f], t_min: $f, t_max: $f) -> $f {
                let mut best = NO_HIT;
                for &t in roots {
                    if t > t_min && t < t_max && t < best {
                        best = t;
                    }
                }
                best
            }

            /// Twin of `intersect_torus_closed`: the quartic's closed form, from the ray
            /// as given.
            pub fn torus_closed(o: $v, d: $v, major: $f, minor: $f, t_min: $f, t_max: $f) -> $f {
                let (roots, count) = solve_quartic(torus_quartic(major, minor, o, d));
                smallest_in(&roots[..count as usize], t_min, t_max)
            }

            /// The Newton steps of the polished closed form.
            pub const POLISH_STEPS: u32 = 2;

            /// Twin of `intersect_torus_polished`: the closed form's roots, each then
            /// polished by Newton steps on the torus's own function along the ray (not on
            /// the quartic's rounded coefficients), as Boost polishes Ferrari's roots.
            pub fn torus_polished(o: $v, d: $v, major: $f, minor: $f, t_min: $f, t_max: $f) -> $f {
                let (mut roots, count) = solve_quartic(torus_quartic(major, minor, o, d));
                for root in &mut roots[..count as usize] {
                    for _ in 0..POLISH_STEPS {
                        let (g, slope) = torus_along(major, minor, o, d, *root);
                        if slope != 0.0 {
                            *root -= g / slope;
                        }
                    }
                }
                smallest_in(&roots[..count as usize], t_min, t_max)
            }

            /// A polynomial of degree 4 (coefficients highest first) at x.
            fn horner(c: &[$f; 5], x: $f) -> $f {
                (((c[0] * x + c[1]) * x + c[2]) * x + c[3]) * x + c[4]
            }

            /// Twin of `monotonic_root`: the root of the polynomial `c` (monotonic on
            /// [lo, hi], of opposite signs `f_lo`, `f_hi` at the ends), by Newton steps that
            /// fall back to bisection when they leave the bracket, until the bracket
            /// stops shrinking.
            fn monotonic_root(c: &[$f; 5], derivative: &[$f; 5], mut lo: $f, mut hi: $f, f_lo: $f) -> $f {
                let rising = f_lo < 0.0;
                let mut x = 0.5 * (lo + hi);
                for _ in 0..MAX_ROOT_STEPS {
                    let f = horner(c, x);
                    if f == 0.0 {
                        return x;
                    }
                    if (f < 0.0) == rising {
                        lo = x;
                    } else {
                        hi = x;
                    }
                    let slope = horner(derivative, x);
                    let mut next = if slope != 0.0 { x - f / slope } else { lo };
                    if !(next > lo && next < hi) {
                        next = 0.5 * (lo + hi);
                    }
                    if next == x || !(next > lo && next < hi) {
                        break;
                    }
                    x = next;
                }
                x
            }

            /// The derivative of a polynomial of degree ≤ 4 (highest first, padded with
            /// leading zeros).
            fn derive(c: &[$f; 5]) -> [$f; 5] {
                [0.0, 4.0 * c[0], 3.0 * c[1], 2.0 * c[2], c[3]]
            }

            /// The roots of `c` in [lo, hi], given the points between which it is
            /// monotonic (`splits`, sorted, inside (lo, hi)), in order; at most 4.
            fn roots_between(c: &[$f; 5], lo: $f, hi: $f, splits: &[$f]) -> ([$f; 4], u32) {
                let derivative = derive(c);
                let mut roots = [NO_HIT; 4];
                let mut count = 0u32;
                let mut left = lo;
                let mut f_left = horner(c, left);
                for k in 0..=splits.len() {
                    let right = if k < splits.len() { splits[k] } else { hi };
                    let f_right = horner(c, right);
                    if count < 4 {
                        if f_left == 0.0 {
                            roots[count as usize] = left;
                            count += 1;
                        } else if (f_left < 0.0) != (f_right < 0.0) && f_right != 0.0 {
                            roots[count as usize] = monotonic_root(c, &derivative, left, right, f_left);
                            count += 1;
                        }
                    }
                    left = right;
                    f_left = f_right;
                }
                if count < 4 && f_left == 0.0 {
                    roots[count as usize] = left;
                    count += 1;
                }
                (roots, count)
            }

            /// Twin of `intersect_torus_bracketed`: every root isolated, then refined
            /// (Yuksel, "High-Performance Polynomial Root Finding for Graphics", HPG
            /// 2022): the quartic is monotonic between its derivative's roots, which are
            /// found the same way between the second derivative's. The ray is first
            /// restarted at its closest approach to the centre, and the search is held
            /// to the torus's bounding sphere, so that the coefficients are those of a
            /// ray near the torus however far the eye is.
            pub fn torus_bracketed(o: $v, d: $v, major: $f, minor: $f, t_min: $f, t_max: $f) -> $f {
                let dd = d.dot(d);
                let t_c = -o.dot(d) / dd;
                let o_c = o + t_c * d;
                // A tenth beyond the bounding sphere, which touches the torus along its
                // outer equator: no root at the interval's ends, where rounding could
                // hide it.
                let bound = 1.1 * (major + minor);
                let h2 = o_c.dot(o_c);
                if !(h2 < bound * bound) {
                    return NO_HIT;
                }
                let half = ((bound * bound - h2) / dd).sqrt();
                let lo = -half;
                let hi = half;
                let c = torus_quartic(major, minor, o_c, d);
                let first = derive(&c);
                let second = derive(&first);
                // The second derivative's roots: monic after dividing by 12 c4.
                let (mut bends, n_bends) = solve_quadratic(second[3] / second[2], second[4] / second[2]);
                if n_bends == 2 && bends[0] > bends[1] {
                    bends.swap(0, 1);
                }
                let mut inside = [0.0; 2];
                let mut n_inside = 0;
                for &x in &bends[..n_bends as usize] {
                    if x > lo && x < hi {
                        inside[n_inside] = x;
                        n_inside += 1;
                    }
                }
                let (turns, n_turns) = roots_between(&first, lo, hi, &inside[..n_inside]);
                let mut splits = [0.0; 4];
                let mut n_splits = 0;
                for &x in &turns[..n_turns as usize] {
                    if x > lo && x < hi {
                        splits[n_splits] = x;
                        n_splits += 1;
                    }
                }
                let (roots, n_roots) = roots_between(&c, lo, hi, &splits[..n_splits]);
                for &s in &roots[..n_roots as usize] {
                    let t = t_c + s;
                    if t > t_min && t < t_max {
                        return t;
                    }
                }
                NO_HIT
            }
        }
    };
}

shape_kernels!(shapes_f64, f64, DVec3);
shape_kernels!(shapes_f32, f32, Vec3);
