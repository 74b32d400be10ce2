//! How much of a trajectory is carrier-phase fixed: the fix rate, the fixed and float epoch
//! counts, RTKLIB's ratio test on the fixed epochs, and the float stretches (maximal runs of
//! consecutive epochs without a fix), for the post-processing report and `packmap gnss`.

use serde::Serialize;

use super::{Epoch, Quality};
use crate::geodesy::gpstime::GpsTime;

/// A run of consecutive non-fixed epochs, or a gap between two epochs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Stretch {
    pub(crate) from_week: u32,
    pub(crate) from_tow_s: f64,
    pub(crate) to_week: u32,
    pub(crate) to_tow_s: f64,
    /// Epochs in the stretch (0 for a gap).
    pub(crate) epochs: usize,
    pub(crate) duration_s: f64,
}

impl Stretch {
    fn new(from: GpsTime, to: GpsTime, epochs: usize) -> Stretch {
        Stretch {
            from_week: from.week(),
            from_tow_s: from.tow(),
            to_week: to.week(),
            to_tow_s: to.tow(),
            epochs,
            // To the ns of the times themselves, so a 31 s gap reads 31, not 31.000000000000004.
            duration_s: (to.seconds_since(from) * 1e9).round() / 1e9,
        }
    }
}

/// The counts and stretches of one trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct FixSummary {
    pub(crate) epochs: usize,
    pub(crate) fixed: usize,
    pub(crate) float: usize,
    /// Neither fix nor float (DGPS, single, …).
    pub(crate) other: usize,
    /// fixed / epochs.
    pub(crate) fix_rate: f64,
    /// Ratio test on the fixed epochs (`None` without a ratio column).
    pub(crate) ratio_min: Option<f64>,
    pub(crate) ratio_median: Option<f64>,
    pub(crate) float_stretches: Vec<Stretch>,
    /// Intervals longer than 1.5 × the median interval: epochs with no solution at all.
    pub(crate) gaps: Vec<Stretch>,
}

pub(crate) fn fix_summary(epochs: &[Epoch]) -> FixSummary {
    let count = |q: Quality| epochs.iter().filter(|e| e.quality == q).count();
    let (fixed, float) = (count(Quality::Fix), count(Quality::Float));
    let mut ratios: Vec<f64> = epochs
        .iter()
        .filter(|e| e.quality == Quality::Fix)
        .filter_map(|e| e.ratio)
        .collect();
    ratios.sort_by(f64::total_cmp);
    let mut intervals: Vec<f64> = epochs
        .windows(2)
        .map(|w| w[1].t.seconds_since(w[0].t))
        .collect();
    intervals.sort_by(f64::total_cmp);
    let median = intervals.get(intervals.len() / 2).copied().unwrap_or(0.0);
    let is_gap = |a: &Epoch, b: &Epoch| b.t.seconds_since(a.t) > 1.5 * median;
    let gaps = epochs
        .windows(2)
        .filter(|w| is_gap(&w[0], &w[1]))
        .map(|w| Stretch::new(w[0].t, w[1].t, 0))
        .collect();
    // A stretch is consecutive non-fixed epochs: a fix or a gap ends it.
    let mut float_stretches = Vec::new();
    let mut run: Option<(GpsTime, GpsTime, usize)> = None;
    let mut previous: Option<&Epoch> = None;
    for e in epochs {
        let broken = e.quality == Quality::Fix || previous.is_some_and(|p| is_gap(p, e));
        if broken && let Some((a, b, n)) = run.take() {
            float_stretches.push(Stretch::new(a, b, n));
        }
        if e.quality != Quality::Fix {
            run = Some(run.map_or((e.t, e.t, 1), |(a, _, n)| (a, e.t, n + 1)));
        }
        previous = Some(e);
    }
    if let Some((a, b, n)) = run {
        float_stretches.push(Stretch::new(a, b, n));
    }
    FixSummary {
        epochs: epochs.len(),
        fixed,
        float,
        other: epochs.len() - fixed - float,
        fix_rate: if epochs.is_empty() {
            0.0
        } else {
            fixed as f64 / epochs.len() as f64
        },
        ratio_min: ratios.first().copied(),
        ratio_median: ratios.get(ratios.len() / 2).copied(),
        float_stretches,
        gaps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn epoch(t: i64, q: u32, ratio: f64) -> Epoch {
        Epoch {
            t: GpsTime(2421 * 604_800 * 1_000_000_000 + t * 1_000_000_000),
            ecef: Vector3::zeros(),
            cov: None,
            quality: Quality::from_q(q),
            ratio: Some(ratio),
            line: 0,
        }
    }

    #[test]
    fn stretches_gaps_and_counts() {
        // 0–9 fixed, 10–12 float, a 30 s gap, 43–44 float, 45–49 fixed.
        let mut epochs: Vec<Epoch> = (0..10).map(|t| epoch(t, 1, 5.0 + t as f64)).collect();
        epochs.extend((10..13).map(|t| epoch(t, 2, 1.2)));
        epochs.extend((43..45).map(|t| epoch(t, 2, 0.0)));
        epochs.extend((45..50).map(|t| epoch(t, 1, 3.5)));
        let s = fix_summary(&epochs);
        assert_eq!((s.epochs, s.fixed, s.float, s.other), (20, 15, 5, 0));
        assert!((s.fix_rate - 0.75).abs() < 1e-12);
        assert_eq!(s.ratio_min, Some(3.5));
        // Fixed ratios: five 3.5, then 5 … 14; the 8th of 15 is 7.
        assert_eq!(s.ratio_median, Some(7.0));
        assert_eq!(s.float_stretches.len(), 2);
        assert_eq!(s.float_stretches[0].epochs, 3);
        assert!((s.float_stretches[0].from_tow_s - 10.0).abs() < 1e-9);
        assert!((s.float_stretches[0].duration_s - 2.0).abs() < 1e-9);
        assert_eq!(s.float_stretches[1].epochs, 2);
        assert_eq!(s.gaps.len(), 1);
        assert!((s.gaps[0].duration_s - 31.0).abs() < 1e-9);
    }
}
