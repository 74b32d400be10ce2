//! Split invariance (attitude.md §1.5): however the receiver cuts the stream into chunks, the records and
//! fragments (values, raw bytes, reasons) and their first-byte times are those of the unsplit stream.

use crate::attitude_support::*;
use packmap_drivers::attitude::config::PortConfig;
use packmap_drivers::attitude::reassembly::PassFamily;
use packmap_drivers::attitude::record::CompassRecord;
use packmap_drivers::attitude::timing::TimingMode;
use proptest::prelude::*;

/// What must not depend on the chunking: raw bytes, decoded result or reason, first-byte time.
fn essence(records: &[CompassRecord]) -> Vec<(Vec<u8>, String, f64)> {
    records
        .iter()
        .map(|r| {
            (
                r.raw.clone(),
                format!("{:?}", r.result),
                r.timing.first_byte_s,
            )
        })
        .collect()
}

fn assert_same(a: &[CompassRecord], b: &[CompassRecord], what: &str) {
    let (ea, eb) = (essence(a), essence(b));
    assert_eq!(
        ea.len(),
        eb.len(),
        "{what}: {} vs {} records",
        ea.len(),
        eb.len()
    );
    for (x, y) in ea.iter().zip(&eb) {
        assert_eq!((&x.0, &x.1), (&y.0, &y.1), "{what}");
        // f64 seconds since the GPS epoch resolve ≈ 0.24 µs; the spec's bound is 1 µs.
        assert!((x.2 - y.2).abs() < 1e-6, "{what}: {} vs {}", x.2, y.2);
    }
}

fn mixed_dmc_frames() -> Vec<Vec<u8>> {
    let mut frames: Vec<Vec<u8>> = (0..6).map(dmc_record).collect();
    frames.insert(2, b"S0320FFG60014cc\r".to_vec());
    frames.insert(4, b"garbage\r".to_vec());
    frames
}

#[test]
fn dmc_record_split_at_every_position_into_two_and_three_chunks() {
    let s = Stream::saturated(&mixed_dmc_frames(), at(1000.0));
    let cfg = dmc_config(TimingMode::BackToBack);
    let (whole, _) = run(&cfg, &s.chunks(&[]));
    assert_eq!(whole.iter().filter(|r| r.status() == "ok").count(), 6);
    // Record 3 (a good one) starts at byte 48.
    let (start, truth, _) = s.records[3];
    assert!((whole[3].timing.first_byte_s - truth).abs() < 1e-6);
    for c1 in 1..16 {
        let (two, _) = run(&cfg, &s.chunks(&[start + c1]));
        assert_same(&whole, &two, &format!("cut {c1}"));
        for c2 in c1 + 1..16 {
            let (three, _) = run(&cfg, &s.chunks(&[start + c1, start + c2]));
            assert_same(&whole, &three, &format!("cuts {c1}, {c2}"));
            assert_eq!(three[3].chunks(), 3);
            assert_eq!(three[3].first_chunk_offset, start);
        }
    }
    // 16 one-byte chunks.
    let cuts: Vec<usize> = (start + 1..start + 16).collect();
    let (ones, _) = run(&cfg, &s.chunks(&cuts));
    assert_same(&whole, &ones, "one-byte chunks");
    assert_eq!(ones[3].chunks(), 16);
}

#[test]
fn hmr_sentence_split_at_every_position() {
    let frames: Vec<Vec<u8>> = vec![
        b"$PTNTHPR,59.6,N,-0.2,N,-3.0,N*0F\r\n".to_vec(),
        b"$PTNTHPR,,N,-1.5,N,,P*03\r\n".to_vec(),
        b"$HCHDG,85.8,0.0,E,0.0,E*77\r\n".to_vec(),
    ];
    let s = Stream::saturated(&frames, at(500.0));
    let cfg = PortConfig::hmr3000(PassFamily::Oem4Plus, 9600);
    let (whole, _) = run(&cfg, &s.chunks(&[]));
    assert_eq!(whole.len(), 3);
    let start = s.records[1].0;
    let len = frames[1].len();
    for c1 in 1..len {
        let (two, _) = run(&cfg, &s.chunks(&[start + c1]));
        assert_same(&whole, &two, &format!("cut {c1}"));
        for c2 in c1 + 1..len {
            let (three, _) = run(&cfg, &s.chunks(&[start + c1, start + c2]));
            assert_same(&whole, &three, &format!("cuts {c1}, {c2}"));
        }
    }
}

/// Random cut positions: chunk sizes of 1…80 bytes.
fn cuts_strategy(len: usize) -> impl Strategy<Value = Vec<usize>> {
    proptest::collection::vec(1usize..=80, 1..200).prop_map(move |sizes| {
        let mut cuts = Vec::new();
        let mut at = 0;
        for s in sizes {
            at += s;
            if at >= len {
                break;
            }
            cuts.push(at);
        }
        cuts
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_chunking_of_a_saturated_dmc_stream(cuts in cuts_strategy(16 * 40)) {
        let mut frames = mixed_dmc_frames();
        frames.extend((10..40).map(dmc_record));
        let s = Stream::saturated(&frames, at(7000.0));
        let cfg = dmc_config(TimingMode::BackToBack);
        let (whole, _) = run(&cfg, &s.chunks(&s.fixed_cuts(80)));
        let (split, _) = run(&cfg, &s.chunks(&cuts));
        assert_same(&whole, &split, "random cuts");
        // back_to_back is exact on a saturated line (§1.5 property 2).
        for r in split.iter().filter(|r| r.status() == "ok") {
            let truth = s.records.iter().find(|(_, _, f)| *f == r.raw).map(|x| x.1);
            prop_assert!(truth.is_some_and(|t| (t - r.timing.first_byte_s).abs() < 1e-6));
        }
        // Feeding one byte at a time changes nothing (§1.5 property 4).
        let every: Vec<usize> = (1..s.bytes.len()).collect();
        let (bytes, _) = run(&cfg, &s.chunks(&every));
        assert_same(&whole, &bytes, "one byte at a time");
    }

    #[test]
    fn random_chunking_of_a_30_hz_stream_keeps_the_records(cuts in cuts_strategy(16 * 120), phase in 0usize..16) {
        let frames: Vec<Vec<u8>> = (0..120).map(dmc_record).collect();
        let s = Stream::periodic(&frames, 30.0, at(9000.0), phase, &[]);
        let cfg = dmc_config(TimingMode::Anchored);
        let (whole, port) = run(&cfg, &s.chunks(&s.fixed_cuts(80)));
        prop_assert_eq!(port.counters().gap_count(), 0);
        let (split, _) = run(&cfg, &s.chunks(&cuts));
        // Values, raw bytes and reasons agree (times legitimately differ: timer-closed chunks give no
        // anchors, §1.2); every split record's time is within its stated uncertainty of the truth or,
        // for back-to-back estimates, an upper bound on it.
        let strip = |v: &[CompassRecord]| v.iter().map(|r| (r.raw.clone(), format!("{:?}", r.result))).collect::<Vec<_>>();
        prop_assert_eq!(strip(&whole), strip(&split));
        for r in whole.iter().filter(|r| r.status() == "ok") {
            let truth = s.records.iter().find(|(_, _, f)| *f == r.raw).map(|x| x.1);
            prop_assert!(truth.is_some_and(|t| (t - r.timing.first_byte_s).abs() < 1e-6), "{:?}", r.timing);
        }
        for r in split.iter().filter(|r| r.status() == "ok") {
            let truth = s.records.iter().find(|(_, _, f)| *f == r.raw).map(|x| x.1).unwrap_or(f64::NAN);
            prop_assert!(r.timing.first_byte_s >= truth - 1e-6, "{:?} truth {}", r.timing, truth);
        }
    }

    #[test]
    fn random_bytes_never_panic(data in proptest::collection::vec(any::<u8>(), 0..600), cuts in cuts_strategy(600)) {
        let s = Stream::saturated(&[data], at(1.0));
        for cfg in [dmc_config(TimingMode::Anchored), PortConfig::hmr3000(PassFamily::Oem4Plus, 19_200)] {
            let (records, port) = run(&cfg, &s.chunks(&cuts));
            let c = port.counters();
            prop_assert_eq!(c.records + c.errors, records.len() as u64);
            // Every byte is in exactly one record or fragment.
            prop_assert_eq!(records.iter().map(|r| r.raw.len()).sum::<usize>(), s.bytes.len());
        }
    }
}
