//! When the writer flushes (recording.md §2.3).
//!
//! - **Age:** when the oldest unflushed item is `flush_interval − 200 ms` old. The 200 ms is the
//!   budget for the flush and fsync themselves, so an item is durable within the interval (1 s).
//! - **Marks:** soon after each `flush_after` item, at most every 100 ms, so a mark is durable within
//!   ~100 ms and a burst of marks does not turn into a burst of fsyncs.
//! - **Idle:** nothing unflushed, no flush (an idle disk stays idle).
//!
//! Pure: it takes instants and returns deadlines, so the rules are tested without a clock or a disk.

use std::time::{Duration, Instant};

/// The fsync budget taken off the interval (§2.3).
pub(crate) const FSYNC_BUDGET: Duration = Duration::from_millis(200);
/// Minimum spacing of mark-triggered flushes (§2.3).
pub(crate) const MARK_SPACING: Duration = Duration::from_millis(100);

#[derive(Debug, Clone)]
pub(crate) struct FlushPolicy {
    max_age: Duration,
    interval: Duration,
    oldest_unflushed: Option<Instant>,
    mark_pending: bool,
    last_flush: Option<Instant>,
}

impl FlushPolicy {
    pub(crate) fn new(flush_interval: Duration) -> Self {
        FlushPolicy {
            max_age: flush_interval.saturating_sub(FSYNC_BUDGET),
            interval: flush_interval,
            oldest_unflushed: None,
            mark_pending: false,
            last_flush: None,
        }
    }

    /// An item queued at `queued_at` has been written (not yet flushed).
    pub(crate) fn written(&mut self, queued_at: Instant, flush_after: bool) {
        self.oldest_unflushed = Some(match self.oldest_unflushed {
            Some(t) => t.min(queued_at),
            None => queued_at,
        });
        self.mark_pending |= flush_after;
    }

    /// The instant the next flush is due, or `None` when nothing is unflushed.
    pub(crate) fn deadline(&self) -> Option<Instant> {
        let oldest = self.oldest_unflushed?;
        let by_age = oldest + self.max_age;
        if !self.mark_pending {
            return Some(by_age);
        }
        let by_mark = match self.last_flush {
            Some(last) => (last + MARK_SPACING).max(oldest),
            None => oldest,
        };
        Some(by_age.min(by_mark))
    }

    pub(crate) fn due(&self, now: Instant) -> bool {
        self.deadline().is_some_and(|d| d <= now)
    }

    /// A flush finished at `now`. Returns the age of the oldest item it made durable, and whether
    /// that exceeded the interval (an overrun, counted in `stats.durability_overruns`).
    pub(crate) fn flushed(&mut self, now: Instant) -> Option<(Duration, bool)> {
        let oldest = self.oldest_unflushed.take();
        self.mark_pending = false;
        self.last_flush = Some(now);
        oldest.map(|t| {
            let lag = now.saturating_duration_since(t);
            (lag, lag > self.interval)
        })
    }

    /// Nothing unflushed (used after an abandoned segment: its items are gone from the file).
    pub(crate) fn reset(&mut self) {
        self.oldest_unflushed = None;
        self.mark_pending = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idle_never_flushes_and_age_flushes_at_interval_minus_budget() {
        let t0 = Instant::now();
        let mut p = FlushPolicy::new(Duration::from_millis(1000));
        assert_eq!(p.deadline(), None);
        p.written(t0, false);
        p.written(t0 + Duration::from_millis(300), false);
        assert_eq!(p.deadline(), Some(t0 + Duration::from_millis(800)));
        assert!(!p.due(t0 + Duration::from_millis(799)));
        assert!(p.due(t0 + Duration::from_millis(800)));
        let (lag, overrun) = p.flushed(t0 + Duration::from_millis(810)).unwrap();
        assert_eq!(lag, Duration::from_millis(810));
        assert!(!overrun);
        assert_eq!(p.deadline(), None);
    }

    #[test]
    fn marks_flush_at_once_but_at_most_every_100_ms() {
        let t0 = Instant::now();
        let mut p = FlushPolicy::new(Duration::from_millis(1000));
        p.written(t0, true);
        assert_eq!(p.deadline(), Some(t0));
        p.flushed(t0 + Duration::from_millis(5));
        p.written(t0 + Duration::from_millis(20), true);
        assert_eq!(p.deadline(), Some(t0 + Duration::from_millis(105)));
        let (_, overrun) = p.flushed(t0 + Duration::from_millis(1300)).unwrap();
        assert!(overrun, "1280 ms lag exceeds the 1 s interval");
    }
}
