//! Static periods of an accelerometer record (attitude.md §4.1 step 1).
//!
//! A sample is static when the moving variance over a `window_s` window centred on it, summed over the
//! three axes, is below `k` times that of the quietest `reference_s` of the whole record (the mean of the
//! moving variance over that stretch, so both sides estimate the same quantity). A run of static samples
//! lasting at least `min_static_s` is a static period; one window is trimmed at each end, because the
//! centred windows there still reach into the motion before and after.

use std::ops::Range;

use super::error::{CalibrateError, Result};

/// One accelerometer reading: GPS time (s) and specific force in the sensor axes (m/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelSample {
    pub t: f64,
    pub f: [f64; 3],
}

/// Detection settings (attitude.md §4.1 step 1 defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StaticOptions {
    /// Moving-variance window, s (1 s).
    pub(crate) window_s: f64,
    /// Length of the quietest stretch that sets the reference level, s (10 s).
    pub(crate) reference_s: f64,
    /// Minimum length of a static period, s (10 s).
    pub(crate) min_static_s: f64,
    /// Threshold factor k on the reference variance. attitude.md §4.1 leaves k open (imu_tk tries
    /// 2…10, attitude.md §4.3). With 1-s windows of 10 samples the summed variance has 27 degrees of freedom and
    /// the quietest 10 s sit ≈ 20 % below the mean, so k = 3 lets ≈ 1e−4 of static samples through as
    /// "moving" and splits periods (seen in the six-position simulation); k = 6 puts that below 1e−12,
    /// while a hand-held turn is 10³–10⁴ times noisier than the noise.
    pub(crate) k: f64,
}

impl Default for StaticOptions {
    fn default() -> Self {
        StaticOptions {
            window_s: 1.0,
            reference_s: 10.0,
            min_static_s: 10.0,
            k: 6.0,
        }
    }
}

/// The median sampling interval, s.
pub(crate) fn sampling_interval(samples: &[AccelSample]) -> Option<f64> {
    let mut dt: Vec<f64> = samples
        .windows(2)
        .map(|w| w[1].t - w[0].t)
        .filter(|d| d.is_finite() && *d > 0.0)
        .collect();
    if dt.is_empty() {
        return None;
    }
    dt.sort_by(f64::total_cmp);
    Some(dt[dt.len() / 2])
}

/// Σ over the axes of the sample variance of `samples[range]`.
fn summed_variance(samples: &[AccelSample], range: Range<usize>) -> f64 {
    let n = range.len() as f64;
    let part = &samples[range];
    (0..3)
        .map(|k| {
            let mean = part.iter().map(|s| s.f[k]).sum::<f64>() / n;
            part.iter().map(|s| (s.f[k] - mean).powi(2)).sum::<f64>() / (n - 1.0)
        })
        .sum()
}

/// The static periods, as sample index ranges in time order. `samples` must be in time order.
pub(crate) fn find_static_periods(
    samples: &[AccelSample],
    options: &StaticOptions,
) -> Result<Vec<Range<usize>>> {
    let dt = sampling_interval(samples).ok_or_else(|| {
        CalibrateError::Data(format!(
            "accelerometer record: {} samples without increasing times; expected a timed record",
            samples.len()
        ))
    })?;
    let w = ((options.window_s / dt).round() as usize).max(3);
    let m = ((options.reference_s / dt).round() as usize).max(1);
    let min_len = (options.min_static_s / dt).round() as usize;
    if samples.len() < w + m {
        return Err(CalibrateError::Data(format!(
            "accelerometer record: {} samples at {:.3} s spacing cover less than one reference stretch \
             of {} s; expected a record of several minutes",
            samples.len(),
            dt,
            options.reference_s
        )));
    }
    // Moving variance, centred: the window of sample i is [i − w/2, i − w/2 + w), clamped to the record.
    let n = samples.len();
    let var: Vec<f64> = (0..n)
        .map(|i| {
            let start = i.saturating_sub(w / 2).min(n - w);
            summed_variance(samples, start..start + w)
        })
        .collect();
    // The quietest stretch: the smallest mean of `m` consecutive moving variances.
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for v in &var {
        prefix.push(prefix.last().copied().unwrap_or(0.0) + v);
    }
    let reference = (0..=n - m)
        .map(|j| (prefix[j + m] - prefix[j]) / m as f64)
        .fold(f64::INFINITY, f64::min);
    if !reference.is_finite() {
        return Err(CalibrateError::Data(
            "accelerometer record: the moving variance is not finite (non-finite samples?)".into(),
        ));
    }
    // A record quantised to constant readings has zero variance: treat ties at zero as static.
    let threshold = options.k * reference;
    let is_static = |v: f64| v < threshold || (reference == 0.0 && v == 0.0);
    let mut periods = Vec::new();
    let mut i = 0;
    while i < n {
        if !is_static(var[i]) {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && is_static(var[i]) {
            i += 1;
        }
        let run = start..i;
        let duration = samples[run.end - 1].t - samples[run.start].t;
        if duration + 0.5 * dt >= options.min_static_s && run.len() >= min_len.max(1) {
            let trimmed = (run.start + w)..run.end.saturating_sub(w);
            if trimmed.len() >= 2 {
                periods.push(trimmed);
            }
        }
    }
    Ok(periods)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-noise in (−1, 1) (a scrambled sine, enough for these small tests).
    fn noise(i: usize, k: usize) -> f64 {
        ((i as f64 * 12.9898 + k as f64 * 78.233).sin() * 43_758.545_3).fract()
    }

    #[test]
    fn finds_two_periods_around_a_motion() {
        // 10 Hz: 30 s static, 5 s of motion, 40 s static.
        let mut samples = Vec::new();
        for i in 0..750 {
            let t = i as f64 * 0.1;
            let moving = (30.0..35.0).contains(&t);
            let amp = if moving { 0.5 } else { 1e-3 };
            samples.push(AccelSample {
                t,
                f: [
                    amp * noise(i, 0),
                    amp * noise(i, 1),
                    9.8 + amp * noise(i, 2),
                ],
            });
        }
        let p = find_static_periods(&samples, &StaticOptions::default()).expect("detects");
        assert_eq!(p.len(), 2, "{p:?}");
        // Trimmed by one window (10 samples) at each end, and never reaching into the motion.
        assert_eq!(p[0].start, 10);
        assert!(
            p[0].end <= 300 - 10 + 5 && p[0].end >= 300 - 10 - 5,
            "{p:?}"
        );
        assert!(
            p[1].start >= 350 + 10 - 5 && p[1].start <= 350 + 10 + 5,
            "{p:?}"
        );
        assert_eq!(p[1].end, 740);
    }

    #[test]
    fn short_record_is_an_error() {
        let samples: Vec<AccelSample> = (0..10)
            .map(|i| AccelSample {
                t: i as f64,
                f: [0.0, 0.0, 9.8],
            })
            .collect();
        let err = find_static_periods(&samples, &StaticOptions::default()).unwrap_err();
        assert!(err.to_string().contains("less than one reference"), "{err}");
    }
}
