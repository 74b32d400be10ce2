//! The simulator's clock: GPS time as seconds since the GPS epoch, and its (week, seconds of week).
//! The survey, the receiver, the files and the declination all read it.

/// The simulator's clock: seconds since the GPS epoch as f64 (~0.2 µs resolution at current epochs,
/// finer than any simulated error). Recorded data use the exact `geodesy::gpstime::GpsTime`.
pub(crate) type GpsSeconds = f64;

pub(crate) fn gps_time(week: u32, seconds: f64) -> GpsSeconds {
    f64::from(week) * 604_800.0 + seconds
}

/// (week, seconds of week) of a GPS time.
pub fn week_seconds(t: GpsSeconds) -> (u32, f64) {
    let week = (t / 604_800.0).floor();
    (week as u32, t - week * 604_800.0)
}
