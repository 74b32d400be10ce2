//! Magnetic declination of the scenario: the World Magnetic Model (`geodesy::declination`) at the site
//! and the survey date (attitude.md §6), or a fixed value. The compass records carry magnetic
//! azimuth = true − D.

use super::clock::{GpsSeconds, week_seconds};
use super::scenario::Scenario;
use crate::geodesy::declination::wmm;
use crate::geodesy::gpstime::{GPS_EPOCH_UNIX_S, civil_from_days};

/// The scenario's site and date are outside the World Magnetic Model; the message says which setting replaces it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct DeclinationUnavailable(pub String);

/// (D, σ_D) in degrees, east positive, at the GPS time `t`.
pub(crate) fn declination(
    s: &Scenario,
    t: GpsSeconds,
) -> Result<(f64, f64), DeclinationUnavailable> {
    if s.declination.source == "fixed" {
        return Ok((s.declination.deg, 0.0));
    }
    let (week, seconds) = week_seconds(t);
    let unix = GPS_EPOCH_UNIX_S + i64::from(week) * 604_800 + seconds as i64 - s.time.leap_seconds;
    let (y, m, d) = civil_from_days(unix.div_euclid(86_400));
    let field = wmm(s.site.lat_deg, s.site.lon_deg, s.site.h_m, (y, m, d)).map_err(|e| {
        DeclinationUnavailable(format!(
            "{e} at {}°, {}°; set [declination] source = \"fixed\" and deg = …",
            s.site.lat_deg, s.site.lon_deg
        ))
    })?;
    Ok((field.deg, field.sigma_deg))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calgary_2026_matches_attitude_md() {
        // attitude.md §6: 2026-06-01, 1.1 km, 51.08, −114.13 → 13.3590° (σ 0.422).
        let s = Scenario::demo().expect("demo");
        let (d, sd) = declination(&s, crate::sim::survey::gps_time(2421, 147_600.0)).expect("wmm");
        assert!((d - 13.359).abs() < 0.01, "{d}");
        assert!((sd - 0.422).abs() < 0.01, "{sd}");
    }

    #[test]
    fn outside_the_model_is_an_error() {
        let mut s = Scenario::demo().expect("demo");
        s.time.gps_week = 1100; // 2001
        let err = declination(&s, crate::sim::survey::gps_time(1100, 0.0)).expect_err("2001");
        assert!(err.to_string().contains("2001-"), "{err}");
        s.declination.source = "fixed".into();
        s.declination.deg = 17.5;
        assert_eq!(declination(&s, 0.0), Ok((17.5, 0.0)));
    }
}
