//! What a compass record decoder returns (attitude.md §2): the decoded frame and the closed set of
//! every device's payload. The decoders (`dmc.rs`, `dmc_table.rs`, `hmr3000.rs`) build these values
//! and re-export their own payload types, so they import this file and it imports none of them.

/// A successfully decoded frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoded {
    pub measurement: Measurement,
    /// False when the sensor itself flags the data invalid (HMR3000 status `C` or `V`).
    pub valid: bool,
    /// The sensor warns (HMR3000 status `M` or `O`).
    pub warning: bool,
    /// Decoded with a placeholder layout, not a documented format (§2.1 raw-data mode).
    pub provisional: bool,
    /// Device azimuth (magnetic, clockwise from north), degrees; `None` when absent or flagged.
    pub azimuth_deg: Option<f64>,
    /// Device pitch / elevation, degrees.
    pub pitch_deg: Option<f64>,
    /// Device roll / bank, degrees.
    pub roll_deg: Option<f64>,
}

impl Decoded {
    /// A decoded frame without angles (replies, raw tables).
    pub fn without_angles(measurement: Measurement) -> Self {
        Decoded {
            measurement,
            valid: true,
            warning: false,
            provisional: false,
            azimuth_deg: None,
            pitch_deg: None,
            roll_deg: None,
        }
    }
}

/// The decoded content of a frame, by device.
#[derive(Debug, Clone, PartialEq)]
pub enum Measurement {
    /// Leica DMC angle record (§2.1).
    DmcAngles(DmcAngles),
    /// A DMC reply to a command (status, compensation) (§2.1, "Other replies").
    DmcReply(DmcReply),
    /// A DMC record described by a configured field table (§2.1, raw-data mode).
    DmcTable(TableRecord),
    /// An HMR3000 sentence (§2.2).
    Hmr(HmrSentence),
}

/// A decoded angle record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DmcAngles {
    /// Unsigned azimuth counts.
    pub azimuth_counts: u16,
    /// Two's complement elevation counts.
    pub elevation_counts: i16,
    /// Two's complement bank counts.
    pub bank_counts: i16,
    /// The two trailer characters as received.
    pub trailer: [u8; 2],
    /// Whether the trailer equals Σ bytes[0..13) mod 256 as two hex digits (counted by `packmap decode`, so
    /// that the first real capture settles the trailer's meaning).
    pub trailer_matches_sum8: bool,
    /// Azimuth in [0°, 360°).
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    pub bank_deg: f64,
}

/// A DMC reply to a command (§2.1 "Other replies").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DmcReply {
    /// `S`/27: bytes 20–21 are a hex flag byte; bit 0x80 = main CPU OK.
    Status { flags: u8, cpu_ok: bool },
    /// `S`/6: bytes 1–2 = decimal count of compensation points taken; byte 4 = `E` means error.
    CompensationPoint { count: u8, error: bool },
    /// `C`/5 `CSnn`: figure of merit digits (the spec: "FOM/10"); `None` for `CSxx` (compensation failed).
    CompensationResult { figure_of_merit: Option<u8> },
    /// `C`/5 `CS--`: store / recall acknowledged.
    StoreRecallOk,
}

/// Units a field may carry (a closed set, §2.1 "Load-time checks").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Standard gravity units.
    G,
    MetresPerSecondSquared,
    MilliGal,
    NanoTesla,
    MicroTesla,
    MilliGauss,
    DegreesCelsius,
    Degrees,
    Counts,
}

impl Unit {
    /// Parse a configuration unit name.
    pub fn parse(name: &str) -> Option<Unit> {
        Some(match name {
            "g" => Unit::G,
            "m/s2" | "m/s^2" => Unit::MetresPerSecondSquared,
            "mGal" => Unit::MilliGal,
            "nT" => Unit::NanoTesla,
            "uT" | "µT" => Unit::MicroTesla,
            "mG" => Unit::MilliGauss,
            "degC" => Unit::DegreesCelsius,
            "deg" => Unit::Degrees,
            "counts" => Unit::Counts,
            _ => return None,
        })
    }

    /// The configuration name.
    pub fn name(self) -> &'static str {
        match self {
            Unit::G => "g",
            Unit::MetresPerSecondSquared => "m/s2",
            Unit::MilliGal => "mGal",
            Unit::NanoTesla => "nT",
            Unit::MicroTesla => "uT",
            Unit::MilliGauss => "mG",
            Unit::DegreesCelsius => "degC",
            Unit::Degrees => "deg",
            Unit::Counts => "counts",
        }
    }
}

/// One decoded field.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldValue {
    pub name: String,
    /// The integer read from the hex digits (sign-extended if signed).
    pub counts: i64,
    /// `sign · counts · scale`, in `unit`.
    pub value: f64,
    pub unit: Unit,
}

/// A record decoded with a layout table.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRecord {
    /// The layout's name.
    pub layout: String,
    pub values: Vec<FieldValue>,
    /// The trailer characters as received.
    pub trailer: Vec<u8>,
}

impl TableRecord {
    /// The value of a field by name.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.values.iter().find(|v| v.name == name).map(|v| v.value)
    }
}

/// One XDR transducer quadruple (type, value, unit, name).
#[derive(Debug, Clone, PartialEq)]
pub struct Transducer {
    pub kind: String,
    pub value: Option<f64>,
    pub unit: String,
    pub name: String,
}

/// A decoded HMR3000 sentence.
#[derive(Debug, Clone, PartialEq)]
pub enum HmrSentence {
    /// `$PTNTHPR`: heading, pitch, roll (degrees after unit conversion) with their status letters.
    Hpr {
        heading: Option<f64>,
        heading_status: u8,
        pitch: Option<f64>,
        pitch_status: u8,
        roll: Option<f64>,
        roll_status: u8,
    },
    /// `$HCHDG`: magnetic heading, deviation and variation (E positive, W negative).
    Hdg {
        heading: Option<f64>,
        deviation: Option<f64>,
        variation: Option<f64>,
    },
    /// `$HCHDT`: true heading (the compass' own variation applied; a cross-check only).
    Hdt { heading: Option<f64> },
    /// `$HCXDR`: transducer measurements (PITCH, ROLL in degrees; MAGX/Y/Z/T in mG).
    Xdr { transducers: Vec<Transducer> },
    /// `$PTNTRCD`: raw counts, 10 integers.
    Rcd { counts: Vec<i64> },
    /// `$PTNTCCD`: TiltX, TiltY (= 32768·tan(pitch, roll)), MagX/Y/Z (hard-iron corrected), MagT, heading.
    Ccd {
        tilt_x: i64,
        tilt_y: i64,
        mag: [i64; 3],
        mag_total: i64,
        heading: Option<f64>,
        pitch_deg: f64,
        roll_deg: f64,
    },
    /// A `#…` reply to a command, kept as text (without `#`, checksum and terminator).
    Reply { text: String },
}
