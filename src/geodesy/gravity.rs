//! Local normal gravity for the six-position calibration (attitude.md §4): the WGS-84 Somigliana
//! formula, minus 3.086e−6 m/s² per metre of height (the free-air gradient). A wrong g biases every
//! scale factor one for one (9.806 65 instead of 9.8116 at 51° N is ≈ 500 ppm), so the CLI asks for the
//! place or an explicit value.

/// WGS-84 normal gravity at the equator, m/s².
const GAMMA_EQUATOR: f64 = 9.780_325_335_9;
/// Somigliana's constant k = (b·γ_p)/(a·γ_e) − 1 for WGS-84.
const SOMIGLIANA_K: f64 = 0.001_931_852_652_41;
/// First eccentricity squared of WGS-84.
const E2: f64 = 0.006_694_379_990_14;
/// Free-air gradient, m/s² per metre.
const FREE_AIR: f64 = 3.086e-6;

/// Standard gravity g₀: the value of the unit "g" the compass reports in (not a local value).
pub(crate) const STANDARD_GRAVITY: f64 = 9.806_65;

/// Normal gravity at geodetic latitude `lat_deg` and ellipsoidal height `h_m`, m/s².
pub(crate) fn normal_gravity(lat_deg: f64, h_m: f64) -> f64 {
    let s2 = lat_deg.to_radians().sin().powi(2);
    GAMMA_EQUATOR * (1.0 + SOMIGLIANA_K * s2) / (1.0 - E2 * s2).sqrt() - FREE_AIR * h_m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn somigliana_values() {
        // WGS-84 normal gravity: 9.780 325 3 at the equator, 9.832 184 9 at the poles.
        assert!((normal_gravity(0.0, 0.0) - 9.780_325_3).abs() < 1e-7);
        assert!((normal_gravity(90.0, 0.0) - 9.832_184_9).abs() < 1e-7);
        // 45°: 9.806 197 8 (the familiar "≈ 9.806" of mid latitudes).
        assert!((normal_gravity(45.0, 0.0) - 9.806_197_8).abs() < 1e-7);
        // Calgary, 51.08° N, 1100 m: the height term is −3.39 mGal·1000.
        let g = normal_gravity(51.08, 1100.0);
        assert!((normal_gravity(51.08, 0.0) - g - 3.3946e-3).abs() < 1e-9);
        assert!((g - 9.808_267_6).abs() < 1e-7, "{g}");
    }
}
