//! The driver-level compass record: everything `/attitude/record` (recording.md §1.5) needs.
//!
//! Records and fragments are the same type: a fragment is a record whose `result` is an error, with its raw
//! bytes, times and chunk tags kept (attitude.md §1.4: "raw bytes kept").

use super::decoder::{Decoded, RecordError};
use super::reassembly::WEEK_S;
use super::timing::{Estimator, RecordTiming};

/// A receiver time tag as (GPS week, seconds of week), as the record carries it; the exact
/// nanosecond GPS time of post-processing is `packmap::geodesy::gpstime::GpsTime`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeekSeconds {
    pub week: u32,
    pub seconds: f64,
}

impl WeekSeconds {
    /// Split seconds since the GPS epoch into week and seconds of week.
    pub fn from_total_seconds(total: f64) -> Self {
        if !total.is_finite() || total < 0.0 {
            return WeekSeconds {
                week: 0,
                seconds: total,
            };
        }
        let week = (total / WEEK_S).floor();
        WeekSeconds {
            week: week as u32,
            seconds: total - week * WEEK_S,
        }
    }

    /// Seconds since the GPS epoch.
    pub fn total_seconds(&self) -> f64 {
        f64::from(self.week) * WEEK_S + self.seconds
    }
}

/// The tag of one chunk that holds bytes of a record (`chunk_tags` of `/attitude/record`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChunkTag {
    pub gps_week: u32,
    pub gps_seconds: f64,
    /// NovAtel time status code; `None` for OEM3 (UNREPORTED).
    pub time_status: Option<u8>,
    /// Bytes in the chunk.
    pub chunk_bytes: usize,
    /// Bytes of this record in the chunk.
    pub record_bytes: usize,
    /// The chunk was closed by the 0.5 s timer.
    pub timer_closed: bool,
}

/// One compass record or fragment of a source port.
#[derive(Debug, Clone, PartialEq)]
pub struct CompassRecord {
    /// `leica_dmc`, `hmr3000`.
    pub decoder: &'static str,
    /// The source port (`COM2`).
    pub source_port: String,
    /// Per-port number of emitted records and fragments, from 0.
    pub record_number: u64,
    /// The frame as received, terminator included.
    pub raw: Vec<u8>,
    /// The decoded record, or why this is a fragment.
    pub result: Result<Decoded, RecordError>,
    /// Times of the first and last byte, and how they were estimated.
    pub timing: RecordTiming,
    /// Time status of the chunk holding the first byte.
    pub time_status: Option<u8>,
    /// Whether the first byte's chunk had a usable receiver time.
    pub timed: bool,
    /// The chunks the record's bytes came from, in order.
    pub chunk_tags: Vec<ChunkTag>,
    /// Offset of the record's first byte in its first chunk.
    pub first_chunk_offset: usize,
    /// Offset of the record's first byte in the port's byte stream.
    pub stream_offset: u64,
    /// The record lies between a gap and the first complete frame after it, inclusive: never interpolate
    /// across it (attitude.md §3.3).
    pub after_gap: bool,
}

impl CompassRecord {
    /// `status` of `/attitude/record`: `ok` or the fragment reason.
    pub fn status(&self) -> &'static str {
        match &self.result {
            Ok(_) => "ok",
            Err(e) => e.status(),
        }
    }

    /// Decoded and not flagged invalid by the sensor.
    pub fn valid(&self) -> bool {
        self.result.as_ref().is_ok_and(|d| d.valid)
    }

    pub fn warning(&self) -> bool {
        self.result.as_ref().is_ok_and(|d| d.warning)
    }

    pub fn provisional(&self) -> bool {
        self.result.as_ref().is_ok_and(|d| d.provisional)
    }

    pub fn azimuth_deg(&self) -> Option<f64> {
        self.result.as_ref().ok().and_then(|d| d.azimuth_deg)
    }

    pub fn pitch_deg(&self) -> Option<f64> {
        self.result.as_ref().ok().and_then(|d| d.pitch_deg)
    }

    pub fn roll_deg(&self) -> Option<f64> {
        self.result.as_ref().ok().and_then(|d| d.roll_deg)
    }

    /// First-byte receive time (`gps_week`, `gps_seconds` of the record).
    pub fn first_byte_time(&self) -> WeekSeconds {
        WeekSeconds::from_total_seconds(self.timing.first_byte_s)
    }

    /// Last-byte receive time (`last_byte_gps_seconds`).
    pub fn last_byte_time(&self) -> WeekSeconds {
        WeekSeconds::from_total_seconds(self.timing.last_byte_s)
    }

    /// `timing` of `/attitude/record`.
    pub fn estimator(&self) -> Estimator {
        self.timing.estimator
    }

    /// Number of chunks the record spans.
    pub fn chunks(&self) -> usize {
        self.chunk_tags.len()
    }

    /// `record_text`: the raw bytes escaped reversibly (recording.md §1.5).
    pub fn record_text(&self) -> String {
        escape(&self.raw)
    }
}

/// Printable ASCII as is, `\` as `\\`, other bytes as `\xNN` (lowercase hex), reversible.
pub fn escape(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len());
    for &b in bytes {
        match b {
            b'\\' => s.push_str("\\\\"),
            0x20..=0x7e => s.push(b as char),
            _ => s.push_str(&format!("\\x{b:02x}")),
        }
    }
    s
}

/// The inverse of [`escape`]; `None` for text that [`escape`] cannot have produced.
pub fn unescape(text: &str) -> Option<Vec<u8>> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        if b != b'\\' {
            out.push(b);
            i += 1;
            continue;
        }
        match bytes.get(i + 1) {
            Some(b'\\') => {
                out.push(b'\\');
                i += 2;
            }
            Some(b'x') => {
                let hex = bytes.get(i + 2..i + 4)?;
                out.push(u8::from_str_radix(std::str::from_utf8(hex).ok()?, 16).ok()?);
                i += 4;
            }
            _ => return None,
        }
    }
    Some(out)
}
