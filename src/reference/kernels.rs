//! The intersection routines of the reference, written once as a macro and compiled for
//! f64 (the reference proper) and for f32 (the f32 CPU mode). Each is the twin of the
//! shader function of the same name in `shaders/intersect.wgsl`.

/// The intersection routines, written once and compiled twice: for f64 (the reference)
/// and for f32 (the f32 CPU mode, which tells what f32 arithmetic does from what the GPU
/// does). Each is the twin of the shader function of the same name.
macro_rules! intersection_kernels {
    ($module:ident, $f:ident, $v:ident) => {
        /// Intersection routines in one float type.
        pub mod $module {
            use glam::$v;

            /// "No hit", as in the shader.
            pub const NO_HIT: $f = 3.0e38;

            fn determinant(c0: $v, c1: $v, c2: $v) -> $f {
                c0.dot(c1.cross(c2))
            }

            fn max_dimension(v: $v) -> usize {
                if v.x > v.y {
                    if v.x > v.z { 0 } else { 2 }
                } else if v.y > v.z {
                    1
                } else {
                    2
                }
            }

            fn permute(v: $v, kx: usize, ky: usize, kz: usize) -> $v {
                $v::new(v[kx], v[ky], v[kz])
            }

            fn gamma_bound(n: $f) -> $f {
                let epsilon = 0.5 * $f::EPSILON;
                (n * epsilon) / (1.0 - n * epsilon)
            }

            /// Twin of `intersect_sphere_lecture` in the shader.
            pub fn sphere_lecture(o: $v, d: $v, center: $v, radius: $f, t_min: $f, t_max: $f) -> $f {
                let f = o - center;
                let a = d.dot(d);
                let b = 2.0 * d.dot(f);
                let c = f.dot(f) - radius * radius;
                let discriminant = b * b - 4.0 * a * c;
                if !(discriminant > 0.0) {
                    return NO_HIT;
                }
                let root = discriminant.sqrt();
                let t0 = (-b - root) / (2.0 * a);
                if t0 > t_min && t0 < t_max {
                    return t0;
                }
                let t1 = (-b + root) / (2.0 * a);
                if t1 > t_min && t1 < t_max {
                    return t1;
                }
                NO_HIT
            }

            /// Twin of `intersect_sphere_stable` in the shader.
            pub fn sphere_stable(o: $v, d: $v, center: $v, radius: $f, t_min: $f, t_max: $f) -> $f {
                let f = o - center;
                let a = d.dot(d);
                let beta = -f.dot(d);
                let perpendicular = f + (beta / a) * d;
                let r2 = radius * radius;
                let discriminant = r2 - perpendicular.dot(perpendicular);
                if !(discriminant > 0.0) {
                    return NO_HIT;
                }
                let c = f.dot(f) - r2;
                let q = beta + if beta >= 0.0 { 1.0 } else { -1.0 } * (a * discriminant).sqrt();
                let (t_a, t_b) = (c / q, q / a);
                let (t0, t1) = (t_a.min(t_b), t_a.max(t_b));
                if t0 > t_min && t0 < t_max {
                    return t0;
                }
                if t1 > t_min && t1 < t_max {
                    return t1;
                }
                NO_HIT
            }

            /// Twin of `intersect_triangle_cramer` in the shader.
            pub fn triangle_cramer(o: $v, d: $v, a: $v, b: $v, c: $v, t_min: $f, t_max: $f) -> ($f, $f, $f) {
                let a_b = a - b;
                let a_c = a - c;
                let a_o = a - o;
                let det = determinant(a_b, a_c, d);
                if det == 0.0 {
                    return (NO_HIT, 0.0, 0.0);
                }
                let beta = determinant(a_o, a_c, d) / det;
                let gamma = determinant(a_b, a_o, d) / det;
                let t = determinant(a_b, a_c, a_o) / det;
                if t > t_min && t < t_max && beta > 0.0 && gamma > 0.0 && beta + gamma < 1.0 {
                    return (t, beta, gamma);
                }
                (NO_HIT, 0.0, 0.0)
            }

            /// Twin of `intersect_triangle_moller_trumbore` in the shader.
            pub fn triangle_moller_trumbore(
                o: $v,
                d: $v,
                a: $v,
                b: $v,
                c: $v,
                t_min: $f,
                t_max: $f,
            ) -> ($f, $f, $f) {
                let e1 = b - a;
                let e2 = c - a;
                let p = d.cross(e2);
                let det = e1.dot(p);
                if !(det.abs() > (super::super::MOLLER_TRUMBORE_EPSILON as $f)) {
                    return (NO_HIT, 0.0, 0.0);
                }
                let inv_det = 1.0 / det;
                let s = o - a;
                let beta = s.dot(p) * inv_det;
                let q = s.cross(e1);
                let gamma = d.dot(q) * inv_det;
                let t = e2.dot(q) * inv_det;
                if t > t_min && t < t_max && beta >= 0.0 && gamma >= 0.0 && beta + gamma <= 1.0 {
                    return (t, beta, gamma);
                }
                (NO_HIT, 0.0, 0.0)
            }

            /// The watertight test's part of the shader's `PreparedRay`: what depends on
            /// the ray alone, worked out once per ray.
            #[derive(Clone, Copy, Debug)]
            pub struct Shear {
                /// The axis permutation: the largest direction component is `kz`.
                pub k: [usize; 3],
                /// `(-d.x / d.z, -d.y / d.z, 1 / d.z)` of the permuted direction.
                pub s: $v,
            }

            /// Twin of the watertight part of `prepare_ray` in the shader.
            pub fn shear(d: $v) -> Shear {
                let kz = max_dimension(d.abs());
                let kx = (kz + 1) % 3;
                let ky = (kx + 1) % 3;
                let d = permute(d, kx, ky, kz);
                Shear { k: [kx, ky, kz], s: $v::new(-d.x / d.z, -d.y / d.z, 1.0 / d.z) }
            }

            /// Twin of `intersect_triangle_watertight` in the shader, for a ray whose
            /// shear is worked out each time.
            pub fn triangle_watertight(
                o: $v,
                d: $v,
                a: $v,
                b: $v,
                c: $v,
                t_min: $f,
                t_max: $f,
            ) -> ($f, $f, $f) {
                triangle_watertight_sheared(o, &shear(d), a, b, c, t_min, t_max)
            }

            /// Twin of `intersect_triangle_watertight` in the shader.
            pub fn triangle_watertight_sheared(
                o: $v,
                shear: &Shear,
                a: $v,
                b: $v,
                c: $v,
                t_min: $f,
                t_max: $f,
            ) -> ($f, $f, $f) {
                let miss: ($f, $f, $f) = (NO_HIT, 0.0, 0.0);
                let [kx, ky, kz] = shear.k;
                let mut p0 = permute(a - o, kx, ky, kz);
                let mut p1 = permute(b - o, kx, ky, kz);
                let mut p2 = permute(c - o, kx, ky, kz);
                let (sx, sy, sz) = (shear.s.x, shear.s.y, shear.s.z);
                for p in [&mut p0, &mut p1, &mut p2] {
                    p.x += sx * p.z;
                    p.y += sy * p.z;
                }
                let e0 = p1.x * p2.y - p1.y * p2.x;
                let e1 = p2.x * p0.y - p2.y * p0.x;
                let e2 = p0.x * p1.y - p0.y * p1.x;
                if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
                    return miss;
                }
                let det = e0 + e1 + e2;
                if det == 0.0 {
                    return miss;
                }
                p0.z *= sz;
                p1.z *= sz;
                p2.z *= sz;
                let t_scaled = e0 * p0.z + e1 * p1.z + e2 * p2.z;
                // No `t_max * det` here, as in the shader: it overflows f32 (design.md
                // §2.1); the final test compares t with t_max.
                if det < 0.0 && t_scaled >= 0.0 {
                    return miss;
                }
                if det > 0.0 && t_scaled <= 0.0 {
                    return miss;
                }
                let inv_det = 1.0 / det;
                let t = t_scaled * inv_det;
                let max_zt = p0.z.abs().max(p1.z.abs()).max(p2.z.abs());
                let delta_z = gamma_bound(3.0) * max_zt;
                let max_xt = p0.x.abs().max(p1.x.abs()).max(p2.x.abs());
                let max_yt = p0.y.abs().max(p1.y.abs()).max(p2.y.abs());
                let delta_x = gamma_bound(5.0) * (max_xt + max_zt);
                let delta_y = gamma_bound(5.0) * (max_yt + max_zt);
                let delta_e =
                    2.0 * (gamma_bound(2.0) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
                let max_e = e0.abs().max(e1.abs()).max(e2.abs());
                let delta_t = 3.0
                    * (gamma_bound(3.0) * max_e * max_zt + delta_e * max_zt + delta_z * max_e)
                    * inv_det.abs();
                if !(t > delta_t && t > t_min && t < t_max) {
                    return miss;
                }
                (t, e1 * inv_det, e2 * inv_det)
            }
        }
    };
}

intersection_kernels!(kernels_f64, f64, DVec3);
intersection_kernels!(kernels_f32, f32, Vec3);
