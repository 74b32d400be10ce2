//! Spot values from the shared captures (novatel.md §2.6, §7) and a decode → encode identity over every
//! frame of every capture. Skips (and passes) when the data folder is absent.

use crate::codec_support::{
    ascii_frames, binary_frame_at, binary_frames, capture, frame, oem3_frames,
};
use packmap_drivers::novatel::enums::{
    ClockModelStatus, ComponentType, Datum, PortAddress, SolStatus, SolType, TimeStatus, UtcStatus,
};
use packmap_drivers::novatel::header::Header;
use packmap_drivers::novatel::message::{Body, Message, decode, encode};
use packmap_drivers::novatel::oem3::unwrap_week;

const CAPTURES: &[&str] = &[
    "oemv_200911218.gps",
    "oem3_20090410.gps",
    "oem7_bestutm_responses.gps",
    "oem7_time.gps",
    "oem7_rxstatus.gps",
    "oem7_bestpos.gps",
    "oem7_align.gps",
    "oem7_ins1.gps",
    "oem7_ins2.gps",
    "oem7_icom_bestpos_bestvel_psrdop2.gps",
];

fn close(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: {actual} vs {expected}"
    );
}

fn decode_at(data: &[u8], offset: usize) -> Message<'_> {
    decode(&frame(binary_frame_at(data, offset)))
        .unwrap_or_else(|e| panic!("frame at {offset}: {e}"))
}

fn long(m: &Message<'_>) -> packmap_drivers::novatel::header::LongHeader {
    match m.header {
        Header::Binary(h) => h,
        other => panic!("{other:?}"),
    }
}

#[test]
fn every_frame_of_every_capture_decodes_and_re_encodes_identically() {
    for name in CAPTURES {
        let Some(data) = capture(name) else { return };
        let mut count = 0;
        for (offset, bytes) in binary_frames(&data).into_iter().chain(oem3_frames(&data)) {
            let m = decode(&frame(bytes)).unwrap_or_else(|e| panic!("{name} @{offset}: {e}"));
            assert_eq!(
                encode(&m).unwrap(),
                bytes,
                "{name} @{offset} ({})",
                m.display_name()
            );
            count += 1;
        }
        for (offset, bytes) in ascii_frames(&data) {
            let m = decode(&frame(bytes)).unwrap_or_else(|e| panic!("{name} @{offset}: {e}"));
            // The shared ASCII lines end in a lone LF; the encoder writes CR LF.
            let encoded = encode(&m).unwrap();
            assert_eq!(
                encoded.strip_suffix(b"\r\n"),
                bytes.strip_suffix(b"\n"),
                "{name} @{offset}"
            );
            count += 1;
        }
        assert!(count > 0, "{name}: no frames found");
    }
}

#[test]
fn oemv_rangecmp_at_9501() {
    let Some(data) = capture("oemv_200911218.gps") else {
        return;
    };
    let m = decode_at(&data, 9501);
    assert_eq!(m.name(), Some("RANGECMP"));
    let Body::RangeCmp(r) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(r.records.len(), 30);
    let r0 = &r.records[0];
    assert_eq!(r0.tracking_status.0, 0x1810_9C04);
    assert_eq!(
        (
            r0.tracking_status.system(),
            r0.tracking_status.signal_type()
        ),
        (0, 0)
    );
    assert_eq!(r0.prn, 3);
    assert_eq!(r0.pseudorange_m(), 20_213_930.640_625);
    assert_eq!(r0.doppler_hz(), -1_140.226_562_5);
    assert_eq!(r0.adr_raw_cycles(), -5_561_636.511_718_75);
    let l1 = r0.tracking_status.gps_wavelength_m().unwrap();
    assert_eq!(r0.adr_cycles(l1), -106_224_932.511_718_75);
    assert_eq!(r0.cn0_dbhz(), 51.0);
    assert_eq!(r0.lock_time_s(), 14_247.375);
    assert_eq!((r0.pseudorange_sigma_index, r0.adr_sigma_index), (0, 2));
    assert_eq!(r0.pseudorange_sigma_m(), 0.050);
    let r1 = &r.records[1];
    assert_eq!(r1.tracking_status.0, 0x1130_9C0B);
    assert_eq!(r1.tracking_status.signal_type(), 9);
    assert_eq!(r1.prn, 3);
    assert_eq!(r1.pseudorange_m(), 20_213_929.546_875);
    assert_eq!(r1.doppler_hz(), -888.492_187_5);
    close(
        r0.doppler_hz() / r1.doppler_hz(),
        154.0 / 120.0,
        1e-3,
        "L1/L2 Doppler ratio",
    );
}

#[test]
fn oemv_bestpos_rawephem_and_counts() {
    let Some(data) = capture("oemv_200911218.gps") else {
        return;
    };
    let m = decode_at(&data, 10257);
    let h = long(&m);
    assert_eq!(
        (h.week, h.milliseconds, h.time_status),
        (1562, 515_220_000, TimeStatus::FINESTEERING)
    );
    assert_eq!(h.message_type, 0x02);
    let Body::BestPos(p) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(
        (p.solution_status, p.position_type, p.datum),
        (SolStatus::SOL_COMPUTED, SolType::WAAS, Datum(61))
    );
    close(p.latitude_deg, 35.872_994_184_87, 5e-12, "lat");
    close(p.longitude_deg, 138.389_661_697_73, 5e-12, "lon");
    close(p.height_msl_m, 964.6399, 5e-5, "hgt");
    close(f64::from(p.undulation_m), 39.2503, 5e-5, "und");
    close(f64::from(p.latitude_sigma_m), 1.5069, 5e-5, "σ lat");
    close(f64::from(p.longitude_sigma_m), 0.9191, 5e-5, "σ lon");
    close(f64::from(p.height_sigma_m), 2.1244, 5e-5, "σ hgt");
    assert_eq!(p.base_station_id.as_bytes(), b"129");
    assert_eq!(p.differential_age_s, 3.0);
    assert_eq!((p.sats_tracked, p.sats_in_solution), (16, 9));

    let m = decode_at(&data, 47085);
    assert_eq!(m.time_status(), Some(TimeStatus::SATTIME));
    let Body::RawEphem(e) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!((e.prn, e.reference_week, e.toe_s), (11, 1562, 518_400));
    assert_eq!(
        (e.subframe_id(0), e.subframe_id(1), e.subframe_id(2)),
        (Some(1), Some(2), Some(3))
    );

    // §7: BESTPOS 49 (3 × INSUFFICIENT_OBS/NONE at week 0, 46 × SOL_COMPUTED/WAAS), RANGECMP 46 × 30 obs,
    // RAWEPHEM 25; everything else raw but named.
    let (mut bestpos, mut week0, mut rangecmp, mut rawephem) = (Vec::new(), 0, 0, 0);
    for (_, bytes) in binary_frames(&data) {
        let m = decode(&frame(bytes)).unwrap();
        match &m.body {
            Body::BestPos(p) => {
                if long(&m).week == 0 {
                    assert!(!long(&m).is_time_known());
                    week0 += 1;
                    assert_eq!(
                        (p.solution_status, p.position_type),
                        (SolStatus::INSUFFICIENT_OBS, SolType::NONE)
                    );
                } else {
                    assert_eq!(
                        (p.solution_status, p.position_type),
                        (SolStatus::SOL_COMPUTED, SolType::WAAS)
                    );
                }
                bestpos.push(*p);
            }
            Body::RangeCmp(r) => {
                assert_eq!(r.records.len(), 30);
                rangecmp += 1;
            }
            Body::RawEphem(e) => {
                assert_eq!(
                    e.ephemeris().unwrap().toe_s,
                    f64::from(e.toe_s),
                    "PRN {}",
                    e.prn
                );
                rawephem += 1;
            }
            Body::Raw(_) => {
                let name = m.name().expect("every OEMV message is in the name table");
                assert!(
                    ["RAWWAASFRAME", "TRACKSTAT", "SATVIS", "GLOEPHEMERIS"].contains(&name),
                    "{name}"
                );
            }
            other => panic!("unexpected body {other:?}"),
        }
    }
    assert_eq!((bestpos.len(), week0, rangecmp, rawephem), (49, 3, 46, 25));
    let last = bestpos.last().unwrap();
    close(last.latitude_deg, 35.872_993_257_40, 5e-12, "last lat");
    close(last.longitude_deg, 138.389_660_374_51, 5e-12, "last lon");
    close(last.height_msl_m, 964.2825, 5e-5, "last hgt");
}

#[test]
fn oem3_rgeb_records() {
    let Some(data) = capture("oem3_20090410.gps") else {
        return;
    };
    let frames = oem3_frames(&data);
    assert_eq!(frames.first().map(|f| f.0), Some(7));
    let mut rgeb = Vec::new();
    for (offset, bytes) in &frames {
        let m = decode(&frame(bytes)).unwrap();
        if *offset == 926 {
            assert_eq!(m.name(), Some("REPB"));
        }
        let name = m.name();
        if let Body::Oem3Range(r) = m.body {
            assert_eq!(name, Some("RGEB"));
            rgeb.push(r);
        }
    }
    assert_eq!(rgeb.len(), 7);
    let seconds: Vec<f64> = rgeb.iter().map(|r| r.seconds).collect();
    assert_eq!(
        seconds,
        [
            487_391.5, 487_392.0, 487_393.0, 487_394.0, 487_395.0, 487_396.0, 487_397.0
        ]
    );
    let r = &rgeb[0];
    assert_eq!(
        (r.week, r.observations.len(), r.self_test_status),
        (502, 20, 0x010B_00FF)
    );
    assert_eq!(unwrap_week(r.week, 1530), 1526);
    let o0 = &r.observations[0];
    assert_eq!(
        (o0.prn, o0.tracking_status, o0.is_l2()),
        (31, 0x0008_2E04, false)
    );
    close(o0.pseudorange_m, 24_386_402.567_5, 5e-5, "psr L1");
    close(o0.adr_cycles, -128_151_446.375, 5e-4, "ADR L1");
    close(f64::from(o0.doppler_hz), -3511.056, 5e-4, "Doppler L1");
    close(f64::from(o0.cn0_dbhz), 42.97, 5e-3, "C/N0");
    close(f64::from(o0.lock_time_s), 24_472.74, 5e-3, "lock");
    let o1 = &r.observations[1];
    assert_eq!(
        (o1.prn, o1.tracking_status, o1.is_l2()),
        (31, 0x0058_2E0B, true)
    );
    close(o1.pseudorange_m, 24_386_401.053_3, 5e-5, "psr L2");
    close(f64::from(o1.doppler_hz), -2735.399, 5e-4, "Doppler L2");
    let m = decode(&frame(frames[0].1)).unwrap();
    assert_eq!(m.gps_time(), Some((502, 487_391.5)));
}

#[test]
fn oem7_time_frames() {
    let Some(data) = capture("oem7_time.gps") else {
        return;
    };
    let frames = binary_frames(&data);
    assert_eq!(frames.len(), 6);
    for (k, (_, bytes)) in frames.iter().enumerate() {
        let m = decode(&frame(bytes)).unwrap();
        let h = long(&m);
        assert_eq!(
            (h.port, h.week, h.milliseconds),
            (PortAddress::COM2, 2070, 241_084_000 + 1000 * k as u32)
        );
        let Body::Time(t) = m.body else { panic!() };
        if k == 0 {
            assert_eq!(
                (t.clock_status, t.utc_status),
                (ClockModelStatus::VALID, UtcStatus::VALID)
            );
            close(t.clock_offset_s, 1.080_863_2e-9, 5e-17, "offset");
            close(t.clock_offset_sigma_s, 1.134_029_0e-9, 5e-17, "σ offset");
            close(t.utc_offset_s, -18.000_000_002_406_345, 1e-14, "UTC offset");
            assert_eq!(
                (
                    t.utc_year,
                    t.utc_month,
                    t.utc_day,
                    t.utc_hour,
                    t.utc_minute,
                    t.utc_ms
                ),
                (2019, 9, 10, 18, 57, 46_000)
            );
        }
    }
}

#[test]
fn oem7_rxstatus_words() {
    let Some(data) = capture("oem7_rxstatus.gps") else {
        return;
    };
    let frames = binary_frames(&data);
    let ms: Vec<u32> = frames
        .iter()
        .map(|(_, b)| long(&decode(&frame(b)).unwrap()).milliseconds)
        .collect();
    assert_eq!(ms, [241_106_017, 241_108_019, 241_110_024]);
    for (_, bytes) in &frames {
        let m = decode(&frame(bytes)).unwrap();
        let Body::RxStatus(s) = m.body else { panic!() };
        assert_eq!(s.error_word, 0);
        let words: Vec<u32> = s.groups.iter().map(|g| g.status).collect();
        assert_eq!(
            words,
            [
                0x0200_4020,
                0x0000_0080,
                0x2000_0000,
                0x8000_0040,
                0xC030_C000
            ]
        );
        assert_eq!(s.receiver_status(), Some(0x0200_4020));
    }
}

#[test]
fn oem7_bestutm_and_version() {
    let Some(data) = capture("oem7_bestutm_responses.gps") else {
        return;
    };
    let m = decode_at(&data, 11);
    let h = long(&m);
    assert_eq!(m.display_name().to_string(), "BESTUTM");
    assert!(matches!(m.body, Body::Raw(_)));
    assert_eq!(
        (h.port, h.idle_time_pct(), h.time_status),
        (PortAddress::SPECIAL, 72.5, TimeStatus::FINESTEERING)
    );
    assert_eq!(
        (
            h.week,
            h.milliseconds,
            h.receiver_status,
            h.reserved,
            h.sw_version
        ),
        (2237, 269_471_000, 0x1A00_0000, 0xA40A, 17007)
    );

    let ascii = ascii_frames(&data);
    assert_eq!(ascii.iter().map(|f| f.0).collect::<Vec<_>>(), [134, 357]);
    let bestutm = decode(&frame(ascii[0].1)).unwrap();
    assert_eq!(bestutm.name(), Some("BESTUTM"));
    assert!(matches!(bestutm.body, Body::Raw(_)));
    let version = decode(&frame(ascii[1].1)).unwrap();
    let Header::Ascii(vh) = version.header else {
        panic!()
    };
    assert_eq!(vh.header.port, PortAddress::USB1);
    let Body::Version(v) = version.body else {
        panic!("{:?}", version.body)
    };
    let c = &v.components[0];
    assert_eq!(c.component_type, ComponentType::GPSCARD);
    assert_eq!(
        (
            c.model.as_bytes(),
            c.psn.as_bytes(),
            c.sw_version.as_bytes()
        ),
        (
            &b"MFNRNNTBN"[..],
            &b"BMSB20190020T"[..],
            &b"OM7MR0814AN0004"[..]
        )
    );
}

#[test]
fn oem7_bestpos_and_short_inspvas() {
    let Some(data) = capture("oem7_bestpos.gps") else {
        return;
    };
    let m = decode_at(&data, 104);
    let Header::ShortBinary(s) = m.header else {
        panic!("{:?}", m.header)
    };
    assert_eq!(
        (s.message_length, s.message_id, s.week, s.milliseconds),
        (88, 508, 2134, 506_710_000)
    );
    assert_eq!(m.name(), Some("INSPVAS"));

    let m = decode_at(&data, 208);
    let h = long(&m);
    assert_eq!((h.week, h.milliseconds), (2134, 506_710_000));
    let Body::BestPos(p) = m.body else { panic!() };
    assert_eq!(
        (p.solution_status, p.position_type),
        (SolStatus::SOL_COMPUTED, SolType::SINGLE)
    );
    close(p.latitude_deg, 51.150_437_823_63, 5e-12, "lat");
    close(p.longitude_deg, -114.030_685_300_01, 5e-12, "lon");
    close(p.height_msl_m, 1094.0991, 5e-5, "hgt");
    assert_eq!(p.undulation_m, -17.0);
    close(f64::from(p.latitude_sigma_m), 1.9175, 5e-5, "σ lat");
    close(f64::from(p.longitude_sigma_m), 1.6865, 5e-5, "σ lon");
    close(f64::from(p.height_sigma_m), 3.5937, 5e-5, "σ hgt");
    let types: Vec<SolType> = binary_frames(&data)
        .into_iter()
        .filter_map(|(_, b)| match decode(&frame(b)).unwrap().body {
            Body::BestPos(p) => Some(p.position_type),
            _ => None,
        })
        .collect();
    assert_eq!(types.len(), 5);
    assert!(
        types[2..].iter().all(|&t| t == SolType::INS_PSRSP),
        "{types:?}"
    );
}

#[test]
fn oem7_icom_first_bestpos() {
    let Some(data) = capture("oem7_icom_bestpos_bestvel_psrdop2.gps") else {
        return;
    };
    let m = decode_at(&data, 67);
    let h = long(&m);
    assert_eq!(
        (h.message_type, h.port, h.week),
        (0x02, PortAddress::SPECIAL, 2080)
    );
    let Body::BestPos(p) = m.body else { panic!() };
    assert_eq!(
        (p.solution_status, p.position_type),
        (SolStatus::SOL_COMPUTED, SolType::SINGLE)
    );
    close(p.latitude_deg, 29.443_919_376_64, 5e-12, "lat");
    close(p.longitude_deg, -98.614_758_130_65, 5e-12, "lon");
    close(p.height_msl_m, 259.5874, 5e-5, "hgt");
    assert_eq!(p.undulation_m, -26.0);
    close(f64::from(p.latitude_sigma_m), 1.6966, 5e-5, "σ lat");
    close(f64::from(p.height_sigma_m), 3.6668, 5e-5, "σ hgt");
    assert_eq!(p.sats_tracked, 8);
}
