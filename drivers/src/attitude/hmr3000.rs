//! Honeywell HMR3000 NMEA 0183 sentences (attitude.md §2.2; Honeywell 900240 Rev. B).
//!
//! `$…*hh<CR><LF>`, hh = XOR of the bytes between `$` and `*`, either case accepted. Command replies
//! `#…*hh` follow the same rule and are kept as text. Status letters (§2.2 table): N normal; M/O warning;
//! L/P alarm (field and heading nulled); C (analogue tuning) and V (magnetometer voltage alarm, gpsd
//! `driver_nmea0183.c`) make the record invalid.

use super::decoder::{Framing, RecordDecoder, RecordError};
use super::hex::hex_digit;
use super::measurement::{Decoded, Measurement};
pub use super::measurement::{HmrSentence, Transducer};

/// Units of the angle fields (`units = "deg" | "mil"`, 6400 mil per revolution).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AngleUnits {
    #[default]
    Degrees,
    Mils,
}

/// Decoder configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HmrConfig {
    /// Reject sentences without `*hh` (default true).
    pub require_checksum: bool,
    pub units: AngleUnits,
}

impl Default for HmrConfig {
    fn default() -> Self {
        HmrConfig {
            require_checksum: true,
            units: AngleUnits::Degrees,
        }
    }
}

/// What a status letter means for its field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusClass {
    Normal,
    Warning,
    Alarm,
    Invalid,
}

/// Classify an HMR3000 status letter; `None` for a letter the guide does not define.
pub fn classify_status(letter: u8) -> Option<StatusClass> {
    Some(match letter.to_ascii_uppercase() {
        b'N' => StatusClass::Normal,
        b'M' | b'O' => StatusClass::Warning,
        b'L' | b'P' => StatusClass::Alarm,
        b'C' | b'V' => StatusClass::Invalid,
        _ => return None,
    })
}

/// The HMR3000 decoder.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hmr3000Decoder {
    pub config: HmrConfig,
}

/// XOR of `bytes` (the NMEA checksum).
pub fn nmea_checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0, |acc, b| acc ^ b)
}

impl Hmr3000Decoder {
    pub fn new(config: HmrConfig) -> Self {
        Hmr3000Decoder { config }
    }

    fn angle(&self, value: f64) -> f64 {
        match self.config.units {
            AngleUnits::Degrees => value,
            AngleUnits::Mils => value * 360.0 / 6400.0,
        }
    }
}

/// Strip CR LF (LF required, CR optional) and split `body*hh` after the sync character.
fn split_frame(frame: &[u8], require_checksum: bool) -> Result<&[u8], RecordError> {
    let bad = |field| RecordError::BadField {
        field,
        text: String::from_utf8_lossy(frame).into_owned(),
    };
    let line = frame.strip_suffix(b"\n").ok_or_else(|| bad("terminator"))?;
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    let inner = line.get(1..).ok_or_else(|| bad("sentence"))?;
    let Some(star) = inner.iter().rposition(|b| *b == b'*') else {
        return if require_checksum {
            Err(RecordError::MissingChecksum)
        } else {
            Ok(inner)
        };
    };
    let (body, tail) = inner.split_at(star);
    let digits = &tail[1..];
    let expected = nmea_checksum(body);
    let found = match digits {
        [hi, lo] => hex_digit(*hi)
            .zip(hex_digit(*lo))
            .map(|(h, l)| (h << 4 | l) as u8),
        _ => None,
    };
    if found != Some(expected) {
        return Err(RecordError::Checksum {
            expected: format!("{expected:02X}"),
            found: String::from_utf8_lossy(digits).into_owned(),
        });
    }
    Ok(body)
}

fn number(field: &'static str, text: &str) -> Result<Option<f64>, RecordError> {
    if text.is_empty() {
        return Ok(None);
    }
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Some(v)),
        _ => Err(RecordError::BadField {
            field,
            text: text.to_string(),
        }),
    }
}

fn integer(field: &'static str, text: &str) -> Result<i64, RecordError> {
    text.parse::<i64>().map_err(|_| RecordError::BadField {
        field,
        text: text.to_string(),
    })
}

fn status_letter(field: &'static str, text: &str) -> Result<(u8, StatusClass), RecordError> {
    match text.as_bytes() {
        [letter] => classify_status(*letter).map(|c| (*letter, c)),
        _ => None,
    }
    .ok_or_else(|| RecordError::BadField {
        field,
        text: text.to_string(),
    })
}

/// Signed value with an E/W direction letter (E positive).
fn east_west(
    field: &'static str,
    value: &str,
    direction: &str,
) -> Result<Option<f64>, RecordError> {
    let v = number(field, value)?;
    match direction {
        "" | "E" | "e" => Ok(v),
        "W" | "w" => Ok(v.map(|x| -x)),
        other => Err(RecordError::BadField {
            field,
            text: other.to_string(),
        }),
    }
}

fn field<'a>(fields: &[&'a str], index: usize, name: &'static str) -> Result<&'a str, RecordError> {
    fields.get(index).copied().ok_or(RecordError::BadField {
        field: name,
        text: String::from("(missing)"),
    })
}

impl Hmr3000Decoder {
    fn decode_hpr(&self, f: &[&str]) -> Result<Decoded, RecordError> {
        let mut heading = number("heading", field(f, 1, "heading")?)?.map(|v| self.angle(v));
        let (heading_status, hs) = status_letter("heading status", field(f, 2, "heading status")?)?;
        let mut pitch = number("pitch", field(f, 3, "pitch")?)?.map(|v| self.angle(v));
        let (pitch_status, ps) = status_letter("pitch status", field(f, 4, "pitch status")?)?;
        let mut roll = number("roll", field(f, 5, "roll")?)?.map(|v| self.angle(v));
        let (roll_status, rs) = status_letter("roll status", field(f, 6, "roll status")?)?;
        let classes = [hs, ps, rs];
        // An alarm nulls its own field and, because the heading is tilt-compensated, the heading too.
        if hs == StatusClass::Alarm {
            heading = None;
        }
        if ps == StatusClass::Alarm {
            pitch = None;
            heading = None;
        }
        if rs == StatusClass::Alarm {
            roll = None;
            heading = None;
        }
        let valid = !classes.contains(&StatusClass::Invalid);
        let sentence = HmrSentence::Hpr {
            heading,
            heading_status,
            pitch,
            pitch_status,
            roll,
            roll_status,
        };
        Ok(Decoded {
            measurement: Measurement::Hmr(sentence),
            valid,
            warning: classes.contains(&StatusClass::Warning),
            provisional: false,
            azimuth_deg: heading.filter(|_| valid),
            pitch_deg: pitch.filter(|_| valid),
            roll_deg: roll.filter(|_| valid),
        })
    }

    fn decode_hdg(&self, f: &[&str]) -> Result<Decoded, RecordError> {
        let heading = number("heading", field(f, 1, "heading")?)?.map(|v| self.angle(v));
        let deviation = east_west(
            "deviation",
            field(f, 2, "deviation")?,
            field(f, 3, "deviation E/W")?,
        )?;
        let variation = east_west(
            "variation",
            field(f, 4, "variation")?,
            field(f, 5, "variation E/W")?,
        )?;
        let mut decoded = Decoded::without_angles(Measurement::Hmr(HmrSentence::Hdg {
            heading,
            deviation,
            variation,
        }));
        decoded.azimuth_deg = heading;
        Ok(decoded)
    }

    fn decode_hdt(&self, f: &[&str]) -> Result<Decoded, RecordError> {
        let heading = number("heading", field(f, 1, "heading")?)?.map(|v| self.angle(v));
        // Not copied to azimuth_deg: HDT carries the compass' own variation; packmap applies declination
        // itself (§2.2 "Settings"), so HDT is a cross-check only.
        Ok(Decoded::without_angles(Measurement::Hmr(
            HmrSentence::Hdt { heading },
        )))
    }

    fn decode_xdr(&self, f: &[&str]) -> Result<Decoded, RecordError> {
        let rest = f.get(1..).unwrap_or_default();
        if rest.is_empty() || rest.len() % 4 != 0 {
            return Err(RecordError::BadField {
                field: "transducers",
                text: rest.join(","),
            });
        }
        let transducers = rest
            .chunks_exact(4)
            .map(|q| {
                Ok(Transducer {
                    kind: q[0].to_string(),
                    value: number("transducer value", q[1])?,
                    unit: q[2].to_string(),
                    name: q[3].to_string(),
                })
            })
            .collect::<Result<Vec<_>, RecordError>>()?;
        let find = |name: &str| {
            transducers
                .iter()
                .find(|t| t.name.eq_ignore_ascii_case(name))
                .and_then(|t| t.value)
        };
        let (pitch, roll) = (find("PITCH"), find("ROLL"));
        let mut decoded =
            Decoded::without_angles(Measurement::Hmr(HmrSentence::Xdr { transducers }));
        decoded.pitch_deg = pitch;
        decoded.roll_deg = roll;
        Ok(decoded)
    }

    fn decode_rcd(&self, f: &[&str]) -> Result<Decoded, RecordError> {
        let rest = f.get(1..).unwrap_or_default();
        if rest.len() != 10 {
            return Err(RecordError::BadField {
                field: "raw counts",
                text: rest.join(","),
            });
        }
        let counts = rest
            .iter()
            .map(|t| integer("raw count", t))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Decoded::without_angles(Measurement::Hmr(
            HmrSentence::Rcd { counts },
        )))
    }

    fn decode_ccd(&self, f: &[&str]) -> Result<Decoded, RecordError> {
        let tilt_x = integer("TiltX", field(f, 1, "TiltX")?)?;
        let tilt_y = integer("TiltY", field(f, 2, "TiltY")?)?;
        let mag = [
            integer("MagX", field(f, 3, "MagX")?)?,
            integer("MagY", field(f, 4, "MagY")?)?,
            integer("MagZ", field(f, 5, "MagZ")?)?,
        ];
        let mag_total = integer("MagT", field(f, 6, "MagT")?)?;
        let heading = number("heading", field(f, 7, "heading")?)?.map(|v| self.angle(v));
        // Tilt = 32768·tan(angle) (§2.2).
        let pitch_deg = (tilt_x as f64 / 32768.0).atan().to_degrees();
        let roll_deg = (tilt_y as f64 / 32768.0).atan().to_degrees();
        let sentence = HmrSentence::Ccd {
            tilt_x,
            tilt_y,
            mag,
            mag_total,
            heading,
            pitch_deg,
            roll_deg,
        };
        let mut decoded = Decoded::without_angles(Measurement::Hmr(sentence));
        decoded.azimuth_deg = heading;
        decoded.pitch_deg = Some(pitch_deg);
        decoded.roll_deg = Some(roll_deg);
        Ok(decoded)
    }
}

impl RecordDecoder for Hmr3000Decoder {
    fn name(&self) -> &'static str {
        "hmr3000"
    }

    fn framing(&self) -> Framing {
        Framing::Nmea
    }

    fn decode(&self, frame: &[u8]) -> Result<Decoded, RecordError> {
        let sync = frame.first().copied();
        let body = split_frame(frame, self.config.require_checksum)?;
        let text = std::str::from_utf8(body).map_err(|_| RecordError::BadField {
            field: "sentence",
            text: String::from_utf8_lossy(body).into_owned(),
        })?;
        if sync == Some(b'#') {
            return Ok(Decoded::without_angles(Measurement::Hmr(
                HmrSentence::Reply {
                    text: text.to_string(),
                },
            )));
        }
        if sync != Some(b'$') {
            return Err(RecordError::Garbage);
        }
        let fields: Vec<&str> = text.split(',').collect();
        match fields.first().copied().unwrap_or_default() {
            "PTNTHPR" => self.decode_hpr(&fields),
            "HCHDG" => self.decode_hdg(&fields),
            "HCHDT" => self.decode_hdt(&fields),
            "HCXDR" => self.decode_xdr(&fields),
            "PTNTRCD" => self.decode_rcd(&fields),
            "PTNTCCD" => self.decode_ccd(&fields),
            name => Err(RecordError::UnknownSentence {
                name: name.to_string(),
            }),
        }
    }
}
