//! The orbit and clock code against a real receiver: the OEMV capture `oemv_200911218.gps`
//! (novatel.md §7) carries RAWEPHEM, RANGECMP and BESTPOS. Each L1 C/A pseudorange, less the range
//! from the receiver's own BESTPOS to the satellite by [`transmit_position`], the satellite clock,
//! T_GD and the two delay models, leaves the receiver clock plus metre-level errors (BESTPOS's own
//! error, the broadcast orbit and clock, the default Klobuchar coefficients of that day).

use std::collections::BTreeMap;
use std::path::PathBuf;

use nalgebra::Vector3;
use packmap_drivers::novatel::logs::rawephem::SubframeEphemeris;
use packmap_drivers::novatel::message::Body;

use super::C;
use super::atmosphere::{klobuchar_l1_m, troposphere_m};
use super::ephemeris::Ephemeris;
use super::observe::transmit_position;
use crate::decode::{Decoder, Item};
use crate::geodesy::{Geodetic, ecef_to_enu_rotation, ecef_to_geodetic, geodetic_to_ecef};

/// From RAWEPHEM subframes 1–3 (novatel.md §2.7). The subframes carry the week modulo 1024; the
/// header's full `reference_week` resolves it.
fn from_subframes(prn: u32, reference_week: u32, s: &SubframeEphemeris) -> Ephemeris {
    let mut week = reference_week - reference_week % 1024 + s.week_mod_1024;
    if week + 512 < reference_week {
        week += 1024;
    } else if week > reference_week + 512 {
        week -= 1024;
    }
    Ephemeris {
        prn: prn as u8,
        week,
        toe_s: s.toe_s,
        toc_s: s.toc_s,
        sqrt_a: s.sqrt_a,
        eccentricity: s.eccentricity,
        i0: s.i0,
        omega0: s.omega0,
        omega: s.omega,
        m0: s.m0,
        delta_n: s.delta_n,
        idot: s.idot,
        omega_dot: s.omega_dot,
        cuc: s.cuc,
        cus: s.cus,
        crc: s.crc,
        crs: s.crs,
        cic: s.cic,
        cis: s.cis,
        af0: s.af0,
        af1: s.af1,
        af2: s.af2,
        tgd_s: s.tgd_s,
        iode: s.iode,
        iodc: s.iodc,
        health: s.health,
        ura_m: ura_metres(s.ura_index),
    }
}

/// URA index → nominal accuracy, m (IS-GPS-200 §20.3.3.3.1.3).
fn ura_metres(index: u32) -> f64 {
    const TABLE: [f64; 15] = [
        2.4, 3.4, 4.85, 6.85, 9.65, 13.65, 24.0, 48.0, 96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0,
        6144.0,
    ];
    TABLE.get(index as usize).copied().unwrap_or(6144.0)
}

fn capture() -> Option<Vec<u8>> {
    let dir = std::env::var_os("PACKMAP_DATA").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"),
        PathBuf::from,
    );
    let path = dir.join("novatel/oemv_200911218.gps");
    match std::fs::read(&path) {
        Ok(b) => Some(b),
        Err(_) if std::env::var("PACKMAP_REQUIRE_DATA").is_ok_and(|v| v == "1") => {
            panic!("{} missing and PACKMAP_REQUIRE_DATA=1", path.display())
        }
        Err(_) => {
            println!("skipping: {} not found (set PACKMAP_DATA)", path.display());
            None
        }
    }
}

/// (time, [(prn, L1 C/A pseudorange)]) of every RANGECMP with known time, ephemerides by PRN, and
/// the BESTPOS positions with their times.
type Decoded = (
    Vec<(f64, Vec<(u8, f64)>)>,
    BTreeMap<u8, Ephemeris>,
    Vec<(f64, Vector3<f64>)>,
);

fn decode(bytes: &[u8]) -> Decoded {
    let mut d = Decoder::new();
    d.push(bytes);
    d.finish();
    let (mut ranges, mut ephs, mut fixes) = (Vec::new(), BTreeMap::new(), Vec::new());
    while let Some(item) = d.next_item() {
        let Item::Message { message, .. } = item else {
            continue;
        };
        let Some(h) = message.header.long() else {
            continue;
        };
        let t = f64::from(h.week) * 604_800.0 + f64::from(h.milliseconds) / 1000.0;
        match &message.body {
            Body::RawEphem(r) => {
                if let Ok(s) = r.ephemeris() {
                    let e = from_subframes(r.prn, r.reference_week, &s);
                    ephs.insert(e.prn, e);
                }
            }
            Body::RangeCmp(rc) if h.is_time_known() => {
                let l1: Vec<(u8, f64)> = rc
                    .records
                    .iter()
                    .filter(|r| {
                        r.tracking_status.system() == 0 && r.tracking_status.signal_type() == 0
                    })
                    .map(|r| (r.prn, r.pseudorange_m()))
                    .collect();
                ranges.push((t, l1));
            }
            Body::BestPos(b) if h.is_time_known() => {
                let g = Geodetic {
                    lat_deg: b.latitude_deg,
                    lon_deg: b.longitude_deg,
                    h_m: b.height_msl_m + f64::from(b.undulation_m),
                };
                fixes.push((t, geodetic_to_ecef(g)));
            }
            _ => {}
        }
    }
    (ranges, ephs, fixes)
}

/// Pseudorange residuals of one epoch after removing their mean (the receiver clock), m.
fn residuals(
    t: f64,
    obs: &[(u8, f64)],
    ephs: &BTreeMap<u8, Ephemeris>,
    rx: &Vector3<f64>,
    sagnac: bool,
) -> Vec<f64> {
    let g = ecef_to_geodetic(rx);
    let (lat, lon) = (g.lat_deg.to_radians(), g.lon_deg.to_radians());
    let mut res = Vec::new();
    for &(prn, p) in obs {
        let Some(e) = ephs.get(&prn).filter(|e| e.valid_at(t)) else {
            continue;
        };
        let sat = if sagnac {
            transmit_position(e, t, rx)
        } else {
            e.position(t - (transmit_position(e, t, rx) - rx).norm() / C)
        };
        let rho = (sat - rx).norm();
        let enu = ecef_to_enu_rotation(g.lat_deg, g.lon_deg) * (sat - rx) / rho;
        let (el, az) = (enu.z.asin(), enu.x.atan2(enu.y));
        if el < 10f64.to_radians() {
            continue;
        }
        let model = rho - C * e.clock(t - rho / C)
            + C * e.tgd_s
            + troposphere_m(lat, g.h_m, el)
            + klobuchar_l1_m(lat, lon, az, el, t.rem_euclid(604_800.0));
        res.push(p - model);
    }
    let mean = res.iter().sum::<f64>() / res.len().max(1) as f64;
    res.iter().map(|r| r - mean).collect()
}

#[test]
fn broadcast_orbits_explain_a_real_receivers_pseudoranges() {
    let Some(bytes) = capture() else {
        return;
    };
    let (ranges, ephs, fixes) = decode(&bytes);
    assert!(ephs.len() >= 6, "{} ephemerides", ephs.len());
    let (mut with, mut without, mut epochs) = (Vec::new(), Vec::new(), 0);
    for (t, obs) in &ranges {
        let Some((_, rx)) = fixes
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
        else {
            continue;
        };
        let r = residuals(*t, obs, &ephs, rx, true);
        if r.len() < 5 {
            continue;
        }
        epochs += 1;
        with.extend(r);
        without.extend(residuals(*t, obs, &ephs, rx, false));
    }
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    println!(
        "{epochs} epochs, {} ranges: RMS {:.2} m with Earth rotation, {:.2} m without",
        with.len(),
        rms(&with),
        rms(&without)
    );
    assert!(epochs >= 10, "{epochs} epochs");
    assert!(rms(&with) < 3.0, "RMS {:.2} m", rms(&with));
    // Earth rotation during the ~70 ms of travel moves the satellite by up to ~30 m across the sky.
    assert!(
        rms(&without) > 2.0 * rms(&with),
        "{:.2} vs {:.2}",
        rms(&without),
        rms(&with)
    );
}
