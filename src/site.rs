//! The inputs GLSL Sandbox and Shadertoy give their shaders beyond the clock and the
//! resolution, kept on the CPU: the date, GLSL Sandbox's pannable and zoomable surface,
//! and Shadertoy's `iMouse` with its click semantics. The viewer and `render` feed them
//! into [`crate::frame::FrameParams`]; WGSL shaders see them as `frame.date`,
//! `frame.surface` and `frame.clicks`.

use std::time::{SystemTime, UNIX_EPOCH};

/// `(year, month 0-11, day 1-31, seconds since midnight)` of `time`, in UTC (the sites
/// use local time; raysandbox has no time-zone database).
pub fn date(time: SystemTime) -> [f32; 4] {
    let since = time.duration_since(UNIX_EPOCH).unwrap_or_default();
    let seconds = since.as_secs();
    let days = (seconds / 86_400) as i64;
    let of_day = (seconds % 86_400) as f64 + f64::from(since.subsec_nanos()) * 1e-9;
    // Civil date from days since 1970-01-01 (proleptic Gregorian).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    [year as f32, (month - 1) as f32, day as f32, of_day as f32]
}

/// GLSL Sandbox's surface: `surfacePosition` spans `centre ± size / 2`. The default is
/// `[-aspect/2, aspect/2] x [-0.5, 0.5]`; a drag pans it, a drag with another button
/// zooms it, as on the site.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    pub center: [f32; 2],
    /// The height; the width is `height * aspect`.
    pub height: f32,
}

impl Default for Surface {
    fn default() -> Surface {
        Surface { center: [0.0, 0.0], height: 1.0 }
    }
}

impl Surface {
    /// `frame.surface` for an image of `resolution`: centre, then width and height.
    pub fn uniform(&self, resolution: [u32; 2]) -> [f32; 4] {
        let aspect = resolution[0] as f32 / resolution[1].max(1) as f32;
        [self.center[0], self.center[1], self.height * aspect, self.height]
    }

    /// A pan by a drag of `(dx, dy)` pixels (y down) over an image `height_px` tall: the
    /// surface follows the pointer.
    pub fn pan(&mut self, dx: f32, dy: f32, height_px: f32) {
        let per_pixel = self.height / height_px.max(1.0);
        self.center[0] -= dx * per_pixel;
        self.center[1] += dy * per_pixel;
    }

    /// A zoom by a drag of `(dx, dy)` pixels: the height scales by 0.997 per pixel of
    /// `dx + dy`, as on the site.
    pub fn zoom(&mut self, dx: f32, dy: f32) {
        self.height *= 0.997_f32.powf(dx + dy);
    }
}

/// Shadertoy's `iMouse`: `xy` follows the pointer while the left button is held, `zw`
/// is where it was pressed; `z` turns negative when the button is released and `w` is
/// positive only on the frame of the press. Kept as fractions of the image from its
/// top-left, so that it does not depend on the size traced; [`ShadertoyMouse::uniform`]
/// gives Shadertoy's pixels, origin bottom-left.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShadertoyMouse {
    /// Position, then press position, as fractions from the top-left.
    at: [f32; 2],
    pressed_at: [f32; 2],
    /// Ever pressed (before that `iMouse` is zero).
    pressed: bool,
    held: bool,
    /// The press has not been drawn yet.
    new_press: bool,
}

impl ShadertoyMouse {
    /// A press at `(u, v)`, fractions of the image from its top-left.
    pub fn press(&mut self, u: f32, v: f32) {
        *self = ShadertoyMouse { at: [u, v], pressed_at: [u, v], pressed: true, held: true, new_press: true };
    }

    /// The pointer moved to `(u, v)`; it counts while the button is held.
    pub fn drag(&mut self, u: f32, v: f32) {
        if self.held {
            self.at = [u, v];
        }
    }

    /// The button was released.
    pub fn release(&mut self) {
        self.held = false;
    }

    /// `iMouse` for an image of `resolution`; call [`ShadertoyMouse::frame_drawn`] after
    /// drawing it.
    pub fn uniform(&self, resolution: [u32; 2]) -> [f32; 4] {
        if !self.pressed {
            return [0.0; 4];
        }
        let [w, h] = resolution.map(|v| v as f32);
        let pixels = |[u, v]: [f32; 2]| [u * w, (1.0 - v) * h];
        let [x, y] = pixels(self.at);
        let [px, py] = pixels(self.pressed_at);
        [x, y, if self.held { px } else { -px }, if self.new_press { py } else { -py }]
    }

    /// A frame was drawn: the press is no longer new.
    pub fn frame_drawn(&mut self) {
        self.new_press = false;
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;

    #[test]
    fn the_date_is_the_civil_date_in_utc() {
        // 2026-12-15 09:30:15.5 UTC.
        let t = UNIX_EPOCH + Duration::from_secs_f64(1_797_327_015.5);
        assert_eq!(date(t), [2026.0, 11.0, 15.0, 9.0 * 3600.0 + 30.0 * 60.0 + 15.5]);
        assert_eq!(date(UNIX_EPOCH), [1970.0, 0.0, 1.0, 0.0]);
        // A leap day.
        assert_eq!(date(UNIX_EPOCH + Duration::from_secs(951_782_400)), [2000.0, 1.0, 29.0, 0.0]);
        // A century into the 400-year cycle, and its last day (the cycle's other terms).
        assert_eq!(date(UNIX_EPOCH + Duration::from_secs(4_107_542_400)), [2100.0, 2.0, 1.0, 0.0]);
        assert_eq!(date(UNIX_EPOCH + Duration::from_secs(13_574_563_200)), [2400.0, 1.0, 29.0, 0.0]);
    }

    #[test]
    fn the_surface_pans_with_the_pointer_and_zooms_as_on_the_site() {
        let mut s = Surface::default();
        assert_eq!(s.uniform([200, 100]), [0.0, 0.0, 2.0, 1.0]);
        // A drag right by half the image height moves the view left by half a unit.
        s.pan(50.0, 0.0, 100.0);
        assert_eq!(s.center, [-0.5, 0.0]);
        s.pan(0.0, 50.0, 100.0);
        assert_eq!(s.center, [-0.5, 0.5]);
        s.zoom(3.0, 7.0);
        assert!((s.height - 0.997_f32.powi(10)).abs() < 1e-6, "by dx + dy: {}", s.height);
    }

    #[test]
    fn imouse_follows_shadertoys_click_semantics() {
        let size = [100, 100];
        let mut m = ShadertoyMouse::default();
        assert_eq!(m.uniform(size), [0.0; 4]);
        m.drag(0.05, 0.05);
        assert_eq!(m.uniform(size), [0.0; 4], "no button, no change");
        m.press(0.1, 0.3);
        assert_eq!(m.uniform(size), [10.0, 70.0, 10.0, 70.0], "the frame of the press");
        m.frame_drawn();
        assert_eq!(m.uniform(size), [10.0, 70.0, 10.0, -70.0]);
        m.drag(0.25, 0.5);
        assert_eq!(m.uniform(size), [25.0, 50.0, 10.0, -70.0]);
        m.release();
        assert_eq!(m.uniform(size), [25.0, 50.0, -10.0, -70.0]);
        m.drag(0.9, 0.9);
        assert_eq!(m.uniform(size)[..2], [25.0, 50.0], "released: xy stays");
        assert_eq!(m.uniform([200, 40])[..2], [50.0, 20.0], "pixels of the size drawn");
    }
}
