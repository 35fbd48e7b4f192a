//! Order statistics of measured samples: the one median and percentile that every
//! benchmark report uses, so that "p50" means the same thing in each table.
//!
//! A percentile is taken by nearest rank: the sorted sample at index `round((n - 1) q)`.
//! For an even number of samples the median is then the upper of the two middle ones
//! (no interpolation: every reported figure is a time that was actually measured).

use std::cmp::Ordering;
use std::time::Duration;

/// A measured quantity that can be sorted: `f64` and `f32` by their total order (NaN
/// sorts after every number), `Duration` as it compares.
pub trait Sample: Copy {
    /// The order samples are sorted in.
    fn total_order(&self, other: &Self) -> Ordering;
}

impl Sample for f64 {
    fn total_order(&self, other: &Self) -> Ordering {
        self.total_cmp(other)
    }
}

impl Sample for f32 {
    fn total_order(&self, other: &Self) -> Ordering {
        self.total_cmp(other)
    }
}

impl Sample for Duration {
    fn total_order(&self, other: &Self) -> Ordering {
        self.cmp(other)
    }
}

/// The `q`-quantile of `samples` (`q` in 0..=1, clamped), by nearest rank: the sorted
/// sample at index `round((n - 1) q)`. `None` when there are no samples.
pub fn percentile<T: Sample>(samples: impl IntoIterator<Item = T>, q: f64) -> Option<T> {
    let mut sorted: Vec<T> = samples.into_iter().collect();
    if sorted.is_empty() {
        return None;
    }
    sorted.sort_by(T::total_order);
    let rank = ((sorted.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    Some(sorted[rank.min(sorted.len() - 1)])
}

/// The median of `samples`: [`percentile`] at 0.5, so the middle sample for an odd
/// count and the upper middle one for an even count. `None` when there are no samples.
pub fn median<T: Sample>(samples: impl IntoIterator<Item = T>) -> Option<T> {
    percentile(samples, 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_is_the_middle_sample_or_the_upper_middle_one() {
        assert_eq!(median([3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median([4.0, 1.0, 3.0, 2.0]), Some(3.0));
        assert_eq!(median([7.0]), Some(7.0));
        assert_eq!(median(Vec::<f64>::new()), None);
    }

    #[test]
    fn percentiles_are_nearest_rank() {
        let samples: Vec<f64> = (0..=20).map(f64::from).collect();
        assert_eq!(percentile(samples.iter().copied(), 0.0), Some(0.0));
        assert_eq!(percentile(samples.iter().copied(), 0.95), Some(19.0));
        assert_eq!(percentile(samples.iter().copied(), 1.0), Some(20.0));
        // Out-of-range quantiles are clamped.
        assert_eq!(percentile(samples.iter().copied(), 2.0), Some(20.0));
        assert_eq!(percentile(samples.iter().copied(), -1.0), Some(0.0));
    }

    #[test]
    fn durations_and_nan_sort_in_a_total_order() {
        let ms = Duration::from_millis;
        assert_eq!(median([ms(30), ms(10), ms(20), ms(40)]), Some(ms(30)));
        // NaN sorts last, so it never becomes the median of mostly-numbers.
        assert_eq!(median([f64::NAN, 1.0, 2.0]), Some(2.0));
        assert_eq!(percentile([f32::NAN, 1.0, 2.0], 0.0), Some(1.0));
    }
}
