//! Unit tests of the reference's sampling and offset helpers, against values that follow
//! from their definitions (ulps, strata, the sRGB curve's segments) rather than from the
//! code under test.

use glam::DVec3;

use super::*;

#[test]
fn the_scale_aware_offset_moves_by_ulps_away_from_zero_and_by_a_fixed_step_near_it() {
    let moved = offset_scale_aware(DVec3::new(1.0, -2.0, 0.01), DVec3::new(1.0, -0.5, 1.0));
    assert_eq!(moved.x, 1.0 + 256.0 * f64::EPSILON, "256 ulps of 1.0 along +n");
    assert_eq!(moved.y, -2.0 - 128.0 * 2.0 * f64::EPSILON, "128 ulps of 2.0 along -n, away from 0");
    assert_eq!(moved.z, 0.01 + 1.0 / 65536.0, "below 1/32 a fixed step");
    let inward = offset_scale_aware(DVec3::new(-1.0, 4.0, -0.02), DVec3::new(1.0, -1.0, -1.0));
    assert_eq!(inward.x, -1.0 + 128.0 * f64::EPSILON, "256 ulps of 1.0 towards 0 (half-ulps below 1)");
    assert_eq!(inward.y, 4.0 - 256.0 * 2.0 * f64::EPSILON);
    assert_eq!(inward.z, -0.02 - 1.0 / 65536.0);
    assert_eq!(
        offset_scale_aware(DVec3::splat(OFFSET_ORIGIN), DVec3::X).x,
        f64::from_bits(OFFSET_ORIGIN.to_bits() + 256)
    );
    // Ulps from 1/32 up, a fixed step below it.
    let around = offset_scale_aware(DVec3::new(0.5, 0.04, 0.03), DVec3::ONE);
    assert_eq!(around.x, 0.5 + 128.0 * f64::EPSILON, "256 ulps of 0.5");
    assert_eq!(around.y, 0.04 + 256.0 * f64::EPSILON / 32.0, "256 ulps of 0.04 (ulps of 1/32 to 1/16)");
    assert_eq!(around.z, 0.03 + 1.0 / 65536.0, "0.03 is below 1/32");
    let fixed = offset_origin(OffsetMethod::Fixed, DVec3::new(5.0, 0.0, 0.0), DVec3::Y);
    assert_eq!(fixed, DVec3::new(5.0, 1e-4, 0.0));
    assert_eq!(
        offset_origin(OffsetMethod::ScaleAware, DVec3::ONE, DVec3::X),
        offset_scale_aware(DVec3::ONE, DVec3::X)
    );
}

#[test]
fn srgb_has_its_linear_toe_and_treats_nan_as_black() {
    // 12.92 x below 0.0031308: 0.001 -> 3.29 / 255 -> 3.
    assert_eq!(linear_to_srgb8(0.001), 3);
    assert_eq!(linear_to_srgb8(0.003), 10);
    // Just above the toe the power segment: 1.055 * 0.0032^(1/2.4) - 0.055 = 0.04134 -> 10.5 -> 11.
    assert_eq!(linear_to_srgb8(0.0032), 11);
    assert_eq!(linear_to_srgb8(f64::NAN), 0);
    assert_eq!(linear_to_srgb8(0.9), 243);
}

#[test]
fn random01_is_the_hashs_top_24_bits_as_a_fraction() {
    // pcg(0) = 129708002 (pcg_gives_the_papers_values), whose top 24 bits are 506671.
    assert_eq!(random01(0), 506671.0 / 16777216.0);
    for seed in [1u32, 7, 0xdeadbeef, u32::MAX] {
        let r = random01(seed);
        assert!((0.0..1.0).contains(&r), "{seed}: {r}");
        assert_eq!(r * 16777216.0, (r * 16777216.0).floor(), "a multiple of 2^-24");
    }
}

#[test]
fn the_seed_hashes_frame_sample_row_then_column() {
    let (x, y, k) = (17.5, 9.5, 3);
    assert_eq!(sample_seed(x, y, k), pcg(17 ^ pcg(9 ^ pcg(3 ^ pcg(0)))));
    assert_ne!(sample_seed(17.5, 9.5, 3), sample_seed(9.5, 17.5, 3));
    assert_ne!(sample_seed(17.5, 9.5, 3), sample_seed(17.5, 9.5, 4));
}

#[test]
fn each_sample_jitters_inside_its_own_stratum_of_the_pixel() {
    for n in [1u32, 2, 3] {
        for k in 0..n * n {
            let (x, y) = sample_offset(n, 10.5, 4.5, k);
            let (column, row) = (f64::from(k % n), f64::from(k / n));
            let nf = f64::from(n);
            assert!((column / nf - 0.5..(column + 1.0) / nf - 0.5).contains(&x), "n {n} k {k}: x {x}");
            assert!((row / nf - 0.5..(row + 1.0) / nf - 0.5).contains(&y), "n {n} k {k}: y {y}");
        }
    }
    // The x and y jitters are different hashes of the sample's seed: y's is the seed
    // xor JITTER_Y_SEED, as in the shader (tests/suite/shader_layout.rs checks the
    // constant).
    let (x, y) = sample_offset(1, 10.5, 4.5, 0);
    let seed = sample_seed(10.5, 4.5, 0);
    assert_eq!((x, y), (random01(seed) - 0.5, random01(seed ^ JITTER_Y_SEED) - 0.5));
}

#[test]
fn a_pixels_lens_samples_visit_every_lens_stratum_once() {
    for (n, pixel) in [(2u32, (3.5, 8.5)), (3, (40.5, 2.5)), (4, (0.5, 0.5))] {
        let mut seen = vec![false; (n * n) as usize];
        for k in 0..n * n {
            let (u, v) = lens_sample(n, pixel.0, pixel.1, k);
            assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v), "{u} {v}");
            let stratum = (v * f64::from(n)) as usize * n as usize + (u * f64::from(n)) as usize;
            assert!(!seen[stratum], "n {n}: stratum {stratum} twice");
            seen[stratum] = true;
            // Within its stratum, the lens jitter hashes the sample's seed xor LENS_X_SEED
            // and LENS_Y_SEED, as the shader does.
            let seed = sample_seed(pixel.0, pixel.1, k);
            let nf = f64::from(n);
            let within = ((u * nf).fract(), (v * nf).fract());
            let want = (random01(seed ^ LENS_X_SEED), random01(seed ^ LENS_Y_SEED));
            assert!(
                (within.0 - want.0).abs() < 1e-9 && (within.1 - want.1).abs() < 1e-9,
                "{within:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn face_forward_turns_a_normal_against_the_ray() {
    assert_eq!(face_forward(DVec3::Y, -DVec3::Y), DVec3::Y);
    assert_eq!(face_forward(DVec3::Y, DVec3::Y), -DVec3::Y);
    assert_eq!(face_forward(DVec3::Y, DVec3::X), DVec3::Y, "a tangent ray keeps the normal");
}
