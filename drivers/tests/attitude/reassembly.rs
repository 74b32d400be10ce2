//! The re-assembler alone: byte receive times and gap verdicts (attitude.md §1.2, §1.4).

use packmap_drivers::attitude::line::{CharFormat, LineTiming, TagMarks};
use packmap_drivers::attitude::reassembly::{
    Chunk, GapEvidence, GapReason, PassFamily, Reassembler, ReassemblerConfig, WEEK_S,
};

fn chunk(seconds: f64, data: &[u8]) -> Chunk<'_> {
    Chunk {
        week: 2398,
        seconds,
        time_status: Some(180),
        data,
    }
}

#[test]
fn character_times() {
    // §1.2: 10 bits for 8N1 or 7E1, 11 for 8E1/8O1/8N2, 12 for 8E2; τ = 1.041 667 ms at 9600 8N1.
    let f = |data_bits, parity, stop_bits| {
        CharFormat {
            data_bits,
            parity,
            stop_bits,
        }
        .bits_per_char()
    };
    assert_eq!(
        (
            f(8, false, 1),
            f(7, true, 1),
            f(8, true, 1),
            f(8, false, 2),
            f(8, true, 2)
        ),
        (10, 10, 11, 11, 12)
    );
    let line = LineTiming::default();
    assert!((line.char_time_s() - 1.041_667e-3).abs() < 1e-9);
}

#[test]
fn every_byte_gets_a_time() {
    let mut r = Reassembler::new(ReassemblerConfig::default());
    let a = r.push(chunk(100.0, b"abcd")).unwrap();
    let tau = 10.0 / 9600.0;
    let t0 = 2398.0 * WEEK_S + 100.0;
    let times: Vec<f64> = a.info.byte_times().collect();
    assert_eq!(times.len(), 4);
    for (i, t) in times.iter().enumerate() {
        assert!((t - (t0 - (3 - i) as f64 * tau)).abs() < 1e-6);
    }
    assert!(a.info.timer_closed && a.gap_before.is_none());
    let b = r.push(chunk(100.5, b"ef\r\n")).unwrap();
    assert!(!b.info.timer_closed, "closed by CR LF");
    assert_eq!((b.info.index, b.info.stream_offset), (1, 4));
    // Lower bound of byte 0: the previous chunk's last byte + τ.
    assert!((b.info.lower_bound(0).unwrap() - (t0 + tau)).abs() < 1e-6);
    assert_eq!(r.push(chunk(101.0, b"")), None);
}

#[test]
fn first_byte_model_and_bias() {
    let line = LineTiming {
        tag_marks: TagMarks::FirstByte,
        tag_bias_s: 0.002,
        ..LineTiming::default()
    };
    let mut r = Reassembler::new(ReassemblerConfig {
        line,
        family: PassFamily::Oem3,
        ..ReassemblerConfig::default()
    });
    let a = r.push(chunk(7.0, b"xyz\r")).unwrap();
    let t0 = 2398.0 * WEEK_S + 7.0;
    assert!((a.info.byte_time(0) - (t0 - 0.002)).abs() < 1e-6);
    assert!((a.info.byte_time(3) - (t0 + 3.0 * line.char_time_s() - 0.002)).abs() < 1e-6);
    assert!(!a.info.timer_closed, "OEM3 closes on a bare CR");
    assert_eq!(a.info.anchor_byte(), Some(0));
}

#[test]
fn gap_verdicts() {
    let mut r = Reassembler::new(ReassemblerConfig::default());
    // A streaming line: 80-byte chunks every 1/6 s teach the byte rate.
    let full = [b'x'; 80];
    let mut t = 10.0;
    for _ in 0..6 {
        assert_eq!(r.push(chunk(t, &full)).unwrap().gap_before, None);
        t += 1.0 / 6.0;
    }
    // One chunk missing: 1/6 s more than the byte rate explains.
    t += 1.0 / 6.0;
    match r.push(chunk(t, &full)).unwrap().gap_before {
        Some(GapReason::Idle { excess_s }) => {
            assert!((excess_s - 1.0 / 6.0).abs() < 1e-3, "{excess_s}")
        }
        other => panic!("{other:?}"),
    }
    // Backwards.
    assert!(matches!(
        r.push(chunk(t - 1.0, &full)).unwrap().gap_before,
        Some(GapReason::TimeBackwards { .. })
    ));
    // Reported by the caller.
    r.report_gap(GapEvidence::LengthMismatch);
    let next = r.push(chunk(t + 1.0, &full)).unwrap();
    assert_eq!(
        next.gap_before,
        Some(GapReason::Reported(GapEvidence::LengthMismatch))
    );
    // Time lost (week 0).
    let lost = r
        .push(Chunk {
            week: 0,
            seconds: 5.0,
            time_status: Some(20),
            data: &full,
        })
        .unwrap();
    assert_eq!(lost.gap_before, Some(GapReason::TimeDiscontinuity));
    assert!(!lost.info.timed && lost.info.anchor_byte().is_none());
}
