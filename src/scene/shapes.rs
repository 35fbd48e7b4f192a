//! The analytic implicit surfaces beside the sphere (docs/design.md §17): planes,
//! quadrics and tori, each in its own coordinates (a centre and three orthonormal axes),
//! where its equation is simplest and the ray is intersected.

use glam::DVec3;

/// A plane, quadric or torus, placed in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    /// What the surface is, in its own coordinates.
    pub kind: ShapeKind,
    /// The origin of the shape's coordinates, in the world.
    pub center: DVec3,
    /// The shape's x, y and z axes in the world: orthonormal and right-handed. The z axis
    /// is a plane's normal, a torus's axis and a named quadric's axis.
    pub axes: [DVec3; 3],
    /// Index into the scene's materials.
    pub material: u32,
}

/// The surface of a [`Shape`], in the shape's own coordinates `(x, y, z)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShapeKind {
    /// `z = 0`, the whole plane or the part inside `bound`.
    Plane {
        /// Where the plane ends.
        bound: PlaneBound,
    },
    /// `A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J = 0`, the part
    /// inside `clip` if there is one.
    Quadric {
        /// `[A, B, C, D, E, F, G, H, I, J]`.
        coefficients: [f64; 10],
        /// The box (`min`, `max`, in the shape's coordinates) outside which the surface
        /// is cut away.
        clip: Option<[DVec3; 2]>,
    },
    /// `(x² + y² + z² + R² - r²)² = 4 R² (x² + y²)`: the circle of radius `major` in the
    /// xy plane swept by a circle of radius `minor`.
    Torus {
        /// `R`, the distance of the tube's centre from the axis.
        major: f64,
        /// `r`, the tube's radius; less than `major` (a ring torus, with a hole).
        minor: f64,
    },
    /// `f(p) = 0` for the scene's own function (`[[implicits]]`), inside the box of
    /// half sides `half` about the shape's centre; the shape's axes are the world's.
    Implicit {
        /// Index into [`crate::scene::Scene::functions`].
        function: u32,
        /// Half the box's sides.
        half: DVec3,
        /// A bound on `|f(p) - f(q)| / |p - q|`, when the scene gives one.
        lipschitz: Option<f64>,
    },
}

/// How far a plane extends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlaneBound {
    /// Everywhere.
    Unbounded,
    /// `|x| ≤ half[0]`, `|y| ≤ half[1]`.
    Rectangle {
        /// Half the rectangle's sides along the shape's x and y axes.
        half: [f64; 2],
    },
    /// `x² + y² ≤ radius²`.
    Disc {
        /// The disc's radius.
        radius: f64,
    },
}

impl PlaneBound {
    /// The bound as the shader's `Shape.bound` code (0 none, 1 rectangle, 2 disc) and
    /// extent (the half sides, or the radius first).
    pub fn code_and_extent(self) -> (u32, [f64; 2]) {
        match self {
            PlaneBound::Unbounded => (0, [0.0; 2]),
            PlaneBound::Rectangle { half } => (1, half),
            PlaneBound::Disc { radius } => (2, [radius, 0.0]),
        }
    }
}

impl Shape {
    /// A point of the world in the shape's coordinates.
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        let [x, y, z] = self.axes;
        let f = p - self.center;
        DVec3::new(f.dot(x), f.dot(y), f.dot(z))
    }

    /// A vector of the shape's coordinates in the world.
    pub fn to_world(&self, v: DVec3) -> DVec3 {
        let [x, y, z] = self.axes;
        v.x * x + v.y * y + v.z * z
    }

    /// The corners of a box around the shape in its own coordinates, if it is bounded.
    pub fn local_bounds(&self) -> Option<[DVec3; 2]> {
        match self.kind {
            ShapeKind::Plane { bound: PlaneBound::Unbounded } => None,
            ShapeKind::Plane { bound: PlaneBound::Rectangle { half } } => {
                Some([DVec3::new(-half[0], -half[1], 0.0), DVec3::new(half[0], half[1], 0.0)])
            }
            ShapeKind::Plane { bound: PlaneBound::Disc { radius } } => {
                Some([DVec3::new(-radius, -radius, 0.0), DVec3::new(radius, radius, 0.0)])
            }
            ShapeKind::Quadric { clip: Some(clip), .. } => Some(clip),
            ShapeKind::Quadric { coefficients, clip: None } => ellipsoid_bounds(&coefficients),
            ShapeKind::Torus { major, minor } => {
                let r = major + minor;
                Some([DVec3::new(-r, -r, -minor), DVec3::new(r, r, minor)])
            }
            ShapeKind::Implicit { half, .. } => Some([-half, half]),
        }
    }

    /// A box around the shape in the world, if it is bounded: the local box's corners
    /// placed.
    pub fn world_bounds(&self) -> Option<[DVec3; 2]> {
        let [lo, hi] = self.local_bounds()?;
        let mut bounds = [DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)];
        for corner in 0..8 {
            let pick = |bit: u32, a: f64, b: f64| if corner & (1 << bit) == 0 { a } else { b };
            let local = DVec3::new(pick(0, lo.x, hi.x), pick(1, lo.y, hi.y), pick(2, lo.z, hi.z));
            let world = self.center + self.to_world(local);
            bounds = [bounds[0].min(world), bounds[1].max(world)];
        }
        Some(bounds)
    }

    /// The outward normal (not of unit length) at `local`, a point on the surface in the
    /// shape's coordinates, as a vector of those coordinates: the gradient of the
    /// surface's function. For a plane `+z`, the side its normal points to. An
    /// implicit's function is the scene's WGSL, which only its evaluators know
    /// (src/reference/implicits.rs): zero here.
    pub fn local_gradient(&self, local: DVec3) -> DVec3 {
        match self.kind {
            ShapeKind::Implicit { .. } => DVec3::ZERO,
            ShapeKind::Plane { .. } => DVec3::Z,
            ShapeKind::Quadric { coefficients, .. } => quadric_gradient(&coefficients, local),
            ShapeKind::Torus { major, minor } => torus_gradient(major, minor, local),
        }
    }
}

/// The box around an unclipped quadric that is an ellipsoid (its quadratic part positive
/// definite), or `None` for one that is unbounded or empty. Writing the quadric as
/// `(p - c)ᵀ M (p - c) = k` with `c = -M⁻¹ b / 2` and `k = cᵀ M c - J`, the surface
/// reaches `c_i ± √(k (M⁻¹)_ii)` along axis `i`. The half sides are grown by 1e-9 of
/// themselves for the rounding of this computation; the BVH adds its own margin.
pub fn ellipsoid_bounds(q: &[f64; 10]) -> Option<[DVec3; 2]> {
    let [a, b, c, d, e, f, g, h, i, j] = *q;
    let m = glam::DMat3::from_cols(
        DVec3::new(a, 0.5 * d, 0.5 * e),
        DVec3::new(0.5 * d, b, 0.5 * f),
        DVec3::new(0.5 * e, 0.5 * f, c),
    );
    // Sylvester's criterion: every leading minor positive.
    let positive_definite = a > 0.0 && a * b - 0.25 * d * d > 0.0 && m.determinant() > 0.0;
    if !positive_definite {
        return None;
    }
    let inverse = m.inverse();
    let centre = -0.5 * (inverse * DVec3::new(g, h, i));
    let k = centre.dot(m * centre) - j;
    let diagonal = DVec3::new(inverse.x_axis.x, inverse.y_axis.y, inverse.z_axis.z);
    let half = (k * diagonal).max(DVec3::ZERO).powf(0.5) * (1.0 + 1e-9);
    (k > 0.0 && half.is_finite() && centre.is_finite()).then_some([centre - half, centre + half])
}

/// The gradient of the quadric with `coefficients` at `p`.
pub fn quadric_gradient(q: &[f64; 10], p: DVec3) -> DVec3 {
    let [a, b, c, d, e, f, g, h, i, _] = *q;
    DVec3::new(
        2.0 * a * p.x + d * p.y + e * p.z + g,
        2.0 * b * p.y + d * p.x + f * p.z + h,
        2.0 * c * p.z + e * p.x + f * p.y + i,
    )
}

/// The quadric's value at `p`.
pub fn quadric_value(q: &[f64; 10], p: DVec3) -> f64 {
    let [a, b, c, d, e, f, g, h, i, j] = *q;
    a * p.x * p.x
        + b * p.y * p.y
        + c * p.z * p.z
        + d * p.x * p.y
        + e * p.x * p.z
        + f * p.y * p.z
        + g * p.x
        + h * p.y
        + i * p.z
        + j
}

/// The torus's function `(|p|² + R² - r²)² - 4 R² (x² + y²)` at `p`.
pub fn torus_value(major: f64, minor: f64, p: DVec3) -> f64 {
    let k = p.dot(p) + major * major - minor * minor;
    k * k - 4.0 * major * major * (p.x * p.x + p.y * p.y)
}

/// The gradient of [`torus_value`] at `p`.
pub fn torus_gradient(major: f64, minor: f64, p: DVec3) -> DVec3 {
    let k = p.dot(p) + major * major - minor * minor;
    let radial = 4.0 * k - 8.0 * major * major;
    DVec3::new(radial * p.x, radial * p.y, 4.0 * k * p.z)
}

/// A right-handed orthonormal basis whose z axis is the unit vector `n` (Duff et al.,
/// "Building an Orthonormal Basis, Revisited", JCGT 2017): continuous except where `n.z`
/// changes sign, and exact for the coordinate axes (`+z` gives x, y, z).
pub fn basis_about(n: DVec3) -> [DVec3; 3] {
    let sign = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let x = DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let y = DVec3::new(b, sign + n.y * n.y * a, -n.y);
    [x, y, n]
}

/// The named quadrics of `[[quadrics]]`, in their own coordinates with the z axis as their
/// axis: the coefficients and the clip box they come with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NamedQuadric {
    /// `x²/a² + y²/b² + z²/c² = 1`, unclipped.
    Ellipsoid {
        /// The semi-axes `a`, `b`, `c`.
        radii: [f64; 3],
    },
    /// `x² + y² = r²`, `|z| ≤ height / 2` when a height is given.
    Cylinder {
        /// `r`.
        radius: f64,
        /// The length along the axis, centred on the shape's centre; `None`: endless.
        height: Option<f64>,
    },
    /// The cone with its apex at the centre, opening along `+z` to `radius` at `height`.
    Cone {
        /// The radius at `height`.
        radius: f64,
        /// How far along the axis the cone goes.
        height: f64,
    },
    /// The paraboloid with its vertex at the centre, opening along `+z` to `radius` at
    /// `height`.
    Paraboloid {
        /// The radius at `height`.
        radius: f64,
        /// How far along the axis it goes.
        height: f64,
    },
    /// The hyperboloid of one sheet with waist `radius` at `z = 0` and `top_radius` at
    /// `z = ±height / 2`.
    Hyperboloid {
        /// The waist's radius.
        radius: f64,
        /// The radius at either end; larger than `radius`.
        top_radius: f64,
        /// The length along the axis.
        height: f64,
    },
}

impl NamedQuadric {
    /// The quadric's coefficients and clip box.
    pub fn surface(self) -> ShapeKind {
        let clip = |r: f64, z0: f64, z1: f64| Some([DVec3::new(-r, -r, z0), DVec3::new(r, r, z1)]);
        let (coefficients, clip) = match self {
            NamedQuadric::Ellipsoid { radii: [a, b, c] } => {
                let q = [1.0 / (a * a), 1.0 / (b * b), 1.0 / (c * c), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0];
                // Bounded by itself: a clip box at its extremes would cut its poles off
                // wherever the hit point rounds outwards.
                (q, None)
            }
            NamedQuadric::Cylinder { radius, height } => {
                let q = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -radius * radius];
                (q, height.and_then(|h| clip(radius, -0.5 * h, 0.5 * h)))
            }
            NamedQuadric::Cone { radius, height } => {
                let slope = radius / height;
                let q = [1.0, 1.0, -slope * slope, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
                (q, clip(radius, 0.0, height))
            }
            NamedQuadric::Paraboloid { radius, height } => {
                let q = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -radius * radius / height, 0.0];
                (q, clip(radius, 0.0, height))
            }
            NamedQuadric::Hyperboloid { radius, top_radius, height } => {
                let half = 0.5 * height;
                let k = (top_radius * top_radius - radius * radius) / (half * half);
                let q = [1.0, 1.0, -k, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -radius * radius];
                (q, clip(top_radius, -half, half))
            }
        };
        ShapeKind::Quadric { coefficients, clip }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn placed(kind: ShapeKind, normal: DVec3) -> Shape {
        Shape { kind, center: DVec3::new(1.0, 2.0, 3.0), axes: basis_about(normal), material: 0 }
    }

    #[test]
    fn the_basis_about_a_normal_is_orthonormal_right_handed_and_exact_on_the_axes() {
        assert_eq!(basis_about(DVec3::Z), [DVec3::X, DVec3::Y, DVec3::Z]);
        for n in [
            DVec3::X,
            -DVec3::Y,
            -DVec3::Z,
            DVec3::new(1.0, -2.0, 0.5).normalize(),
            DVec3::new(0.0, 1e-9, -1.0),
        ] {
            let n = n.normalize();
            let [x, y, z] = basis_about(n);
            assert_eq!(z, n);
            for (a, b) in [(x, y), (y, z), (x, z)] {
                assert!(a.dot(b).abs() < 1e-15, "{n}: {a} · {b}");
            }
            for v in [x, y] {
                assert!((v.length() - 1.0).abs() < 1e-15, "{n}: |{v}|");
            }
            assert!((x.cross(y) - z).length() < 1e-15, "{n}: not right-handed");
        }
    }

    #[test]
    fn local_and_world_coordinates_are_inverse() {
        let shape =
            placed(ShapeKind::Torus { major: 2.0, minor: 0.5 }, DVec3::new(0.3, 0.4, -0.8).normalize());
        let p = DVec3::new(-4.0, 0.25, 7.0);
        let back = shape.center + shape.to_world(shape.to_local(p));
        assert!((back - p).length() < 1e-14, "{back}");
    }

    #[test]
    fn named_quadrics_vanish_on_their_surfaces() {
        let cases = [
            (NamedQuadric::Ellipsoid { radii: [1.0, 2.0, 3.0] }, DVec3::new(0.0, 0.0, 3.0)),
            (NamedQuadric::Ellipsoid { radii: [1.0, 2.0, 3.0] }, DVec3::new(0.0, 2.0, 0.0)),
            (NamedQuadric::Cylinder { radius: 2.0, height: Some(1.0) }, DVec3::new(2.0, 0.0, 0.4)),
            (NamedQuadric::Cone { radius: 1.0, height: 2.0 }, DVec3::new(0.0, 1.0, 2.0)),
            (NamedQuadric::Cone { radius: 1.0, height: 2.0 }, DVec3::new(0.25, 0.0, 0.5)),
            (NamedQuadric::Paraboloid { radius: 2.0, height: 4.0 }, DVec3::new(2.0, 0.0, 4.0)),
            (NamedQuadric::Paraboloid { radius: 2.0, height: 4.0 }, DVec3::new(0.0, 1.0, 1.0)),
            (
                NamedQuadric::Hyperboloid { radius: 1.0, top_radius: 2.0, height: 2.0 },
                DVec3::new(1.0, 0.0, 0.0),
            ),
            (
                NamedQuadric::Hyperboloid { radius: 1.0, top_radius: 2.0, height: 2.0 },
                DVec3::new(0.0, 2.0, 1.0),
            ),
        ];
        for (named, p) in cases {
            let ShapeKind::Quadric { coefficients, clip } = named.surface() else { unreachable!() };
            assert!(quadric_value(&coefficients, p).abs() < 1e-15, "{named:?} at {p}");
            if let Some([lo, hi]) = clip {
                assert!(p.cmpge(lo).all() && p.cmple(hi).all(), "{named:?}: {p} outside its clip box");
            }
        }
        let endless = NamedQuadric::Cylinder { radius: 1.0, height: None }.surface();
        assert!(matches!(endless, ShapeKind::Quadric { clip: None, .. }));
    }

    /// A turned, moved ellipsoid written as a general quadric: its box holds every point
    /// of its surface and touches it on every side; a cylinder, a hyperboloid and an empty
    /// quadric have none.
    #[test]
    fn an_ellipsoid_in_the_general_form_has_its_tight_box() {
        let turn = glam::DMat3::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 0.7);
        let (radii, centre) = (DVec3::new(3.0, 0.5, 1.5), DVec3::new(-2.0, 10.0, 0.25));
        let m = turn * glam::DMat3::from_diagonal(1.0 / (radii * radii)) * turn.transpose();
        let b = -2.0 * (m * centre);
        let q = [
            m.x_axis.x,
            m.y_axis.y,
            m.z_axis.z,
            2.0 * m.y_axis.x,
            2.0 * m.z_axis.x,
            2.0 * m.z_axis.y,
            b.x,
            b.y,
            b.z,
            centre.dot(m * centre) - 1.0,
        ];
        let [lo, hi] = ellipsoid_bounds(&q).expect("an ellipsoid has a box");
        let mut reach = [DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)];
        for k in 0..20_000 {
            let (u, v) = (f64::from(k % 200) / 200.0, f64::from(k / 200) / 100.0);
            let (phi, theta) = (std::f64::consts::TAU * u, std::f64::consts::PI * v);
            let unit = DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            let p = centre + turn * (radii * unit);
            assert!(p.cmpge(lo).all() && p.cmple(hi).all(), "{p} outside [{lo}, {hi}]");
            reach = [reach[0].min(p), reach[1].max(p)];
        }
        assert!((reach[0] - lo).abs().max_element() < 1e-3, "{:?} against {lo}", reach[0]);
        assert!((reach[1] - hi).abs().max_element() < 1e-3, "{:?} against {hi}", reach[1]);
        let cylinder = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0];
        let hyperboloid = [1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0];
        let empty = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        for q in [cylinder, hyperboloid, empty] {
            assert_eq!(ellipsoid_bounds(&q), None, "{q:?}");
        }
    }

    #[test]
    fn gradients_are_the_functions_derivatives() {
        let q = [1.0, -2.0, 0.5, 0.3, -0.7, 1.1, 0.2, -0.4, 0.9, -1.0];
        let p = DVec3::new(0.3, -1.2, 2.0);
        let h = 1e-6;
        let numeric = |f: &dyn Fn(DVec3) -> f64| {
            DVec3::new(
                (f(p + DVec3::X * h) - f(p - DVec3::X * h)) / (2.0 * h),
                (f(p + DVec3::Y * h) - f(p - DVec3::Y * h)) / (2.0 * h),
                (f(p + DVec3::Z * h) - f(p - DVec3::Z * h)) / (2.0 * h),
            )
        };
        let quadric = numeric(&|p| quadric_value(&q, p));
        assert!((quadric - quadric_gradient(&q, p)).length() < 1e-8, "{quadric}");
        let torus = numeric(&|p| torus_value(2.0, 0.5, p));
        assert!((torus - torus_gradient(2.0, 0.5, p)).length() < 1e-6, "{torus}");
        // On the torus's outer equator the normal points away from the axis.
        let outward = torus_gradient(2.0, 0.5, DVec3::new(2.5, 0.0, 0.0));
        assert!(outward.x > 0.0 && outward.y == 0.0 && outward.z == 0.0, "{outward}");
        assert_eq!(torus_value(2.0, 0.5, DVec3::new(0.0, 1.5, 0.0)), 0.0);
    }

    #[test]
    fn bounds_hold_the_surface() {
        let torus = placed(ShapeKind::Torus { major: 2.0, minor: 0.5 }, DVec3::Z);
        assert_eq!(torus.world_bounds(), Some([DVec3::new(-1.5, -0.5, 2.5), DVec3::new(3.5, 4.5, 3.5)]));
        let plane = placed(ShapeKind::Plane { bound: PlaneBound::Unbounded }, DVec3::Y);
        assert_eq!(plane.world_bounds(), None);
        let disc = placed(ShapeKind::Plane { bound: PlaneBound::Disc { radius: 1.0 } }, DVec3::Z);
        assert_eq!(disc.world_bounds(), Some([DVec3::new(0.0, 1.0, 3.0), DVec3::new(2.0, 3.0, 3.0)]));
    }
}
