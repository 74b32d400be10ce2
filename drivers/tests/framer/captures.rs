//! Every shared capture decodes to exactly the facts of novatel.md §7: frames per message, responses
//! (and their offsets), unknown bytes (and the unknown runs the spec lists), no CRC errors, every byte
//! accounted for, and byte-at-a-time framing equal to whole-file framing.

use std::collections::BTreeMap;

use crate::framer_support::{
    Framed, Owned, assert_accounts_for, capture, frame_bytewise, frame_whole,
};
use packmap_drivers::novatel::frame::{Format, Frame, ResponseForm};
use packmap_drivers::novatel::message;

/// Expected facts of one capture (novatel.md §7).
struct Expected {
    name: &'static str,
    bytes: usize,
    frames: usize,
    responses: usize,
    unknown: usize,
    by_message: &'static [(&'static str, usize)],
}

const EXPECTED: &[Expected] = &[
    Expected {
        name: "oemv_200911218.gps",
        bytes: 262_144,
        frames: 317,
        responses: 5,
        unknown: 53,
        by_message: &[
            ("RAWWAASFRAME", 90),
            ("TRACKSTAT", 50),
            ("BESTPOS", 49),
            ("SATVIS", 49),
            ("RANGECMP", 46),
            ("RAWEPHEM", 25),
            ("GLOEPHEMERIS", 8),
        ],
    },
    Expected {
        name: "oem3_20090410.gps",
        bytes: 14_343,
        frames: 73,
        responses: 0,
        unknown: 933,
        by_message: &[
            ("ALMB", 30),
            ("REPB", 23),
            ("FRMB", 11),
            ("RGEB", 7),
            ("IONB", 1),
            ("UTCB", 1),
        ],
    },
    Expected {
        name: "oem7_bestutm_responses.gps",
        bytes: 551,
        frames: 3,
        responses: 3,
        unknown: 21,
        by_message: &[("BESTUTM", 2), ("VERSION", 1)],
    },
    Expected {
        name: "oem7_time.gps",
        bytes: 456,
        frames: 6,
        responses: 0,
        unknown: 0,
        by_message: &[("TIME", 6)],
    },
    Expected {
        name: "oem7_rxstatus.gps",
        bytes: 360,
        frames: 3,
        responses: 0,
        unknown: 0,
        by_message: &[("RXSTATUS", 3)],
    },
    Expected {
        name: "oem7_bestpos.gps",
        bytes: 2720,
        frames: 26,
        responses: 8,
        unknown: 64,
        by_message: &[
            ("INSPVAS", 10),
            ("BESTPOS", 5),
            ("BESTVEL", 5),
            ("PSRDOP2", 2),
            ("INSPVAX", 2),
            ("BESTUTM", 2),
        ],
    },
    Expected {
        name: "oem7_align.gps",
        bytes: 960,
        frames: 12,
        responses: 0,
        unknown: 0,
        by_message: &[("HEADING2", 12)],
    },
    Expected {
        name: "oem7_ins1.gps",
        bytes: 28_740,
        frames: 284,
        responses: 0,
        unknown: 0,
        by_message: &[
            ("INSPVAS", 243),
            ("INSSTDEV", 29),
            ("CORRIMUS", 10),
            ("INSCONFIG", 2),
        ],
    },
    Expected {
        name: "oem7_ins2.gps",
        bytes: 65_748,
        frames: 835,
        responses: 0,
        unknown: 0,
        by_message: &[
            ("IMURATECORRIMUS", 766),
            ("INSPVAS", 62),
            ("INSPVAX", 6),
            ("INSCONFIG", 1),
        ],
    },
    Expected {
        name: "oem7_icom_bestpos_bestvel_psrdop2.gps",
        bytes: 8527,
        frames: 109,
        responses: 0,
        unknown: 7,
        by_message: &[("PSRDOP2", 43), ("BESTPOS", 33), ("BESTVEL", 33)],
    },
];

/// Frames per message name, through the typed decoder (names without format suffix, novatel.md §2.2).
fn by_message(framed: &Framed) -> BTreeMap<String, usize> {
    let mut counts = BTreeMap::new();
    for (format, offset, bytes) in framed.frames() {
        let decoded = message::decode(&Frame {
            format,
            bytes,
            offset,
        })
        .unwrap_or_else(|e| panic!("frame at {offset} ({format:?}) does not decode: {e}"));
        *counts
            .entry(decoded.display_name().to_string())
            .or_default() += 1;
    }
    counts
}

fn unknown_runs(framed: &Framed) -> Vec<(u64, &[u8])> {
    framed
        .events
        .iter()
        .filter(|e| matches!(e, Owned::Prompt { .. } | Owned::Unknown { .. }))
        .map(|e| (e.offset(), e.bytes()))
        .collect()
}

fn response_offsets(framed: &Framed) -> Vec<u64> {
    framed.responses().map(Owned::offset).collect()
}

#[test]
fn every_capture_decodes_to_the_spec_counts() {
    for expected in EXPECTED {
        let Some(data) = capture(expected.name) else {
            return;
        };
        let framed = frame_whole(&data);
        let name = expected.name;
        assert_eq!(data.len(), expected.bytes, "{name}: bytes");
        assert_accounts_for(&data, &framed);
        assert_eq!(framed.crc_errors, 0, "{name}: crc_errors");
        assert_eq!(framed.frames().count(), expected.frames, "{name}: frames");
        assert_eq!(
            framed.responses().count(),
            expected.responses,
            "{name}: responses"
        );
        assert_eq!(
            framed.unknown_bytes(),
            expected.unknown,
            "{name}: unknown bytes"
        );
        let want: BTreeMap<String, usize> = expected
            .by_message
            .iter()
            .map(|(n, c)| ((*n).to_string(), *c))
            .collect();
        assert_eq!(by_message(&framed), want, "{name}: by_message");
    }
}

#[test]
fn every_capture_frames_identically_byte_at_a_time() {
    for expected in EXPECTED {
        let Some(data) = capture(expected.name) else {
            return;
        };
        assert_eq!(
            frame_bytewise(&data),
            frame_whole(&data),
            "{}",
            expected.name
        );
    }
}

#[test]
fn oemv_responses_prompts_and_truncated_tail() {
    let Some(data) = capture("oemv_200911218.gps") else {
        return;
    };
    let framed = frame_whole(&data);
    assert_eq!(response_offsets(&framed), [9438, 9451, 9464, 9477, 9490]);
    assert!(framed.responses().all(|r| matches!(r, Owned::Response { form: ResponseForm::Abbreviated, bytes, .. } if bytes == b"<OK\r\n")));
    let runs = unknown_runs(&framed);
    // novatel.md §7: `\r\n` @9436, `[USB1]\r\n` ×4, `[USB1]` (a prompt ends at `]`; the CR LF after
    // it is unknown bytes of its own), then the truncated GLOEPHEMERIS.
    let mut want: Vec<(u64, &[u8])> = vec![(9436, b"\r\n")];
    for at in [9443u64, 9456, 9469, 9482] {
        want.push((at, b"[USB1]"));
        want.push((at + 6, b"\r\n"));
    }
    want.push((9495, b"[USB1]"));
    let tail = &data[262_131..];
    assert_eq!(
        tail,
        [
            0xaa, 0x44, 0x12, 0x1c, 0xd3, 0x02, 0x02, 0xa0, 0x90, 0x00, 0x03, 0x00, 0x55
        ]
    );
    want.push((262_131, tail));
    assert_eq!(runs, want);
    // All frames long binary with a 28-byte header and message type 0x02 (novatel.md §7).
    assert!(
        framed
            .frames()
            .all(|(format, _, bytes)| format == Format::Binary
                && bytes[3] == 28
                && bytes[6] == 0x02)
    );
    let first_bestpos = framed
        .frames()
        .find(|(_, _, b)| u16::from_le_bytes([b[4], b[5]]) == 42 && b[13] == 180);
    assert_eq!(first_bestpos.map(|(_, offset, _)| offset), Some(10257));
    let first_rangecmp = framed
        .frames()
        .find(|(_, _, b)| u16::from_le_bytes([b[4], b[5]]) == 140);
    assert_eq!(
        first_rangecmp.map(|(_, offset, bytes)| (offset, bytes.len())),
        Some((9501, 756))
    );
}

#[test]
fn oem3_prompts_and_truncated_rgeb() {
    let Some(data) = capture("oem3_20090410.gps") else {
        return;
    };
    let framed = frame_whole(&data);
    let runs = unknown_runs(&framed);
    // `Com1>\r\n` at 0, 919, 3410, 4145 (the prompt, then its CR LF), then the truncated RGEB.
    let mut want: Vec<(u64, &[u8])> = Vec::new();
    for at in [0u64, 919, 3410, 4145] {
        want.push((at, b"Com1>"));
        want.push((at + 5, b"\r\n"));
    }
    assert_eq!(runs[..8], want[..]);
    assert_eq!(runs[8].0, 13_438);
    assert_eq!(runs[8].1.len(), 905, "truncated RGEB: 905 of 912 bytes");
    assert_eq!(runs.len(), 9);
    let prompts = framed
        .events
        .iter()
        .filter(|e| matches!(e, Owned::Prompt { .. }))
        .count();
    assert_eq!(prompts, 4);
    let (format, offset, first) = framed.frames().next().unwrap();
    assert_eq!((format, offset, first.len()), (Format::Oem3Binary, 7, 912));
    assert_eq!(
        &first[..12],
        [0xaa, 0x44, 0x11, 0xa5, 0x20, 0, 0, 0, 0x90, 0x03, 0, 0]
    );
}

#[test]
fn bestutm_lf_only_responses_and_frames() {
    let Some(data) = capture("oem7_bestutm_responses.gps") else {
        return;
    };
    let framed = frame_whole(&data);
    assert_eq!(response_offsets(&framed), [1, 124, 347]);
    let frames: Vec<(Format, u64, usize)> =
        framed.frames().map(|(f, o, b)| (f, o, b.len())).collect();
    assert_eq!(
        frames,
        [
            (Format::Binary, 11, 112),
            (Format::Ascii, 134, 212),
            (Format::Ascii, 357, 194)
        ]
    );
    let runs: Vec<(u64, &[u8])> = unknown_runs(&framed);
    assert_eq!(
        runs,
        [
            (0, &b"\n"[..]),
            (5, b"[USB1]"),
            (123, b"\n"),
            (128, b"[USB1]"),
            (346, b"\n"),
            (351, b"[USB1]")
        ]
    );
}

#[test]
fn bestpos_responses_and_prompts() {
    let Some(data) = capture("oem7_bestpos.gps") else {
        return;
    };
    let framed = frame_whole(&data);
    assert_eq!(
        response_offsets(&framed),
        (0..8).map(|k| 2 + 13 * k).collect::<Vec<u64>>()
    );
    // `\r\n` + `[COM1]\r\n` × 7 + `[COM1]` (novatel.md §7).
    let runs = unknown_runs(&framed);
    let mut want: Vec<(u64, &[u8])> = vec![(0, b"\r\n")];
    for k in 0..7u64 {
        want.push((7 + 13 * k, b"[COM1]"));
        want.push((13 + 13 * k, b"\r\n"));
    }
    want.push((98, b"[COM1]"));
    assert_eq!(runs, want);
    let first_short = framed
        .frames()
        .find(|(format, _, _)| *format == Format::ShortBinary);
    assert_eq!(
        first_short.map(|(_, offset, bytes)| (offset, bytes[..12].to_vec())),
        Some((
            104,
            vec![
                0xaa, 0x44, 0x13, 0x58, 0xfc, 0x01, 0x56, 0x08, 0xf0, 0xc7, 0x33, 0x1e
            ]
        ))
    );
}

#[test]
fn icom_prompt_and_retransmitted_duplicates() {
    let Some(data) = capture("oem7_icom_bestpos_bestvel_psrdop2.gps") else {
        return;
    };
    let framed = frame_whole(&data);
    assert_eq!(unknown_runs(&framed), [(0, &b"[ICOM1]"[..])]);
    // 10 byte-identical repeats of the frame before: identical frames are separate frames.
    let frames: Vec<&[u8]> = framed.frames().map(|(_, _, bytes)| bytes).collect();
    let repeats = frames.windows(2).filter(|pair| pair[0] == pair[1]).count();
    assert_eq!(repeats, 10);
    assert_eq!(framed.frames().next().map(|(_, offset, _)| offset), Some(7));
}
