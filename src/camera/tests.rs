//! Unit tests of `src/camera.rs`.

use super::*;

fn camera(from: DVec3, to: DVec3, up: DVec3) -> Camera {
    Camera { from, to, up, film: Film::default(), lens: Lens::default() }
}

fn assert_orthonormal_right_handed(b: &Basis) {
    for (name, axis) in [("u", b.u), ("v", b.v), ("w", b.w)] {
        assert!((axis.length() - 1.0).abs() < 1e-12, "{name} not unit: {axis:?}");
    }
    assert!(b.u.dot(b.v).abs() < 1e-12);
    assert!(b.v.dot(b.w).abs() < 1e-12);
    assert!(b.w.dot(b.u).abs() < 1e-12);
    let det = b.u.cross(b.v).dot(b.w);
    assert!((det - 1.0).abs() < 1e-12, "det = {det}, expected +1");
}

#[test]
fn basis_is_orthonormal_and_right_handed() {
    let cameras = [
        camera(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y),
        camera(DVec3::new(3.0, -2.0, 7.0), DVec3::new(0.5, 1.0, -1.0), DVec3::new(0.2, 1.0, 0.1)),
        // `up` far from perpendicular to the view direction.
        camera(DVec3::new(0.0, 5.0, 1.0), DVec3::ZERO, DVec3::Y),
    ];
    for cam in cameras {
        let b = cam.basis().unwrap();
        assert_orthonormal_right_handed(&b);
        assert!(b.w.dot(cam.from - cam.to) > 0.0, "w must point back towards `from`");
        assert!(b.v.dot(cam.up) > 0.0, "v must lean towards `up`");
        assert_eq!(b.e, cam.from);
    }
}

#[test]
fn lecture_camera_has_the_expected_axes() {
    let b = camera(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y).basis().unwrap();
    assert!((b.u - DVec3::X).length() < 1e-15);
    assert!((b.v - DVec3::Y).length() < 1e-15);
    assert!((b.w - DVec3::Z).length() < 1e-15);
}

#[test]
fn pixel_centres_map_to_the_film_symmetrically() {
    let film = Film { width: 2.0, height: 1.0, distance: 1.0 };
    let res = [4, 2];
    // Pixel (0, 0) is the top-left of the image; on the (flipped) film it is at +x, -y.
    let (x, y) = film.point(0.5, 0.5, res);
    assert!((x - 0.75).abs() < 1e-15 && (y + 0.25).abs() < 1e-15, "({x}, {y})");
    let (x, y) = film.point(3.5, 1.5, res);
    assert!((x + 0.75).abs() < 1e-15 && (y - 0.25).abs() < 1e-15, "({x}, {y})");
    // The image centre is the film centre.
    assert_eq!(film.point(2.0, 1.0, res), (0.0, 0.0));
}

#[test]
fn ray_through_the_upper_right_pixel_points_up_and_right() {
    let cam = camera(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y);
    let b = cam.basis().unwrap();
    let res = [64, 36];
    let ray = b.ray_for_pixel(&cam.film, 63, 0, res);
    assert!(ray.direction.x > 0.0, "right of the image is +u: {:?}", ray.direction);
    assert!(ray.direction.y > 0.0, "top of the image is +v: {:?}", ray.direction);
    assert!(ray.direction.z < 0.0, "rays go forward, along -w");
    assert!((ray.direction.length() - 1.0).abs() < 1e-15);
}

#[test]
fn project_inverts_ray_through() {
    let cam = camera(DVec3::new(1.0, 2.0, 9.0), DVec3::new(0.0, 0.5, 0.0), DVec3::Y);
    let b = cam.basis().unwrap();
    let res = [320, 180];
    for (px, py) in [(0.5, 0.5), (100.25, 33.0), (319.5, 179.5)] {
        let ray = b.ray_through(&cam.film, px, py, res);
        let point = ray.origin + 7.0 * ray.direction;
        let (qx, qy) = b.project(&cam.film, point, res).unwrap();
        assert!((qx - px).abs() < 1e-9 && (qy - py).abs() < 1e-9, "({qx}, {qy}) vs ({px}, {py})");
    }
}

#[test]
fn horizontal_fov_follows_the_film() {
    let mut cam = camera(DVec3::Z, DVec3::ZERO, DVec3::Y);
    cam.film.width = 2.0;
    cam.film.distance = 1.0;
    assert!((cam.horizontal_fov() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    cam.film.distance = 2.0;
    assert!((cam.horizontal_fov() - 2.0 * 0.5f64.atan()).abs() < 1e-15);
    // The edge pixels' rays span that angle (up to half a pixel at each side).
    let b = cam.basis().unwrap();
    let res = [1000, 10];
    let left = b.ray_through(&cam.film, 0.0, 5.0, res).direction;
    let right = b.ray_through(&cam.film, 1000.0, 5.0, res).direction;
    assert!((left.angle_between(right) - cam.horizontal_fov()).abs() < 1e-12);
}

#[test]
fn from_equal_to_to_is_an_error() {
    let p = DVec3::new(1.0, 2.0, 3.0);
    assert_eq!(camera(p, p, DVec3::Y).basis(), Err(CameraError::FromEqualsTo(p)));
    // Also far from the origin, where `from - to` is a few ulps.
    let far = DVec3::splat(1e6);
    let nudged = far + DVec3::new(1e-10, 0.0, 0.0);
    assert!(matches!(camera(far, nudged, DVec3::Y).basis(), Err(CameraError::FromEqualsTo(_))));
}

#[test]
fn zero_up_is_an_error() {
    assert_eq!(camera(DVec3::Z, DVec3::ZERO, DVec3::ZERO).basis(), Err(CameraError::ZeroUp));
}

#[test]
fn up_parallel_to_view_is_an_error() {
    for up in [DVec3::Z, -DVec3::Z, DVec3::new(0.0, 0.0, 5.0)] {
        let result = camera(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, up).basis();
        assert!(matches!(result, Err(CameraError::UpParallelToView { .. })), "{up:?}: {result:?}");
    }
}

#[test]
fn up_within_1e_7_rad_of_view_gives_the_exact_basis() {
    // Looking straight down -y with `up` tilted 1e-7 rad towards -z: the f64 cross
    // product resolves it, and `v` is the projection of `up` (here -z), exactly as for
    // any other `up`.
    let angle = 1e-7f64;
    let up = DVec3::new(0.0, angle.cos(), -angle.sin());
    let b = camera(DVec3::new(0.0, 10.0, 0.0), DVec3::ZERO, up).basis().unwrap();
    assert_orthonormal_right_handed(&b);
    assert!((b.v - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-8, "{:?}", b.v);
    assert!((b.u - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-8, "{:?}", b.u);
}

#[test]
fn basis_changes_continuously_with_up_away_from_the_degenerate_point() {
    // Sweeping `up` through the view direction flips the roll by 180° (inherent in the
    // look-at model); on each side of it the basis varies smoothly.
    let from = DVec3::new(0.0, 10.0, 0.0);
    let basis_at =
        |angle: f64| camera(from, DVec3::ZERO, DVec3::new(angle.sin(), angle.cos(), 0.0)).basis().unwrap();
    let mut previous = basis_at(1e-6);
    for k in 2..100 {
        let b = basis_at(k as f64 * 1e-6);
        assert!((b.u - previous.u).length() < 1e-9, "u jumped at step {k}");
        previous = b;
    }
}

#[test]
fn non_finite_and_bad_film_are_errors() {
    let mut cam = camera(DVec3::new(f64::NAN, 0.0, 1.0), DVec3::ZERO, DVec3::Y);
    assert_eq!(cam.basis(), Err(CameraError::NonFinite));
    cam.from = DVec3::Z;
    cam.film.distance = 0.0;
    assert!(matches!(cam.basis(), Err(CameraError::BadFilm { name: "distance", .. })));
    cam.film.distance = 1.0;
    cam.film.width = -1.0;
    assert!(matches!(cam.basis(), Err(CameraError::BadFilm { name: "width", .. })));
}

#[test]
fn far_camera_rays_keep_full_precision() {
    // A camera 1e6 from the origin: the ray direction must not depend on where the
    // eye is, which it would if `pixel` were formed and `e` subtracted again.
    let offset = DVec3::splat(1e6);
    let near = camera(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y);
    let far = camera(near.from + offset, near.to + offset, DVec3::Y);
    let res = [16, 9];
    let (bn, bf) = (near.basis().unwrap(), far.basis().unwrap());
    for (i, j) in [(0, 0), (15, 8), (7, 4)] {
        let dn = bn.ray_for_pixel(&near.film, i, j, res).direction;
        let df = bf.ray_for_pixel(&far.film, i, j, res).direction;
        assert!((dn - df).length() < 1e-15, "{dn:?} vs {df:?}");
    }
}

fn view_camera() -> Camera {
    camera(DVec3::new(1.0, 2.0, 8.0), DVec3::new(0.5, 0.5, -1.0), DVec3::Y)
}

#[test]
fn orbit_keeps_the_distance_to_the_target() {
    let mut cam = view_camera();
    let distance = (cam.from - cam.to).length();
    for k in 0..500 {
        cam.orbit(0.037 * k as f64, 0.013 * ((k % 7) as f64 - 3.0));
        assert!(((cam.from - cam.to).length() - distance).abs() < 1e-9 * distance, "step {k}");
        assert!(cam.basis().is_ok(), "step {k}: {:?}", cam.basis());
    }
}

#[test]
fn orbit_yaw_moves_the_eye_right() {
    let mut cam = camera(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y);
    let right = cam.basis().unwrap().u;
    cam.orbit(0.1, 0.0);
    assert!(cam.from.dot(right) > 0.9, "{:?}", cam.from);
    assert!(cam.from.y.abs() < 1e-12);
}

#[test]
fn orbit_stops_short_of_the_poles_without_flipping() {
    for pitch in [10.0, -10.0, std::f64::consts::PI, 1e6] {
        let mut cam = view_camera();
        let v_before = cam.basis().unwrap().v;
        for _ in 0..50 {
            cam.orbit(0.0, pitch / 50.0);
        }
        let basis = cam.basis().expect("still a valid camera at the pole");
        assert!(cam.from.is_finite() && basis.u.is_finite());
        let polar = (cam.from - cam.to).normalize().dot(DVec3::Y).clamp(-1.0, 1.0).acos();
        assert!((POLE_MARGIN - 1e-9..=std::f64::consts::PI - POLE_MARGIN + 1e-9).contains(&polar), "{polar}");
        // No flip-over: the image's up still leans the same way as `up`.
        assert!(basis.v.dot(DVec3::Y) > 0.0 && v_before.dot(DVec3::Y) > 0.0);
    }
}

#[test]
fn orbit_ignores_non_finite_input() {
    let mut cam = view_camera();
    let before = cam;
    cam.orbit(f64::NAN, 0.1);
    cam.orbit(0.1, f64::INFINITY);
    assert_eq!(cam, before);
}

#[test]
fn dolly_never_crosses_the_target() {
    let mut cam = view_camera();
    let forward = (cam.to - cam.from).normalize();
    for _ in 0..10_000 {
        cam.dolly(0.5);
        let offset = cam.to - cam.from;
        assert!(offset.dot(forward) > 0.0, "from passed to");
        assert!(cam.basis().is_ok());
    }
    let near = (cam.to - cam.from).length();
    assert!(near >= MIN_DOLLY_DISTANCE * (1.0 - 1e-9) && near < 1e-5, "{near}");
    cam.dolly(4.0);
    assert!(((cam.to - cam.from).length() - 4.0 * near).abs() < 1e-12);
    let before = cam;
    cam.dolly(0.0);
    cam.dolly(-1.0);
    cam.dolly(f64::NAN);
    assert_eq!(cam, before);
}

#[test]
fn pan_moves_from_and_to_by_the_same_vector() {
    let mut cam = view_camera();
    let before = cam;
    let basis = cam.basis().unwrap();
    cam.pan(0.7, -0.3);
    let moved_from = cam.from - before.from;
    let moved_to = cam.to - before.to;
    assert!((moved_from - moved_to).length() < 1e-12);
    assert!((moved_from - (0.7 * basis.u - 0.3 * basis.v)).length() < 1e-12);
    assert_eq!(cam.basis().unwrap().w, basis.w, "the view direction is unchanged");
}

#[test]
fn concentric_disc_maps_the_squares_centre_edges_and_corners_in_closed_form() {
    use std::f64::consts::FRAC_PI_4;
    let close = |got: (f64, f64), want: (f64, f64)| {
        assert!((got.0 - want.0).abs() < 1e-15 && (got.1 - want.1).abs() < 1e-15, "{got:?} vs {want:?}")
    };
    assert_eq!(concentric_disc((0.5, 0.5)), (0.0, 0.0));
    close(concentric_disc((1.0, 0.5)), (1.0, 0.0));
    close(concentric_disc((0.5, 0.0)), (0.0, -1.0));
    close(concentric_disc((1.0, 1.0)), (FRAC_PI_4.cos(), FRAC_PI_4.sin()));
    // Inside the right-hand wedge, r = a and phi = pi/4 * b / a.
    close(concentric_disc((0.75, 0.625)), (0.5 * (FRAC_PI_4 / 2.0).cos(), 0.5 * (FRAC_PI_4 / 2.0).sin()));
    // Inside the upper wedge, r = b and phi = pi/2 - pi/4 * a / b.
    let phi = 2.0 * FRAC_PI_4 - FRAC_PI_4 * 0.5;
    close(concentric_disc((0.625, 0.75)), (0.5 * phi.cos(), 0.5 * phi.sin()));
    for u in [(0.1, 0.9), (0.3, 0.2), (0.99, 0.01), (0.5, 0.75)] {
        let (x, y) = concentric_disc(u);
        let square_radius = (2.0 * u.0 - 1.0).abs().max((2.0 * u.1 - 1.0).abs());
        assert!((x.hypot(y) - square_radius).abs() < 1e-15, "{u:?}");
    }
}

#[test]
fn focus_and_fields_of_view_follow_lens_and_film() {
    let mut cam = camera(DVec3::new(1.0, 4.0, 6.0), DVec3::new(1.0, 1.0, 2.0), DVec3::Y);
    assert!((cam.focus_distance() - 5.0).abs() < 1e-15, "no focus given: |to - from|");
    cam.lens = Lens { aperture: 0.1, focus: Some(2.5) };
    assert_eq!(cam.focus_distance(), 2.5);
    cam.film = Film { width: 2.0, height: 1.0, distance: 0.25 };
    assert!((cam.horizontal_fov() - 2.0 * 4.0f64.atan()).abs() < 1e-15);
    assert!((cam.vertical_fov() - 2.0 * 2.0f64.atan()).abs() < 1e-15);
    assert!(Lens::default().is_pinhole() && Lens { aperture: -1.0, focus: None }.is_pinhole());
    assert!(!cam.lens.is_pinhole());
}

#[test]
fn lens_rays_start_on_the_lens_and_meet_in_the_focus_plane() {
    let cam = view_camera();
    let basis = cam.basis().unwrap();
    let res = [64, 36];
    let (aperture, focus) = (0.25, 3.0);
    for pixel in [(32.0, 18.0), (5.5, 30.5)] {
        let pinhole = basis.ray_through(&cam.film, pixel.0, pixel.1, res);
        let no_aperture = basis.ray_through_lens(&cam.film, 0.0, focus, pixel, res, (0.9, 0.1));
        assert_eq!(no_aperture, pinhole, "a zero aperture is the pinhole ray exactly");
        let centre = basis.ray_through_lens(&cam.film, aperture, focus, pixel, res, (0.5, 0.5));
        assert!((centre.direction - pinhole.direction).length() < 1e-15 && centre.origin == basis.e);
        let in_focus = |ray: Ray| {
            let t = focus / ray.direction.dot(-basis.w);
            ray.origin + t * ray.direction
        };
        for sample in [(1.0, 0.5), (0.1, 0.8), (0.7, 0.05)] {
            let ray = basis.ray_through_lens(&cam.film, aperture, focus, pixel, res, sample);
            let disc = concentric_disc(sample);
            let lens_point = basis.e + aperture * (disc.0 * basis.u + disc.1 * basis.v);
            assert!((ray.origin - lens_point).length() < 1e-14, "{sample:?}");
            assert!((ray.direction.length() - 1.0).abs() < 1e-14);
            assert!((in_focus(ray) - in_focus(pinhole)).length() < 1e-13, "{pixel:?} {sample:?}");
        }
    }
}

#[test]
fn units_per_pixel_at_the_target_scale_with_distance_and_film() {
    let mut cam = camera(DVec3::new(1.0, 2.0, 13.0), DVec3::new(1.0, 2.0, 3.0), DVec3::Y);
    cam.film = Film { width: 2.0, height: 1.0, distance: 4.0 };
    assert!((cam.units_per_pixel_at_target(50.0) - 10.0 * 2.0 / 4.0 / 50.0).abs() < 1e-15);
    assert!(
        (cam.units_per_pixel_at_target(0.0) - 5.0).abs() < 1e-15,
        "a zero-width view counts as one pixel"
    );
}

#[test]
fn points_at_or_behind_the_eye_do_not_project() {
    let cam = view_camera();
    let basis = cam.basis().unwrap();
    assert_eq!(basis.project(&cam.film, basis.e, [64, 36]), None);
    assert_eq!(basis.project(&cam.film, basis.e + basis.w, [64, 36]), None);
    assert_eq!(basis.project(&cam.film, basis.e + basis.u, [64, 36]), None, "beside the eye: depth 0");
    let ahead = basis.project(&cam.film, cam.to, [64, 36]).unwrap();
    assert!((ahead.0 - 32.0).abs() < 1e-9 && (ahead.1 - 18.0).abs() < 1e-9, "{ahead:?}");
}

#[test]
fn from_and_to_a_few_ulps_apart_are_the_same_point_but_a_short_view_is_not() {
    let from = DVec3::new(1e8, 0.0, 0.0);
    let one_ulp = camera(from, DVec3::new(f64::from_bits(1e8f64.to_bits() + 1), 0.0, 0.0), DVec3::Y);
    assert!(matches!(one_ulp.basis(), Err(CameraError::FromEqualsTo(_))));
    let thousand_ulps = camera(from, DVec3::new(f64::from_bits(1e8f64.to_bits() + 1000), 0.0, 0.0), DVec3::Y);
    assert!(thousand_ulps.basis().is_ok());
    let short = camera(DVec3::new(0.0, 0.0, 1e-3), DVec3::ZERO, DVec3::Y);
    assert!(short.basis().is_ok());
}

#[test]
fn moves_leave_a_camera_they_cannot_move_unchanged() {
    let mut stuck = camera(DVec3::ONE, DVec3::ONE, DVec3::Y);
    let before = stuck;
    stuck.orbit(0.3, 0.2);
    stuck.dolly(0.5);
    stuck.pan(1.0, 1.0);
    assert_eq!(stuck, before);
    let mut no_up = camera(DVec3::Z, DVec3::ZERO, DVec3::ZERO);
    no_up.orbit(0.3, 0.2);
    assert_eq!(no_up.from, DVec3::Z);
    let mut cam = view_camera();
    let before = cam;
    cam.pan(f64::INFINITY, 0.0);
    assert_eq!(cam, before);
    // Below the minimum distance a dolly closer keeps the distance; one away grows it.
    let mut close = camera(DVec3::new(0.0, 0.0, 1e-7), DVec3::ZERO, DVec3::Y);
    close.dolly(0.5);
    assert_eq!(close.from.z, 1e-7);
    close.dolly(2.0);
    assert!((close.from.z - 1e-6).abs() < 1e-18, "{}", close.from.z);
}

#[test]
fn up_is_a_direction_whatever_its_length() {
    for scale in [1e-7, 1e7] {
        let cam = camera(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::new(0.0, scale, 0.0));
        let basis = cam.basis().unwrap_or_else(|e| panic!("up of length {scale}: {e}"));
        assert!((basis.v - DVec3::Y).length() < 1e-15);
    }
    // Parallel to the view within 1e-15 rad is degenerate however long `up` is.
    let view = DVec3::new(0.0, 0.0, -1.0);
    let nearly = (view + DVec3::new(1e-15, 0.0, 0.0)) * 1e7;
    let cam = camera(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, nearly);
    assert_eq!(cam.basis(), Err(CameraError::UpParallelToView { up: nearly, view }));
}

#[test]
fn pixel_rays_go_through_pixel_centres_and_project_back_on_any_film() {
    let mut cam = view_camera();
    cam.film = Film { width: 2.0, height: 1.5, distance: 0.7 };
    let basis = cam.basis().unwrap();
    let res = [40, 30];
    for (i, j) in [(0, 0), (3, 5), (39, 29)] {
        let ray = basis.ray_for_pixel(&cam.film, i, j, res);
        let centre = (f64::from(i) + 0.5, f64::from(j) + 0.5);
        assert_eq!(ray, basis.ray_through(&cam.film, centre.0, centre.1, res));
        let point = ray.origin + 3.7 * ray.direction;
        let (x, y) = basis.project(&cam.film, point, res).unwrap();
        assert!((x - centre.0).abs() < 1e-9 && (y - centre.1).abs() < 1e-9, "{i},{j}: {x},{y}");
    }
}

#[test]
fn orbit_pitch_moves_the_eye_up_and_keeps_its_side_at_the_poles() {
    let mut still = view_camera();
    still.orbit(0.0, 0.0);
    assert!((still.from - view_camera().from).length() < 1e-12, "no turn, no move: {:?}", still.from);
    let mut up = view_camera();
    up.orbit(0.0, 0.1);
    assert!(up.from.y > view_camera().from.y, "positive pitch raises the eye");
    let horizontal = |c: &Camera| {
        let o = c.from - c.to;
        DVec3::new(o.x, 0.0, o.z).normalize()
    };
    for pitch in [10.0, -10.0] {
        let mut pole = view_camera();
        pole.orbit(0.0, pitch);
        assert!(
            horizontal(&pole).dot(horizontal(&view_camera())) > 0.99,
            "pitch {pitch}: the eye stays on its side of the pole"
        );
    }
}

#[test]
fn the_closest_dolly_scales_with_the_target_and_factor_one_never_moves() {
    let mut far = camera(DVec3::new(100.0, 0.0, 1.0), DVec3::new(100.0, 0.0, 0.0), DVec3::Y);
    for _ in 0..100 {
        far.dolly(0.5);
    }
    let near = (far.from - far.to).length();
    assert!((near - MIN_DOLLY_DISTANCE * 100.0).abs() < 1e-12, "{near}");
    let mut below = camera(DVec3::new(0.0, 0.0, 1e-7), DVec3::ZERO, DVec3::Y);
    below.dolly(1.0);
    assert_eq!(below.from.z, 1e-7, "a factor of 1 asks for no move");
}
