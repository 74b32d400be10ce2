//! RINEX 3.04 observation files (IGS/RTCM, "RINEX The Receiver Independent Exchange Format Version
//! 3.04", 2018, §5.1 and Tables A1–A3): GPS only, observation types C1C L1C D1C S1C C2W L2W D2W S2W
//! (L2 P(Y) semi-codeless, as a NovAtel OEM tracks it: RANGECMP signal type 9, novatel.md §2.6).
//! Times are GPS time; phases in cycles with the LLI bit 0 set after a loss of lock.

use std::fmt::Write;

use nalgebra::Vector3;

use super::observe::Epoch;
use crate::geodesy::gpstime::{civil_from_days, days_from_civil};

/// Header values of one receiver's file.
#[derive(Debug, Clone)]
pub(crate) struct ObsHeader {
    pub(crate) marker: String,
    pub(crate) receiver_type: String,
    pub(crate) antenna_type: String,
    /// Approximate marker position, ECEF m.
    pub(crate) approx_ecef: Vector3<f64>,
    /// Antenna reference point above the marker: height, east, north, m.
    pub(crate) antenna_delta_hen: [f64; 3],
    pub(crate) interval_s: f64,
    pub(crate) leap_seconds: i64,
}

/// (year, month, day, hour, minute, seconds) of a GPS time (s since 1980-01-06 00:00 GPS), in the GPS
/// time scale itself, as RINEX writes GPS-system epochs.
pub(crate) fn calendar(t_gps: f64) -> (i32, u32, u32, u32, u32, f64) {
    let days = (t_gps / 86_400.0).floor();
    let sod = t_gps - days * 86_400.0;
    let (y, m, d) = civil_from_days(days as i64 + days_from_civil(1980, 1, 6));
    let hour = (sod / 3600.0).floor();
    let minute = ((sod - hour * 3600.0) / 60.0).floor();
    (
        y,
        m,
        d,
        hour as u32,
        minute as u32,
        sod - hour * 3600.0 - minute * 60.0,
    )
}

/// A header line: content padded to 60 columns, then the label (RINEX §4, "header labels in
/// columns 61–80").
pub(crate) fn header_line(out: &mut String, content: &str, label: &str) {
    let _ = writeln!(out, "{content:<60}{label}");
}

/// RINEX 3 signal strength indicator from C/N0 (Table 7 of RINEX 3.04: 1 ≤ 12 dB-Hz … 9 ≥ 54).
fn ssi(cn0: f64) -> u8 {
    ((cn0 / 6.0).floor() as i64).clamp(1, 9) as u8
}

/// The whole file.
pub(crate) fn write(header: &ObsHeader, epochs: &[Epoch], program: &str) -> String {
    let mut out = String::new();
    header_line(
        &mut out,
        &format!(
            "{:>9}{:11}{:<20}{:<20}",
            "3.04", "", "OBSERVATION DATA", "G"
        ),
        "RINEX VERSION / TYPE",
    );
    header_line(
        &mut out,
        &format!("{:<20}{:<20}{:<20}", program, "packmap", ""),
        "PGM / RUN BY / DATE",
    );
    header_line(&mut out, &header.marker, "MARKER NAME");
    header_line(&mut out, "GEODETIC", "MARKER TYPE");
    header_line(
        &mut out,
        &format!("{:<20}{:<40}", "packmap", "simulation"),
        "OBSERVER / AGENCY",
    );
    header_line(
        &mut out,
        &format!("{:<20}{:<20}{:<20}", "SIM", header.receiver_type, "1"),
        "REC # / TYPE / VERS",
    );
    header_line(
        &mut out,
        &format!("{:<20}{:<20}", "SIM", header.antenna_type),
        "ANT # / TYPE",
    );
    let p = header.approx_ecef;
    header_line(
        &mut out,
        &format!("{:14.4}{:14.4}{:14.4}", p.x, p.y, p.z),
        "APPROX POSITION XYZ",
    );
    let [h, e, n] = header.antenna_delta_hen;
    header_line(
        &mut out,
        &format!("{h:14.4}{e:14.4}{n:14.4}"),
        "ANTENNA: DELTA H/E/N",
    );
    header_line(
        &mut out,
        "G    8 C1C L1C D1C S1C C2W L2W D2W S2W",
        "SYS / # / OBS TYPES",
    );
    header_line(&mut out, &format!("{:10.3}", header.interval_s), "INTERVAL");
    if let (Some(first), Some(last)) = (epochs.first(), epochs.last()) {
        for (t, label) in [
            (first.time, "TIME OF FIRST OBS"),
            (last.time, "TIME OF LAST OBS"),
        ] {
            let (y, mo, d, hh, mi, s) = calendar(t);
            header_line(
                &mut out,
                &format!("{y:6}{mo:6}{d:6}{hh:6}{mi:6}{s:13.7}{:5}{}", "", "GPS"),
                label,
            );
        }
    }
    header_line(&mut out, "G L1C", "SYS / PHASE SHIFT");
    header_line(&mut out, "G L2W", "SYS / PHASE SHIFT");
    header_line(
        &mut out,
        &format!("{:6}", header.leap_seconds),
        "LEAP SECONDS",
    );
    header_line(&mut out, "", "END OF HEADER");
    for epoch in epochs {
        let (y, mo, d, hh, mi, s) = calendar(epoch.time);
        let _ = writeln!(
            out,
            "> {y:4} {mo:02} {d:02} {hh:02} {mi:02}{s:11.7}  0{:3}",
            epoch.satellites.len()
        );
        for sat in &epoch.satellites {
            let _ = write!(out, "G{:02}", sat.prn);
            let lli = if sat.slip { '1' } else { ' ' };
            for f in 0..2 {
                let q = ssi(sat.cn0_dbhz[f]);
                let _ = write!(
                    out,
                    "{:14.3}  {:14.3}{lli}{q}{:14.3}  {:14.3}  ",
                    sat.code_m[f], sat.phase_cycles[f], sat.doppler_hz[f], sat.cn0_dbhz[f]
                );
            }
            // Trailing blanks of the last field are allowed but not needed.
            let trimmed = out.trim_end_matches(' ').len();
            out.truncate(trimmed);
            out.push('\n');
        }
    }
    out
}
