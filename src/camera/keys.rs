//! Camera keyframes (`[[camera.keys]]`): the camera at any time of a path through keys,
//! for `record` and `render --time`. Positions (`from`, `to`) follow a Catmull–Rom spline
//! parametrised by the keys' own times (Barry and Goldman's pyramid), so the path passes
//! through every key at its time, and motion at a steady speed between keys stays
//! steady even when the keys are unevenly spaced in time. `up`, the film distance, the
//! aperture and the focus move linearly. Before the first key the camera is the first
//! key's, after the last the last's.

use glam::DVec3;

use super::{Camera, Lens};

/// One key: the camera at `time` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraKey {
    pub time: f64,
    pub camera: Camera,
}

/// The camera at `time` on the path through `keys` (times strictly increasing; at least
/// one key). Where the interpolated `up` would make no camera (parallel to the view, or
/// zero), the nearer key's `up` is used.
pub fn camera_at(keys: &[CameraKey], time: f64) -> Camera {
    let (first, last) = (keys[0], keys[keys.len() - 1]);
    if keys.len() == 1 || time.is_nan() || time <= first.time {
        return first.camera;
    }
    if time >= last.time {
        return last.camera;
    }
    let i = keys.partition_point(|k| k.time <= time) - 1;
    let (a, b) = (keys[i], keys[i + 1]);
    // Phantom keys beyond the ends, reflected, so that a straight path stays straight.
    let before = if i > 0 { keys[i - 1] } else { reflected(b, a) };
    let after = if i + 2 < keys.len() { keys[i + 2] } else { reflected(a, b) };
    let times = [before.time, a.time, b.time, after.time];
    let spline = |p: fn(&Camera) -> DVec3| {
        catmull_rom(times, [p(&before.camera), p(&a.camera), p(&b.camera), p(&after.camera)], time)
    };
    let s = (time - a.time) / (b.time - a.time);
    let lerp = |x: f64, y: f64| x + (y - x) * s;
    let focus = match (a.camera.lens.focus, b.camera.lens.focus) {
        (Some(x), Some(y)) => Some(lerp(x, y)),
        _ => None,
    };
    let camera = Camera {
        from: spline(|c| c.from),
        to: spline(|c| c.to),
        up: a.camera.up.lerp(b.camera.up, s),
        film: super::Film { distance: lerp(a.camera.film.distance, b.camera.film.distance), ..a.camera.film },
        lens: Lens { aperture: lerp(a.camera.lens.aperture, b.camera.lens.aperture), focus },
    };
    if camera.basis().is_ok() {
        return camera;
    }
    let nearer = if s < 0.5 { a } else { b };
    Camera { up: nearer.camera.up, ..camera }
}

/// `key` reflected through `about`: its position and time mirrored.
fn reflected(key: CameraKey, about: CameraKey) -> CameraKey {
    let mirror = |p: DVec3, q: DVec3| 2.0 * q - p;
    CameraKey {
        time: 2.0 * about.time - key.time,
        camera: Camera {
            from: mirror(key.camera.from, about.camera.from),
            to: mirror(key.camera.to, about.camera.to),
            ..about.camera
        },
    }
}

/// The Catmull–Rom spline through `p[1]` at `t[1]` and `p[2]` at `t[2]`, with `p[0]`,
/// `p[3]` as neighbours, at `time` (Barry and Goldman's recursive form for any knots).
fn catmull_rom(t: [f64; 4], p: [DVec3; 4], time: f64) -> DVec3 {
    let mix =
        |p: DVec3, q: DVec3, t0: f64, t1: f64| p * ((t1 - time) / (t1 - t0)) + q * ((time - t0) / (t1 - t0));
    let a1 = mix(p[0], p[1], t[0], t[1]);
    let a2 = mix(p[1], p[2], t[1], t[2]);
    let a3 = mix(p[2], p[3], t[2], t[3]);
    let b1 = mix(a1, a2, t[0], t[2]);
    let b2 = mix(a2, a3, t[1], t[3]);
    mix(b1, b2, t[1], t[2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Film;

    fn key(time: f64, from: DVec3, to: DVec3) -> CameraKey {
        CameraKey {
            time,
            camera: Camera { from, to, up: DVec3::Y, film: Film::default(), lens: Lens::default() },
        }
    }

    /// At its time each key's camera is the key's, before the first and after the last
    /// the ends'.
    #[test]
    fn the_path_passes_through_every_key() {
        let keys = [
            key(0.0, DVec3::new(0.0, 1.0, 5.0), DVec3::ZERO),
            key(1.5, DVec3::new(4.0, 2.0, 1.0), DVec3::new(0.0, 0.5, 0.0)),
            key(2.0, DVec3::new(-3.0, 1.0, -2.0), DVec3::new(1.0, 0.0, 0.0)),
            key(5.0, DVec3::new(0.0, 6.0, 0.5), DVec3::ZERO),
        ];
        for k in &keys {
            let c = camera_at(&keys, k.time);
            assert!(
                (c.from - k.camera.from).length() < 1e-12 && (c.to - k.camera.to).length() < 1e-12,
                "{k:?}"
            );
        }
        assert_eq!(camera_at(&keys, -1.0), keys[0].camera);
        assert_eq!(camera_at(&keys, 9.0), keys[3].camera);
        assert_eq!(camera_at(&keys[..1], 3.0), keys[0].camera);
    }

    /// Keys on a line at a steady speed, unevenly spaced in time: between them the
    /// camera is where steady motion puts it (the closed form p0 + v t).
    #[test]
    fn steady_motion_stays_steady_between_uneven_keys() {
        let v = DVec3::new(0.5, -0.2, 1.0);
        let at = |t: f64| DVec3::new(-2.0, 1.0, 0.0) + v * t;
        let keys: Vec<CameraKey> =
            [0.0, 0.3, 2.0, 2.5, 6.0].iter().map(|&t| key(t, at(t), at(t) + DVec3::X)).collect();
        for t in [0.1, 0.29, 1.0, 2.2, 4.4, 5.9] {
            let c = camera_at(&keys, t);
            assert!((c.from - at(t)).length() < 1e-12, "at {t}: {} against {}", c.from, at(t));
            assert!((c.to - (at(t) + DVec3::X)).length() < 1e-12, "at {t}");
        }
    }

    /// The film distance and aperture move linearly; an `up` that would be parallel to
    /// the view halfway is replaced by the nearer key's.
    #[test]
    fn the_lens_moves_linearly_and_up_stays_valid() {
        let mut a = key(0.0, DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO);
        let mut b = key(2.0, DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO);
        a.camera.film.distance = 1.0;
        b.camera.film.distance = 3.0;
        b.camera.lens.aperture = 0.2;
        let c = camera_at(&[a, b], 0.5);
        assert!((c.film.distance - 1.5).abs() < 1e-15 && (c.lens.aperture - 0.05).abs() < 1e-15);
        // Up from +y to -y: halfway it is zero, not a camera.
        b.camera.up = -DVec3::Y;
        let halfway = camera_at(&[a, b], 1.0);
        assert!(halfway.basis().is_ok(), "{halfway:?}");
        assert_eq!(camera_at(&[a, b], 0.9).up.normalize(), DVec3::Y);
    }
}
