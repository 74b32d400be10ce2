//! Helpers shared by the framer tests: locating the shared captures and collecting framer events into
//! owned values that can be compared.

#![allow(dead_code)] // each test binary uses a different subset

use packmap_drivers::novatel::crc::crc32;
use packmap_drivers::novatel::frame::{Event, Format, ResponseForm};
use packmap_drivers::novatel::framer::Framer;

#[path = "../../../tests/support/external.rs"]
mod external;

/// The bytes of a capture in `novatel/`, or `None` (after saying so) when the data folder is absent, so
/// the suite passes on a machine without the shared captures; a failure under `PACKMAP_REQUIRE_DATA=1`.
pub fn capture(name: &str) -> Option<Vec<u8>> {
    external::data_bytes(&format!("novatel/{name}"))
}

/// Every capture listed in novatel.md §7.
pub const CAPTURES: &[&str] = &[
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

/// A framer event with its bytes copied out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Owned {
    Frame {
        format: Format,
        offset: u64,
        bytes: Vec<u8>,
    },
    Response {
        form: ResponseForm,
        offset: u64,
        bytes: Vec<u8>,
    },
    Prompt {
        offset: u64,
        bytes: Vec<u8>,
    },
    Unknown {
        offset: u64,
        bytes: Vec<u8>,
    },
}

impl Owned {
    pub fn offset(&self) -> u64 {
        match self {
            Owned::Frame { offset, .. }
            | Owned::Response { offset, .. }
            | Owned::Prompt { offset, .. }
            | Owned::Unknown { offset, .. } => *offset,
        }
    }

    pub fn bytes(&self) -> &[u8] {
        match self {
            Owned::Frame { bytes, .. }
            | Owned::Response { bytes, .. }
            | Owned::Prompt { bytes, .. }
            | Owned::Unknown { bytes, .. } => bytes,
        }
    }
}

/// What framing a whole stream produced.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Framed {
    pub events: Vec<Owned>,
    pub crc_errors: u64,
}

impl Framed {
    pub fn frames(&self) -> impl Iterator<Item = (Format, u64, &[u8])> {
        self.events.iter().filter_map(|e| match e {
            Owned::Frame {
                format,
                offset,
                bytes,
            } => Some((*format, *offset, bytes.as_slice())),
            _ => None,
        })
    }

    pub fn responses(&self) -> impl Iterator<Item = &Owned> {
        self.events
            .iter()
            .filter(|e| matches!(e, Owned::Response { .. }))
    }

    /// Bytes in prompts and unknown runs (both count as unknown in `packmap decode`).
    pub fn unknown_bytes(&self) -> usize {
        self.events
            .iter()
            .filter(|e| matches!(e, Owned::Prompt { .. } | Owned::Unknown { .. }))
            .map(|e| e.bytes().len())
            .sum()
    }
}

fn drain(framer: &mut Framer, events: &mut Vec<Owned>) {
    while let Some(event) = framer.next_event() {
        events.push(match event {
            Event::Frame(f) => Owned::Frame {
                format: f.format,
                offset: f.offset,
                bytes: f.bytes.to_vec(),
            },
            Event::Response(r) => Owned::Response {
                form: r.form,
                offset: r.offset,
                bytes: r.bytes.to_vec(),
            },
            Event::Prompt(s) => Owned::Prompt {
                offset: s.offset,
                bytes: s.bytes.to_vec(),
            },
            Event::Unknown(s) => Owned::Unknown {
                offset: s.offset,
                bytes: s.bytes.to_vec(),
            },
        });
    }
}

/// Frames `data` pushed in pieces of the given sizes (the rest in one piece), then finishes.
pub fn frame_chunked(data: &[u8], sizes: impl IntoIterator<Item = usize>) -> Framed {
    let mut framer = Framer::new();
    let mut events = Vec::new();
    let mut rest = data;
    for size in sizes {
        let (head, tail) = rest.split_at(size.min(rest.len()));
        framer.push(head);
        drain(&mut framer, &mut events);
        rest = tail;
    }
    framer.push(rest);
    drain(&mut framer, &mut events);
    framer.finish();
    drain(&mut framer, &mut events);
    Framed {
        events,
        crc_errors: framer.crc_errors(),
    }
}

/// Frames `data` pushed whole.
pub fn frame_whole(data: &[u8]) -> Framed {
    frame_chunked(data, [])
}

/// Frames `data` pushed one byte at a time.
pub fn frame_bytewise(data: &[u8]) -> Framed {
    frame_chunked(data, std::iter::repeat_n(1, data.len()))
}

/// Checks rule 5 of novatel.md §1.11: the events tile the input exactly, in order, byte for byte.
pub fn assert_accounts_for(data: &[u8], framed: &Framed) {
    let mut at = 0u64;
    for event in &framed.events {
        assert_eq!(
            event.offset(),
            at,
            "event {event:?} does not start where the previous one ended"
        );
        let start = usize::try_from(at).unwrap();
        let end = start + event.bytes().len();
        assert!(!event.bytes().is_empty(), "empty event at {at}");
        assert_eq!(
            &data[start..end],
            event.bytes(),
            "event bytes differ from the input at {at}"
        );
        at = end as u64;
    }
    assert_eq!(
        at,
        data.len() as u64,
        "events cover {at} of {} bytes",
        data.len()
    );
}

/// A long binary frame (novatel.md §1.2) with the given ID, message type and body, CRC appended.
pub fn long_frame(id: u16, message_type: u8, body: &[u8]) -> Vec<u8> {
    let mut frame = vec![0xAA, 0x44, 0x12, 28];
    frame.extend_from_slice(&id.to_le_bytes());
    frame.push(message_type);
    frame.push(0x20);
    frame.extend_from_slice(&u16::try_from(body.len()).unwrap().to_le_bytes());
    frame.extend_from_slice(&[0; 18]);
    frame.extend_from_slice(body);
    let crc = crc32(&frame);
    frame.extend_from_slice(&crc.to_le_bytes());
    frame
}

/// A short binary frame (novatel.md §1.6).
pub fn short_frame(id: u16, body: &[u8]) -> Vec<u8> {
    let mut frame = vec![0xAA, 0x44, 0x13, u8::try_from(body.len()).unwrap()];
    frame.extend_from_slice(&id.to_le_bytes());
    frame.extend_from_slice(&[0; 6]);
    frame.extend_from_slice(body);
    let crc = crc32(&frame);
    frame.extend_from_slice(&crc.to_le_bytes());
    frame
}

/// A MiLLennium binary frame (novatel.md §6.1): checksum byte chosen so the XOR over the frame is 0.
pub fn oem3_frame(id: u32, body: &[u8]) -> Vec<u8> {
    let mut frame = vec![0xAA, 0x44, 0x11, 0];
    frame.extend_from_slice(&id.to_le_bytes());
    frame.extend_from_slice(&u32::try_from(12 + body.len()).unwrap().to_le_bytes());
    frame.extend_from_slice(body);
    frame[3] = frame.iter().fold(0, |a, b| a ^ b);
    frame
}

pub fn ascii_line(sync: char, text: &str, ending: &str) -> Vec<u8> {
    format!("{sync}{text}*{:08x}{ending}", crc32(text.as_bytes())).into_bytes()
}

pub fn nmea_line(text: &str) -> Vec<u8> {
    let xor = text.bytes().fold(0, |a, b| a ^ b);
    format!("${text}*{xor:02X}\r\n").into_bytes()
}
