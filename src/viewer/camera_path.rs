//! The viewer's camera path: the scene file's `[[camera.keys]]`, keys added at the
//! current view (K), two seconds apart, and the path played on the viewer's clock (L), the same path that
//! `raysandbox record` and `render --time` follow (src/camera/keys.rs).

use raysandbox::camera::Camera;
use raysandbox::camera::keys::{CameraKey, camera_at};

/// The keys, and whether the view follows them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CameraPath {
    /// Times strictly increasing.
    pub keys: Vec<CameraKey>,
    /// The view follows the path on the clock.
    pub playing: bool,
}

impl CameraPath {
    /// The path of a scene's keys, not playing.
    pub fn of(keys: &[CameraKey]) -> CameraPath {
        CameraPath { keys: keys.to_vec(), playing: false }
    }

    /// Seconds between keys added in the viewer (the scene file's times can be edited
    /// after saving).
    pub const KEY_SPACING: f64 = 2.0;

    /// Adds a key with `camera`: the first at 0 s, each next [`Self::KEY_SPACING`] after
    /// the last. Returns the key's time.
    pub fn add(&mut self, camera: Camera) -> f64 {
        let time = self.keys.last().map_or(0.0, |last| last.time + Self::KEY_SPACING);
        self.keys.push(CameraKey { time, camera });
        time
    }

    /// The last key's time: how long playing the path takes from 0 s.
    pub fn duration(&self) -> f64 {
        self.keys.last().map_or(0.0, |k| k.time)
    }

    /// The camera on the path at `time` when it is playing, keeping `view`'s film width
    /// and height (the window's aspect) and taking the path's eye, target, up, lens and
    /// film distance.
    pub fn camera_at(&self, time: f64, view: &Camera) -> Option<Camera> {
        if !self.playing || self.keys.is_empty() {
            return None;
        }
        let on_path = camera_at(&self.keys, time);
        let film = raysandbox::camera::Film { distance: on_path.film.distance, ..view.film };
        Some(Camera { film, ..on_path })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn camera(x: f64) -> Camera {
        Camera {
            from: DVec3::new(x, 0.0, 5.0),
            to: DVec3::ZERO,
            up: DVec3::Y,
            film: raysandbox::camera::Film::default(),
            lens: raysandbox::camera::Lens::default(),
        }
    }

    #[test]
    fn keys_go_two_seconds_apart_from_zero() {
        let mut path = CameraPath::default();
        assert_eq!(path.add(camera(0.0)), 0.0);
        assert_eq!(path.add(camera(1.0)), 2.0);
        let mut from_file = CameraPath::of(&[CameraKey { time: 0.5, camera: camera(0.0) }]);
        assert_eq!(from_file.add(camera(1.0)), 2.5, "after the scene's last key");
        assert_eq!(from_file.duration(), 2.5);
    }

    #[test]
    fn playing_follows_the_keys_and_keeps_the_windows_film() {
        let mut path = CameraPath::default();
        path.add(camera(0.0));
        path.add(camera(4.0));
        let mut view = camera(9.0);
        view.film.height = 0.3;
        assert_eq!(path.camera_at(1.0, &view), None, "not playing");
        path.playing = true;
        let at_key = path.camera_at(2.0, &view).unwrap();
        assert_eq!(at_key.from, camera(4.0).from);
        assert_eq!(at_key.film.height, 0.3);
        let between = path.camera_at(1.0, &view).unwrap();
        assert!((between.from.x - 2.0).abs() < 1e-9, "half way on a straight path: {}", between.from);
    }
}
