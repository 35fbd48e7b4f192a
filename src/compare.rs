//! Image comparison: the numbers behind every GPU-vs-CPU and golden-image assertion.

use image::RgbaImage;

/// How two images of the same size differ, over the RGB channels of 8-bit pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Mean absolute channel difference, in [0, 1] (1 = every channel 0 vs 255).
    pub mean: f64,
    /// Largest channel difference, 0..=255.
    pub max: u8,
    /// Pixels where some channel differs by more than [`ImageDiff::NOTICEABLE`].
    pub noticeable_pixels: usize,
    /// Pixels compared.
    pub pixels: usize,
}

impl ImageDiff {
    /// A channel difference a viewer can see on a flat area (about 2% of full scale).
    pub const NOTICEABLE: u8 = 5;

    /// The share of pixels with a noticeable difference, in [0, 1].
    pub fn noticeable_fraction(&self) -> f64 {
        self.noticeable_pixels as f64 / self.pixels.max(1) as f64
    }
}

/// Compares two images of the same size.
///
/// # Panics
/// If the sizes differ: that is a bug in the caller, not an image difference.
pub fn compare(a: &RgbaImage, b: &RgbaImage) -> ImageDiff {
    assert_eq!(a.dimensions(), b.dimensions(), "compared images differ in size");
    let mut sum = 0u64;
    let mut max = 0u8;
    let mut noticeable_pixels = 0;
    for (pa, pb) in a.pixels().zip(b.pixels()) {
        let mut pixel_max = 0;
        for c in 0..3 {
            let d = pa.0[c].abs_diff(pb.0[c]);
            sum += u64::from(d);
            pixel_max = pixel_max.max(d);
        }
        max = max.max(pixel_max);
        if pixel_max > ImageDiff::NOTICEABLE {
            noticeable_pixels += 1;
        }
    }
    let pixels = (a.width() * a.height()) as usize;
    ImageDiff { mean: sum as f64 / (pixels.max(1) * 3 * 255) as f64, max, noticeable_pixels, pixels }
}

/// Share of positions where two masks agree, in [0, 1].
pub fn mask_agreement(a: &[bool], b: &[bool]) -> f64 {
    assert_eq!(a.len(), b.len(), "compared masks differ in size");
    let same = a.iter().zip(b).filter(|(x, y)| x == y).count();
    same as f64 / a.len().max(1) as f64
}

/// Reads a hit mask back from an `Output::HitMask` render (white = hit).
pub fn mask_from_image(image: &RgbaImage) -> Vec<bool> {
    image.pixels().map(|p| p.0[0] >= 128).collect()
}

/// Averages `factor` x `factor` blocks: for comparing renders of one scene at two
/// resolutions. The image's sides must be multiples of `factor`.
pub fn downsample(image: &RgbaImage, factor: u32) -> RgbaImage {
    assert!(image.width() % factor == 0 && image.height() % factor == 0);
    RgbaImage::from_fn(image.width() / factor, image.height() / factor, |x, y| {
        let mut sum = [0u32; 4];
        for dy in 0..factor {
            for dx in 0..factor {
                let p = image.get_pixel(x * factor + dx, y * factor + dy).0;
                for c in 0..4 {
                    sum[c] += u32::from(p[c]);
                }
            }
        }
        let n = factor * factor;
        image::Rgba(sum.map(|s| ((s + n / 2) / n) as u8))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_do_not_differ() {
        let a = RgbaImage::from_pixel(4, 3, image::Rgba([10, 20, 30, 255]));
        let d = compare(&a, &a);
        assert_eq!((d.mean, d.max, d.noticeable_pixels, d.pixels), (0.0, 0, 0, 12));
    }

    #[test]
    fn one_changed_pixel_is_counted() {
        let a = RgbaImage::from_pixel(2, 2, image::Rgba([0, 0, 0, 255]));
        let mut b = a.clone();
        b.put_pixel(1, 1, image::Rgba([255, 0, 0, 255]));
        let d = compare(&a, &b);
        assert_eq!(d.max, 255);
        assert_eq!(d.noticeable_pixels, 1);
        assert!((d.mean - 1.0 / 12.0).abs() < 1e-12);
    }

    /// A pixel is noticeable from one step over [`ImageDiff::NOTICEABLE`], and the share
    /// counts all pixels.
    #[test]
    fn noticeable_starts_just_over_the_threshold() {
        let a = RgbaImage::from_pixel(2, 2, image::Rgba([100, 100, 100, 255]));
        let mut b = a.clone();
        b.put_pixel(0, 0, image::Rgba([100 + ImageDiff::NOTICEABLE, 100, 100, 255]));
        b.put_pixel(1, 0, image::Rgba([100, 100 + ImageDiff::NOTICEABLE + 1, 100, 255]));
        let d = compare(&a, &b);
        assert_eq!(d.noticeable_pixels, 1);
        assert_eq!(d.noticeable_fraction(), 0.25);
    }

    #[test]
    fn masks_agree_where_they_are_equal() {
        assert_eq!(mask_agreement(&[true, false, true, true], &[true, true, true, false]), 0.5);
        assert_eq!(mask_agreement(&[false, true, false], &[false, true, false]), 1.0);
    }

    #[test]
    fn a_mask_is_read_at_half_brightness() {
        let mut image = RgbaImage::new(4, 1);
        for (x, r) in [0u8, 127, 128, 255].into_iter().enumerate() {
            image.put_pixel(x as u32, 0, image::Rgba([r, 0, 0, 255]));
        }
        assert_eq!(mask_from_image(&image), [false, false, true, true]);
    }

    /// Each block is averaged on its own, rounding to nearest.
    #[test]
    fn downsample_rounds_and_keeps_blocks_apart() {
        let mut a = RgbaImage::from_pixel(4, 4, image::Rgba([0, 0, 0, 255]));
        a.put_pixel(1, 1, image::Rgba([2, 0, 0, 255])); // top left: 2 / 4 rounds to 1
        for (x, y) in [(2, 0), (3, 0), (2, 1), (3, 1)] {
            a.put_pixel(x, y, image::Rgba([0, 200, 0, 255])); // top right
        }
        for (x, y) in [(0, 2), (1, 2), (0, 3), (1, 3)] {
            a.put_pixel(x, y, image::Rgba([0, 0, 90, 255])); // bottom left
        }
        let small = downsample(&a, 2);
        assert_eq!(small.dimensions(), (2, 2));
        assert_eq!(small.get_pixel(0, 0).0, [1, 0, 0, 255]);
        assert_eq!(small.get_pixel(1, 0).0, [0, 200, 0, 255]);
        assert_eq!(small.get_pixel(0, 1).0, [0, 0, 90, 255]);
        assert_eq!(small.get_pixel(1, 1).0, [0, 0, 0, 255]);
    }

    /// A 3 x 3 block divides by 9 (where 2 x 2 could not tell `f * f` from `f + f`).
    #[test]
    fn downsample_divides_by_the_blocks_area() {
        let mut a = RgbaImage::from_pixel(3, 3, image::Rgba([0, 0, 0, 255]));
        a.put_pixel(2, 2, image::Rgba([9, 0, 0, 255]));
        assert_eq!(downsample(&a, 3).get_pixel(0, 0).0, [1, 0, 0, 255]);
    }

    #[test]
    fn downsample_averages_blocks() {
        let mut a = RgbaImage::from_pixel(2, 2, image::Rgba([0, 0, 0, 255]));
        a.put_pixel(0, 0, image::Rgba([200, 100, 4, 255]));
        let small = downsample(&a, 2);
        assert_eq!(small.get_pixel(0, 0).0, [50, 25, 1, 255]);
    }
}
