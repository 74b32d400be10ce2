//! Magnetic declination D, east positive (postprocess.md §4.7, attitude.md §6): the World Magnetic
//! Model (`world_magnetic_model` crate, 2020–2029) at a position and UTC date. Outside the model is an
//! error, never a silent zero; the caller says which setting replaces it.

use world_magnetic_model::GeomagneticField;
use world_magnetic_model::time::{Date, Month};
use world_magnetic_model::uom::si::angle::degree;
use world_magnetic_model::uom::si::f32::{Angle, Length};
use world_magnetic_model::uom::si::length::meter;

/// D with its σ and the WMM warning zone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Declination {
    pub(crate) deg: f64,
    pub(crate) sigma_deg: f64,
    /// `BlackoutZone` (H < 2000 nT) or `CautionZone` (H < 6000 nT): flag `declination_warning`.
    pub(crate) warning: bool,
}

/// Why the WMM gave no declination.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum DeclinationError {
    #[error(
        "survey date {0:04}-{1:02}-{2:02} is outside the World Magnetic Model (2020-01-01 … 2029-12-31)"
    )]
    OutsideModel(i32, u32, u32),
    #[error("declination at {lat_deg}°, {lon_deg}°, {h_m} m: {what}")]
    Model {
        lat_deg: f64,
        lon_deg: f64,
        h_m: f64,
        what: String,
    },
}

/// The WMM at (lat, lon [deg], h [m]) on a UTC date (year, month, day): the one wrapper of the
/// `world_magnetic_model` crate, for post-processing and the simulator alike.
pub(crate) fn wmm(
    lat_deg: f64,
    lon_deg: f64,
    h_m: f64,
    date: (i32, u32, u32),
) -> Result<Declination, DeclinationError> {
    let (y, m, d) = date;
    let outside = || DeclinationError::OutsideModel(y, m, d);
    let month = u8::try_from(m)
        .ok()
        .and_then(|m| Month::try_from(m).ok())
        .ok_or_else(outside)?;
    let day = u8::try_from(d).map_err(|_| outside())?;
    let date = Date::from_calendar_date(y, month, day).map_err(|_| outside())?;
    // The crate takes longitudes in −180…180 only (attitude.md §6).
    let lon = (lon_deg + 180.0).rem_euclid(360.0) - 180.0;
    let field = GeomagneticField::new(
        Length::new::<meter>(h_m as f32),
        Angle::new::<degree>(lat_deg as f32),
        Angle::new::<degree>(lon as f32),
        date,
    )
    .map_err(|e| match e {
        world_magnetic_model::Error::DateOutsideOfValidityRange { .. } => outside(),
        other => DeclinationError::Model {
            lat_deg,
            lon_deg,
            h_m,
            // The crate's own words (its Display), never its Debug dump.
            what: other.to_string(),
        },
    })?;
    Ok(Declination {
        deg: f64::from(field.declination().get::<degree>()),
        sigma_deg: f64::from(field.declination_uncertainty().get::<degree>()),
        warning: field.declination_warning().is_some(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calgary_2026() {
        // postprocess.md §7.3: Calgary (51.08°, −114.13°, 1.1 km) on 2026-06-01 gives D = 13.359°.
        let d = wmm(51.08, -114.13, 1100.0, (2026, 6, 1)).expect("wmm");
        assert!((d.deg - 13.359).abs() <= 0.01, "{}", d.deg);
        assert!((d.sigma_deg - 0.422).abs() <= 0.01);
        assert!(!d.warning);
        // Magnetic 100° becomes true 113.359°.
        assert!((100.0 + d.deg - 113.359).abs() <= 0.01);
        // Longitude 240 is normalised to −120 (attitude.md §6, WMM2025 test value 68.7754°).
        let s = wmm(-80.0, 240.0, 0.0, (2025, 1, 1)).expect("wmm");
        assert!((s.deg - 68.7754).abs() <= 0.01);
        assert!(
            wmm(89.0, -121.0, 28_000.0, (2025, 1, 1))
                .expect("wmm")
                .warning
        );
    }

    #[test]
    fn outside_the_model_is_an_error_naming_the_date() {
        let e = wmm(51.08, -114.13, 1100.0, (2001, 6, 1)).expect_err("2001");
        assert_eq!(e, DeclinationError::OutsideModel(2001, 6, 1));
        assert_eq!(
            e.to_string(),
            "survey date 2001-06-01 is outside the World Magnetic Model (2020-01-01 … 2029-12-31)"
        );
    }
}
