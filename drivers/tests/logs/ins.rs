//! SPAN (INS) logs on the shared OEM7 captures (novatel.md §2.14–§2.16, §7): exact counts, exact first and
//! last values, and the checks physics and the receiver's own redundancy allow — INSPVAX and INSPVAS of the
//! same epoch agree (INSPVAX height + undulation = INSPVAS ellipsoidal height), σ are positive, the site is
//! NovAtel's Calgary campus (51.15° N, 114.03° W). MARKxPVA and long INSPVA are in no capture: encoded
//! vectors check their IDs and layout.

use crate::codec_support::{binary_frames, capture, frame};
use packmap_drivers::novatel::enums::{InsStatus, Mark, SolType};
use packmap_drivers::novatel::header::{Header, LongHeader, ShortHeader};
use packmap_drivers::novatel::logs::inspva::InsPva;
use packmap_drivers::novatel::logs::insstdev::InsStdDev;
use packmap_drivers::novatel::message::{
    Body, Message, decode, encode, encode_binary, encode_short_binary,
};
use std::collections::BTreeMap;

fn messages(data: &[u8]) -> Vec<Message<'_>> {
    binary_frames(data)
        .into_iter()
        .map(|(offset, b)| decode(&frame(b)).unwrap_or_else(|e| panic!("@{offset}: {e}")))
        .collect()
}

fn pvas<'a>(all: &'a [Message<'a>]) -> Vec<(&'a Message<'a>, InsPva)> {
    all.iter()
        .filter_map(|m| match m.body {
            Body::InsPva(p) => Some((m, p)),
            _ => None,
        })
        .collect()
}

fn header_ms(m: &Message<'_>) -> u32 {
    m.header.milliseconds().expect("binary header time")
}

/// Counts of the typed INS bodies (other logs stay raw).
fn typed_counts(all: &[Message<'_>]) -> (usize, usize, usize, usize) {
    let count = |f: fn(&Body<'_>) -> bool| all.iter().filter(|m| f(&m.body)).count();
    (
        count(|b| matches!(b, Body::InsPva(_))),
        count(|b| matches!(b, Body::InsPvax(_))),
        count(|b| matches!(b, Body::InsStdDev(_))),
        count(|b| matches!(b, Body::MarkPva(_))),
    )
}

#[test]
fn ins1_inspvas_and_insstdev_exact() {
    let Some(data) = capture("oem7_ins1.gps") else {
        return;
    };
    let all = messages(&data);
    assert_eq!(typed_counts(&all), (243, 0, 29, 0));
    let p = pvas(&all);
    assert!(
        p.iter()
            .all(|(m, _)| matches!(m.header, Header::ShortBinary(_)))
    );
    let (m, first) = p[0];
    assert_eq!((m.header.week(), header_ms(m)), (Some(2101), 148_472_900));
    assert_eq!(
        first,
        InsPva {
            week: 2101,
            seconds: 148_472.9,
            latitude_deg: 51.150_438_187_388_01,
            longitude_deg: -114.030_673_901_137_45,
            height_m: 1_079.875_931_419_432_2,
            north_velocity_mps: 0.000_673_111_290_595_935_3,
            east_velocity_mps: 0.000_504_084_441_503_902_8,
            up_velocity_mps: -0.001_746_289_606_352_677_7,
            roll_deg: -0.871_901_955_310_511_4,
            pitch_deg: -0.650_180_291_285_309_9,
            azimuth_deg: 338.128_279_128_477_1,
            status: InsStatus::INS_ALIGNMENT_COMPLETE,
        }
    );
    let (_, last) = p[p.len() - 1];
    assert_eq!(
        (last.seconds, last.azimuth_deg),
        (148_531.0, 339.856_909_875_812_6)
    );
    // Body time = header time on every INSPVAS (the short header carries the solution epoch).
    for (m, v) in &p {
        assert_eq!((v.seconds * 1000.0).round() as u32, header_ms(m), "{v:?}");
    }
    assert!(
        p.iter()
            .all(|(_, v)| v.status == InsStatus::INS_ALIGNMENT_COMPLETE)
    );

    let sd: Vec<(u32, InsStdDev)> = all
        .iter()
        .filter_map(|m| match m.body {
            Body::InsStdDev(s) => Some((header_ms(m), s)),
            _ => None,
        })
        .collect();
    let (ms, s) = sd[0];
    assert_eq!(ms, 148_473_000);
    assert_eq!(
        (
            s.sigma.latitude_m,
            s.sigma.roll_deg,
            s.sigma.pitch_deg,
            s.sigma.azimuth_deg
        ),
        (2.299_515_7, 0.070_654_37, 0.070_668_82, 14.409_559)
    );
    assert_eq!((s.extended_status, s.time_since_update_s), (318_767_109, 0));
    assert_eq!(s.reserved, (0, 8_376_767, 0));
    assert_eq!(sd[28].0, 148_530_000);
    assert_eq!(sd[28].1.sigma.azimuth_deg, 14.470_747);
    // An aligned but unconverged heading: σ azimuth 14.4°…14.5°, roll/pitch 0.07°, all positive.
    for (_, s) in &sd {
        let g = s.sigma;
        for v in [
            g.latitude_m,
            g.longitude_m,
            g.height_m,
            g.roll_deg,
            g.pitch_deg,
        ] {
            assert!(v > 0.0 && v < 3.0, "{g:?}");
        }
        assert!((14.4..14.5).contains(&g.azimuth_deg), "{g:?}");
    }
}

#[test]
fn ins2_inspvax_agrees_with_inspvas_of_the_same_epoch() {
    let Some(data) = capture("oem7_ins2.gps") else {
        return;
    };
    let all = messages(&data);
    assert_eq!(typed_counts(&all), (62, 6, 0, 0));
    let by_ms: BTreeMap<u32, InsPva> = pvas(&all)
        .into_iter()
        .map(|(m, v)| (header_ms(m), v))
        .collect();
    assert_eq!(by_ms.len(), 62);
    let xs: Vec<_> = all
        .iter()
        .filter_map(|m| match m.body {
            Body::InsPvax(x) => Some((header_ms(m), x)),
            _ => None,
        })
        .collect();
    let (ms, x) = xs[0];
    assert_eq!(ms, 600_119_000);
    assert_eq!(
        (x.status, x.position_type),
        (InsStatus::INS_ALIGNMENT_COMPLETE, SolType::INS_PSRSP)
    );
    assert_eq!(
        (
            x.latitude_deg,
            x.longitude_deg,
            x.height_msl_m,
            x.undulation_m
        ),
        (
            51.150_442_618_967_82,
            -114.030_660_356_350_07,
            1_097.765_624_768_100_7,
            -17.0
        )
    );
    assert_eq!(
        (x.roll_deg, x.pitch_deg, x.azimuth_deg),
        (
            -0.882_878_477_395_622_2,
            -0.688_582_188_448_102,
            196.290_337_133_376_7
        )
    );
    assert_eq!(
        (
            x.sigma.latitude_m,
            x.sigma.roll_deg,
            x.sigma.pitch_deg,
            x.sigma.azimuth_deg
        ),
        (2.286_197_4, 0.070_658_356, 0.070_729_71, 15.742_954)
    );
    assert_eq!((x.extended_status, x.time_since_update_s), (318_767_109, 0));
    assert_eq!(xs[5].0, 600_124_000);
    for (ms, x) in &xs {
        let p = by_ms[ms];
        // The receiver computes both from one state: equal to the last bit.
        assert_eq!(
            (
                p.latitude_deg,
                p.longitude_deg,
                p.roll_deg,
                p.pitch_deg,
                p.azimuth_deg
            ),
            (
                x.latitude_deg,
                x.longitude_deg,
                x.roll_deg,
                x.pitch_deg,
                x.azimuth_deg
            ),
            "at {ms}"
        );
        assert!(
            (x.ellipsoidal_height_m() - p.height_m).abs() < 1e-9,
            "at {ms}"
        );
    }
    // 10 Hz: consecutive INSPVAS 100 ms apart over the whole capture.
    let times: Vec<u32> = by_ms.keys().copied().collect();
    assert!(times.windows(2).all(|w| w[1] - w[0] == 100));
    assert_eq!((times[0], times[61]), (600_118_400, 600_124_500));
}

#[test]
fn bestpos_capture_inspvas_alignment_and_inspvax_types() {
    let Some(data) = capture("oem7_bestpos.gps") else {
        return;
    };
    let all = messages(&data);
    assert_eq!(typed_counts(&all), (10, 2, 0, 0));
    let statuses: Vec<InsStatus> = pvas(&all).iter().map(|(_, v)| v.status).collect();
    assert_eq!(
        statuses
            .iter()
            .filter(|s| **s == InsStatus::INS_ALIGNING)
            .count(),
        2
    );
    assert_eq!(
        statuses
            .iter()
            .filter(|s| **s == InsStatus::INS_ALIGNMENT_COMPLETE)
            .count(),
        8
    );
    let types: Vec<SolType> = all
        .iter()
        .filter_map(|m| match m.body {
            Body::InsPvax(x) => Some(x.position_type),
            _ => None,
        })
        .collect();
    assert_eq!(types, [SolType::SINGLE, SolType::INS_PSRSP]);
}

#[test]
fn typed_short_and_long_ins_frames_re_encode_identically() {
    for name in ["oem7_ins1.gps", "oem7_ins2.gps", "oem7_bestpos.gps"] {
        let Some(data) = capture(name) else { return };
        for (offset, bytes) in binary_frames(&data) {
            let m = decode(&frame(bytes)).unwrap();
            assert_eq!(encode(&m).unwrap(), bytes, "{name} @{offset}");
        }
    }
}

fn sample_pva() -> InsPva {
    InsPva {
        week: 2300,
        seconds: 345_600.123_456_789,
        latitude_deg: 46.5,
        longitude_deg: 6.6,
        height_m: 450.25,
        north_velocity_mps: 1.1,
        east_velocity_mps: -0.4,
        up_velocity_mps: 0.02,
        roll_deg: 1.5,
        pitch_deg: -2.25,
        azimuth_deg: 271.75,
        status: InsStatus::INS_SOLUTION_GOOD,
    }
}

#[test]
fn mark_pva_and_long_inspva_by_id() {
    let pva = sample_pva();
    let mut body = Vec::new();
    pva.encode(&mut body);
    assert_eq!(body.len(), InsPva::LEN);
    // Field offsets of the manual's table: seconds @4, azimuth @76, status @84.
    assert_eq!(body[4..12], pva.seconds.to_le_bytes());
    assert_eq!(body[76..84], pva.azimuth_deg.to_le_bytes());
    assert_eq!(body[84..88], 3u32.to_le_bytes());
    for (id, mark) in [
        (1067u16, Some(Mark::MARK1)),
        (1068, Some(Mark::MARK2)),
        (507, None),
    ] {
        let bytes = encode_binary(&LongHeader::new(id), &Body::Raw(&body)).unwrap();
        let m = decode(&frame(&bytes)).unwrap();
        match (id, &m.body) {
            (507, Body::InsPva(v)) | (_, Body::MarkPva(v)) => assert_eq!(*v, pva),
            other => panic!("{other:?}"),
        }
        assert_eq!(m.mark_input(), mark, "ID {id}");
        assert_eq!(encode(&m).unwrap(), bytes);
    }
    assert_eq!(
        packmap_drivers::novatel::names::message_name(1068),
        Some("MARK2PVA")
    );
    // A typed body under a foreign ID is refused, not written.
    assert!(encode_binary(&LongHeader::new(42), &Body::MarkPva(pva)).is_err());
}

#[test]
fn short_ins_bodies_are_errors() {
    for (id, len) in [
        (507u16, 88usize),
        (1067, 88),
        (1068, 88),
        (1465, 126),
        (2051, 52),
    ] {
        let short = vec![0u8; len - 1];
        let bytes = encode_binary(&LongHeader::new(id), &Body::Raw(&short)).unwrap();
        let err = decode(&frame(&bytes)).expect_err("short body");
        assert!(err.to_string().contains(&(len).to_string()), "{id}: {err}");
    }
    let header = ShortHeader {
        message_id: 508,
        message_length: 87,
        week: 1,
        milliseconds: 0,
    };
    let bytes = encode_short_binary(&header, &[0u8; 87]).unwrap();
    assert!(decode(&frame(&bytes)).is_err());
}

/// DOC7 `SPAN_Logs/MARKxPVA.htm` ASCII examples (the CRCs of the page's "ASCII Example", recomputed with
/// §1.5; the page's abbreviated example prints other, wrong CRCs for the same lines).
const MARK1PVAA: &str = "#MARK1PVAA,COM1,0,74.5,FINESTEERING,1732,247231.455,02040020,5790,12002;1732,247231.454623850,51.11693182283,-114.03885213810,1047.4525,0.0004,0.0004,-0.0006,0.847121689,1.124640813,278.577037489,INS_SOLUTION_GOOD*47b2778f";
const MARK2PVAA: &str = "#MARK2PVAA,COM1,0,74.5,FINESTEERING,1732,247232.271,02040020,2425,12002;1732,247232.271459820,51.11693179023,-114.03885206704,1047.4529,0.0004,-0.0011,-0.0007,0.837101074,1.134127754,278.346498557,INS_SOLUTION_GOOD*9282f407";

#[test]
fn doc7_markpva_ascii_lines_decode_and_print_back() {
    for (text, mark, seconds, azimuth) in [
        (MARK1PVAA, Mark::MARK1, 247_231.454_623_85, 278.577_037_489),
        (MARK2PVAA, Mark::MARK2, 247_232.271_459_82, 278.346_498_557),
    ] {
        let bytes = format!("{text}\r\n").into_bytes();
        let m = decode(&frame(&bytes)).unwrap_or_else(|e| panic!("{e}"));
        let Body::MarkPva(p) = m.body else {
            panic!("{:?}", m.body)
        };
        assert_eq!(m.mark_input(), Some(mark));
        assert_eq!((p.week, p.seconds, p.azimuth_deg), (1732, seconds, azimuth));
        assert_eq!(p.status, InsStatus::INS_SOLUTION_GOOD);
        // The header carries the mark's time to the millisecond; the body to 10 ns.
        let header_s = f64::from(m.header.milliseconds().unwrap()) / 1000.0;
        assert!(
            (header_s - p.seconds).abs() < 0.001,
            "{header_s} {}",
            p.seconds
        );
        assert_eq!(encode(&m).unwrap(), bytes);
    }
}

#[test]
fn insconfig_reads_back_the_rbv_rotation() {
    use packmap_drivers::novatel::enums::{InsFrame, InsOffsetType};
    for (name, count) in [("oem7_ins1.gps", 2), ("oem7_ins2.gps", 1)] {
        let Some(data) = capture(name) else { return };
        let all = messages(&data);
        let configs: Vec<_> = all
            .iter()
            .filter_map(|m| match &m.body {
                Body::InsConfig(c) => Some(c),
                _ => None,
            })
            .collect();
        assert_eq!(configs.len(), count, "{name}");
        let c = configs[0];
        // As DOC7's INSCONFIGA example of a unit left at its defaults: no translation, RBV 0 0 0 ± 3°.
        assert_eq!(
            (c.imu_type, c.translations.len(), c.rotations.len()),
            (41, 0, 1)
        );
        let rbv = c.rotation(InsOffsetType::RBV).expect("RBV");
        assert_eq!(rbv.frame, InsFrame::IMUBODY);
        assert_eq!((rbv.values, rbv.sigma, rbv.source), ([0.0; 3], [3.0; 3], 4));
        assert!(c.translation(InsOffsetType::ANT1).is_none());
        assert!(c.trailing.is_empty());
    }
}
