//! The one interface every compass record decoder implements (attitude.md §2), and what it returns.
//!
//! Decoding is a pure function of (decoder configuration, raw frame), so `replay` and `decode` can re-decode
//! an old session with a corrected table (§2, "Re-decoding"). Framing failures and decoding failures share
//! one error type, because both end up as a fragment with a `status` reason in `/attitude/record`.

pub use super::measurement::{Decoded, Measurement};

/// How a decoder's frames are delimited in the byte stream (attitude.md §1.4 resynchronisation rules).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Framing {
    /// Frames end in a bare CR (Leica DMC); after a gap, skip past the next CR.
    CarriageReturn,
    /// `$…<LF>` sentences and `#…<LF>` replies (HMR3000); after a gap, hunt for `$` or `#`.
    Nmea,
}

/// Why a frame or fragment is not a good record. The `status` code is what `/attitude/record` stores.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    /// The bytes were cut by a detected gap between chunks (§1.4); never joined across it.
    #[error("gap between chunks: partial frame discarded")]
    Gap,
    /// The frame buffer cap was reached without a terminator (§1.4).
    #[error("no terminator within {limit} bytes")]
    TooLong { limit: usize },
    /// Bytes between frames that start no frame (NMEA text before `$`).
    #[error("bytes outside any frame")]
    Garbage,
    /// The input ended inside a frame.
    #[error("input ended inside a frame")]
    Truncated,
    /// No layout for this (header, length) (§2, "Classification").
    #[error("no record layout for header {header:?} and length {length}")]
    UnknownLength { header: char, length: usize },
    /// A character that should be a hex digit is not (§2.1, "Hex case").
    #[error("character {found:?} at position {position} is not a hex digit")]
    BadHex { position: usize, found: char },
    /// The trailer does not match the configured check (§2.1, `trailer_check = "sum8"`).
    #[error("trailer mismatch: expected {expected:?}, found {found:?}")]
    TrailerMismatch { expected: String, found: String },
    /// NMEA XOR checksum mismatch (§2.2); both values are kept.
    #[error("checksum mismatch: computed {expected:?}, sentence has {found:?}")]
    Checksum { expected: String, found: String },
    /// An NMEA sentence without `*hh` while `require_checksum = true`.
    #[error("sentence has no checksum")]
    MissingChecksum,
    /// A field that does not parse.
    #[error("field {field} does not parse: {text:?}")]
    BadField { field: &'static str, text: String },
    /// A well-formed sentence this decoder does not know.
    #[error("unknown sentence {name:?}")]
    UnknownSentence { name: String },
}

impl RecordError {
    /// The `status` string of `/attitude/record` (recording.md §1.5).
    pub fn status(&self) -> &'static str {
        match self {
            RecordError::Gap => "gap",
            RecordError::TooLong { .. } => "too_long",
            RecordError::Garbage => "garbage",
            RecordError::Truncated => "truncated",
            RecordError::UnknownLength { .. } => "unknown_length",
            RecordError::BadHex { .. } => "bad_hex",
            RecordError::TrailerMismatch { .. } => "trailer",
            RecordError::Checksum { .. } => "checksum",
            RecordError::MissingChecksum => "no_checksum",
            RecordError::BadField { .. } => "bad_field",
            RecordError::UnknownSentence { .. } => "unknown_sentence",
        }
    }
}

/// A compass record decoder: a pure function from one complete frame to a record.
pub trait RecordDecoder: Send + Sync {
    /// The `decoder` value of `/attitude/record` (`leica_dmc`, `hmr3000`, …).
    fn name(&self) -> &'static str;
    /// How frames are delimited.
    fn framing(&self) -> Framing;
    /// Decode one complete frame, terminator included. Must not panic on any input.
    fn decode(&self, frame: &[u8]) -> Result<Decoded, RecordError>;
}
