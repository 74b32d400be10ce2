//! The attitude chain per exposure (postprocess.md §4): compass records in a window around the exposure,
//! roll and pitch by arithmetic mean, azimuth by circular mean (attitude.md §3.3; the thesis' one-second
//! averages of 6.2.2), σ from spread and floor, warm-up and motion flags. Raw-mode records are turned
//! into angles with the accelerometer calibration first (§4.2). Declination is applied by the caller,
//! which knows the antenna position and date.

use packmap_drivers::attitude::angles::DeviceSigns;
use packmap_drivers::attitude::circular::{circular_mean, wrap_180, wrap_360};
use packmap_drivers::attitude::tilt::{roll_pitch_from_accelerometers, tilt_compensated_azimuth};

use super::interpolate::polynomial_weights;
use crate::geodesy::gpstime::GpsTime;
use crate::record::session::{CompassSample, window};

/// Where the averaging window sits relative to the exposure (`window`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Placement {
    Centred,
    Before,
    After,
}

/// `warmup_policy` (attitude.md §4.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum WarmupPolicy {
    Flag,
    /// Adds 0.4° to σ_roll and 0.2° to σ_pitch in quadrature (the thesis' 20-minute drift, 6.1.2).
    Inflate,
    Exclude,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Method {
    Average,
    Interpolate,
}

/// Accelerometer bias (mGal) and scale (ppm) per axis (attitude.md §4): f = (f_raw − b)/(1 + s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AccelCalibration {
    pub(crate) bias_mgal: [f64; 3],
    pub(crate) scale_ppm: [f64; 3],
}

/// Magnetometer hard/soft iron (attitude.md §5): v = A₁·(raw − b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MagCalibration {
    pub(crate) offset_nt: [f64; 3],
    pub(crate) matrix: [[f64; 3]; 3],
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Settings {
    pub(crate) method: Method,
    pub(crate) window_s: f64,
    pub(crate) placement: Placement,
    pub(crate) min_samples: usize,
    pub(crate) sigma_floor_deg: [f64; 3],
    pub(crate) max_spread_deg: [f64; 3],
    pub(crate) warmup_s: f64,
    pub(crate) warmup_policy: WarmupPolicy,
    pub(crate) sensor_latency_s: f64,
    pub(crate) signs: DeviceSigns,
    pub(crate) accel: Option<AccelCalibration>,
    pub(crate) mag: Option<MagCalibration>,
    /// Standard gravity for converting raw g readings, m/s².
    pub(crate) gravity_m_s2: f64,
}

impl Default for Settings {
    /// postprocess.md §1.5 and attitude.md §4.4 defaults.
    fn default() -> Self {
        Settings {
            method: Method::Average,
            window_s: 1.0,
            placement: Placement::Centred,
            min_samples: 3,
            sigma_floor_deg: [0.5, 0.5, 1.0],
            max_spread_deg: [1.0, 1.0, 3.0],
            warmup_s: 1800.0,
            warmup_policy: WarmupPolicy::Inflate,
            sensor_latency_s: 0.0,
            signs: DeviceSigns::default(),
            accel: None,
            mag: None,
            gravity_m_s2: 9.806_65,
        }
    }
}

/// The magnetic attitude of one exposure (declination not yet applied).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MagneticAttitude {
    pub(crate) roll_deg: f64,
    pub(crate) pitch_deg: f64,
    /// Magnetic azimuth A_m, [0, 360).
    pub(crate) azimuth_deg: f64,
    pub(crate) sigma_deg: [f64; 3],
    /// Sample spreads (roll σ, pitch σ, circular σ).
    pub(crate) spread_deg: [f64; 3],
    /// Correlations (roll·pitch, roll·azimuth, pitch·azimuth) of the samples; `None` below 3 samples.
    pub(crate) correlation: Option<[f64; 3]>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct AttitudeResult {
    pub(crate) value: Option<MagneticAttitude>,
    pub(crate) samples: usize,
    /// `no_attitude`, `attitude_sparse`, `moving`, `warmup`, `temp_transient`, `pitch_high`.
    pub(crate) flags: Vec<&'static str>,
}

/// Roll, pitch and magnetic azimuth of one record in the thesis convention (attitude.md §2.4), from the
/// device angles or, for raw-mode records, from the corrected accelerometers and magnetometers (§3.1,
/// §3.2).
pub(crate) fn sample_angles(c: &CompassSample, s: &Settings) -> Option<(f64, f64, f64)> {
    if let (Some(a), Some(m)) = (c.accel_g, c.mag_nt) {
        let mut f = [0.0; 3];
        for k in 0..3 {
            let raw = a[k] * s.gravity_m_s2;
            f[k] = match s.accel {
                // mGal = 1e-5 m/s²; ppm = 1e-6.
                Some(cal) => (raw - cal.bias_mgal[k] * 1e-5) / (1.0 + cal.scale_ppm[k] * 1e-6),
                None => raw,
            };
        }
        let m = match s.mag {
            Some(cal) => {
                let d = [
                    m[0] - cal.offset_nt[0],
                    m[1] - cal.offset_nt[1],
                    m[2] - cal.offset_nt[2],
                ];
                let a = cal.matrix;
                [
                    a[0][0] * d[0] + a[0][1] * d[1] + a[0][2] * d[2],
                    a[1][0] * d[0] + a[1][1] * d[1] + a[1][2] * d[2],
                    a[2][0] * d[0] + a[2][1] * d[1] + a[2][2] * d[2],
                ]
            }
            None => m,
        };
        let rp = roll_pitch_from_accelerometers(f).ok()?;
        let az = tilt_compensated_azimuth(m, rp).ok()?;
        return Some((rp.roll_deg, rp.pitch_deg, az));
    }
    if !c.valid {
        return None;
    }
    Some((
        s.signs.bank * c.bank_deg?,
        s.signs.elevation * c.elevation_deg?,
        wrap_360(s.signs.azimuth * c.azimuth_deg?),
    ))
}

fn mean_and_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    (mean, sd)
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ma, sa) = mean_and_sd(a);
    let (mb, sb) = mean_and_sd(b);
    if sa == 0.0 || sb == 0.0 {
        return 0.0;
    }
    let n = a.len() as f64;
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - ma) * (y - mb))
        .sum::<f64>()
        / ((n - 1.0) * sa * sb)
}

/// Estimate the attitude at exposure time `t`. `compass` is GPS-sorted; `power_on` is the first compass
/// byte of the session (t_power_on, attitude.md §4.4).
pub(crate) fn estimate(
    compass: &[CompassSample],
    t: GpsTime,
    power_on: Option<GpsTime>,
    s: &Settings,
) -> AttitudeResult {
    let mut flags = Vec::new();
    // Record times are first-byte times; the measurement is sensor_latency_s earlier (attitude.md §1.3).
    let t_first_byte = t.add_seconds(s.sensor_latency_s);
    let (from, to) = match s.placement {
        Placement::Centred => (
            t_first_byte.add_seconds(-s.window_s / 2.0),
            t_first_byte.add_seconds(s.window_s / 2.0),
        ),
        Placement::Before => (t_first_byte.add_seconds(-s.window_s), t_first_byte),
        Placement::After => (t_first_byte, t_first_byte.add_seconds(s.window_s)),
    };
    let in_warmup = power_on.is_some_and(|p| t.seconds_since(p) < s.warmup_s);
    if in_warmup {
        flags.push("warmup");
        if s.warmup_policy == WarmupPolicy::Exclude {
            flags.push("no_attitude");
            return AttitudeResult {
                value: None,
                samples: 0,
                flags,
            };
        }
    }
    let range = window(compass, |c| c.t, from, to);
    let records = &compass[range.clone()];
    if temperature_transient(compass, range.start, records, t) {
        flags.push("temp_transient");
    }
    let (value, samples) = match s.method {
        Method::Average => average(records, s, &mut flags),
        Method::Interpolate => interpolate_at(compass, t_first_byte, power_on, s, &mut flags),
    };
    if let Some(v) = value
        && v.pitch_deg.abs() > 80.0
    {
        flags.push("pitch_high");
    }
    if value.is_none() {
        flags.push("no_attitude");
    }
    AttitudeResult {
        value: value.map(|mut v| {
            if in_warmup && s.warmup_policy == WarmupPolicy::Inflate {
                v.sigma_deg[0] = v.sigma_deg[0].hypot(0.4);
                v.sigma_deg[1] = v.sigma_deg[1].hypot(0.2);
            }
            v
        }),
        samples,
        flags,
    }
}

fn average(
    records: &[CompassSample],
    s: &Settings,
    flags: &mut Vec<&'static str>,
) -> (Option<MagneticAttitude>, usize) {
    let angles: Vec<(f64, f64, f64)> = records.iter().filter_map(|c| sample_angles(c, s)).collect();
    let n = angles.len();
    if n == 0 {
        return (None, 0);
    }
    let roll: Vec<f64> = angles.iter().map(|a| a.0).collect();
    let pitch: Vec<f64> = angles.iter().map(|a| a.1).collect();
    let azimuth: Vec<f64> = angles.iter().map(|a| a.2).collect();
    let Ok(circ) = circular_mean(&azimuth) else {
        return (None, n);
    };
    let (mr, sr) = mean_and_sd(&roll);
    let (mp, sp) = mean_and_sd(&pitch);
    let spread = [sr, sp, circ.spread_deg];
    let floor = s.sigma_floor_deg;
    let sigma = if n < s.min_samples {
        flags.push("attitude_sparse");
        [2.0 * floor[0], 2.0 * floor[1], 2.0 * floor[2]]
    } else {
        [
            spread[0].hypot(floor[0]),
            spread[1].hypot(floor[1]),
            spread[2].hypot(floor[2]),
        ]
    };
    if (0..3).any(|k| spread[k] > s.max_spread_deg[k]) {
        flags.push("moving");
    }
    let correlation = (n >= 3).then(|| {
        // Azimuth unwrapped about the circular mean, so 359°/1° are neighbours.
        let unwrapped: Vec<f64> = azimuth
            .iter()
            .map(|a| wrap_180(a - circ.mean_deg))
            .collect();
        // The sample correlation describes the spread only. The floor (the compass' slowly varying error,
        // which no window shows) is uncorrelated between the axes, so the correlation of the whole σ is
        // cov_spread / (σ_i σ_j): without this scaling a 1 s window's chance correlation of ±0.5 was
        // imposed on errors dominated by the floor, and the adjustment trusted combinations of angles
        // that are no better than the angles (up error/σ 1.14 over 100 simulated seeds).
        let total = |i: usize, j: usize, r: f64| {
            let denominator = sigma[i] * sigma[j];
            if denominator > 0.0 {
                r * spread[i] * spread[j] / denominator
            } else {
                0.0
            }
        };
        [
            total(0, 1, correlation(&roll, &pitch)),
            total(0, 2, correlation(&roll, &unwrapped)),
            total(1, 2, correlation(&pitch, &unwrapped)),
        ]
    });
    (
        Some(MagneticAttitude {
            roll_deg: mr,
            pitch_deg: mp,
            azimuth_deg: circ.mean_deg,
            sigma_deg: sigma,
            spread_deg: spread,
            correlation,
        }),
        n,
    )
}

/// `method = "interpolate"` (postprocess.md §3 "Angles"): a quadratic through four records around t,
/// azimuth unwrapped before the fit and wrapped back; never across a gap (an interval longer than the
/// window) or the end of warm-up.
fn interpolate_at(
    compass: &[CompassSample],
    t: GpsTime,
    power_on: Option<GpsTime>,
    s: &Settings,
    flags: &mut Vec<&'static str>,
) -> (Option<MagneticAttitude>, usize) {
    let valid: Vec<(GpsTime, (f64, f64, f64))> = {
        let lo = compass.partition_point(|c| c.t < t.add_seconds(-2.0 * s.window_s));
        let hi = compass.partition_point(|c| c.t <= t.add_seconds(2.0 * s.window_s));
        compass[lo..hi]
            .iter()
            .filter_map(|c| sample_angles(c, s).map(|a| (c.t, a)))
            .collect()
    };
    let at_or_before = valid.partition_point(|(tc, _)| *tc <= t);
    if at_or_before < 2 || valid.len() - at_or_before < 2 {
        return (None, 0);
    }
    let w = &valid[at_or_before - 2..at_or_before + 2];
    if w.windows(2)
        .any(|p| p[1].0.seconds_since(p[0].0) > s.window_s)
    {
        return (None, 0);
    }
    if let Some(p) = power_on {
        let end = p.add_seconds(s.warmup_s);
        if w[0].0 < end && w[3].0 >= end {
            return (None, 0);
        }
    }
    let tau: Vec<f64> = w.iter().map(|(tc, _)| tc.seconds_since(t)).collect();
    let Some((w0, _)) = polynomial_weights(&tau, 2) else {
        return (None, 0);
    };
    let mut unwrapped = vec![w[0].1.2];
    for k in 1..4 {
        let prev = unwrapped[k - 1];
        unwrapped.push(prev + wrap_180(w[k].1.2 - prev));
    }
    let f = |get: &dyn Fn(usize) -> f64| (0..4).map(|k| w0[k] * get(k)).sum::<f64>();
    let roll = f(&|k| w[k].1.0);
    let pitch = f(&|k| w[k].1.1);
    let azimuth = wrap_360(f(&|k| unwrapped[k]));
    let _ = flags;
    (
        Some(MagneticAttitude {
            roll_deg: roll,
            pitch_deg: pitch,
            azimuth_deg: azimuth,
            sigma_deg: s.sigma_floor_deg,
            spread_deg: [0.0; 3],
            correlation: None,
        }),
        4,
    )
}

/// attitude.md §4.4: a raw temperature ≥ 1 °C from the median of the last 10 min sets `temp_transient`.
fn temperature_transient(
    compass: &[CompassSample],
    window_start: usize,
    records: &[CompassSample],
    t: GpsTime,
) -> bool {
    if records.iter().all(|c| c.temperature_c.is_none()) {
        return false;
    }
    let lo = compass[..window_start].partition_point(|c| c.t < t.add_seconds(-600.0));
    let mut history: Vec<f64> = compass[lo..window_start]
        .iter()
        .filter_map(|c| c.temperature_c)
        .collect();
    if history.is_empty() {
        return false;
    }
    history.sort_by(f64::total_cmp);
    let median = history[history.len() / 2];
    records
        .iter()
        .filter_map(|c| c.temperature_c)
        .any(|x| (x - median).abs() >= 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, roll: f64, pitch: f64, azimuth: f64) -> CompassSample {
        CompassSample {
            t: GpsTime::from_seconds(1.0e9 + t).expect("t"),
            valid: true,
            warning: false,
            azimuth_deg: Some(azimuth),
            elevation_deg: Some(pitch),
            bank_deg: Some(roll),
            accel_g: None,
            mag_nt: None,
            temperature_c: None,
        }
    }

    fn at(t: f64) -> GpsTime {
        GpsTime::from_seconds(1.0e9 + t).expect("t")
    }

    #[test]
    fn azimuth_oscillating_across_north_averages_to_north() {
        // postprocess.md §7.3: an azimuth oscillating 359° ↔ 1° averages to within 0.01° of truth.
        let samples: Vec<CompassSample> = (0..30)
            .map(|k| {
                sample(
                    k as f64 / 30.0,
                    1.0,
                    -2.0,
                    if k % 2 == 0 { 359.0 } else { 1.0 },
                )
            })
            .collect();
        let s = Settings {
            warmup_s: 0.0,
            ..Settings::default()
        };
        let r = estimate(&samples, at(0.5), Some(at(0.0)), &s);
        let v = r.value.expect("attitude");
        assert!(wrap_180(v.azimuth_deg).abs() < 0.01, "{}", v.azimuth_deg);
        assert!((v.roll_deg - 1.0).abs() < 1e-12 && (v.pitch_deg + 2.0).abs() < 1e-12);
        assert_eq!(r.samples, 31 - 1);
        // spread ≈ 1°, so σ_A = √(1² + 1²).
        assert!((v.sigma_deg[2] - (v.spread_deg[2].hypot(1.0))).abs() < 1e-12);
        assert!(r.flags.is_empty(), "{:?}", r.flags);
    }

    #[test]
    fn the_spread_correlation_covers_the_spread_not_the_floor() {
        // Roll and pitch move together within the window (sample correlation 1) with a spread of s;
        // the floor f is the compass' slowly varying error, independent per axis. The correlation of
        // the whole σ is then s²/(s² + f²), not 1.
        let samples: Vec<CompassSample> = (0..30)
            .map(|k| {
                let d = if k % 2 == 0 { 0.2 } else { -0.2 };
                sample(k as f64 / 30.0, 1.0 + d, -2.0 + d, 10.0)
            })
            .collect();
        let s = Settings {
            warmup_s: 0.0,
            ..Settings::default()
        };
        let v = estimate(&samples, at(0.5), Some(at(0.0)), &s)
            .value
            .expect("attitude");
        let r = v.correlation.expect("correlation");
        let spread = v.spread_deg[0];
        assert!(
            (spread - v.spread_deg[1]).abs() < 1e-12,
            "{:?}",
            v.spread_deg
        );
        let expected = spread * spread / (spread * spread + 0.5 * 0.5);
        assert!(
            (r[0] - expected).abs() < 1e-9,
            "{} against {expected}",
            r[0]
        );
        assert!((v.sigma_deg[0] - spread.hypot(0.5)).abs() < 1e-12);
        // A constant azimuth has no spread and so no correlation with anything.
        assert_eq!([r[1], r[2]], [0.0, 0.0]);
    }

    #[test]
    fn sparse_missing_warmup_and_moving() {
        let s = Settings::default();
        let few = vec![sample(0.0, 0.0, 0.0, 10.0), sample(0.1, 0.0, 0.0, 10.0)];
        let r = estimate(&few, at(0.05), Some(at(-4000.0)), &s);
        assert!(r.flags.contains(&"attitude_sparse"));
        assert_eq!(r.value.expect("v").sigma_deg, [1.0, 1.0, 2.0]);
        let r = estimate(&few, at(100.0), None, &s);
        assert_eq!(r.flags, vec!["no_attitude"]);
        let r = estimate(&few, at(0.05), Some(at(0.0)), &s);
        assert!(r.flags.contains(&"warmup"));
        let v = r.value.expect("v");
        assert!((v.sigma_deg[0] - 1.0f64.hypot(0.4)).abs() < 1e-12);
        let turning: Vec<CompassSample> = (0..30)
            .map(|k| sample(k as f64 / 30.0, 0.0, 0.0, 10.0 * k as f64))
            .collect();
        let r = estimate(&turning, at(0.5), None, &s);
        assert!(r.flags.contains(&"moving"));
    }

    #[test]
    fn interpolation_across_north() {
        // Azimuth turning 1°/s through 0/360: interpolation unwraps it.
        let samples: Vec<CompassSample> = (0..10)
            .map(|k| {
                sample(
                    k as f64 * 0.1,
                    0.0,
                    0.0,
                    wrap_360(359.7 + 1.0 * k as f64 * 0.1),
                )
            })
            .collect();
        let s = Settings {
            method: Method::Interpolate,
            ..Settings::default()
        };
        let v = estimate(&samples, at(0.45), None, &s).value.expect("v");
        assert!(
            wrap_180(v.azimuth_deg - 0.15).abs() < 1e-9,
            "{}",
            v.azimuth_deg
        );
    }
}
