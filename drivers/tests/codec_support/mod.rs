//! Helpers shared by the typed-decoder tests: hex, frames built straight from bytes (these tests exercise
//! the decoders, not the framer), and the shared captures.

#![allow(dead_code)] // each test binary uses a different subset

use packmap_drivers::novatel::frame::{Format, Frame, Response, ResponseForm};

pub fn hex(text: &str) -> Vec<u8> {
    assert!(text.len() % 2 == 0, "odd hex length");
    (0..text.len())
        .step_by(2)
        .map(|k| u8::from_str_radix(&text[k..k + 2], 16).unwrap())
        .collect()
}

/// The frame format by its sync bytes (novatel.md §1.1).
pub fn format_of(bytes: &[u8]) -> Format {
    match bytes {
        [0xAA, 0x44, 0x12, ..] => Format::Binary,
        [0xAA, 0x44, 0x13, ..] => Format::ShortBinary,
        [0xAA, 0x44, 0x11, ..] => Format::Oem3Binary,
        [b'#', ..] => Format::Ascii,
        [b'%', ..] => Format::ShortAscii,
        [b'$', ..] => Format::Nmea,
        _ => panic!("not a frame: {bytes:02x?}"),
    }
}

pub fn frame(bytes: &[u8]) -> Frame<'_> {
    Frame {
        format: format_of(bytes),
        bytes,
        offset: 0,
    }
}

pub fn response(form: ResponseForm, bytes: &[u8]) -> Response<'_> {
    Response {
        form,
        bytes,
        offset: 0,
    }
}

/// An ASCII line as the receiver sends it (CR LF).
pub fn line(text: &str) -> Vec<u8> {
    format!("{text}\r\n").into_bytes()
}

#[path = "../../../tests/support/external.rs"]
mod external;

/// The bytes of a capture in `novatel/`, or `None` (after saying so) when the data folder is absent, so
/// the suite passes on a machine without the shared captures; a failure under `PACKMAP_REQUIRE_DATA=1`.
pub fn capture(name: &str) -> Option<Vec<u8>> {
    external::data_bytes(&format!("novatel/{name}"))
}

/// The binary frame (long, short or OEM3) starting at `offset` of a capture, cut by its own length fields.
pub fn binary_frame_at(data: &[u8], offset: usize) -> &[u8] {
    let b = &data[offset..];
    let len = match b {
        [0xAA, 0x44, 0x12, h, ..] => *h as usize + u16::from_le_bytes([b[8], b[9]]) as usize + 4,
        [0xAA, 0x44, 0x13, n, ..] => 12 + *n as usize + 4,
        [0xAA, 0x44, 0x11, ..] => u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize,
        _ => panic!("no binary frame at offset {offset}"),
    };
    &b[..len]
}

/// Every complete long or short binary frame with a valid CRC in `data`, found by a simple scan (enough for
/// tests over the shared captures; the real framer lives in `framer.rs`).
pub fn binary_frames(data: &[u8]) -> Vec<(usize, &[u8])> {
    use packmap_drivers::novatel::crc::crc32;
    let mut out = Vec::new();
    let mut i = 0;
    while i + 12 <= data.len() {
        let candidate = match &data[i..] {
            [0xAA, 0x44, 0x12, h, ..] if i + 28 <= data.len() && *h >= 28 => {
                Some(*h as usize + u16::from_le_bytes([data[i + 8], data[i + 9]]) as usize + 4)
            }
            [0xAA, 0x44, 0x13, n, ..] => Some(12 + *n as usize + 4),
            _ => None,
        };
        if let Some(len) = candidate.filter(|&len| i + len <= data.len()) {
            let f = &data[i..i + len];
            let (body, check) = f.split_at(len - 4);
            if crc32(body).to_le_bytes() == check {
                out.push((i, f));
                i += len;
                continue;
            }
        }
        i += 1;
    }
    out
}

/// Every complete OEM3 binary frame (byte count in range, XOR over the frame 0, novatel.md §6.1).
pub fn oem3_frames(data: &[u8]) -> Vec<(usize, &[u8])> {
    let mut out = Vec::new();
    let mut i = 0;
    while i + 12 <= data.len() {
        if data[i..].starts_with(&[0xAA, 0x44, 0x11]) {
            let len =
                u32::from_le_bytes([data[i + 8], data[i + 9], data[i + 10], data[i + 11]]) as usize;
            if (12..=0x8000).contains(&len) && i + len <= data.len() {
                let f = &data[i..i + len];
                if f.iter().fold(0u8, |a, b| a ^ b) == 0 {
                    out.push((i, f));
                    i += len;
                    continue;
                }
            }
        }
        i += 1;
    }
    out
}

/// Every `#` line (through its LF) in `data` whose CRC is valid.
pub fn ascii_frames(data: &[u8]) -> Vec<(usize, &[u8])> {
    use packmap_drivers::novatel::crc::crc32;
    let mut out = Vec::new();
    let mut i = 0;
    while i < data.len() {
        if data[i] == b'#' {
            if let Some(lf) = data[i..].iter().position(|&b| b == b'\n') {
                let f = &data[i..i + lf + 1];
                let text = f.strip_suffix(b"\n").unwrap();
                let text = text.strip_suffix(b"\r").unwrap_or(text);
                if text.len() > 10 && text[text.len() - 9] == b'*' {
                    let crc = std::str::from_utf8(&text[text.len() - 8..])
                        .ok()
                        .and_then(|h| u32::from_str_radix(h, 16).ok());
                    if crc == Some(crc32(&text[1..text.len() - 9])) {
                        out.push((i, f));
                        i += f.len();
                        continue;
                    }
                }
            }
        }
        i += 1;
    }
    out
}
