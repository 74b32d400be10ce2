//! RINEX 3.04 GPS navigation file (RINEX 3.04 §5.2 and Table A8): the broadcast ephemerides the
//! simulator used, and the Klobuchar coefficients in the header (`IONOSPHERIC CORR` GPSA/GPSB).

use std::fmt::Write;

use super::atmosphere::KLOBUCHAR;
use super::ephemeris::Ephemeris;
use super::rinex_obs::{calendar, header_line};

/// Fortran `D19.12` as RINEX writes it, e.g. ` 1.234567890123E-04` (19 columns, 13 significant
/// digits: enough for every broadcast quantity, whose LSBs are coarser).
pub(crate) fn d19(x: f64) -> String {
    let text = format!("{:.12E}", x);
    let (mantissa, exponent) = text.split_once('E').unwrap_or((&text, "0"));
    let exp: i32 = exponent.parse().unwrap_or(0);
    let sign = if exp < 0 { '-' } else { '+' };
    format!("{mantissa:>15}E{sign}{:02}", exp.abs())
}

/// `D12.4` of the ionospheric header line.
fn d12(x: f64) -> String {
    let text = format!("{:.4E}", x);
    let (mantissa, exponent) = text.split_once('E').unwrap_or((&text, "0"));
    let exp: i32 = exponent.parse().unwrap_or(0);
    let sign = if exp < 0 { '-' } else { '+' };
    format!("{mantissa:>8}E{sign}{:02}", exp.abs())
}

/// The whole file.
pub(crate) fn write(ephs: &[Ephemeris], leap_seconds: i64, program: &str) -> String {
    let mut out = String::new();
    header_line(
        &mut out,
        &format!(
            "{:>9}{:11}{:<20}{:<20}",
            "3.04", "", "N: GNSS NAV DATA", "G: GPS"
        ),
        "RINEX VERSION / TYPE",
    );
    header_line(
        &mut out,
        &format!("{:<20}{:<20}{:<20}", program, "packmap", ""),
        "PGM / RUN BY / DATE",
    );
    for (name, coeffs) in [("GPSA", &KLOBUCHAR[..4]), ("GPSB", &KLOBUCHAR[4..])] {
        let values: String = coeffs.iter().map(|&c| d12(c)).collect();
        header_line(&mut out, &format!("{name} {values}"), "IONOSPHERIC CORR");
    }
    header_line(&mut out, &format!("{leap_seconds:6}"), "LEAP SECONDS");
    header_line(&mut out, "", "END OF HEADER");
    for e in ephs {
        let toc = f64::from(e.week) * 604_800.0 + e.toc_s;
        let (y, mo, d, hh, mi, s) = calendar(toc);
        let _ = writeln!(
            out,
            "G{:02} {y:4} {mo:02} {d:02} {hh:02} {mi:02} {:02}{}{}{}",
            e.prn,
            s.round() as u32,
            d19(e.af0),
            d19(e.af1),
            d19(e.af2)
        );
        let transmission = (e.toe_s - 7200.0).max(0.0);
        let rows: [[f64; 4]; 7] = [
            [f64::from(e.iode), e.crs, e.delta_n, e.m0],
            [e.cuc, e.eccentricity, e.cus, e.sqrt_a],
            [e.toe_s, e.cic, e.omega0, e.cis],
            [e.i0, e.crc, e.omega, e.omega_dot],
            // Codes on L2 = 1 (P), the full GPS week, L2 P data flag 0.
            [e.idot, 1.0, f64::from(e.week), 0.0],
            [e.ura_m, f64::from(e.health), e.tgd_s, f64::from(e.iodc)],
            [transmission, 4.0, 0.0, 0.0],
        ];
        for (i, row) in rows.iter().enumerate() {
            let n = if i == 6 { 2 } else { 4 };
            let fields: String = row[..n].iter().map(|&v| d19(v)).collect();
            let _ = writeln!(out, "    {fields}");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_exponent_forms() {
        assert_eq!(d19(-1.234567890123e-4), "-1.234567890123E-04");
        assert_eq!(d19(5153.7), " 5.153700000000E+03");
        assert_eq!(d19(0.0).len(), 19);
        assert_eq!(d12(0.1118e-07), "  1.1180E-08");
    }
}
