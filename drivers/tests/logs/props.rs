//! Property tests: encode → decode is the identity for every typed log (binary; ASCII where the log has an
//! ASCII form), and decoding never panics on arbitrary bytes inside a valid-CRC frame.

use std::borrow::Cow;

use crate::codec_support;
use crate::codec_support::frame;
use packmap_drivers::novatel::enums::*;
use packmap_drivers::novatel::frame::{Format, Frame};
use packmap_drivers::novatel::header::{Header, LongHeader};
use packmap_drivers::novatel::logs::bestpos::BestPos;
use packmap_drivers::novatel::logs::bestxyz::BestXyz;
use packmap_drivers::novatel::logs::gpsephem::GpsEphem;
use packmap_drivers::novatel::logs::ionutc::IonUtc;
use packmap_drivers::novatel::logs::mark::MarkTime;
use packmap_drivers::novatel::logs::pass::{PassCom, PassThrough};
use packmap_drivers::novatel::logs::range::{Range, RangeObservation, TrackingStatus};
use packmap_drivers::novatel::logs::rangecmp::{RangeCmp, RangeCmpRecord};
use packmap_drivers::novatel::logs::rawephem::RawEphem;
use packmap_drivers::novatel::logs::rxstatus::{RxStatus, StatusGroup};
use packmap_drivers::novatel::logs::time::Time;
use packmap_drivers::novatel::logs::version::{Version, VersionComponent};
use packmap_drivers::novatel::message::{Body, decode, encode_ascii, encode_binary, encode_oem3};
use packmap_drivers::novatel::oem3::{
    Oem3MarkTime, Oem3PassThrough, Oem3Position, Oem3Range, Oem3RangeObservation,
};
use packmap_drivers::novatel::text::FixedStr;
use proptest::collection::vec;
use proptest::prelude::*;

fn f64s() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), -1e15..1e15f64, -1.0..1.0f64]
}
fn f32s() -> impl Strategy<Value = f32> {
    prop_oneof![Just(0.0f32), -1e7..1e7f32, -1.0..1.0f32]
}
fn fixed<const N: usize>() -> impl Strategy<Value = FixedStr<N>> {
    proptest::array::uniform(any::<u8>()).prop_map(FixedStr)
}
/// Printable text without `"` that fits the array (what ASCII can carry).
fn fixed_text<const N: usize>() -> impl Strategy<Value = FixedStr<N>> {
    vec(0x20u8..0x7F, 0..=N).prop_filter_map("no quote", |b| {
        if b.contains(&b'"') {
            None
        } else {
            FixedStr::from_bytes(&b)
        }
    })
}

prop_compose! {
    fn long_header(id: u16)(
        message_type in (0u8..=0x1F),
        port in any::<u8>(),
        sequence in any::<u16>(),
        idle_time in any::<u8>(),
        time_status in any::<u8>(),
        week in any::<u16>(),
        milliseconds in any::<u32>(),
        receiver_status in any::<u32>(),
        reserved in any::<u16>(),
        sw_version in any::<u16>(),
    ) -> LongHeader {
        LongHeader {
            message_id: id,
            message_type,
            port: PortAddress(u32::from(port)),
            sequence,
            idle_time,
            time_status: TimeStatus(time_status),
            week,
            milliseconds,
            receiver_status,
            reserved,
            sw_version,
            ..LongHeader::default()
        }
    }
}

/// Headers whose fields survive the ASCII form: named ports, named time statuses, times below 2^32 ms.
fn ascii_header(id: u16) -> impl Strategy<Value = LongHeader> {
    let ports = prop::sample::select(vec![
        0x20u32, 0x40, 0x60, 0xA0, 0xBE, 0xC0, 0x5A0, 0xFA0, 0x21,
    ]);
    let statuses = prop::sample::select(vec![20u8, 60, 100, 160, 180, 200, 7]);
    (long_header(id), ports, statuses).prop_map(|(mut h, port, status)| {
        h.port = PortAddress(port);
        h.time_status = TimeStatus(status);
        h
    })
}

prop_compose! {
    fn bestpos()(
        s in any::<u32>(), t in any::<u32>(), lat in f64s(), lon in f64s(), hgt in f64s(), und in f32s(),
        datum in any::<u32>(), sig in proptest::array::uniform3(f32s()), base in fixed::<4>(),
        ages in proptest::array::uniform2(f32s()), bytes in proptest::array::uniform8(any::<u8>()),
    ) -> BestPos {
        BestPos {
            solution_status: SolStatus(s), position_type: SolType(t), latitude_deg: lat, longitude_deg: lon,
            height_msl_m: hgt, undulation_m: und, datum: Datum(datum), latitude_sigma_m: sig[0],
            longitude_sigma_m: sig[1], height_sigma_m: sig[2], base_station_id: base, differential_age_s: ages[0],
            solution_age_s: ages[1], sats_tracked: bytes[0], sats_in_solution: bytes[1], sats_l1_in_solution: bytes[2],
            sats_multi_in_solution: bytes[3], reserved: bytes[4], extended_solution_status: bytes[5],
            galileo_beidou_signal_mask: bytes[6], gps_glonass_signal_mask: bytes[7],
        }
    }
}

prop_compose! {
    /// BESTPOS values as the ASCII form prints them exactly enough to re-print identically.
    fn bestpos_ascii()(
        mut p in bestpos(), s in 0u32..23, t in prop::sample::select(vec![0u32, 16, 18, 50, 53, 99]),
        lat in -90.0..90.0f64, lon in -180.0..180.0f64, hgt in -1000.0..9000.0f64, und in -100.0..100.0f32,
        sig in proptest::array::uniform3(0.0..100.0f32), ages in proptest::array::uniform2(0.0..100.0f32),
        base in fixed_text::<4>(), datum in prop::sample::select(vec![61u32, 7]),
    ) -> BestPos {
        p.solution_status = SolStatus(s); p.position_type = SolType(t);
        p.latitude_deg = lat; p.longitude_deg = lon; p.height_msl_m = hgt; p.undulation_m = und;
        p.latitude_sigma_m = sig[0]; p.longitude_sigma_m = sig[1]; p.height_sigma_m = sig[2];
        p.differential_age_s = ages[0]; p.solution_age_s = ages[1]; p.base_station_id = base; p.datum = Datum(datum);
        p
    }
}

prop_compose! {
    fn bestxyz()(
        a in bestpos(), b in bestpos(), pos in proptest::array::uniform3(f64s()), vel in proptest::array::uniform3(f64s()),
        ps in proptest::array::uniform3(f32s()), vs in proptest::array::uniform3(f32s()), lat in f32s(),
    ) -> BestXyz {
        BestXyz {
            position_status: a.solution_status, position_type: a.position_type, position_m: pos, position_sigma_m: ps,
            velocity_status: b.solution_status, velocity_type: b.position_type, velocity_m_s: vel, velocity_sigma_m_s: vs,
            base_station_id: a.base_station_id, velocity_latency_s: lat, differential_age_s: a.differential_age_s,
            solution_age_s: a.solution_age_s, sats_tracked: a.sats_tracked, sats_in_solution: a.sats_in_solution,
            sats_l1_in_solution: a.sats_l1_in_solution, sats_multi_in_solution: a.sats_multi_in_solution,
            reserved: a.reserved, extended_solution_status: a.extended_solution_status,
            galileo_beidou_signal_mask: a.galileo_beidou_signal_mask, gps_glonass_signal_mask: a.gps_glonass_signal_mask,
        }
    }
}

prop_compose! {
    fn range_obs()(
        prn in any::<u16>(), glo in any::<u16>(), psr in f64s(), psr_s in f32s(), adr in f64s(),
        f in proptest::array::uniform5(f32s()), status in any::<u32>(),
    ) -> RangeObservation {
        RangeObservation {
            prn, glonass_frequency: glo, pseudorange_m: psr, pseudorange_sigma_m: psr_s, adr_cycles: adr,
            adr_sigma_cycles: f[0], doppler_hz: f[1], cn0_dbhz: f[2], lock_time_s: f[3],
            tracking_status: TrackingStatus(status),
        }
    }
}

prop_compose! {
    /// RANGECMP records with every field inside its bit width.
    fn rangecmp_record()(
        status in any::<u32>(), doppler in -(1i32 << 27)..(1i32 << 27), psr in 0u64..(1 << 36), adr in any::<i32>(),
        psr_i in 0u8..16, adr_i in 0u8..16, prn in any::<u8>(), lock in 0u32..(1 << 21), cn0 in 0u8..32,
        glo in 0u8..64, reserved in any::<u16>(),
    ) -> RangeCmpRecord {
        RangeCmpRecord {
            tracking_status: TrackingStatus(status), doppler_raw: doppler, pseudorange_raw: psr, adr_raw: adr,
            pseudorange_sigma_index: psr_i, adr_sigma_index: adr_i, prn, lock_time_raw: lock, cn0_raw: cn0,
            glonass_frequency: glo, reserved,
        }
    }
}

prop_compose! {
    fn gpsephem()(u in proptest::array::uniform8(any::<u32>()), d in vec(f64s(), 25)) -> GpsEphem {
        GpsEphem {
            prn: u[0], tow_s: d[0], health: u[1], iode1: u[2], iode2: u[3], week: u[4], z_week: u[5], toe_s: d[1],
            a_m: d[2], delta_n: d[3], m0: d[4], eccentricity: d[5], omega: d[6], cuc: d[7], cus: d[8], crc: d[9],
            crs: d[10], cic: d[11], cis: d[12], i0: d[13], idot: d[14], omega0: d[15], omega_dot: d[16], iodc: u[6],
            toc_s: d[17], tgd_s: d[18], af0: d[19], af1: d[20], af2: d[21], anti_spoofing: u[7], n: d[22],
            ura_variance_m2: d[23],
        }
    }
}

prop_compose! {
    fn ionutc()(d in vec(f64s(), 10), u in proptest::array::uniform5(any::<u32>()), i in proptest::array::uniform2(any::<i32>())) -> IonUtc {
        IonUtc {
            alpha: [d[0], d[1], d[2], d[3]], beta: [d[4], d[5], d[6], d[7]], utc_week: u[0], tot_s: u[1], a0: d[8],
            a1: d[9], week_lsf: u[2], day_number: u[3], delta_t_ls: i[0], delta_t_lsf: i[1], delta_t_utc: u[4],
        }
    }
}

prop_compose! {
    fn marktime()(week in any::<i32>(), d in proptest::array::uniform4(f64s()), status in any::<u32>()) -> MarkTime {
        MarkTime { week, seconds: d[0], clock_offset_s: d[1], clock_offset_sigma_s: d[2], utc_offset_s: d[3], clock_status: ClockModelStatus(status) }
    }
}

prop_compose! {
    fn marktime_ascii()(
        week in 0i32..5000, seconds in 0.0..604_800.0f64, offset in prop_oneof![Just(0.0), -1e-3..1e-3f64, -50.0..50.0f64],
        sigma in prop_oneof![Just(0.0), 0.0..1e-3f64], utc in -30.0..0.0f64, status in 0u32..6,
    ) -> MarkTime {
        MarkTime { week, seconds, clock_offset_s: offset, clock_offset_sigma_s: sigma, utc_offset_s: utc, clock_status: ClockModelStatus(status) }
    }
}

prop_compose! {
    fn time()(status in any::<u32>(), d in proptest::array::uniform3(f64s()), year in any::<u32>(), b in proptest::array::uniform4(any::<u8>()), ms in any::<u32>(), utc in any::<u32>()) -> Time {
        Time {
            clock_status: ClockModelStatus(status), clock_offset_s: d[0], clock_offset_sigma_s: d[1], utc_offset_s: d[2],
            utc_year: year, utc_month: b[0], utc_day: b[1], utc_hour: b[2], utc_minute: b[3], utc_ms: ms, utc_status: UtcStatus(utc),
        }
    }
}

prop_compose! {
    fn time_ascii()(mut t in time(), status in 0u32..5, utc in 0u32..3, offset in prop_oneof![Just(0.0), -1e-3..1e-3f64],
        sigma in 0.0..1e-3f64, utc_offset in -30.0..0.0f64) -> Time {
        t.clock_status = ClockModelStatus(status); t.utc_status = UtcStatus(utc);
        t.clock_offset_s = offset; t.clock_offset_sigma_s = sigma; t.utc_offset_s = utc_offset;
        t
    }
}

prop_compose! {
    fn component()(t in any::<u32>(), s in proptest::array::uniform5(fixed::<16>()), d in fixed::<12>(), c in fixed::<12>()) -> VersionComponent {
        VersionComponent { component_type: ComponentType(t), model: s[0], psn: s[1], hw_version: s[2], sw_version: s[3], boot_version: s[4], compile_date: d, compile_time: c }
    }
}

prop_compose! {
    fn component_ascii()(t in prop::sample::select(vec![1u32, 5]), s in proptest::array::uniform5(fixed_text::<16>()), d in fixed_text::<12>(), c in fixed_text::<12>()) -> VersionComponent {
        VersionComponent { component_type: ComponentType(t), model: s[0], psn: s[1], hw_version: s[2], sw_version: s[3], boot_version: s[4], compile_date: d, compile_time: c }
    }
}

/// IDs whose bodies are typed (binary), with a body of that type.
fn typed_body() -> impl Strategy<Value = (u16, Body<'static>)> {
    let pass_ids =
        prop::sample::select(vec![233u16, 234, 235, 1384, 405, 406, 795, 690, 607, 1209]);
    prop_oneof![
        bestpos().prop_map(|b| (42, Body::BestPos(b))),
        (prop::sample::select(vec![181u16, 615, 1738]), bestpos())
            .prop_map(|(id, b)| (id, Body::MarkPos(b))),
        bestxyz().prop_map(|b| (241, Body::BestXyz(b))),
        vec(range_obs(), 0..8).prop_map(|o| (43, Body::Range(Range { observations: o }))),
        vec(rangecmp_record(), 0..8).prop_map(|r| (140, Body::RangeCmp(RangeCmp { records: r }))),
        (
            any::<[u32; 3]>(),
            proptest::array::uniform3(proptest::array::uniform30(any::<u8>()))
        )
            .prop_map(|(u, s)| (
                41,
                Body::RawEphem(RawEphem {
                    prn: u[0],
                    reference_week: u[1],
                    toe_s: u[2],
                    subframes: s
                })
            )),
        gpsephem().prop_map(|e| (7, Body::GpsEphem(e))),
        ionutc().prop_map(|e| (8, Body::IonUtc(e))),
        (prop::sample::select(vec![231u16, 1130, 616]), marktime())
            .prop_map(|(id, t)| (id, Body::MarkTime(t))),
        (pass_ids, vec(any::<u8>(), 0..100)).prop_map(|(id, d)| (
            id,
            Body::PassCom(PassCom {
                data: Cow::Owned(d)
            })
        )),
        (any::<u32>(), vec(any::<u8>(), 0..100)).prop_map(|(s, d)| (
            1342,
            Body::PassThrough(PassThrough {
                source: CommPort(s),
                data: Cow::Owned(d)
            })
        )),
        time().prop_map(|t| (101, Body::Time(t))),
        vec(component(), 0..3).prop_map(|c| (37, Body::Version(Version { components: c }))),
        (any::<u32>(), vec(any::<[u32; 4]>(), 0..6)).prop_map(|(e, g)| (
            93,
            Body::RxStatus(RxStatus {
                error_word: e,
                groups: g
                    .into_iter()
                    .map(|w| StatusGroup {
                        status: w[0],
                        priority_mask: w[1],
                        set_mask: w[2],
                        clear_mask: w[3]
                    })
                    .collect(),
            })
        )),
    ]
}

fn oem3_body() -> impl Strategy<Value = (u32, Body<'static>)> {
    prop_oneof![
        (
            prop::sample::select(vec![1u32, 5]),
            any::<[i32; 3]>(),
            vec(f64s(), 9)
        )
            .prop_map(|(id, i, d)| (
                id,
                Body::Oem3Position(Oem3Position {
                    week: i[0],
                    seconds: d[0],
                    latitude_deg: d[1],
                    longitude_deg: d[2],
                    height_m: d[3],
                    undulation_m: d[4],
                    datum: i[1],
                    latitude_sigma_m: d[5],
                    longitude_sigma_m: d[6],
                    height_sigma_m: d[7],
                    solution_status: i[2],
                })
            )),
        (any::<[i32; 2]>(), proptest::array::uniform4(f64s())).prop_map(|(i, d)| (
            4,
            Body::Oem3MarkTime(Oem3MarkTime {
                week: i[0],
                seconds: d[0],
                clock_offset_s: d[1],
                clock_offset_sigma_s: d[2],
                utc_offset_s: d[3],
                clock_status: i[1]
            })
        )),
        (
            prop::sample::select(vec![30u32, 31]),
            any::<u32>(),
            f64s(),
            vec(any::<u8>(), 0..81)
        )
            .prop_map(|(id, w, s, d)| (
                id,
                Body::Oem3PassThrough(Oem3PassThrough {
                    week: w,
                    seconds: s,
                    data: Cow::Owned(d)
                })
            )),
        (
            any::<[u32; 2]>(),
            f64s(),
            vec(
                (
                    any::<u32>(),
                    f64s(),
                    f64s(),
                    proptest::array::uniform6(f32s()),
                    any::<i32>()
                ),
                0..6
            )
        )
            .prop_map(|(u, s, obs)| (
                32,
                Body::Oem3Range(Oem3Range {
                    week: u[0],
                    seconds: s,
                    self_test_status: u[1],
                    observations: obs
                        .into_iter()
                        .map(|(prn, psr, adr, f, st)| Oem3RangeObservation {
                            prn,
                            pseudorange_m: psr,
                            pseudorange_sigma_m: f[0],
                            adr_cycles: adr,
                            adr_sigma_cycles: f[1],
                            doppler_hz: f[2],
                            cn0_dbhz: f[3],
                            lock_time_s: f[4],
                            tracking_status: st,
                        })
                        .collect(),
                })
            )),
    ]
}

/// Bodies with an ASCII form, limited to values that ASCII carries to its printed precision.
fn ascii_body() -> impl Strategy<Value = (u16, Body<'static>)> {
    let pass_ids = prop::sample::select(vec![233u16, 234, 235, 1384, 690]);
    let comm = prop::sample::select(vec![1u32, 2, 3, 6, 13, 23]);
    prop_oneof![
        bestpos_ascii().prop_map(|b| (42, Body::BestPos(b))),
        (
            prop::sample::select(vec![181u16, 615, 1738]),
            bestpos_ascii()
        )
            .prop_map(|(id, b)| (id, Body::MarkPos(b))),
        (
            prop::sample::select(vec![231u16, 1130, 616]),
            marktime_ascii()
        )
            .prop_map(|(id, t)| (id, Body::MarkTime(t))),
        (pass_ids, vec(any::<u8>(), 0..=80)).prop_map(|(id, d)| (
            id,
            Body::PassCom(PassCom {
                data: Cow::Owned(d)
            })
        )),
        (comm, vec(any::<u8>(), 0..=80)).prop_map(|(s, d)| (
            1342,
            Body::PassThrough(PassThrough {
                source: CommPort(s),
                data: Cow::Owned(d)
            })
        )),
        time_ascii().prop_map(|t| (101, Body::Time(t))),
        vec(component_ascii(), 0..3).prop_map(|c| (37, Body::Version(Version { components: c }))),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn binary_round_trip((id, body) in typed_body(), seed in long_header(0)) {
        let header = LongHeader { message_id: id, ..seed };
        let bytes = encode_binary(&header, &body).unwrap();
        let m = decode(&frame(&bytes)).unwrap();
        prop_assert_eq!(&m.body, &body);
        let Header::Binary(h) = m.header else { panic!("{:?}", m.header) };
        prop_assert_eq!(LongHeader { message_length: 0, ..h }, header);
        prop_assert_eq!(usize::from(h.message_length), bytes.len() - 32);
    }

    #[test]
    fn oem3_round_trip((id, body) in oem3_body()) {
        let bytes = encode_oem3(id, &body).unwrap();
        prop_assert_eq!(bytes.iter().fold(0u8, |a, b| a ^ b), 0);
        let m = decode(&frame(&bytes)).unwrap();
        prop_assert_eq!(m.message_id(), Some(id));
        prop_assert_eq!(m.body, body);
    }

    #[test]
    fn ascii_round_trip((id, body) in ascii_body(), header in (0u16..1).prop_flat_map(|_| ascii_header(0))) {
        let header = LongHeader { message_id: id, ..header };
        let line = encode_ascii(&header, &body).unwrap();
        let m = decode(&frame(&line)).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&line)));
        let Header::Ascii(h) = m.header else { panic!("{:?}", m.header) };
        prop_assert_eq!(h.header, LongHeader { message_length: 0, ..header });
        // Printing what was parsed gives the same line (the text is the fixed point) …
        let again = encode_ascii(&h.header, &m.body).unwrap();
        prop_assert_eq!(String::from_utf8_lossy(&again), String::from_utf8_lossy(&line));
        // … and the values survive to the printed precision (exactly for integers, names and data).
        match (&body, &m.body) {
            (Body::BestPos(a), Body::BestPos(b)) | (Body::MarkPos(a), Body::MarkPos(b)) => {
                prop_assert!((a.latitude_deg - b.latitude_deg).abs() <= 5e-12 + 1e-13);
                prop_assert!((a.height_msl_m - b.height_msl_m).abs() <= 5e-5);
                prop_assert!((a.latitude_sigma_m - b.latitude_sigma_m).abs() <= 6e-5, "half a printed digit plus the f32 spacing");
                prop_assert_eq!(a.base_station_id, b.base_station_id);
                prop_assert_eq!((a.solution_status, a.position_type, a.datum), (b.solution_status, b.position_type, b.datum));
                prop_assert_eq!(
                    (a.sats_tracked, a.reserved, a.gps_glonass_signal_mask),
                    (b.sats_tracked, b.reserved, b.gps_glonass_signal_mask)
                );
            }
            (Body::MarkTime(a), Body::MarkTime(b)) => {
                prop_assert_eq!((a.week, a.clock_status), (b.week, b.clock_status));
                // Half a printed digit plus the f64 spacing at the magnitude.
                prop_assert!((a.seconds - b.seconds).abs() <= 5e-10 + 1e-10);
                let offset_tolerance = 5e-10 * a.clock_offset_s.abs().max(1.0) + 1e-13;
                prop_assert!((a.clock_offset_s - b.clock_offset_s).abs() <= offset_tolerance);
            }
            (Body::Time(a), Body::Time(b)) => {
                prop_assert_eq!((a.utc_year, a.utc_ms, a.utc_status), (b.utc_year, b.utc_ms, b.utc_status));
                prop_assert!((a.utc_offset_s - b.utc_offset_s).abs() <= 5e-12 + 1e-13);
            }
            (a, b) => prop_assert_eq!(a, b),
        }
    }

    #[test]
    fn decode_never_panics_inside_valid_crc_frames(
        id in prop::sample::select(vec![7u16, 8, 37, 41, 42, 43, 93, 101, 140, 181, 231, 233, 234, 241, 616, 1130, 1342, 1384, 726]),
        body in vec(any::<u8>(), 0..300),
        seed in long_header(0),
    ) {
        let header = LongHeader { message_id: id, ..seed };
        let bytes = encode_binary(&header, &Body::Raw(&body)).unwrap();
        let _ = decode(&frame(&bytes));
    }

    #[test]
    fn decode_never_panics_on_oem3_bodies(id in prop::sample::select(vec![1u32, 4, 5, 14, 30, 31, 32]), body in vec(any::<u8>(), 0..300)) {
        let bytes = encode_oem3(id, &Body::Raw(&body)).unwrap();
        let _ = decode(&frame(&bytes));
    }

    #[test]
    fn decode_never_panics_on_ascii_bodies(
        id in prop::sample::select(vec![37u16, 42, 101, 181, 231, 234, 241, 1130, 1342, 726]),
        body in prop_oneof![vec(any::<u8>(), 0..200), vec(prop::sample::select(b",\"\\x0123456789.-ABCEFGHILNOSTUV*;".to_vec()), 0..200)],
        header in ascii_header(0),
    ) {
        let header = LongHeader { message_id: id, ..header };
        let Ok(text) = std::str::from_utf8(&body) else { return Ok(()) };
        let line = encode_ascii(&header, &Body::Raw(text.as_bytes())).unwrap();
        let _ = decode(&frame(&line));
    }

    #[test]
    fn decode_never_panics_on_text_after_known_prefixes(
        prefix in prop::sample::select(vec![
            "$MKTA,",
            "#BESTPOSA,",
            "#PASSCOM2A,COM1,0,80.0,FINESTEERING,1562,515220.300,00000000,2b46,4807;",
            "#VERSIONA,USB1,0,70.5,FINESTEERING,2238,172189.053,1a000000,3681,17007;",
            "#TIMEA,COM2,0,81.0,FINESTEERING,2070,241084.000,02004020,9924,32768;",
            "%INSPVASA,",
        ]),
        tail in vec(prop::sample::select(b",;*\"x0123456789.-+eABCDFGKLMNORSTUVW\r\n".to_vec()), 0..120),
    ) {
        let mut bytes = prefix.as_bytes().to_vec();
        bytes.extend_from_slice(&tail);
        let f = codec_support::frame(&bytes);
        let _ = decode(&f);
    }

    #[test]
    fn decode_never_panics_on_arbitrary_frames(
        format in prop::sample::select(vec![Format::Binary, Format::ShortBinary, Format::Oem3Binary, Format::Ascii, Format::ShortAscii, Format::Nmea]),
        bytes in vec(any::<u8>(), 0..200),
    ) {
        let _ = decode(&Frame { format, bytes: &bytes, offset: 0 });
    }
}

#[test]
fn short_bodies_are_errors_not_panics() {
    // Fixed-size logs one byte short, and variable arrays whose count overstates the body.
    for (id, len) in [
        (42u16, 72usize),
        (181, 72),
        (241, 112),
        (41, 102),
        (7, 224),
        (8, 108),
        (231, 40),
        (101, 44),
    ] {
        let body = vec![0u8; len - 1];
        let bytes = encode_binary(&LongHeader::new(id), &Body::Raw(&body)).unwrap();
        assert!(
            decode(&frame(&bytes)).is_err(),
            "ID {id} with {} bytes",
            len - 1
        );
        let body = vec![0u8; len];
        let bytes = encode_binary(&LongHeader::new(id), &Body::Raw(&body)).unwrap();
        assert!(decode(&frame(&bytes)).is_ok(), "ID {id} with {len} bytes");
    }
    for id in [43u16, 140, 37, 93, 234, 1342] {
        let body = [0xFFu8; 12];
        let bytes = encode_binary(&LongHeader::new(id), &Body::Raw(&body)).unwrap();
        let err = decode(&frame(&bytes)).unwrap_err();
        assert!(!err.to_string().is_empty(), "ID {id}");
    }
}
