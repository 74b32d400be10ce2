//! Re-assembly, framing, gaps and timing end to end (attitude.md §1.2–§1.5).

use crate::attitude_support::*;
use packmap_drivers::attitude::config::PortConfig;
use packmap_drivers::attitude::decoder::RecordError;
use packmap_drivers::attitude::port::CompassPort;
use packmap_drivers::attitude::ports::CompassPorts;
use packmap_drivers::attitude::reassembly::{Chunk, GapEvidence, PassFamily, WEEK_S};
use packmap_drivers::attitude::record::{self, CompassRecord};
use packmap_drivers::attitude::sources::pass_log_source;
use packmap_drivers::attitude::timing::{Estimator, TimingMode};

fn frames(n: u32) -> Vec<Vec<u8>> {
    (0..n).map(dmc_record).collect()
}

fn ok(records: &[CompassRecord]) -> Vec<&CompassRecord> {
    records.iter().filter(|r| r.status() == "ok").collect()
}

/// The worked example's stream: chunk 0 holds the last 8 bytes of record 0, then records 1…5 at offsets
/// 8, 24, 40, 56, 72; record 5 continues into chunk 1; chunk 0's tag is 345 600.500 000.
fn worked_example_stream() -> Stream {
    let t5 = at(345_600.5) - 7.0 * TAU;
    Stream::periodic(&frames(150), 30.0, t5 - 5.0 / 30.0, 8, &[])
}

#[test]
fn worked_example_anchored() {
    let s = worked_example_stream();
    let chunks = s.chunks(&s.fixed_cuts(80));
    assert!((chunks[0].0 - at(345_600.5)).abs() < 1e-6);
    let (records, port) = run(&dmc_config(TimingMode::Anchored), &chunks);
    let by_number = |n: u64| records.iter().find(|r| r.record_number == n).unwrap();
    // The 8-byte tail of record 0 is an unknown-length fragment.
    assert_eq!(by_number(0).status(), "unknown_length");
    let at72 = by_number(5);
    assert_eq!(at72.first_chunk_offset, 72);
    assert_eq!(at72.chunks(), 2);
    assert_eq!(at72.estimator(), Estimator::Anchor);
    let t = at72.first_byte_time();
    assert_eq!(t.week, WEEK);
    assert!((t.seconds - 345_600.492_708).abs() < 1e-6, "{t:?}");
    let tags = &at72.chunk_tags;
    assert_eq!(
        (
            tags[0].chunk_bytes,
            tags[0].record_bytes,
            tags[1].record_bytes
        ),
        (80, 8, 8)
    );
    // Its CR is byte 7 of chunk 1: T₁ − (n₁ − 8)·τ.
    let (t1, n1) = (chunks[1].0, chunks[1].1.len());
    assert!((at72.timing.last_byte_s - (t1 - (n1 - 8) as f64 * TAU)).abs() < 1e-6);
    let at56 = by_number(4);
    assert_eq!(at56.first_chunk_offset, 56);
    assert_eq!(at56.estimator(), Estimator::Fitted);
    assert!(
        (at56.first_byte_time().seconds - 345_600.459_375).abs() < 1e-6,
        "{:?}",
        at56.timing
    );
    // Every record is within 1 µs of the truth (§1.5 property 2: no anchor chunk was timer-closed).
    for r in ok(&records) {
        let truth = s.records.iter().find(|(_, _, f)| *f == r.raw).unwrap().1;
        assert!(
            (r.timing.first_byte_s - truth).abs() < 1e-6,
            "record {} {:?}",
            r.record_number,
            r.timing
        );
        assert!(matches!(
            r.estimator(),
            Estimator::Anchor | Estimator::Fitted
        ));
        assert!(!r.timing.inconsistent);
    }
    assert_eq!(port.counters().records, 149);
    assert_eq!(port.counters().gap_count(), 0);
    assert_eq!(port.counters().timing_inconsistent, 0);
}

#[test]
fn worked_example_back_to_back() {
    let s = worked_example_stream();
    let (records, _) = run(
        &dmc_config(TimingMode::BackToBack),
        &s.chunks(&s.fixed_cuts(80)),
    );
    let at56 = records.iter().find(|r| r.record_number == 4).unwrap();
    assert_eq!(at56.estimator(), Estimator::BackToBack);
    assert!(
        (at56.first_byte_time().seconds - 345_600.476_042).abs() < 1e-6,
        "{:?}",
        at56.timing
    );
    // 16.7 ms later than the anchored estimate: the idle gap.
    assert!((at56.first_byte_time().seconds - 345_600.459_375 - 1.0 / 60.0).abs() < 1e-5);
}

#[test]
fn back_to_back_is_exact_on_a_saturated_line() {
    let s = Stream::saturated(&frames(60), at(100.0));
    let cuts: Vec<usize> = (7..s.bytes.len()).step_by(23).collect();
    let (records, _) = run(&dmc_config(TimingMode::BackToBack), &s.chunks(&cuts));
    assert_eq!(records.len(), 60);
    for (r, (offset, truth, frame)) in records.iter().zip(&s.records) {
        assert_eq!(&r.raw, frame);
        assert_eq!(r.stream_offset, *offset as u64);
        assert!((r.timing.first_byte_s - truth).abs() < 1e-6);
    }
}

#[test]
fn a_lost_chunk_is_a_gap_and_nothing_joins_across_it() {
    // §1.4 "Trap": 80 = 5 × 16; drop one chunk from a stream whose phase is not 0.
    for phase in [3, 8, 13] {
        let s = Stream::periodic(&frames(200), 30.0, at(2000.0), phase, &[]);
        let mut chunks = s.chunks(&s.fixed_cuts(80));
        chunks.remove(20);
        let (records, port) = run(&dmc_config(TimingMode::Anchored), &chunks);
        assert_eq!(
            port.counters().gaps.get("idle"),
            Some(&1),
            "phase {phase}: {:?}",
            port.counters()
        );
        for r in ok(&records) {
            let (_, truth, _) = s
                .records
                .iter()
                .find(|(_, _, f)| *f == r.raw)
                .unwrap_or_else(|| {
                    panic!(
                        "phase {phase}: record {} joins two measurements: {}",
                        r.record_number,
                        r.record_text()
                    )
                });
            assert!(
                (r.timing.first_byte_s - truth).abs() < 1e-6,
                "phase {phase}: {:?}",
                r.timing
            );
        }
        let gap: Vec<_> = records.iter().filter(|r| r.status() == "gap").collect();
        assert!(!gap.is_empty() && gap.len() <= 2, "{gap:?}");
        // 5 records lost in the chunk, at most 2 more cut by the gap.
        let good = ok(&records).len();
        assert!(
            (200 - 1 - 5 - 2..=200 - 1 - 5).contains(&good),
            "phase {phase}: {good}"
        );
        // The records right after the gap are good and timed after the gap.
        let first_after = records
            .iter()
            .skip_while(|r| r.status() != "gap")
            .find(|r| r.status() == "ok")
            .unwrap();
        assert!(first_after.after_gap);
    }
}

#[test]
fn skipped_records_are_an_anchor_jump() {
    // One record not sent: 33 ms of extra idle is below max_idle_s (50 ms), so only the anchors show it.
    let s = Stream::periodic(&frames(200), 30.0, at(3000.0), 0, &[100]);
    let (records, port) = run(
        &dmc_config(TimingMode::Anchored),
        &s.chunks(&s.fixed_cuts(80)),
    );
    let c = port.counters();
    assert_eq!(c.gaps.get("anchor_jump"), Some(&1), "{c:?}");
    assert_eq!(c.records_lost, 1);
    assert_eq!(c.records, 199);
    // Records between the last anchor and the one that revealed the loss may lie on either side of it:
    // they are flagged `after_gap` and their uncertainty covers the truth.
    let mut ambiguous = 0;
    for r in ok(&records) {
        let truth = s.records.iter().find(|(_, _, f)| *f == r.raw).unwrap().1;
        let error = (r.timing.first_byte_s - truth).abs();
        if r.estimator() == Estimator::AfterGap {
            ambiguous += 1;
            assert!(
                error <= r.timing.uncertainty_s + 1e-6,
                "record {}: {:?}",
                r.record_number,
                r.timing
            );
        } else {
            assert!(error < 1e-6, "record {}: {:?}", r.record_number, r.timing);
        }
    }
    assert!(ambiguous <= 5, "{ambiguous}");
}

fn feed(port: &mut CompassPort, t: f64, data: &[u8]) -> Vec<CompassRecord> {
    let (week, seconds) = week_seconds(t);
    port.push_chunk(Chunk {
        week,
        seconds,
        time_status: Some(180),
        data,
    })
}

#[test]
fn time_running_backwards_is_a_gap() {
    let mut port = CompassPort::new("COM2", &dmc_config(TimingMode::BackToBack)).unwrap();
    let mut out = feed(&mut port, at(10.0), b"S0320FFF60014cc\rS0320FF");
    out.extend(feed(&mut port, at(9.0), b"F60014cc\rS0320FFF60014cc\r"));
    out.extend(port.finish());
    let status: Vec<_> = out.iter().map(|r| r.status()).collect();
    assert_eq!(status, ["ok", "gap", "gap", "ok"]);
    assert_eq!(port.counters().gaps.get("time_backwards"), Some(&1));
    assert_eq!(out[1].raw, b"S0320FF");
    assert_eq!(out[2].raw, b"F60014cc\r");
}

#[test]
fn week_rollover() {
    // A continuous rollover (week w, 604 799.99 → w + 1, 0.02) is no gap: the record spans it intact.
    let mut port = CompassPort::new("COM2", &dmc_config(TimingMode::BackToBack)).unwrap();
    let mut out = port.push_chunk(Chunk {
        week: 2398,
        seconds: 604_799.99,
        time_status: Some(180),
        data: b"S0320FFF",
    });
    out.extend(port.push_chunk(Chunk {
        week: 2399,
        seconds: 0.02,
        time_status: Some(180),
        data: b"60014cc\r",
    }));
    assert_eq!(out.len(), 1);
    assert_eq!(out[0].status(), "ok");
    let t = out[0].first_byte_time();
    assert_eq!(t.week, 2398);
    assert!((t.seconds - (604_799.99 - 7.0 * TAU)).abs() < 1e-6);
    assert_eq!(out[0].chunk_tags[1].gps_week, 2399);
    assert_eq!(port.counters().gap_count(), 0);
    // An OEM3 1024-week wrap (or a seconds wrap without a week increment) runs time backwards: a gap.
    let mut port = CompassPort::new("COM2", &dmc_config(TimingMode::BackToBack)).unwrap();
    let mut out = port.push_chunk(Chunk {
        week: 1023,
        seconds: 604_799.99,
        time_status: None,
        data: b"S0320FFF",
    });
    out.extend(port.push_chunk(Chunk {
        // The raw MiLLennium week wraps 1023 → 0; callers unwrap it (novatel.md §6.1), and a wrapped week
        // reaching the re-assembler is a discontinuity, never a join.
        week: 0,
        seconds: 0.02,
        time_status: None,
        data: b"60014cc\r",
    }));
    out.extend(port.push_chunk(Chunk {
        week: 1023,
        seconds: 604_799.5,
        time_status: None,
        data: b"S0320FFF60014cc\r",
    }));
    out.extend(port.finish());
    // The wrapped week cuts and resynchronises (skip past the next CR): nothing is joined across it.
    // The record after it lies whole in a chunk with a usable tag again, and decodes (a tag becoming
    // usable is no evidence of missing bytes).
    let status: Vec<_> = out.iter().map(|r| (r.status(), r.raw.len())).collect();
    assert_eq!(status, [("gap", 8), ("gap", 8), ("ok", 16)]);
    assert_eq!(port.counters().gaps.get("time_discontinuity"), Some(&1));
    let mut port = CompassPort::new("COM2", &dmc_config(TimingMode::BackToBack)).unwrap();
    let mut out = port.push_chunk(Chunk {
        week: 2398,
        seconds: 604_799.99,
        time_status: None,
        data: b"S0320FFF",
    });
    out.extend(port.push_chunk(Chunk {
        week: 2398,
        seconds: 0.02,
        time_status: None,
        data: b"60014cc\rS0320FFF60014cc\r",
    }));
    assert_eq!(port.counters().gaps.get("time_backwards"), Some(&1));
    assert_eq!(out.iter().filter(|r| r.status() == "ok").count(), 1);
}

#[test]
fn reported_gap_cuts_the_frame_and_resyncs() {
    let mut port = CompassPort::new("COM2", &dmc_config(TimingMode::BackToBack)).unwrap();
    let mut out = feed(&mut port, at(10.0), b"S0320FFF60014cc\rS0C80FC");
    out.extend(port.report_gap(GapEvidence::CrcFailedFrame));
    assert_eq!(out.last().map(|r| r.status()), Some("gap"));
    out.extend(feed(&mut port, at(10.2), b"180190cc\rS18FF00C8FF38cc\r"));
    let status: Vec<_> = out.iter().map(|r| (r.status(), r.raw.len())).collect();
    assert_eq!(status, [("ok", 16), ("gap", 7), ("gap", 9), ("ok", 16)]);
    assert_eq!(port.counters().gaps.get("reported"), Some(&1));
    assert_eq!(port.counters().records, 2);
    assert_eq!(port.counters().errors, 2);
}

#[test]
fn garbage_overflow_and_truncation() {
    let mut port = CompassPort::new("COM2", &dmc_config(TimingMode::BackToBack)).unwrap();
    let junk = [b'x'; 200];
    let mut out = Vec::new();
    let mut t = at(50.0);
    for piece in junk.chunks(80) {
        t += 0.2;
        out.extend(feed(&mut port, t, piece));
    }
    out.extend(feed(
        &mut port,
        t + 0.1,
        b"zz\rS0320FFF60014cc\rS0320FFG60014cc\rS0320",
    ));
    out.extend(port.finish());
    let status: Vec<_> = out.iter().map(|r| r.status()).collect();
    assert_eq!(
        status,
        ["too_long", "too_long", "ok", "bad_hex", "truncated"],
        "{out:?}"
    );
    assert_eq!(out[0].raw.len(), 128);
    assert_eq!(out[1].raw.len(), 200 - 128 + 3);
    let c = port.counters();
    assert_eq!((c.records, c.errors), (1, 4));
    assert_eq!(c.by_status.get("too_long"), Some(&2));
    assert_eq!(c.bytes, 200 + 3 + 16 + 16 + 5);
}

#[test]
fn hmr_sentences_across_chunks_with_garbage_and_bad_checksums() {
    let text = b"junk$PTNTHPR,59.6,N,-0.2,N,-3.0,N*0F\r\n$PTNTHPR,59.6,N,-0.2,N,-3.0,N*0E\r\n$HCHDT,86.2,T*15\r\n";
    let cfg = PortConfig::hmr3000(PassFamily::Oem4Plus, 19_200);
    for cut in 1..text.len() {
        let mut port = CompassPort::new("COM3", &cfg).unwrap();
        let (a, b) = text.split_at(cut);
        let mut out = feed(&mut port, at(1.0), a);
        out.extend(feed(&mut port, at(1.01), b));
        out.extend(port.finish());
        let status: Vec<_> = out.iter().map(|r| r.status()).collect();
        assert_eq!(status, ["garbage", "ok", "checksum", "ok"], "cut {cut}");
        assert_eq!(out[1].azimuth_deg(), Some(59.6));
        assert_eq!(out[1].decoder, "hmr3000");
        assert_eq!(
            out[2].result,
            Err(RecordError::Checksum {
                expected: "0F".into(),
                found: "0E".into()
            })
        );
        let c = port.counters();
        assert_eq!((c.records, c.errors), (2, 2));
    }
}

#[test]
fn hmr_sentence_chunks_are_anchors_of_their_own() {
    // Each sentence closes its chunk with CR LF, so back-to-back timing is exact (§1.2).
    let cfg = PortConfig::hmr3000(PassFamily::Oem4Plus, 19_200);
    let tau = 10.0 / 19_200.0;
    let mut port = CompassPort::new("COM2", &cfg).unwrap();
    let s = b"$PTNTHPR,59.6,N,-0.2,N,-3.0,N*0F\r\n";
    let out = feed(&mut port, at(7.0), s);
    assert_eq!(out[0].estimator(), Estimator::BackToBack);
    assert!((out[0].timing.first_byte_s - (at(7.0) - (s.len() - 1) as f64 * tau)).abs() < 1e-6);
    assert!((out[0].timing.last_byte_s - at(7.0)).abs() < 1e-6);
}

#[test]
fn timer_closed_chunks_give_upper_bounds() {
    let mut port = CompassPort::new("COM2", &dmc_config(TimingMode::BackToBack)).unwrap();
    let mut out = feed(&mut port, at(20.0), b"S0320FFF60014cc\r");
    out.extend(feed(&mut port, at(20.5), b"S0320FFF60014cc\r"));
    assert_eq!(out[1].estimator(), Estimator::UpperBound);
    // Lower bound: the previous chunk's last byte + 1·τ.
    let width = (at(20.5) - 15.0 * TAU) - (at(20.0) + TAU);
    assert!((out[1].timing.uncertainty_s - width).abs() < 1e-6);
    assert!(out[1].chunk_tags[0].timer_closed);
}

#[test]
fn untimed_chunks_and_multiple_ports() {
    let mut ports = CompassPorts::new(dmc_config(TimingMode::BackToBack)).unwrap();
    let source = pass_log_source(234).unwrap();
    assert_eq!(source, "COM2");
    let mut out = ports.push(
        source,
        Chunk {
            week: 0,
            seconds: 4005.0,
            time_status: Some(20),
            data: b"S0320FFF60014cc\r",
        },
    );
    out.extend(ports.push(
        "COM3",
        Chunk {
            week: WEEK,
            seconds: 5.0,
            time_status: Some(180),
            data: b"S0320FFF60014cc\r",
        },
    ));
    out.extend(ports.push(
        source,
        Chunk {
            week: WEEK,
            seconds: 6.0,
            time_status: Some(180),
            data: b"S0320FF",
        },
    ));
    out.extend(ports.finish());
    assert!(!out[0].timed && out[0].time_status == Some(20));
    assert!(out[1].timed);
    let counters: Vec<_> = ports
        .counters()
        .map(|(p, c)| (p.to_string(), c.records, c.errors, c.untimed_chunks))
        .collect();
    assert_eq!(
        counters,
        [("COM2".to_string(), 1, 1, 1), ("COM3".to_string(), 1, 0, 0)]
    );
    // Time becoming known mid-stream is no gap: no byte is missing (attitude.md §1.4).
    assert_eq!(
        ports
            .get("COM2")
            .unwrap()
            .counters()
            .gaps
            .get("time_discontinuity"),
        None
    );
}

#[test]
fn oem3_records_are_their_own_chunks() {
    // MiLLennium closes a chunk on each CR: every DMC record is one COM2B chunk, timed back to back.
    let cfg = PortConfig::leica_dmc(PassFamily::Oem3);
    let mut port = CompassPort::new("COM2", &cfg).unwrap();
    let mut out = Vec::new();
    for k in 0..5u32 {
        let (week, seconds) = (1526 % 1024, 487_391.5 + f64::from(k) / 30.0);
        let frame = dmc_record(k);
        out.extend(port.push_chunk(Chunk {
            week,
            seconds,
            time_status: None,
            data: &frame,
        }));
    }
    assert_eq!(out.len(), 5);
    for (k, r) in out.iter().enumerate() {
        assert_eq!(r.estimator(), Estimator::BackToBack);
        assert_eq!(r.time_status, None);
        let expected = f64::from(502u32) * WEEK_S + 487_391.5 + k as f64 / 30.0 - 15.0 * TAU;
        assert!((r.timing.first_byte_s - expected).abs() < 1e-6);
    }
}

#[test]
fn record_text_escaping() {
    let raw = b"S0320FFF600145B\r\\\x00\xff";
    let text = record::escape(raw);
    assert_eq!(text, "S0320FFF600145B\\x0d\\\\\\x00\\xff");
    assert_eq!(record::unescape(&text).as_deref(), Some(&raw[..]));
    assert_eq!(record::unescape("\\q"), None);
}

#[test]
fn first_byte_tags() {
    // `tag_marks = "first_byte"` (the MiLLennium reading, §1.2): t(k, i) = T_k + i·τ − bias.
    let mut cfg = PortConfig::leica_dmc(PassFamily::Oem3);
    cfg.reassembly.line.tag_marks = packmap_drivers::attitude::line::TagMarks::FirstByte;
    cfg.reassembly.line.tag_bias_s = 0.001;
    cfg.timing = TimingMode::Anchored;
    let frames = frames(120);
    let s = Stream::periodic(&frames, 30.0, at(400.0), 0, &[]);
    // One chunk per record (OEM3 closes on CR), tagged with its first byte's time plus the bias.
    let mut port = CompassPort::new("COM2", &cfg).unwrap();
    let mut out = Vec::new();
    for (offset, t, frame) in &s.records {
        let (week, seconds) = week_seconds(t + 0.001);
        assert_eq!(&s.bytes[*offset..offset + frame.len()], &frame[..]);
        out.extend(port.push_chunk(Chunk {
            week,
            seconds,
            time_status: None,
            data: frame,
        }));
    }
    out.extend(port.finish());
    assert_eq!(out.len(), 120);
    for (r, (_, t, _)) in out.iter().zip(&s.records) {
        assert_eq!(r.estimator(), Estimator::Anchor);
        assert!((r.timing.first_byte_s - t).abs() < 1e-6, "{:?}", r.timing);
        assert!((r.timing.last_byte_s - (t + 15.0 * TAU)).abs() < 1e-6);
    }
}

#[test]
fn per_port_configuration_and_first_byte_time() {
    let mut ports = CompassPorts::new(dmc_config(TimingMode::BackToBack)).unwrap();
    ports
        .configure_port("COM3", &PortConfig::hmr3000(PassFamily::Oem4Plus, 19_200))
        .unwrap();
    let dmc = ports.push(
        "COM2",
        Chunk {
            week: WEEK,
            seconds: 10.0,
            time_status: Some(180),
            data: b"S0320FFF60014cc\r",
        },
    );
    let hmr = ports.push(
        "COM3",
        Chunk {
            week: WEEK,
            seconds: 11.0,
            time_status: Some(180),
            data: b"$HCHDT,86.2,T*15\r\n",
        },
    );
    assert_eq!((dmc[0].decoder, hmr[0].decoder), ("leica_dmc", "hmr3000"));
    let first = ports
        .get("COM2")
        .unwrap()
        .counters()
        .first_timed_byte_s
        .unwrap();
    assert!((first - (at(10.0) - 15.0 * TAU)).abs() < 1e-6);
    let mut bad = dmc_config(TimingMode::BackToBack);
    bad.reassembly.line.baud = 0;
    assert!(ports.configure_port("COM1", &bad).is_err());
    assert!(CompassPorts::new(bad).is_err());
}

#[test]
fn frozen_tags_do_not_hold_records_forever() {
    // A receiver without time repeats one week-0 tag: the anchored timer releases records anyway.
    let mut port = CompassPort::new("COM2", &dmc_config(TimingMode::Anchored)).unwrap();
    let record = dmc_record(1);
    let mut released = 0;
    for _ in 0..3000 {
        let out = port.push_chunk(Chunk {
            week: 0,
            seconds: 12.0,
            time_status: Some(20),
            data: &record,
        });
        released += out.len();
    }
    assert!(released >= 3000 - 1025, "{released}");
    released += port.finish().len();
    assert_eq!(released, 3000);
}
