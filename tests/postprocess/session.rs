//! Reading sessions (postprocess.md §1.1, §7.7): segments in number order, an unfinished `.mcap.part`
//! truncated mid-chunk yields every mark before the cut and the report says so; records are ordered by
//! GPS time; duplicates are dropped by (channel, sequence).

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use packmap::record::session::{ReadOptions, expand_session_paths, read_session};
use packmap::record::sink::{McapSink, RawChannelInfo};
use packmap::record::{self, CameraMark, Header, TimeFields};

fn mark(number: u64, seconds: f64) -> CameraMark {
    CameraMark {
        time: TimeFields::receiver(
            2398,
            seconds,
            "FINESTEERING",
            Some(180),
            1_766_687_527_000_000_000,
        ),
        header: Header {
            message: "MARK1TIME".into(),
            message_id: 1130,
            format: "binary".into(),
            port: "COM1".into(),
            sequence: Some(0),
            idle_time_pct: Some(80.0),
            receiver_status: Some(0),
            sw_version: Some(17007),
        },
        mark_input: "MARK1".into(),
        mark_number: number,
        receiver_week: 2398,
        receiver_seconds: seconds,
        clock_offset_s: 0.0,
        clock_offset_sigma_s: 1e-8,
        utc_offset_s: -18.0,
        clock_status: "VALID".into(),
        clock_status_code: 0,
        exposure_offset_s: 0.0,
        exposure_gps_seconds: seconds,
    }
}

/// Write marks (number, seconds, sequence) into a zstd MCAP, flushing (closing the chunk) after each,
/// with 200 raw blocks of filler between marks so that chunks have some size. Returns the file length
/// after each mark's chunk was closed.
fn write_segment(path: &Path, marks: &[(u64, f64, u32)], finish: bool) -> Vec<u64> {
    let file = File::create(path).expect("create");
    let mut sink = McapSink::open(
        "test",
        BufWriter::new(file),
        None,
        true,
        &RawChannelInfo::default(),
    )
    .expect("sink");
    let mut ends = Vec::new();
    let mut raw_seq = 0;
    for (number, seconds, sequence) in marks {
        for _ in 0..200 {
            let filler: Vec<u8> = (0..64u32).map(|i| (i * 7 + raw_seq) as u8).collect();
            sink.write_message(record::RAW.id, raw_seq, 1, 1, &filler)
                .expect("raw");
            raw_seq += 1;
        }
        let json = serde_json::to_vec(&mark(*number, *seconds)).expect("json");
        sink.write_message(record::CAMERA_MARK.id, *sequence, 1, 1, &json)
            .expect("mark");
        sink.flush().expect("flush");
        ends.push(std::fs::metadata(path).expect("len").len());
    }
    if finish {
        sink.finish().expect("finish");
    } else {
        drop(sink);
    }
    ends
}

#[test]
fn an_unfinished_segment_yields_every_mark_before_the_cut() {
    let dir = tempfile::tempdir().expect("tmp");
    let session = dir.path().join("20260612T081500Z");
    std::fs::create_dir(&session).expect("dir");
    // Segment 1, finished: marks 1–3, written out of time order (arrival order ≠ GPS order), and mark 3
    // repeated in segment 2 with the same sequence (a duplicate).
    write_segment(
        &session.join("0001.mcap"),
        &[(2, 20.0, 1), (1, 10.0, 0), (3, 30.0, 2)],
        true,
    );
    // Segment 2, unfinished: marks 4–9, cut in the middle of the chunk after mark 6.
    let part = session.join("0002.mcap.part");
    let marks: Vec<(u64, f64, u32)> = (4..10)
        .map(|n| (n, 10.0 * n as f64, n as u32 - 1))
        .collect();
    let mut with_dup = vec![(3, 30.0, 2)];
    with_dup.extend(marks);
    let ends = write_segment(&part, &with_dup, false);
    // ends[3] is the end of mark 6's chunk and its message index; the next record is the chunk of the
    // following 200 raw blocks and mark 7. Cut 30 bytes into it (inside the chunk record).
    let cut = ends[3] + 30;
    assert!(cut < ends[4]);
    let bytes = std::fs::read(&part).expect("read");
    std::fs::write(&part, &bytes[..cut as usize]).expect("truncate");

    let segments = expand_session_paths(std::slice::from_ref(&session)).expect("segments");
    assert_eq!(
        segments
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect::<Vec<_>>(),
        vec!["0001.mcap", "0002.mcap.part"]
    );
    let s = read_session(&segments, ReadOptions::default(), |_| {}).expect("read");
    let numbers: Vec<u64> = s.marks.iter().map(|m| m.mark_number).collect();
    assert_eq!(
        numbers,
        vec![1, 2, 3, 4, 5, 6],
        "every mark before the cut, in GPS order, once"
    );
    assert_eq!(s.duplicates, 1);
    assert!(s.segments[0].truncated.is_none());
    assert!(
        s.segments[1].truncated.is_some(),
        "the report says the tail was truncated"
    );
    // 4 marks (3 dup + 4, 5, 6) and 4 × 200 raw blocks before the cut.
    assert_eq!(s.segments[1].messages, 4 * 201);
    // Inputs are never modified.
    assert_eq!(std::fs::metadata(&part).expect("len").len(), cut);
}

#[test]
fn missing_session_paths_are_named() {
    let dir = tempfile::tempdir().expect("tmp");
    let missing = dir.path().join("nope");
    let e = expand_session_paths(std::slice::from_ref(&missing))
        .expect_err("missing")
        .to_string();
    assert!(
        e.starts_with(&missing.display().to_string()) && e.contains("no such session"),
        "{e}"
    );
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).expect("dir");
    let e = expand_session_paths(&[empty])
        .expect_err("empty")
        .to_string();
    assert!(e.contains("no segments"), "{e}");
}
