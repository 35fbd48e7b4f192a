//! The plane, quadric and torus kernels against closed forms, in f64 and f32.

use glam::{DVec3, Vec3};

use super::{shapes_f32, shapes_f64 as k};

const NO_HIT: f64 = k::NO_HIT;

fn tori() -> [(&'static str, fn(DVec3, DVec3, f64, f64, f64, f64) -> f64); 3] {
    [("closed", k::torus_closed), ("polished", k::torus_polished), ("bracketed", k::torus_bracketed)]
}

#[test]
fn every_torus_form_finds_the_analytic_hits() {
    // R = 2, r = 0.5 about z: the outer equator at 2.5, the inner at 1.5, the top at z = 0.5.
    let cases = [
        (DVec3::new(-10.0, 0.0, 0.0), DVec3::X, 7.5),
        (DVec3::new(2.0, 0.0, 10.0), -DVec3::Z, 9.5),
        (DVec3::new(0.0, 0.0, 0.0), DVec3::Y, 1.5),
        (DVec3::new(0.0, -3.0, 0.25), DVec3::Y, 3.0 - (2.0 + (0.25f64 - 0.0625).sqrt())),
        (DVec3::new(0.0, 0.0, 10.0), -DVec3::Z, NO_HIT),
        (DVec3::new(-10.0, 0.0, 0.6), DVec3::X, NO_HIT),
    ];
    for (name, form) in tori() {
        for (o, d, want) in cases {
            let got = form(o, d, 2.0, 0.5, 0.0, NO_HIT);
            if want == NO_HIT {
                assert_eq!(got, NO_HIT, "{name}: from {o} along {d}");
            } else {
                assert!((got - want).abs() < 1e-9, "{name}: from {o} along {d}: {got}, want {want}");
            }
        }
        // The interval is respected: from inside the tube, the next wall; beyond t_max, nothing.
        let o = DVec3::new(-10.0, 0.0, 0.0);
        assert!((form(o, DVec3::X, 2.0, 0.5, 7.6, NO_HIT) - 8.5).abs() < 1e-9, "{name}: t_min");
        assert_eq!(form(o, DVec3::X, 2.0, 0.5, 0.0, 7.0), NO_HIT, "{name}: t_max");
    }
}

/// A torus 1e4 radii away in f32, seen edge-on: the closed form's coefficients carry
/// t⁴ ≈ 1e16 against a constant of order 1, and Ferrari's method loses the hit (or puts
/// it far off); the bracketed form, restarted beside the torus, holds it to f32's
/// precision at that distance.
#[test]
fn far_away_in_f32_the_closed_form_fails_and_the_bracketed_one_holds() {
    let o = Vec3::new(-1.0e4, 0.0, 0.1);
    let want = 1.0e4 - (2.0 + (0.25f64 - 0.01).sqrt());
    let closed = shapes_f32::torus_closed(o, Vec3::X, 2.0, 0.5, 0.0, shapes_f32::NO_HIT);
    let bracketed = shapes_f32::torus_bracketed(o, Vec3::X, 2.0, 0.5, 0.0, shapes_f32::NO_HIT);
    assert!(
        (f64::from(closed) - want).abs() > 0.1,
        "the closed form in f32 is expected to fail here, got {closed} for {want}"
    );
    // f32's spacing at 1e4 is 1e-3: a few of them.
    assert!((f64::from(bracketed) - want).abs() < 4e-3, "{bracketed}, want {want}");
    let f64_bracketed = k::torus_bracketed(o.as_dvec3(), DVec3::X, 2.0, 0.5, 0.0, NO_HIT);
    assert!((f64_bracketed - want).abs() < 1e-9, "{f64_bracketed}, want {want}");
}

#[test]
fn a_grazing_ray_is_a_double_root_that_bracketing_finds() {
    // Just below the tangent to the top of the tube (z = 0.5 over its centre line, at
    // x = 2, y = 0): two roots 0.13 apart, a double root in the limit.
    let o = DVec3::new(2.0, -10.0, 0.5 - 1e-6);
    let t = k::torus_bracketed(o, DVec3::Y, 2.0, 0.5, 0.0, NO_HIT);
    // Where the ray enters: the tube's outer wall at distance 2 + s from the axis, with
    // s = √(r² - z²), so y = -√((2 + s)² - 4).
    let s = (0.25 - o.z * o.z).sqrt();
    let want = -((2.0 + s) * (2.0 + s) - 4.0).sqrt();
    assert!((o.y + t - want).abs() < 1e-9, "entered at y = {}, want {want}", o.y + t);
}

#[test]
fn every_quadric_form_finds_the_analytic_hits() {
    use crate::scene::{NamedQuadric, ShapeKind};
    let quadric = |named: NamedQuadric| match named.surface() {
        ShapeKind::Quadric { coefficients, clip } => (coefficients, clip.map(|[a, b]| (a, b))),
        _ => unreachable!(),
    };
    let ellipsoid = quadric(NamedQuadric::Ellipsoid { radii: [1.0, 2.0, 3.0] });
    let cylinder = quadric(NamedQuadric::Cylinder { radius: 1.0, height: Some(2.0) });
    let cone = quadric(NamedQuadric::Cone { radius: 1.0, height: 2.0 });
    let hyperboloid = quadric(NamedQuadric::Hyperboloid { radius: 1.0, top_radius: 2.0, height: 2.0 });
    let cases = [
        (ellipsoid, DVec3::new(0.0, 0.0, -10.0), DVec3::Z, 7.0),
        (ellipsoid, DVec3::new(0.0, -10.0, 0.0), DVec3::Y, 8.0),
        (cylinder, DVec3::new(-10.0, 0.0, 0.5), DVec3::X, 9.0),
        // Above the clip box: the cylinder is cut there.
        (cylinder, DVec3::new(-10.0, 0.0, 1.5), DVec3::X, NO_HIT),
        // Into the open end: the far wall from inside.
        (cylinder, DVec3::new(0.0, 0.0, 0.0), DVec3::X, 1.0),
        (cone, DVec3::new(-10.0, 0.0, 1.0), DVec3::X, 9.5),
        // The other nappe is clipped away.
        (cone, DVec3::new(-10.0, 0.0, -1.0), DVec3::X, NO_HIT),
        (hyperboloid, DVec3::new(-10.0, 0.0, 0.0), DVec3::X, 9.0),
        (hyperboloid, DVec3::new(-10.0, 0.0, 1.0), DVec3::X, 8.0),
    ];
    for ((q, clip), o, d, want) in cases {
        for (name, got) in [
            ("lecture", k::quadric_lecture(o, d, &q, clip, 0.0, NO_HIT)),
            ("stable", k::quadric_stable(o, d, &q, clip, 0.0, NO_HIT)),
        ] {
            if want == NO_HIT {
                assert_eq!(got, NO_HIT, "{name}: {q:?} from {o} along {d}");
            } else {
                assert!((got - want).abs() < 1e-12, "{name}: {q:?} from {o} along {d}: {got}, want {want}");
            }
        }
    }
}

/// A ray along a paraboloid's axis has a = 0: the textbook formula divides by it and
/// misses; the stable form keeps the one root.
#[test]
fn along_a_paraboloids_axis_the_textbook_formula_misses_and_the_stable_one_hits() {
    let q = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0];
    let o = DVec3::new(0.0, 0.0, -10.0);
    assert_eq!(k::quadric_lecture(o, DVec3::Z, &q, None, 0.0, NO_HIT), NO_HIT);
    assert_eq!(k::quadric_stable(o, DVec3::Z, &q, None, 0.0, NO_HIT), 10.0);
}

#[test]
fn planes_are_hit_inside_their_bounds() {
    let o = DVec3::new(0.5, 0.25, 4.0);
    let down = -DVec3::Z;
    assert_eq!(k::plane(o, down, 0, [0.0; 2], 0.0, NO_HIT), 4.0);
    assert_eq!(k::plane(o, down, 1, [1.0, 0.5], 0.0, NO_HIT), 4.0);
    assert_eq!(k::plane(o, down, 1, [1.0, 0.2], 0.0, NO_HIT), NO_HIT);
    assert_eq!(k::plane(o, down, 2, [0.6, 0.0], 0.0, NO_HIT), 4.0);
    assert_eq!(k::plane(o, down, 2, [0.5, 0.0], 0.0, NO_HIT), NO_HIT);
    assert_eq!(k::plane(o, DVec3::X, 0, [0.0; 2], 0.0, NO_HIT), NO_HIT, "parallel");
    assert_eq!(k::plane(o, DVec3::Z, 0, [0.0; 2], 0.0, NO_HIT), NO_HIT, "behind");
    assert_eq!(k::plane(o, down, 0, [0.0; 2], 0.0, 3.0), NO_HIT, "beyond t_max");
}

#[test]
fn the_quartic_solver_finds_four_separated_roots() {
    // (t - 1)(t - 2)(t - 3)(t - 4) = t⁴ - 10t³ + 35t² - 50t + 24.
    let (mut roots, count) = k::solve_quartic([1.0, -10.0, 35.0, -50.0, 24.0]);
    assert_eq!(count, 4);
    roots.sort_by(f64::total_cmp);
    for (got, want) in roots.iter().zip([1.0, 2.0, 3.0, 4.0]) {
        assert!((got - want).abs() < 1e-9, "{roots:?}");
    }
    // t⁴ + 1 has no real root.
    assert_eq!(k::solve_quartic([1.0, 0.0, 0.0, 0.0, 1.0]).1, 0);
}

/// With the scale-aware offset the hit point is moved onto the surface: a point 1e-3 off
/// the torus (as o + t d is, in f32, 1e4 away) comes to within 1e-6 of it (a Newton
/// step squares the distance, times the curvature), its normal the gradient's there;
/// without it the point stays where it was.
#[test]
fn the_scale_aware_surface_point_is_moved_onto_the_shape() {
    use crate::camera::Ray;
    use crate::scene::{Shape, ShapeKind, shapes::basis_about};
    let torus = Shape {
        kind: ShapeKind::Torus { major: 2.0, minor: 0.5 },
        center: DVec3::new(1.0, 2.0, 3.0),
        axes: basis_about(DVec3::new(0.0, 1.0, 1.0).normalize()),
        material: 0,
    };
    let on = torus.center + torus.to_world(DVec3::new(2.5, 0.0, 0.0));
    let off = on + 1e-3 * DVec3::new(0.3, -0.5, 0.8);
    let ray = Ray { origin: off + 10.0 * torus.axes[0], direction: -torus.axes[0] };
    let moved = super::shapes::shape_surface(&torus, &ray, off, true);
    // The distance to the surface, to first order: |f| / |∇f|.
    let distance = |p: DVec3| {
        let local = torus.to_local(p);
        k::torus_value(2.0, 0.5, local).abs() / crate::scene::shapes::torus_gradient(2.0, 0.5, local).length()
    };
    assert!(distance(moved.position) < 1e-6, "{} off the torus", distance(moved.position));
    assert!(distance(off) > 2e-4, "the unmoved point is {} off it", distance(off));
    assert!((moved.geometric_normal - torus.axes[0]).length() < 1e-3, "{}", moved.geometric_normal);
    assert_eq!(super::shapes::shape_surface(&torus, &ray, off, false).position, off);
}
