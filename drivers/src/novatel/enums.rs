//! Enumerations of novatel.md §1.4, §1.8 and §2.13 as thin newtypes over the wire code.
//!
//! A newtype (rather than a Rust `enum`) keeps every code a receiver may send, including ones newer than
//! this table: decoding never fails on an unknown value, and [`Display`](std::fmt::Display) prints
//! `UNKNOWN_<n>` for it, which is what the JSON records show (recording.md §1.5).

use std::fmt;

macro_rules! code_enum {
    (
        $(#[$meta:meta])*
        $name:ident($repr:ty) {
            $( $(#[$vmeta:meta])* $konst:ident = $code:literal => $text:literal ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
        pub struct $name(pub $repr);

        impl $name {
            $( $(#[$vmeta])* pub const $konst: Self = Self($code); )*

            /// The receiver's name of this code, `None` if this table does not know it.
            pub const fn name(self) -> Option<&'static str> {
                match self.0 {
                    $( $code => Some($text), )*
                    _ => None,
                }
            }

            /// The code of a name as the receiver prints it (exact, upper case).
            pub fn from_name(text: &str) -> Option<Self> {
                match text {
                    $( $text => Some(Self($code)), )*
                    _ => None,
                }
            }

            /// The wire code.
            pub const fn code(self) -> $repr {
                self.0
            }

            /// Like [`Self::from_name`], also accepting the `UNKNOWN_<n>` form [`Display`](std::fmt::Display)
            /// prints for codes this table does not name, so every printed value parses back.
            pub fn parse(text: &str) -> Option<Self> {
                Self::from_name(text)
                    .or_else(|| text.strip_prefix("UNKNOWN_").and_then(|n| n.parse().ok()).map(Self))
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                match self.name() {
                    Some(text) => f.write_str(text),
                    None => write!(f, "UNKNOWN_{}", self.0),
                }
            }
        }
    };
}

code_enum! {
    /// Header time status, byte 13 (novatel.md §1.8). Post-processing uses status ≥ FINE.
    TimeStatus(u8) {
        UNKNOWN = 20 => "UNKNOWN",
        APPROXIMATE = 60 => "APPROXIMATE",
        COARSEADJUSTING = 80 => "COARSEADJUSTING",
        COARSE = 100 => "COARSE",
        COARSESTEERING = 120 => "COARSESTEERING",
        FREEWHEELING = 130 => "FREEWHEELING",
        FINEADJUSTING = 140 => "FINEADJUSTING",
        FINE = 160 => "FINE",
        FINEBACKUPSTEERING = 170 => "FINEBACKUPSTEERING",
        FINESTEERING = 180 => "FINESTEERING",
        SATTIME = 200 => "SATTIME",
        EXTERN = 220 => "EXTERN",
        EXACT = 240 => "EXACT",
    }
}

code_enum! {
    /// Solution status (novatel.md §2.13).
    SolStatus(u32) {
        SOL_COMPUTED = 0 => "SOL_COMPUTED",
        INSUFFICIENT_OBS = 1 => "INSUFFICIENT_OBS",
        NO_CONVERGENCE = 2 => "NO_CONVERGENCE",
        SINGULARITY = 3 => "SINGULARITY",
        COV_TRACE = 4 => "COV_TRACE",
        TEST_DIST = 5 => "TEST_DIST",
        COLD_START = 6 => "COLD_START",
        V_H_LIMIT = 7 => "V_H_LIMIT",
        VARIANCE = 8 => "VARIANCE",
        RESIDUALS = 9 => "RESIDUALS",
        DELTA_POS = 10 => "DELTA_POS",
        NEGATIVE_VAR = 11 => "NEGATIVE_VAR",
        OLD_SOLUTION = 12 => "OLD_SOLUTION",
        INTEGRITY_WARNING = 13 => "INTEGRITY_WARNING",
        INS_INACTIVE = 14 => "INS_INACTIVE",
        INS_ALIGNING = 15 => "INS_ALIGNING",
        INS_BAD = 16 => "INS_BAD",
        IMU_UNPLUGGED = 17 => "IMU_UNPLUGGED",
        PENDING = 18 => "PENDING",
        INVALID_FIX = 19 => "INVALID_FIX",
        UNAUTHORIZED = 20 => "UNAUTHORIZED",
        ANTENNA_WARNING = 21 => "ANTENNA_WARNING",
        INVALID_RATE = 22 => "INVALID_RATE",
    }
}

code_enum! {
    /// Position / velocity type (novatel.md §2.13; codes not listed there print by number).
    SolType(u32) {
        NONE = 0 => "NONE",
        FIXEDPOS = 1 => "FIXEDPOS",
        FIXEDHEIGHT = 2 => "FIXEDHEIGHT",
        DOPPLER_VELOCITY = 8 => "DOPPLER_VELOCITY",
        SINGLE = 16 => "SINGLE",
        PSRDIFF = 17 => "PSRDIFF",
        WAAS = 18 => "WAAS",
        PROPAGATED = 19 => "PROPAGATED",
        OMNISTAR = 20 => "OMNISTAR",
        L1_FLOAT = 32 => "L1_FLOAT",
        IONOFREE_FLOAT = 33 => "IONOFREE_FLOAT",
        NARROW_FLOAT = 34 => "NARROW_FLOAT",
        L1_INT = 48 => "L1_INT",
        WIDE_INT = 49 => "WIDE_INT",
        NARROW_INT = 50 => "NARROW_INT",
        INS_SBAS = 52 => "INS_SBAS",
        INS_PSRSP = 53 => "INS_PSRSP",
        INS_PSRDIFF = 54 => "INS_PSRDIFF",
        INS_RTKFLOAT = 55 => "INS_RTKFLOAT",
        INS_RTKFIXED = 56 => "INS_RTKFIXED",
        PPP_CONVERGING = 68 => "PPP_CONVERGING",
        PPP = 69 => "PPP",
        INS_PPP_CONVERGING = 73 => "INS_PPP_CONVERGING",
        INS_PPP = 74 => "INS_PPP",
    }
}

code_enum! {
    /// Inertial solution status of INSPVA(S) @84, INSPVAX @0 and MARKxPVA @84 (novatel.md §2.14; OEM7
    /// Commands and Logs Reference Manual, SPAN logs, "Inertial Solution Status" table). Only
    /// INS_SOLUTION_GOOD is an aligned, GNSS-aided solution; INS_SOLUTION_FREE is the INS coasting without
    /// GNSS (its σ grows, and the logs' σ say by how much).
    InsStatus(u32) {
        INS_INACTIVE = 0 => "INS_INACTIVE",
        INS_ALIGNING = 1 => "INS_ALIGNING",
        INS_HIGH_VARIANCE = 2 => "INS_HIGH_VARIANCE",
        INS_SOLUTION_GOOD = 3 => "INS_SOLUTION_GOOD",
        INS_SOLUTION_FREE = 6 => "INS_SOLUTION_FREE",
        INS_ALIGNMENT_COMPLETE = 7 => "INS_ALIGNMENT_COMPLETE",
        DETERMINING_ORIENTATION = 8 => "DETERMINING_ORIENTATION",
        WAITING_INITIALPOS = 9 => "WAITING_INITIALPOS",
        WAITING_AZIMUTH = 10 => "WAITING_AZIMUTH",
        INITIALIZING_BIASES = 11 => "INITIALIZING_BIASES",
        MOTION_DETECT = 12 => "MOTION_DETECT",
        WAITING_ALIGNMENTORIENTATION = 14 => "WAITING_ALIGNMENTORIENTATION",
    }
}

code_enum! {
    /// Offset type of SETINSTRANSLATION / SETINSROTATION and of INSCONFIG's arrays (novatel.md §2.17; OEM7
    /// manual, SETINSTRANSLATION "Translation offset types"). RBV = 11 is what `oem7_ins1.gps` reports.
    InsOffsetType(u32) {
        ANT1 = 1 => "ANT1",
        ANT2 = 2 => "ANT2",
        EXTERNAL = 3 => "EXTERNAL",
        USER = 4 => "USER",
        MARK1 = 5 => "MARK1",
        MARK2 = 6 => "MARK2",
        GIMBAL = 7 => "GIMBAL",
        ALIGN = 8 => "ALIGN",
        MARK3 = 9 => "MARK3",
        MARK4 = 10 => "MARK4",
        RBV = 11 => "RBV",
        RBM = 12 => "RBM",
    }
}

code_enum! {
    /// Input frame of an INS offset (OEM7 manual, SETINSTRANSLATION "InputFrame").
    InsFrame(u32) {
        IMUBODY = 0 => "IMUBODY",
        VEHICLE = 1 => "VEHICLE",
    }
}

impl InsStatus {
    /// Whether the attitude is usable for georeferencing: aligned and either GNSS-aided (GOOD), coasting
    /// (FREE, σ grown) or aligned but not yet converged (ALIGNMENT_COMPLETE, σ still large, e.g. 14° azimuth
    /// in `oem7_ins1.gps`). The σ of INSSTDEV / INSPVAX decide the weight; this only excludes the states with
    /// no attitude at all.
    pub const fn has_attitude(self) -> bool {
        matches!(self.0, 2 | 3 | 6 | 7)
    }
}

code_enum! {
    /// Datum of BESTPOS @36; only WGS84 is named (novatel.md §2.3).
    Datum(u32) {
        WGS84 = 61 => "WGS84",
    }
}

code_enum! {
    /// Clock model status (TIME @0, MARKxTIME @36; novatel.md §2.13).
    ClockModelStatus(u32) {
        VALID = 0 => "VALID",
        CONVERGING = 1 => "CONVERGING",
        ITERATING = 2 => "ITERATING",
        INVALID = 3 => "INVALID",
        ERROR = 4 => "ERROR",
    }
}

code_enum! {
    /// UTC status of TIME @40 (novatel.md §2.13).
    UtcStatus(u32) {
        INVALID = 0 => "INVALID",
        VALID = 1 => "VALID",
        WARNING = 2 => "WARNING",
    }
}

code_enum! {
    /// LOG trigger (novatel.md §2.13, §4.1).
    LogTrigger(u32) {
        ONNEW = 0 => "ONNEW",
        ONCHANGED = 1 => "ONCHANGED",
        ONTIME = 2 => "ONTIME",
        ONNEXT = 3 => "ONNEXT",
        ONCE = 4 => "ONCE",
        ONMARK = 5 => "ONMARK",
        ONALL = 6 => "ONALL",
    }
}

code_enum! {
    /// LOG hold flag: HOLD logs survive a plain UNLOGALL (novatel.md §4.1).
    Hold(u32) {
        NOHOLD = 0 => "NOHOLD",
        HOLD = 1 => "HOLD",
    }
}

code_enum! {
    /// INTERFACEMODE receive/transmit mode (novatel.md §2.13).
    InterfaceMode(u32) {
        NONE = 0 => "NONE",
        NOVATEL = 1 => "NOVATEL",
        RTCM = 2 => "RTCM",
        RTCA = 3 => "RTCA",
        CMR = 4 => "CMR",
        RTCMV3 = 14 => "RTCMV3",
        NOVATELBINARY = 15 => "NOVATELBINARY",
        GENERIC = 18 => "GENERIC",
        AUTO = 27 => "AUTO",
    }
}

code_enum! {
    /// OFF / ON switches (INTERFACEMODE responses, SERIALCONFIG break, COM echo; novatel.md §2.13).
    OnOff(u32) {
        OFF = 0 => "OFF",
        ON = 1 => "ON",
    }
}

code_enum! {
    /// Boolean fields of commands (UNLOGALL held flag), printed TRUE/FALSE (novatel.md §5.4).
    Bool(u32) {
        FALSE = 0 => "FALSE",
        TRUE = 1 => "TRUE",
    }
}

code_enum! {
    /// Serial parity (novatel.md §2.13).
    Parity(u32) {
        N = 0 => "N",
        E = 1 => "E",
        O = 2 => "O",
    }
}

code_enum! {
    /// Serial handshake (novatel.md §2.13).
    Handshake(u32) {
        N = 0 => "N",
        XON = 1 => "XON",
        CTS = 2 => "CTS",
    }
}

code_enum! {
    /// Mark (event) input (novatel.md §2.13).
    Mark(u32) {
        MARK1 = 0 => "MARK1",
        MARK2 = 1 => "MARK2",
        MARK3 = 2 => "MARK3",
        MARK4 = 3 => "MARK4",
    }
}

code_enum! {
    /// Mark input polarity (novatel.md §2.13): NEGATIVE suits a contact pulling the line to ground.
    Polarity(u32) {
        NEGATIVE = 0 => "NEGATIVE",
        POSITIVE = 1 => "POSITIVE",
    }
}

code_enum! {
    /// MARKCONTROL switch (novatel.md §2.13).
    Enable(u32) {
        DISABLE = 0 => "DISABLE",
        ENABLE = 1 => "ENABLE",
    }
}

code_enum! {
    /// EVENTINCONTROL switch (novatel.md §2.13).
    EventInEnable(u32) {
        DISABLE = 0 => "DISABLE",
        EVENT = 1 => "EVENT",
        COUNT = 2 => "COUNT",
        ENABLE = 3 => "ENABLE",
    }
}

code_enum! {
    /// The `CommPort` enum of INTERFACEMODE, SERIALCONFIG, COM, SEND, SENDHEX and PASSTHROUGH
    /// (novatel.md §1.4 trap: not the header's [`PortAddress`]; COM2 is 2 here, 0x40 there).
    CommPort(u32) {
        NOPORT = 0 => "NOPORT",
        COM1 = 1 => "COM1",
        COM2 = 2 => "COM2",
        COM3 = 3 => "COM3",
        THISPORT = 6 => "THISPORT",
        FILE = 7 => "FILE",
        ALL = 8 => "ALL",
        XCOM1 = 9 => "XCOM1",
        XCOM2 = 10 => "XCOM2",
        USB1 = 13 => "USB1",
        USB2 = 14 => "USB2",
        USB3 = 15 => "USB3",
        AUX = 16 => "AUX",
        XCOM3 = 17 => "XCOM3",
        COM4 = 19 => "COM4",
        ETH1 = 20 => "ETH1",
        IMU = 21 => "IMU",
        ICOM1 = 23 => "ICOM1",
    }
}

code_enum! {
    /// VERSION component type @0 (novatel.md §2.12).
    ComponentType(u32) {
        GPSCARD = 1 => "GPSCARD",
    }
}

/// `PortAddress` (novatel.md §1.4): header byte 7 holds its low 8 bits; LOG/UNLOG/UNLOGALL bodies and ASCII
/// headers carry the full value. Sub-ports are base + 1 … 31 and print as `BASE_n` (`SPECIAL_30`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct PortAddress(pub u32);

/// Full names (novatel.md §1.4). Values ≥ 0x100 arrive truncated in binary headers (USB1 0x5A0 → 0xA0).
const PORT_NAMES: &[(u32, &str)] = &[
    (0x00, "NO_PORTS"),
    (0x01, "COM1_ALL"),
    (0x02, "COM2_ALL"),
    (0x03, "COM3_ALL"),
    (0x06, "THISPORT_ALL"),
    (0x08, "ALL_PORTS"),
    (0x20, "COM1"),
    (0x40, "COM2"),
    (0x60, "COM3"),
    (0x80, "USB"),
    (0xA0, "SPECIAL"),
    (0xC0, "THISPORT"),
    (0xE0, "FILE"),
    (0x1A0, "XCOM1"),
    (0x2A0, "XCOM2"),
    (0x5A0, "USB1"),
    (0x6A0, "USB2"),
    (0x7A0, "USB3"),
    (0x8A0, "AUX"),
    (0x9A0, "XCOM3"),
    (0xBA0, "COM4"),
    (0xCA0, "ETH1"),
    (0xFA0, "ICOM1"),
];

impl PortAddress {
    pub const COM1: Self = Self(0x20);
    pub const COM2: Self = Self(0x40);
    pub const COM3: Self = Self(0x60);
    pub const USB: Self = Self(0x80);
    pub const SPECIAL: Self = Self(0xA0);
    pub const THISPORT: Self = Self(0xC0);
    pub const FILE: Self = Self(0xE0);
    pub const USB1: Self = Self(0x5A0);
    pub const ICOM1: Self = Self(0xFA0);
    pub const ALL_PORTS: Self = Self(0x08);

    /// The name of a base port (no sub-port), if known.
    pub fn base_name(self) -> Option<&'static str> {
        PORT_NAMES
            .iter()
            .find(|(code, _)| *code == self.0)
            .map(|(_, name)| *name)
    }

    /// The low 8 bits as they appear in a binary header (novatel.md §1.4).
    pub const fn header_byte(self) -> u8 {
        (self.0 & 0xFF) as u8
    }

    /// Parses `COM1`, `USB1`, `SPECIAL_30`, `COM1_ALL`, … (ASCII headers and command text).
    pub fn from_name(text: &str) -> Option<Self> {
        if let Some((code, _)) = PORT_NAMES.iter().find(|(_, name)| *name == text) {
            return Some(Self(*code));
        }
        let (base, sub) = text.rsplit_once('_')?;
        let sub: u32 = sub.parse().ok()?;
        let (code, _) = PORT_NAMES
            .iter()
            .find(|(code, name)| *name == base && *code >= 0x20)?;
        (1..=31).contains(&sub).then_some(Self(code + sub))
    }
}

impl fmt::Display for PortAddress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(name) = self.base_name() {
            return f.write_str(name);
        }
        let sub = self.0 & 0x1F;
        if self.0 >= 0x20 && sub != 0 {
            if let Some(base) = PortAddress(self.0 - sub).base_name() {
                return write!(f, "{base}_{sub}");
            }
        }
        write!(f, "UNKNOWN_{}", self.0)
    }
}
