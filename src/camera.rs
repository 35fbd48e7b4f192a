//! The pinhole camera of the lecture, exactly as in `docs/design.md` §1, and its thin-lens
//! extension (Kolb et al., §1.8): a [`Lens`] of radius `aperture` that focuses on a plane.
//!
//! A camera is `from`, `to`, `up` and a film (`width`, `height`, `distance`, in world
//! units). The film sits *behind* the pinhole, so the image on it is flipped; the pixel
//! mapping below flips it back, which is why `x` runs from `+width/2` on the left to
//! `-width/2` on the right. The basis is built once, on the CPU, in f64
//! ([`Camera::basis`]); the GPU receives it rounded to f32.
//!
//! Degenerate cameras are refused with a [`CameraError`] rather than patched up: a
//! `from == to` camera has no view direction at all, and for an `up` parallel to the view
//! direction no choice of roll is right, so any silent fallback would hand the user an
//! image rotated by an angle they did not ask for. An `up` that is merely *close* to the
//! view direction (say 1e-7 rad) is not degenerate: the cross product is evaluated in f64,
//! where it still has about nine correct digits, and gives the exact basis.

use glam::DVec3;

/// Below this `|up × w| / |up|` (the sine of the angle between `up` and the view
/// direction) the cross product is dominated by f64 rounding of the inputs, so the roll
/// it would give is noise. 1e-12 rad is far below any angle a user sets on purpose and
/// far above f64's relative precision (1.1e-16).
pub const MIN_UP_SINE: f64 = 1e-12;

/// The film of the pinhole camera, in world units: independent of the image resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Film {
    /// Width of the film.
    pub width: f64,
    /// Height of the film.
    pub height: f64,
    /// Distance from the pinhole to the film, behind the pinhole.
    pub distance: f64,
}

impl Default for Film {
    /// A 16:9 film one unit behind the pinhole: 53° horizontal field of view.
    fn default() -> Self {
        Self { width: 1.0, height: 0.5625, distance: 1.0 }
    }
}

/// The thin lens in front of the film (`docs/design.md` §1.8). The default is the
/// pinhole: aperture 0.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Lens {
    /// Lens radius in world units; 0 is the pinhole.
    pub aperture: f64,
    /// Distance from the eye to the plane in focus, along the view direction; `None`
    /// focuses on `to` (`|to - from|`).
    pub focus: Option<f64>,
}

impl Lens {
    /// Whether this lens is a pinhole (no aperture): every ray starts at the eye.
    pub fn is_pinhole(&self) -> bool {
        self.aperture <= 0.0
    }
}

/// The Shirley–Chiu concentric mapping of the unit square `[0, 1)²` onto the unit disc
/// (`docs/design.md` §1.8): strata of the square stay strata of the disc, with little
/// distortion. The centre maps to `(0, 0)` without dividing by zero. Mirrored by
/// `concentric_disc` in `shaders/prelude.wgsl`.
pub fn concentric_disc(u: (f64, f64)) -> (f64, f64) {
    let (a, b) = (2.0 * u.0 - 1.0, 2.0 * u.1 - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let quarter = std::f64::consts::FRAC_PI_4;
    let (r, phi) =
        if a.abs() > b.abs() { (a, quarter * (b / a)) } else { (b, 2.0 * quarter - quarter * (a / b)) };
    (r * phi.cos(), r * phi.sin())
}

/// A look-at pinhole camera, optionally with a thin lens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The eye: the pinhole, origin of every camera ray.
    pub from: DVec3,
    /// The point looked at; only the direction `to - from` matters.
    pub to: DVec3,
    /// Which way is up in the image; need not be perpendicular to the view direction.
    pub up: DVec3,
    /// The film behind the pinhole.
    pub film: Film,
    /// The lens; the default is the pinhole.
    pub lens: Lens,
}

/// The camera's orthonormal, right-handed frame (lecture slide 20).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Basis {
    /// Right.
    pub u: DVec3,
    /// Up in the image (`w × u`).
    pub v: DVec3,
    /// Backwards, from `to` towards `from`.
    pub w: DVec3,
    /// The eye.
    pub e: DVec3,
}

/// A ray `p(t) = origin + t * direction`, `direction` of unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: DVec3,
    /// Unit direction.
    pub direction: DVec3,
}

/// Why a camera cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// `from` and `to` coincide (to f64 precision), so there is no view direction.
    #[error("camera `from` and `to` are the same point {0:?}: there is no view direction")]
    FromEqualsTo(DVec3),
    /// `up` has zero length.
    #[error("camera `up` has zero length: give the direction that should point up in the image")]
    ZeroUp,
    /// `up` is parallel to the view direction, so the image's roll is undefined.
    #[error(
        "camera `up` {up:?} is parallel to the view direction {view:?}: the roll is undefined; \
         pick an `up` that is not along `to - from`"
    )]
    UpParallelToView {
        /// The `up` given.
        up: DVec3,
        /// The unit view direction `to - from`.
        view: DVec3,
    },
    /// A coordinate is NaN or infinite.
    #[error("camera has a non-finite coordinate")]
    NonFinite,
    /// A film dimension is zero, negative or not finite.
    #[error("film {name} must be positive and finite, got {value}")]
    BadFilm {
        /// `width`, `height` or `distance`.
        name: &'static str,
        /// The value given.
        value: f64,
    },
}

impl Camera {
    /// Builds the basis `u, v, w, e` of `docs/design.md` §1, or says why the camera is
    /// degenerate. This is the only place the basis is computed.
    pub fn basis(&self) -> Result<Basis, CameraError> {
        self.film.validate()?;
        if !(self.from.is_finite() && self.to.is_finite() && self.up.is_finite()) {
            return Err(CameraError::NonFinite);
        }
        let back = self.from - self.to;
        let scale = self.from.abs().max(self.to.abs()).max_element();
        // `from - to` within a few ulps of zero has a direction made of rounding error.
        if back.length() <= 4.0 * f64::EPSILON * scale || back == DVec3::ZERO {
            return Err(CameraError::FromEqualsTo(self.from));
        }
        let w = back.normalize();
        let up_length = self.up.length();
        if up_length == 0.0 {
            return Err(CameraError::ZeroUp);
        }
        let up = self.up / up_length;
        let right = up.cross(w);
        if right.length() < MIN_UP_SINE {
            return Err(CameraError::UpParallelToView { up: self.up, view: -w });
        }
        let u = right.normalize();
        let v = w.cross(u);
        Ok(Basis { u, v, w, e: self.from })
    }

    /// Distance from the eye to the plane in focus: the lens's `focus`, or `|to - from|`.
    pub fn focus_distance(&self) -> f64 {
        self.lens.focus.unwrap_or_else(|| (self.to - self.from).length())
    }

    /// Horizontal field of view in radians: `2 atan(width / (2 distance))`.
    pub fn horizontal_fov(&self) -> f64 {
        2.0 * (self.film.width / (2.0 * self.film.distance)).atan()
    }

    /// Vertical field of view in radians: `2 atan(height / (2 distance))`.
    pub fn vertical_fov(&self) -> f64 {
        2.0 * (self.film.height / (2.0 * self.film.distance)).atan()
    }
}

impl Film {
    /// Checks that every dimension is positive and finite.
    pub fn validate(&self) -> Result<(), CameraError> {
        for (name, value) in [("width", self.width), ("height", self.height), ("distance", self.distance)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(CameraError::BadFilm { name, value });
            }
        }
        Ok(())
    }

    /// The film point `(x, y)` in camera coordinates for a position on the image given in
    /// pixels (`(i + 0.5, j + 0.5)` is the centre of pixel `(i, j)`, `j` downwards).
    /// The signs undo the pinhole's flip, so the stored image is upright and unmirrored.
    pub fn point(&self, pixel_x: f64, pixel_y: f64, resolution: [u32; 2]) -> (f64, f64) {
        let x = self.width * (0.5 - pixel_x / f64::from(resolution[0]));
        let y = self.height * (pixel_y / f64::from(resolution[1]) - 0.5);
        (x, y)
    }
}

impl Basis {
    /// The camera ray through a position on the image given in pixels (see
    /// [`Film::point`]). Mirrored by `camera_ray` in `shaders/raytrace.wgsl`.
    ///
    /// `direction = (e - pixel) / |e - pixel|` with `pixel = x u + y v + z w + e`, which
    /// is `-(x u + y v + z w)` normalised: computing it without adding and subtracting
    /// `e` keeps full precision for a camera far from the origin.
    pub fn ray_through(&self, film: &Film, pixel_x: f64, pixel_y: f64, resolution: [u32; 2]) -> Ray {
        let (x, y) = film.point(pixel_x, pixel_y, resolution);
        let toward_pixel = x * self.u + y * self.v + film.distance * self.w;
        Ray { origin: self.e, direction: -toward_pixel.normalize() }
    }

    /// The thin-lens camera ray through a position on the image (`docs/design.md` §1.8),
    /// for a `lens_sample` in `[0, 1)²`. Mirrored by `camera_ray_lens` in
    /// `shaders/prelude.wgsl`.
    ///
    /// The pinhole direction `d` meets the focus plane, `focus` in front of the eye, at
    /// the offset `d · focus / (d · -w)` from the eye; the ray starts at the lens point
    /// `e + aperture · (disc.x u + disc.y v)` and goes through that focus point. Both
    /// are offsets from the eye, so no `e` is added and subtracted. A zero aperture is
    /// the pinhole ray exactly.
    pub fn ray_through_lens(
        &self,
        film: &Film,
        aperture: f64,
        focus: f64,
        pixel: (f64, f64),
        resolution: [u32; 2],
        lens_sample: (f64, f64),
    ) -> Ray {
        let pinhole = self.ray_through(film, pixel.0, pixel.1, resolution);
        if !(aperture > 0.0) {
            return pinhole;
        }
        let d = pinhole.direction;
        let toward_focus = d * (focus / d.dot(-self.w));
        let disc = concentric_disc(lens_sample);
        let toward_lens = aperture * (disc.0 * self.u + disc.1 * self.v);
        Ray { origin: self.e + toward_lens, direction: (toward_focus - toward_lens).normalize() }
    }

    /// The camera ray through the centre of pixel `(i, j)`.
    pub fn ray_for_pixel(&self, film: &Film, i: u32, j: u32, resolution: [u32; 2]) -> Ray {
        self.ray_through(film, f64::from(i) + 0.5, f64::from(j) + 0.5, resolution)
    }

    /// Projects a world point to continuous pixel coordinates (the inverse of
    /// [`Basis::ray_through`]), or `None` for a point at or behind the eye.
    pub fn project(&self, film: &Film, point: DVec3, resolution: [u32; 2]) -> Option<(f64, f64)> {
        let rel = point - self.e;
        let depth = -rel.dot(self.w);
        if depth <= 0.0 {
            return None;
        }
        // The film point lies on the line through the eye, mirrored: film = -rel * distance / depth.
        let x = -rel.dot(self.u) * film.distance / depth;
        let y = -rel.dot(self.v) * film.distance / depth;
        let pixel_x = (0.5 - x / film.width) * f64::from(resolution[0]);
        let pixel_y = (y / film.height + 0.5) * f64::from(resolution[1]);
        Some((pixel_x, pixel_y))
    }
}

/// How close to the poles (in radians from `up` or `-up`) an orbit may take the view
/// direction. Stopping short keeps `up` from becoming parallel to the view, where the
/// basis is undefined and the image would flip over.
pub const POLE_MARGIN: f64 = 0.01;

/// The closest a dolly may bring `from` to `to`, relative to the scene's scale: keeps
/// `from - to` far above f64 rounding, so the camera never becomes `from == to`.
pub const MIN_DOLLY_DISTANCE: f64 = 1e-6;

/// Interactive camera moves, as the viewer's mouse drives them. Each keeps the camera
/// valid when it starts valid, and leaves it unchanged when it cannot.
impl Camera {
    /// Turntable orbit of `from` around `to`: `yaw` radians about `up` (positive moves the
    /// eye to the right), then `pitch` radians towards `up` (positive moves the eye up),
    /// clamped [`POLE_MARGIN`] short of the poles. The distance to `to` is kept.
    pub fn orbit(&mut self, yaw: f64, pitch: f64) {
        let up = self.up.normalize_or_zero();
        let offset = self.from - self.to;
        let distance = offset.length();
        if up == DVec3::ZERO || distance == 0.0 || !yaw.is_finite() || !pitch.is_finite() {
            return;
        }
        let direction = glam::DQuat::from_axis_angle(up, yaw) * (offset / distance);
        let Some(horizontal) = (direction - direction.dot(up) * up).try_normalize() else {
            return;
        };
        let polar = direction.dot(up).clamp(-1.0, 1.0).acos();
        let polar = (polar - pitch).clamp(POLE_MARGIN, std::f64::consts::PI - POLE_MARGIN);
        self.from = self.to + distance * (polar.cos() * up + polar.sin() * horizontal);
    }

    /// Moves `from` along the view line so that its distance to `to` is multiplied by
    /// `factor` (below 1 moves closer). The factor is positive, so `from` never reaches or
    /// passes `to`; the distance stops at [`MIN_DOLLY_DISTANCE`] times the scene scale.
    pub fn dolly(&mut self, factor: f64) {
        let offset = self.from - self.to;
        let distance = offset.length();
        if !(factor.is_finite() && factor > 0.0) || distance == 0.0 {
            return;
        }
        let scale = self.to.abs().max_element().max(1.0);
        let wanted = (distance * factor).max(MIN_DOLLY_DISTANCE * scale);
        // Never move away unless asked to (a camera from a file may start below the
        // minimum).
        let new_distance = if factor <= 1.0 { wanted.min(distance) } else { wanted };
        self.from = self.to + offset * (new_distance / distance);
    }

    /// Moves `from` and `to` together by `right` units along the camera's right axis and
    /// `up` units along its up axis: the view slides in the image plane.
    pub fn pan(&mut self, right: f64, up: f64) {
        let Ok(basis) = self.basis() else {
            return;
        };
        let delta = right * basis.u + up * basis.v;
        if delta.is_finite() {
            self.from += delta;
            self.to += delta;
        }
    }

    /// World units per pixel in the plane through `to`, for a view `viewport_width`
    /// pixels wide: what makes a pan follow the cursor.
    pub fn units_per_pixel_at_target(&self, viewport_width: f64) -> f64 {
        (self.from - self.to).length() * self.film.width / self.film.distance / viewport_width.max(1.0)
    }
}

pub mod keys;

#[cfg(test)]
mod tests;
