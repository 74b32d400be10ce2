//! GPS time as integer nanoseconds since the GPS epoch (postprocess.md §2: "GPS week plus integer ns of
//! week, exact at the 10 ns mark resolution; fits use f64 seconds relative to t").

use std::fmt;

use crate::record::time::{GPS_EPOCH_UNIX_S, SECONDS_PER_WEEK, civil_from_days, days_from_civil};

const NS: i64 = 1_000_000_000;
const WEEK_NS: i64 = SECONDS_PER_WEEK * NS;

/// An instant in GPS time, nanoseconds since 1980-01-06T00:00:00 GPST.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct GpsTime(pub i64);

impl GpsTime {
    /// From week and seconds of week; `None` when the seconds are not finite or out of range.
    pub fn from_week_seconds(week: u32, seconds: f64) -> Option<GpsTime> {
        if !seconds.is_finite() || seconds.abs() > 1e12 {
            return None;
        }
        Some(GpsTime(
            i64::from(week) * WEEK_NS + (seconds * 1e9).round() as i64,
        ))
    }

    /// From seconds since the GPS epoch.
    pub fn from_seconds(seconds: f64) -> Option<GpsTime> {
        if !seconds.is_finite() || seconds.abs() > 1e12 {
            return None;
        }
        Some(GpsTime((seconds * 1e9).round() as i64))
    }

    /// From a UTC civil time and the leap seconds GPS − UTC in force (postprocess.md §1.1).
    pub fn from_utc(
        year: i32,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: f64,
        leap_s: i64,
    ) -> Option<GpsTime> {
        if !(1..=12).contains(&month)
            || !(1..=31).contains(&day)
            || hour > 23
            || minute > 59
            || !(0.0..61.0).contains(&second)
        {
            return None;
        }
        let unix_s = days_from_civil(year, month, day) * 86_400
            + i64::from(hour) * 3600
            + i64::from(minute) * 60;
        let gps_whole = unix_s - GPS_EPOCH_UNIX_S + leap_s;
        Some(GpsTime(gps_whole * NS + (second * 1e9).round() as i64))
    }

    pub fn week(self) -> u32 {
        self.0.div_euclid(WEEK_NS).clamp(0, i64::from(u32::MAX)) as u32
    }

    /// Seconds of week.
    pub fn tow(self) -> f64 {
        self.0.rem_euclid(WEEK_NS) as f64 * 1e-9
    }

    /// Nanoseconds of week.
    pub fn tow_ns(self) -> i64 {
        self.0.rem_euclid(WEEK_NS)
    }

    /// `self − other` in seconds.
    pub fn seconds_since(self, other: GpsTime) -> f64 {
        (self.0 - other.0) as f64 * 1e-9
    }

    pub fn add_seconds(self, seconds: f64) -> GpsTime {
        GpsTime(self.0 + (seconds * 1e9).round() as i64)
    }

    /// The UTC civil date for leap seconds `leap_s` (UTC = GPS − leap).
    pub fn utc_date(self, leap_s: i64) -> (i32, u32, u32) {
        let unix_s = self.0.div_euclid(NS) + GPS_EPOCH_UNIX_S - leap_s;
        civil_from_days(unix_s.div_euclid(86_400))
    }

    /// ISO 8601 UTC, millisecond resolution, for reports.
    pub fn utc_iso(self, leap_s: i64) -> String {
        let unix_ns = self.0 + (GPS_EPOCH_UNIX_S - leap_s) * NS;
        let days = unix_ns.div_euclid(86_400 * NS);
        let (y, m, d) = civil_from_days(days);
        let in_day = unix_ns.rem_euclid(86_400 * NS);
        let ms = in_day / 1_000_000;
        format!(
            "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{:03}Z",
            ms / 3_600_000,
            ms / 60_000 % 60,
            ms / 1000 % 60,
            ms % 1000
        )
    }
}

impl fmt::Display for GpsTime {
    /// `week tow` with 9 decimals, the form of exposures.csv (postprocess.md §5.1).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ns = self.tow_ns();
        write!(f, "{} {}.{:09}", self.week(), ns / NS, ns % NS)
    }
}

/// Seconds of week with exactly 9 decimals, from integer nanoseconds (no float rounding).
pub fn tow_9(t: GpsTime) -> String {
    let ns = t.tow_ns();
    format!("{}.{:09}", ns / NS, ns % NS)
}

/// The GPS event time of a mark: receiver seconds − clock offset (postprocess.md §2; NovAtel MARKxTIME
/// "GPS reference time = receiver time − offset"). Both terms are rounded to ns separately, which is
/// exact at the 10 ns mark resolution.
pub fn mark_event_time(
    receiver_week: u32,
    receiver_seconds: f64,
    clock_offset_s: f64,
) -> Option<GpsTime> {
    let t = GpsTime::from_week_seconds(receiver_week, receiver_seconds)?;
    if !clock_offset_s.is_finite() {
        return None;
    }
    Some(GpsTime(t.0 - (clock_offset_s * 1e9).round() as i64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mark_time_example_of_postprocess_md_7_5() {
        // §7.5: receiver seconds 422621.0000005, offset −1.398163614e−08 s → GPS 422621.0000005140 s.
        let t = mark_event_time(2398, 422_621.000_000_5, -1.398_163_614e-8).expect("time");
        assert_eq!(t.tow_ns(), 422_621_000_000_514);
        assert_eq!(tow_9(t), "422621.000000514");
    }

    #[test]
    fn utc_round_trip_and_display() {
        // recording.md §1.3: week 2398, 412 345 s ↔ 2025-12-25T18:32:07Z with 18 leap seconds.
        let t = GpsTime::from_week_seconds(2398, 412_345.0).expect("t");
        assert_eq!(t.utc_iso(18), "2025-12-25T18:32:07.000Z");
        assert_eq!(GpsTime::from_utc(2025, 12, 25, 18, 32, 7.0, 18), Some(t));
        assert_eq!(t.utc_date(18), (2025, 12, 25));
        assert_eq!(t.to_string(), "2398 412345.000000000");
        assert_eq!(t.add_seconds(1.5).seconds_since(t), 1.5);
    }
}
