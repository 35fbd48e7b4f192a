//! The panel's lines that change with every frame (the frame rate and times, the trace
//! count, the clock), refreshed a few times a second rather than every frame: while
//! only the image animates, the panel then draws the same, and its painting is reused
//! (src/viewer/overlay_cache.rs).

use std::time::{Duration, Instant};

/// The lines as the panel shows them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LiveLines {
    /// Frames per second, CPU frame time, the last trace's GPU time.
    pub rate: String,
    /// The trace size and how many traces in how many frames.
    pub traces: String,
    /// The clock's time and frame.
    pub clock: String,
    refreshed: Option<Instant>,
}

impl LiveLines {
    /// How often the lines may change.
    pub const EVERY: Duration = Duration::from_millis(250);

    /// Takes `rate`, `traces` and `clock` if [`Self::EVERY`] has passed since the last
    /// change (or they never changed); otherwise keeps the shown ones and returns when
    /// to look again, so that the panel catches up even when nothing else draws.
    pub fn refresh(&mut self, now: Instant, rate: String, traces: String, clock: String) -> Option<Instant> {
        if (&rate, &traces, &clock) == (&self.rate, &self.traces, &self.clock) {
            return None;
        }
        match self.refreshed {
            Some(at) if now.duration_since(at) < Self::EVERY => Some(at + Self::EVERY),
            _ => {
                (self.rate, self.traces, self.clock) = (rate, traces, clock);
                self.refreshed = Some(now);
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_change_at_most_every_quarter_second() {
        let start = Instant::now();
        let mut lines = LiveLines::default();
        let line = |s: &str| s.to_string();
        assert_eq!(lines.refresh(start, line("1 fps"), line("t"), line("c")), None);
        assert_eq!(lines.rate, "1 fps");
        let soon = start + Duration::from_millis(100);
        assert_eq!(lines.refresh(soon, line("2 fps"), line("t"), line("c")), Some(start + LiveLines::EVERY));
        assert_eq!(lines.rate, "1 fps", "kept until a quarter second has passed");
        assert_eq!(lines.refresh(soon, line("1 fps"), line("t"), line("c")), None, "unchanged: nothing due");
        let later = start + Duration::from_millis(260);
        assert_eq!(lines.refresh(later, line("2 fps"), line("t"), line("c2")), None);
        assert_eq!((lines.rate.as_str(), lines.clock.as_str()), ("2 fps", "c2"));
    }
}
