//! Propagation delays, each the model RTKLIB itself applies, so that a simulated delay and the
//! solver's model agree where they should (single-point positioning) and cancel where RTK
//! differences them:
//! - troposphere: Saastamoinen with the standard atmosphere and 70 % humidity, mapped by 1/cos z
//!   (Saastamoinen 1972; RTKLIB `tropmodel`, rtkcmn.c, `REL_HUMI` 0.7);
//! - ionosphere: Klobuchar's broadcast model (IS-GPS-200 §20.3.3.5.2.5, Figure 20-4; RTKLIB
//!   `ionmodel`) with RTKLIB's default coefficients, written into the navigation file's header.

use std::f64::consts::PI;

use super::C;

/// Klobuchar α0..α3, β0..β3 (RTKLIB `ion_default`, 2004/1/1): the coefficients broadcast in the
/// simulated navigation message.
pub(crate) const KLOBUCHAR: [f64; 8] = [
    0.1118e-07,
    -0.7451e-08,
    -0.5961e-07,
    0.1192e-06,
    0.1167e+06,
    -0.2294e+06,
    -0.1311e+06,
    0.1049e+07,
];

/// Relative humidity of RTKLIB's troposphere model.
const HUMIDITY: f64 = 0.7;

/// Zenith-mapped Saastamoinen delay, m, at geodetic latitude `lat` (rad), ellipsoidal height `h_m`,
/// for a satellite at elevation `el` (rad). Positive: it lengthens code and phase alike.
pub(crate) fn troposphere_m(lat: f64, h_m: f64, el: f64) -> f64 {
    if !(-100.0..=1e4).contains(&h_m) || el <= 0.0 {
        return 0.0;
    }
    let h = h_m.max(0.0);
    let pressure_hpa = 1013.25 * (1.0 - 2.2557e-5 * h).powf(5.2568);
    let temp_k = 15.0 - 6.5e-3 * h + 273.16;
    let e_hpa = 6.108 * HUMIDITY * ((17.15 * temp_k - 4684.0) / (temp_k - 38.45)).exp();
    let cos_z = (PI / 2.0 - el).cos();
    let hydrostatic =
        0.002_276_8 * pressure_hpa / (1.0 - 0.002_66 * (2.0 * lat).cos() - 0.000_28 * h / 1e3);
    let wet = 0.002_277 * (1255.0 / temp_k + 0.05) * e_hpa;
    (hydrostatic + wet) / cos_z
}

/// Klobuchar L1 group delay, m, at `lat`, `lon` (rad) for azimuth `az` and elevation `el` (rad) at GPS
/// seconds of week `tow`. Code is delayed by it, carrier phase advanced by it; on L2 both scale by
/// (f1/f2)² (first-order dispersion, IS-GPS-200 §20.3.3.3.3.3).
pub(crate) fn klobuchar_l1_m(lat: f64, lon: f64, az: f64, el: f64, tow: f64) -> f64 {
    let ion = &KLOBUCHAR;
    if el <= 0.0 {
        return 0.0;
    }
    // Earth-centred angle and the ionospheric pierce point, semicircles.
    let psi = 0.0137 / (el / PI + 0.11) - 0.022;
    let phi_i = (lat / PI + psi * az.cos()).clamp(-0.416, 0.416);
    let lam_i = lon / PI + psi * az.sin() / (phi_i * PI).cos();
    let phi_m = phi_i + 0.064 * ((lam_i - 1.617) * PI).cos();
    let local = (43_200.0 * lam_i + tow).rem_euclid(86_400.0);
    let slant = 1.0 + 16.0 * (0.53 - el / PI).powi(3);
    let amp = (ion[0] + phi_m * (ion[1] + phi_m * (ion[2] + phi_m * ion[3]))).max(0.0);
    let per = (ion[4] + phi_m * (ion[5] + phi_m * (ion[6] + phi_m * ion[7]))).max(72_000.0);
    let x = 2.0 * PI * (local - 50_400.0) / per;
    let delay_s = if x.abs() < 1.57 {
        5e-9 + amp * (1.0 + x * x * (-0.5 + x * x / 24.0))
    } else {
        5e-9
    };
    C * slant * delay_s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zenith_troposphere_is_the_textbook_2_4_m_at_sea_level() {
        // Standard atmosphere at sea level, 45°: hydrostatic 2.3 m + wet ≈ 0.1–0.2 m.
        let z = troposphere_m(45f64.to_radians(), 0.0, PI / 2.0);
        assert!((2.3..2.6).contains(&z), "{z}");
        // 1/cos z mapping: twice at 30° elevation.
        let low = troposphere_m(45f64.to_radians(), 0.0, 30f64.to_radians());
        assert!((low / z - 2.0).abs() < 1e-12);
        // Thinner air higher up.
        assert!(troposphere_m(45f64.to_radians(), 2000.0, PI / 2.0) < z * 0.8);
    }

    #[test]
    fn klobuchar_has_its_night_floor_and_day_peak() {
        let (lat, lon) = (51f64.to_radians(), -114f64.to_radians());
        // Local night at the pierce point: the 5 ns floor times the slant factor.
        let night_tow = (2.0 * 3600.0 - 43_200.0 * lon / PI).rem_euclid(86_400.0);
        let night = klobuchar_l1_m(lat, lon, 0.0, PI / 2.0, night_tow);
        let slant = 1.0 + 16.0 * (0.53f64 - 0.5).powi(3);
        assert!((night - C * 5e-9 * slant).abs() < 0.05, "{night}");
        // Local 14:00 is the peak: larger than night, and larger still at low elevation.
        let day_tow = (14.0 * 3600.0 - 43_200.0 * lon / PI).rem_euclid(86_400.0);
        let day = klobuchar_l1_m(lat, lon, 0.0, PI / 2.0, day_tow);
        assert!(day > night * 1.5, "{day} vs {night}");
        assert!(klobuchar_l1_m(lat, lon, 0.0, 15f64.to_radians(), day_tow) > 2.0 * day);
    }
}
