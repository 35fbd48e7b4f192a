//! The error of the current view (the viewer's error view, docs/design.md §11.4): the
//! GPU's image against the f64 reference, as a heatmap with the hit/miss disagreements
//! in their own colour, and the numbers, which are [`crate::compare::compare`]'s over
//! the rows the reference has finished.

use image::{Rgba, RgbaImage};

use crate::compare::{ImageDiff, compare};

/// The colour of a pixel whose hit/miss differs between the GPU's f32 rays (the f32 CPU
/// mode, which reproduces them) and the f64 reference.
pub const HIT_MISS_COLOR: [u8; 3] = [255, 0, 255];

/// A channel difference at which the heatmap saturates (a quarter of full scale): small
/// errors stay visible.
pub const HEAT_FULL_SCALE: u8 = 64;

/// What the error view shows.
#[derive(Clone, Debug)]
pub struct ErrorMap {
    /// The heatmap, the GPU image's size: black where equal, through red and yellow to
    /// white at [`HEAT_FULL_SCALE`], [`HIT_MISS_COLOR`] for hit/miss disagreements,
    /// transparent for rows the reference has not reached.
    pub heatmap: RgbaImage,
    /// `compare` of the GPU image with the reference, over the rows done.
    pub diff: ImageDiff,
    /// Pixels whose hit/miss differs, over the rows done.
    pub hit_miss: usize,
    /// Rows of the reference done.
    pub rows: u32,
}

/// The heat colour of a channel difference `d`: black, red, yellow, white.
pub fn heat(d: u8) -> [u8; 3] {
    let x = (f32::from(d.min(HEAT_FULL_SCALE)) / f32::from(HEAT_FULL_SCALE)) * 3.0;
    let ramp = |from: f32| ((x - from).clamp(0.0, 1.0) * 255.0).round() as u8;
    [ramp(0.0), ramp(1.0), ramp(2.0)]
}

/// The error map of `gpu` (the GPU's image) against `reference` (the f64 reference's
/// image of the same view) over their first `rows` rows; `gpu_hits` and `reference_hits`
/// are the two hit masks (row-major, the image's size).
pub fn error_map(
    gpu: &RgbaImage,
    reference: &RgbaImage,
    gpu_hits: &[bool],
    reference_hits: &[bool],
    rows: u32,
) -> ErrorMap {
    let (width, height) = gpu.dimensions();
    let rows = rows.min(height);
    let crop = |image: &RgbaImage| image::imageops::crop_imm(image, 0, 0, width, rows).to_image();
    let diff = compare(&crop(gpu), &crop(reference));
    let mut hit_miss = 0;
    let heatmap = RgbaImage::from_fn(width, height, |x, y| {
        if y >= rows {
            return Rgba([0, 0, 0, 0]);
        }
        let k = (y * width + x) as usize;
        if gpu_hits[k] != reference_hits[k] {
            hit_miss += 1;
            let [r, g, b] = HIT_MISS_COLOR;
            return Rgba([r, g, b, 255]);
        }
        let (a, b) = (gpu.get_pixel(x, y).0, reference.get_pixel(x, y).0);
        let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
        let [r, g, b] = heat(d);
        Rgba([r, g, b, 255])
    });
    ErrorMap { heatmap, diff, hit_miss, rows }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_numbers_are_compares_and_the_colours_say_which_is_which() {
        let a = RgbaImage::from_fn(4, 2, |x, _| Rgba([x as u8 * 10, 0, 0, 255]));
        let b = RgbaImage::from_pixel(4, 2, Rgba([0, 0, 0, 255]));
        let hits = [true; 8];
        let mut other = hits;
        other[1] = false;
        let map = error_map(&a, &b, &hits, &other, 2);
        assert_eq!(map.diff, compare(&a, &b));
        assert_eq!(map.hit_miss, 1);
        assert_eq!(map.heatmap.get_pixel(1, 0).0[..3], HIT_MISS_COLOR);
        assert_eq!(map.heatmap.get_pixel(0, 0).0, [0, 0, 0, 255], "equal pixels are black");
        let half = error_map(&a, &b, &hits, &hits, 1);
        assert_eq!(half.heatmap.get_pixel(0, 1).0[3], 0, "rows not done are transparent");
        assert_eq!(half.diff.pixels, 4);
        assert_eq!(heat(HEAT_FULL_SCALE), [255, 255, 255]);
        assert_eq!(heat(0), [0, 0, 0]);
    }
}
