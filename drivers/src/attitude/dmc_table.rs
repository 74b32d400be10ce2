//! Table-driven DMC records (attitude.md §2, §2.1 "Raw-data mode").
//!
//! The DMC raw-mode command, layout and scaling are not public \[U\], so a record layout is configuration:
//! header character, total length, hex fields (width, signedness, scale, unit, sign) and trailer length.
//! The built-in default ([`RecordLayout::placeholder_raw`]) is a placeholder, not a documented format, and
//! records decoded with it are `provisional`.

use super::decoder::RecordError;
use super::hex::parse_hex;
pub use super::measurement::{FieldValue, TableRecord, Unit};

/// One hex field of a layout.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSpec {
    pub name: String,
    /// Number of hex digits: 2, 4, 6 or 8.
    pub hex: usize,
    /// Two's complement over `4·hex` bits.
    pub signed: bool,
    /// Physical value = sign · counts · scale.
    pub scale: f64,
    pub unit: Unit,
    /// ±1: flips an axis whose sign convention differs (e.g. a DMC z axis reading −g when level, §2.1 "Sign").
    pub sign: f64,
}

impl FieldSpec {
    pub fn new(name: &str, hex: usize, signed: bool, scale: f64, unit: Unit) -> Self {
        FieldSpec {
            name: name.to_string(),
            hex,
            signed,
            scale,
            unit,
            sign: 1.0,
        }
    }
}

/// A record layout: `header`, fields in order, `trailer_chars` trailer characters, CR.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordLayout {
    pub name: String,
    pub header: u8,
    /// Total length including the header and the CR.
    pub length: usize,
    pub trailer_chars: usize,
    pub fields: Vec<FieldSpec>,
    /// Records decoded with this layout are flagged `provisional` (layout not confirmed on hardware).
    pub provisional: bool,
}

/// Why a layout table is rejected at load time.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LayoutError {
    #[error("record layout {name:?}: length {length} ≠ 1 + Σhex + trailer + 1 = {expected}")]
    Length {
        name: String,
        length: usize,
        expected: usize,
    },
    #[error("record layout {name:?}, field {field:?}: hex width {hex} is not 2, 4, 6 or 8")]
    HexWidth {
        name: String,
        field: String,
        hex: usize,
    },
    #[error("record layout {name:?}, field {field:?}: scale and sign must be finite and sign ±1")]
    Scale { name: String, field: String },
    #[error(
        "record layout {name:?}: header {header:?} with length {length} is already taken by {other:?}"
    )]
    Duplicate {
        name: String,
        header: char,
        length: usize,
        other: String,
    },
    #[error("record layout {name:?}: header must be a printable ASCII character")]
    Header { name: String },
}

impl RecordLayout {
    /// attitude.md §2.1's placeholder raw layout: `S`, ax ay az (4 hex, signed, 1e−4 g), bx by bz
    /// (4 hex, signed, 10 nT), t (2 hex, signed, 1 °C), 2 trailer characters, CR: 30 bytes.
    /// Provisional.
    pub fn placeholder_raw() -> Self {
        let accel = |n: &str| FieldSpec::new(n, 4, true, 1.0e-4, Unit::G);
        let field = |n: &str| FieldSpec::new(n, 4, true, 10.0, Unit::NanoTesla);
        RecordLayout {
            name: "raw".to_string(),
            header: b'S',
            length: 30,
            trailer_chars: 2,
            fields: vec![
                accel("ax"),
                accel("ay"),
                accel("az"),
                field("bx"),
                field("by"),
                field("bz"),
                FieldSpec::new("t", 2, true, 1.0, Unit::DegreesCelsius),
            ],
            provisional: true,
        }
    }

    /// Load-time checks of one layout (§2.1): length arithmetic, hex widths, finite scales, header.
    pub fn validate(&self) -> Result<(), LayoutError> {
        if !(0x21..=0x7e).contains(&self.header) {
            return Err(LayoutError::Header {
                name: self.name.clone(),
            });
        }
        for f in &self.fields {
            if ![2, 4, 6, 8].contains(&f.hex) {
                return Err(LayoutError::HexWidth {
                    name: self.name.clone(),
                    field: f.name.clone(),
                    hex: f.hex,
                });
            }
            if !f.scale.is_finite() || (f.sign != 1.0 && f.sign != -1.0) {
                return Err(LayoutError::Scale {
                    name: self.name.clone(),
                    field: f.name.clone(),
                });
            }
        }
        let expected =
            1 + self.fields.iter().map(|f| f.hex).sum::<usize>() + self.trailer_chars + 1;
        if expected != self.length {
            return Err(LayoutError::Length {
                name: self.name.clone(),
                length: self.length,
                expected,
            });
        }
        Ok(())
    }

    /// Decode a frame already classified to this layout (header and length match).
    pub fn decode(&self, frame: &[u8]) -> Result<TableRecord, RecordError> {
        let mut offset = 1;
        let mut values = Vec::with_capacity(self.fields.len());
        for f in &self.fields {
            let digits = frame
                .get(offset..offset + f.hex)
                .ok_or(RecordError::UnknownLength {
                    header: self.header as char,
                    length: frame.len(),
                })?;
            let raw = parse_hex(digits, offset)?;
            let counts = if f.signed {
                sign_extend(raw, 4 * f.hex)
            } else {
                i64::from(raw)
            };
            values.push(FieldValue {
                name: f.name.clone(),
                counts,
                value: f.sign * counts as f64 * f.scale,
                unit: f.unit,
            });
            offset += f.hex;
        }
        let trailer = frame
            .get(offset..offset + self.trailer_chars)
            .unwrap_or_default()
            .to_vec();
        Ok(TableRecord {
            layout: self.name.clone(),
            values,
            trailer,
        })
    }
}

/// Two's complement of the low `bits` bits.
fn sign_extend(raw: u32, bits: usize) -> i64 {
    let value = i64::from(raw);
    if bits < 64 && value >= 1i64 << (bits - 1) {
        value - (1i64 << bits)
    } else {
        value
    }
}

/// Check a whole layout table: each layout valid and (header, length) unique, also against `reserved`
/// (the built-in classifications of the decoder using the table).
pub fn validate_table(
    layouts: &[RecordLayout],
    reserved: &[(u8, usize, &str)],
) -> Result<(), LayoutError> {
    for (i, layout) in layouts.iter().enumerate() {
        layout.validate()?;
        let clash = reserved
            .iter()
            .find(|(h, l, _)| *h == layout.header && *l == layout.length)
            .map(|(_, _, n)| n.to_string())
            .or_else(|| {
                layouts[..i]
                    .iter()
                    .find(|o| o.header == layout.header && o.length == layout.length)
                    .map(|o| o.name.clone())
            });
        if let Some(other) = clash {
            return Err(LayoutError::Duplicate {
                name: layout.name.clone(),
                header: layout.header as char,
                length: layout.length,
                other,
            });
        }
    }
    Ok(())
}
