//! Leica / Vectronix DMC hex-coded records (attitude.md §2.1).
//!
//! Frames end in a bare CR and are classified by (header, length) once the CR arrives. Built in: the angle
//! record `S`/16 ("mode 13": after `S91`, or the reply to `M`), the status reply `S`/27, the compensation
//! point acknowledgement `S`/6 and the compensation / store-recall reply `C`/5. Anything else is looked up
//! in the configured layout table (raw-data mode), else it is an `unknown_length` fragment.

use super::decoder::{Framing, RecordDecoder, RecordError};
use super::dmc_table::{self, LayoutError, RecordLayout};
use super::hex::parse_hex;
use super::measurement::{Decoded, Measurement};
pub use super::measurement::{DmcAngles, DmcReply};

/// Length of the angle record: `S` + 3×4 hex + 2 trailer characters + CR.
pub const ANGLE_RECORD_LEN: usize = 16;

/// How the two trailer characters of an angle record are checked (§2.1 "Trailer", unverified \[U\]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrailerCheck {
    /// Store the trailer, check nothing (attitude.md §2.1's default until a capture settles it).
    #[default]
    Off,
    /// The trailer is two hex digits = Σ bytes[0..13) mod 256, as in Vectronix LRF modules.
    Sum8,
}

/// Decoder configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct DmcConfig {
    /// Counts per revolution of the angle fields (default 6400 mil; `S3` seems to set it \[I\]).
    pub counts_per_rev: u32,
    pub trailer_check: TrailerCheck,
    /// Further record layouts (raw-data mode), classified by (header, length).
    pub layouts: Vec<RecordLayout>,
}

impl Default for DmcConfig {
    fn default() -> Self {
        DmcConfig {
            counts_per_rev: 6400,
            trailer_check: TrailerCheck::Off,
            layouts: Vec::new(),
        }
    }
}

/// Σ bytes mod 256 of the first 13 bytes, the sum8 trailer hypothesis.
pub fn sum8(frame: &[u8]) -> u8 {
    frame
        .iter()
        .take(13)
        .fold(0u8, |acc, b| acc.wrapping_add(*b))
}

/// The Leica DMC decoder.
#[derive(Debug, Clone)]
pub struct DmcDecoder {
    config: DmcConfig,
}

/// (header, length) pairs the decoder classifies itself; table layouts may not reuse them.
const BUILT_IN: [(u8, usize, &str); 4] = [
    (b'S', ANGLE_RECORD_LEN, "angles"),
    (b'S', 27, "status"),
    (b'S', 6, "compensation point"),
    (b'C', 5, "compensation"),
];

/// Why a DMC configuration is rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DmcConfigError {
    #[error("dmc counts_per_rev must be positive")]
    CountsPerRev,
    #[error(transparent)]
    Layout(#[from] LayoutError),
}

impl DmcDecoder {
    /// Validate the configuration (layouts checked as at load time, §2.1).
    pub fn new(config: DmcConfig) -> Result<Self, DmcConfigError> {
        if config.counts_per_rev == 0 {
            return Err(DmcConfigError::CountsPerRev);
        }
        dmc_table::validate_table(&config.layouts, &BUILT_IN)?;
        Ok(DmcDecoder { config })
    }

    pub fn config(&self) -> &DmcConfig {
        &self.config
    }

    fn decode_angles(&self, frame: &[u8]) -> Result<Decoded, RecordError> {
        let azimuth_counts = parse_hex(&frame[1..5], 1)? as u16;
        let elevation_counts = parse_hex(&frame[5..9], 5)? as u16 as i16;
        let bank_counts = parse_hex(&frame[9..13], 9)? as u16 as i16;
        let trailer = [frame[13], frame[14]];
        let expected = format!("{:02X}", sum8(frame));
        let found = String::from_utf8_lossy(&trailer).into_owned();
        let trailer_matches_sum8 = found.eq_ignore_ascii_case(&expected);
        if self.config.trailer_check == TrailerCheck::Sum8 && !trailer_matches_sum8 {
            return Err(RecordError::TrailerMismatch { expected, found });
        }
        let per_count = 360.0 / f64::from(self.config.counts_per_rev);
        let azimuth_deg =
            crate::attitude::circular::wrap_360(f64::from(azimuth_counts) * per_count);
        let angles = DmcAngles {
            azimuth_counts,
            elevation_counts,
            bank_counts,
            trailer,
            trailer_matches_sum8,
            azimuth_deg,
            elevation_deg: f64::from(elevation_counts) * per_count,
            bank_deg: f64::from(bank_counts) * per_count,
        };
        Ok(Decoded {
            measurement: Measurement::DmcAngles(angles),
            valid: true,
            warning: false,
            provisional: false,
            azimuth_deg: Some(angles.azimuth_deg),
            pitch_deg: Some(angles.elevation_deg),
            roll_deg: Some(angles.bank_deg),
        })
    }
}

fn decode_status(frame: &[u8]) -> Result<Decoded, RecordError> {
    let flags = parse_hex(&frame[20..22], 20)? as u8;
    Ok(Decoded::without_angles(Measurement::DmcReply(
        DmcReply::Status {
            flags,
            cpu_ok: flags & 0x80 != 0,
        },
    )))
}

fn decode_compensation_point(frame: &[u8]) -> Result<Decoded, RecordError> {
    let digits = &frame[1..3];
    let count = std::str::from_utf8(digits)
        .ok()
        .and_then(|s| s.parse::<u8>().ok())
        .ok_or_else(|| RecordError::BadField {
            field: "compensation point count",
            text: String::from_utf8_lossy(digits).into_owned(),
        })?;
    Ok(Decoded::without_angles(Measurement::DmcReply(
        DmcReply::CompensationPoint {
            count,
            error: frame[4] == b'E',
        },
    )))
}

fn decode_compensation(frame: &[u8]) -> Result<Decoded, RecordError> {
    let bad = || RecordError::BadField {
        field: "compensation reply",
        text: String::from_utf8_lossy(frame).into_owned(),
    };
    if frame[1] != b'S' {
        return Err(bad());
    }
    let reply = match &frame[2..4] {
        b"--" => DmcReply::StoreRecallOk,
        b"xx" | b"XX" => DmcReply::CompensationResult {
            figure_of_merit: None,
        },
        digits => {
            let fom = std::str::from_utf8(digits)
                .ok()
                .and_then(|s| s.parse::<u8>().ok())
                .ok_or_else(bad)?;
            DmcReply::CompensationResult {
                figure_of_merit: Some(fom),
            }
        }
    };
    Ok(Decoded::without_angles(Measurement::DmcReply(reply)))
}

impl RecordDecoder for DmcDecoder {
    fn name(&self) -> &'static str {
        "leica_dmc"
    }

    fn framing(&self) -> Framing {
        Framing::CarriageReturn
    }

    fn decode(&self, frame: &[u8]) -> Result<Decoded, RecordError> {
        let (Some(&header), Some(&b'\r')) = (frame.first(), frame.last()) else {
            return Err(RecordError::UnknownLength {
                header: frame.first().map_or('\0', |b| *b as char),
                length: frame.len(),
            });
        };
        // Every slice below is within `frame`, because the length is matched first.
        match (header, frame.len()) {
            (b'S', ANGLE_RECORD_LEN) => self.decode_angles(frame),
            (b'S', 27) => decode_status(frame),
            (b'S', 6) => decode_compensation_point(frame),
            (b'C', 5) => decode_compensation(frame),
            (header, length) => {
                let layout = self
                    .config
                    .layouts
                    .iter()
                    .find(|l| l.header == header && l.length == length);
                let Some(layout) = layout else {
                    return Err(RecordError::UnknownLength {
                        header: header as char,
                        length,
                    });
                };
                let record = layout.decode(frame)?;
                let mut decoded = Decoded::without_angles(Measurement::DmcTable(record));
                decoded.provisional = layout.provisional;
                Ok(decoded)
            }
        }
    }
}
