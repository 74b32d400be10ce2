//! The one message-name table (novatel.md §2.1 logs packmap decodes, §2.2 other names and commands) and the
//! OEM3 table (§6.2). Names carry no format suffix (`BESTPOS`, not `BESTPOSB`); unknown IDs print as `#<id>`.

use std::fmt;

/// OEM4–OEM7 message IDs, sorted by ID for binary search (the framer's hot path looks names up per frame).
const NAMES: &[(u16, &str)] = &[
    (1, "LOG"),
    (3, "INTERFACEMODE"),
    (4, "COM"),
    (5, "LOGLIST"),
    (7, "GPSEPHEM"),
    (8, "IONUTC"),
    (18, "RESET"),
    (19, "SAVECONFIG"),
    (20, "FRESET"),
    (36, "UNLOG"),
    (37, "VERSION"),
    (38, "UNLOGALL"),
    (41, "RAWEPHEM"),
    (42, "BESTPOS"),
    (43, "RANGE"),
    (48, "SATVIS"),
    (72, "PORTSTATS"),
    (83, "TRACKSTAT"),
    (93, "RXSTATUS"),
    (94, "RXSTATUSEVENT"),
    (99, "BESTVEL"),
    (101, "TIME"),
    (128, "RXCONFIG"),
    (140, "RANGECMP"),
    (177, "SEND"),
    (178, "SENDHEX"),
    (181, "MARKPOS"),
    (231, "MARKTIME"),
    (233, "PASSCOM1"),
    (234, "PASSCOM2"),
    (235, "PASSCOM3"),
    (241, "BESTXYZ"),
    (264, "INSCOV"),
    (287, "RAWWAASFRAME"),
    (320, "INSCOVS"),
    (405, "PASSXCOM1"),
    (406, "PASSXCOM2"),
    (507, "INSPVA"),
    (508, "INSPVAS"),
    (607, "PASSUSB1"),
    (614, "MARKCONTROL"),
    (615, "MARK2POS"),
    (616, "MARK2TIME"),
    (690, "PASSAUX"),
    (723, "GLOEPHEMERIS"),
    (726, "BESTUTM"),
    (795, "PASSXCOM3"),
    (812, "CORRIMUDATA"),
    (973, "RAWSBASFRAME"),
    (1066, "RAWCNAVFRAME"),
    (1067, "MARK1PVA"),
    (1068, "MARK2PVA"),
    (1075, "MARK3TIME"),
    (1076, "MARK4TIME"),
    (1122, "GALEPHEMERIS"),
    (1130, "MARK1TIME"),
    (1163, "PSRDOP2"),
    (1209, "PASSETH1"),
    (1246, "SERIALCONFIG"),
    (1330, "QZSSRAWSUBFRAME"),
    (1331, "QZSSRAWEPHEM"),
    (1335, "HEADING2"),
    (1342, "PASSTHROUGH"),
    (1362, "IMURATECORRIMUS"),
    (1384, "PASSCOM4"),
    (1465, "INSPVAX"),
    (1637, "EVENTINCONTROL"),
    (1696, "BDSEPHEMERIS"),
    (1738, "MARK3POS"),
    (1945, "INSCONFIG"),
    (2051, "INSSTDEV"),
    (2264, "CORRIMUS"),
];

/// OEM3 (MiLLennium) binary log IDs (novatel.md §6.2). The `B` is part of the MiLLennium log name.
const OEM3_NAMES: &[(u32, &str)] = &[
    (1, "POSB"),
    (4, "MKTB"),
    (5, "MKPB"),
    (14, "REPB"),
    (16, "IONB"),
    (17, "UTCB"),
    (18, "ALMB"),
    (30, "COM1B"),
    (31, "COM2B"),
    (32, "RGEB"),
    (54, "FRMB"),
    (65, "RGED"),
];

/// Name of an OEM4–OEM7 message or command ID, without format suffix.
pub fn message_name(id: u16) -> Option<&'static str> {
    NAMES
        .binary_search_by_key(&id, |(code, _)| *code)
        .ok()
        .and_then(|i| NAMES.get(i))
        .map(|(_, name)| *name)
}

/// ID of a message or command name (without format suffix), for ASCII headers and LOG commands.
pub fn message_id(name: &str) -> Option<u16> {
    NAMES.iter().find(|(_, n)| *n == name).map(|(id, _)| *id)
}

/// Name of an OEM3 binary log ID (`RGEB`, `COM2B`, …).
pub fn oem3_message_name(id: u32) -> Option<&'static str> {
    OEM3_NAMES
        .iter()
        .find(|(code, _)| *code == id)
        .map(|(_, name)| *name)
}

/// ID of an OEM3 binary log name.
pub fn oem3_message_id(name: &str) -> Option<u32> {
    OEM3_NAMES
        .iter()
        .find(|(_, n)| *n == name)
        .map(|(id, _)| *id)
}

/// A message name for display and counting without allocating: the table name, the text an ASCII or NMEA
/// frame carried, or `#<id>` for an unnamed ID (novatel.md §2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MessageName<'a> {
    Known(&'static str),
    Text(&'a str),
    Id(u32),
}

impl fmt::Display for MessageName<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MessageName::Known(name) => f.write_str(name),
            MessageName::Text(name) => f.write_str(name),
            MessageName::Id(id) => write!(f, "#{id}"),
        }
    }
}
