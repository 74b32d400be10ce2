//! Property tests of the framer (novatel.md §1.11): chunking invariance, full accounting on arbitrary
//! input, and robustness of real captures to corruption (bit flips, inserted and deleted bytes).

use std::collections::HashSet;
use std::sync::OnceLock;

use crate::framer_support::{
    CAPTURES, Framed, Owned, ascii_line, assert_accounts_for, capture, frame_chunked, frame_whole,
    long_frame, nmea_line, oem3_frame, short_frame,
};
use packmap_drivers::novatel::frame::Format;
use proptest::prelude::*;
use proptest::sample::Index;

/// The shared captures that are present, each with its framing (computed once per test binary).
fn captures() -> &'static [(&'static str, Vec<u8>, Framed)] {
    static CAPTURED: OnceLock<Vec<(&'static str, Vec<u8>, Framed)>> = OnceLock::new();
    CAPTURED.get_or_init(|| {
        CAPTURES
            .iter()
            .filter_map(|name| capture(name).map(|data| (*name, data.clone(), frame_whole(&data))))
            .collect()
    })
}

/// Pieces of a synthetic stream: every sync form, responses, prompts, and the bytes that start
/// candidates, so random concatenations exercise every branch of the framer.
fn piece() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        any::<Vec<u8>>(),
        prop::collection::vec(
            prop::sample::select(b"\xAA\x44\x12\x13\x11\x1C#%$<[]*\r\nOKERROR:Com1>".to_vec()),
            0..12
        ),
        (
            any::<u16>(),
            any::<u8>(),
            prop::collection::vec(any::<u8>(), 0..300)
        )
            .prop_map(|(id, t, body)| long_frame(id, t, &body)),
        (any::<u16>(), prop::collection::vec(any::<u8>(), 0..255))
            .prop_map(|(id, body)| short_frame(id, &body)),
        (any::<u32>(), prop::collection::vec(any::<u8>(), 0..300))
            .prop_map(|(id, body)| oem3_frame(id, &body)),
        "[A-Z]{1,8}[AR],COM1,0,80.0;[ -~]{0,60}".prop_map(|text| ascii_line('#', &text, "\r\n")),
        "[A-Z]{1,8}A,2101,1.0;[ -~]{0,40}".prop_map(|text| ascii_line('%', &text, "\n")),
        "GP[A-Z]{3},[0-9.,]{0,40}".prop_map(|text| nmea_line(&text)),
        prop::sample::select(vec![
            &b"<OK\r\n"[..],
            b"\r\n<OK\r\n[COM1]",
            b"<ERROR:Invalid\r\n",
            b"[USB1]\r\n",
            b"Com1>\r\n"
        ])
        .prop_map(<[u8]>::to_vec),
    ]
}

fn stream() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(piece(), 0..30).prop_map(|pieces| pieces.concat())
}

/// Split sizes for pushing a stream in chunks (the rest goes in one last push).
fn splits() -> impl Strategy<Value = Vec<usize>> {
    prop::collection::vec(prop_oneof![1..8usize, 1..4000usize], 0..120)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn synthetic_streams_are_chunking_invariant_and_fully_accounted(data in stream(), sizes in splits()) {
        let whole = frame_whole(&data);
        assert_accounts_for(&data, &whole);
        prop_assert_eq!(&frame_chunked(&data, sizes), &whole);
        prop_assert_eq!(&frame_chunked(&data, std::iter::repeat_n(1, data.len())), &whole);
    }

    #[test]
    fn captures_are_chunking_invariant(which in any::<Index>(), sizes in splits()) {
        let captured = captures();
        if captured.is_empty() {
            return Ok(());
        }
        let (name, data, whole) = which.get(captured);
        prop_assert_eq!(&frame_chunked(data, sizes), whole, "{}", name);
    }
}

/// One corruption of a stream at an original byte index.
#[derive(Debug, Clone)]
enum Damage {
    Flip { at: Index, bit: u8 },
    Insert { at: Index, byte: u8 },
    Delete { at: Index },
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        (any::<Index>(), 0..8u8).prop_map(|(at, bit)| Damage::Flip { at, bit }),
        (any::<Index>(), any::<u8>()).prop_map(|(at, byte)| Damage::Insert { at, byte }),
        any::<Index>().prop_map(|at| Damage::Delete { at }),
    ]
}

/// The damaged stream, where each original byte went (`None` if deleted), which original bytes were
/// touched (flipped or deleted, or for an insertion the byte it was inserted before), and where the
/// damage is in the new stream (changed or inserted bytes, and the places of deleted ones).
struct Damaged {
    data: Vec<u8>,
    moved_to: Vec<Option<usize>>,
    flipped_or_deleted: HashSet<usize>,
    inserted_before: HashSet<usize>,
    changed: Vec<bool>,
    cuts: Vec<usize>,
}

fn apply(original: &[u8], damages: &[Damage]) -> Damaged {
    let len = original.len();
    let mut flips = vec![0u8; len];
    let mut deleted = vec![false; len];
    let mut inserts: Vec<Vec<u8>> = vec![Vec::new(); len + 1];
    let mut out = Damaged {
        data: Vec::new(),
        moved_to: Vec::new(),
        flipped_or_deleted: HashSet::new(),
        inserted_before: HashSet::new(),
        changed: Vec::new(),
        cuts: Vec::new(),
    };
    for damage in damages {
        match damage {
            Damage::Flip { at, bit } => {
                let at = at.index(len);
                flips[at] ^= 1 << bit;
                out.flipped_or_deleted.insert(at);
            }
            Damage::Insert { at, byte } => {
                let at = at.index(len + 1);
                inserts[at].push(*byte);
                out.inserted_before.insert(at);
            }
            Damage::Delete { at } => {
                let at = at.index(len);
                deleted[at] = true;
                out.flipped_or_deleted.insert(at);
            }
        }
    }
    for (k, &byte) in original.iter().enumerate() {
        for &inserted in &inserts[k] {
            out.data.push(inserted);
            out.changed.push(true);
        }
        if deleted[k] {
            out.moved_to.push(None);
            out.cuts.push(out.data.len());
        } else {
            out.moved_to.push(Some(out.data.len()));
            out.data.push(byte ^ flips[k]);
            out.changed.push(flips[k] != 0);
        }
    }
    for &inserted in &inserts[len] {
        out.data.push(inserted);
        out.changed.push(true);
    }
    out
}

impl Damaged {
    /// Whether the corruption touched the original range `start..end`: a byte in it flipped or deleted,
    /// or a byte inserted strictly inside it.
    fn touches(&self, start: usize, end: usize) -> bool {
        self.flipped_or_deleted
            .iter()
            .any(|&k| (start..end).contains(&k))
            || self.inserted_before.iter().any(|&k| start < k && k < end)
    }

    /// Whether the damaged-stream range `start..end` contains damage.
    fn contains_damage(&self, start: usize, end: usize) -> bool {
        self.changed[start..end].iter().any(|&c| c)
            || self.cuts.iter().any(|&c| start < c && c < end)
    }
}

/// An ASCII log with the hex digits of its `*xxxxxxxx` CRC in upper case, to compare logs whatever
/// the case of their CRC.
fn crc_in_upper_case(bytes: &[u8]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    if let Some(star) = out.iter().rposition(|&b| b == b'*') {
        for b in out.iter_mut().skip(star + 1).take(8) {
            b.make_ascii_uppercase();
        }
    }
    out
}

/// Formats whose check is an 8-bit XOR (novatel.md §6.1): a corruption passes it with probability
/// 1/256, so a frame of these formats that was not in the input is tolerated where it covers damage.
fn weakly_checked(format: Format) -> bool {
    matches!(format, Format::Oem3Binary | Format::Nmea)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn corrupted_captures_yield_no_new_frames_and_keep_untouched_ones(
        which in any::<Index>(),
        damages in prop::collection::vec(damage(), 1..8),
    ) {
        let captured = captures();
        if captured.is_empty() {
            return Ok(());
        }
        let (name, original, framed) = which.get(captured);
        let damaged = apply(original, &damages);
        let result = frame_whole(&damaged.data);
        assert_accounts_for(&damaged.data, &result);

        // No frame that was not in the input (CRC-32 formats; 8-bit checks only where damage is).
        let known: HashSet<&[u8]> = framed.frames().map(|(_, _, bytes)| bytes).collect();
        let known_crc_case: HashSet<Vec<u8>> =
            framed.frames().map(|(_, _, bytes)| crc_in_upper_case(bytes)).collect();
        let mut tolerated = Vec::new();
        for (format, offset, bytes) in result.frames() {
            // A flipped case bit in the hex CRC of an ASCII log ('a' ↔ 'A'; receivers send either)
            // leaves the same log with the same checksum value: not a new frame.
            if known.contains(bytes) || known_crc_case.contains(&crc_in_upper_case(bytes)) {
                continue;
            }
            let start = usize::try_from(offset).unwrap();
            prop_assert!(
                weakly_checked(format) && damaged.contains_damage(start, start + bytes.len()),
                "{}: new {:?} frame at {} ({} bytes)", name, format, offset, bytes.len()
            );
            tolerated.push(start..start + bytes.len());
        }

        // Every frame the corruption did not touch is still decoded, where it was moved to.
        let found: HashSet<(u64, &[u8])> = result.frames().map(|(_, offset, bytes)| (offset, bytes)).collect();
        for (_, offset, bytes) in framed.frames() {
            let start = usize::try_from(offset).unwrap();
            let end = start + bytes.len();
            if damaged.touches(start, end) {
                continue;
            }
            let Some(moved) = damaged.moved_to[start] else { continue };
            if tolerated.iter().any(|r| r.start < moved + bytes.len() && moved < r.end) {
                continue;
            }
            prop_assert!(
                found.contains(&(moved as u64, bytes)),
                "{}: untouched frame at {} (now {}) lost; damage {:?}", name, offset, moved, damages
            );
        }
    }
}

#[test]
fn untouched_frames_survive_a_lost_byte_in_every_frame_of_one_capture() {
    // Deterministic companion of the property: delete the 10th byte of every other frame of the
    // OEMV capture; every frame in between is still found.
    let Some((_, original, framed)) = captures()
        .iter()
        .find(|(name, _, _)| *name == "oemv_200911218.gps")
    else {
        return;
    };
    let frames: Vec<(u64, usize)> = framed
        .frames()
        .map(|(_, offset, bytes)| (offset, bytes.len()))
        .collect();
    let mut data = Vec::new();
    let mut kept = Vec::new();
    let mut at = 0usize;
    for (k, &(offset, len)) in frames.iter().enumerate() {
        let start = usize::try_from(offset).unwrap();
        data.extend_from_slice(&original[at..start]);
        let frame = &original[start..start + len];
        if k % 2 == 0 {
            data.extend_from_slice(&frame[..9]);
            data.extend_from_slice(&frame[10..]);
        } else {
            kept.push(frame.to_vec());
            data.extend_from_slice(frame);
        }
        at = start + len;
    }
    data.extend_from_slice(&original[at..]);
    let result = frame_whole(&data);
    assert_accounts_for(&data, &result);
    let decoded: Vec<Vec<u8>> = result
        .events
        .iter()
        .filter_map(|e| match e {
            Owned::Frame { bytes, .. } => Some(bytes.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(decoded, kept);
}
