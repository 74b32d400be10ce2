//! The name tables (novatel.md §2.1, §2.2, §6.2), enumeration names with their `UNKNOWN_<n>` fallback
//! (§2.13), and the pass-through escaping over all 256 byte values (§3).

use packmap_drivers::novatel::enums::{ClockModelStatus, LogTrigger, SolType, TimeStatus};
use packmap_drivers::novatel::escape::{escape, unescape, unescape_count};
use packmap_drivers::novatel::names::{
    MessageName, message_id, message_name, oem3_message_id, oem3_message_name,
};

#[test]
fn message_names_of_section_2() {
    for (id, name) in [
        (42, "BESTPOS"),
        (241, "BESTXYZ"),
        (43, "RANGE"),
        (140, "RANGECMP"),
        (41, "RAWEPHEM"),
        (7, "GPSEPHEM"),
        (8, "IONUTC"),
        (181, "MARKPOS"),
        (615, "MARK2POS"),
        (1738, "MARK3POS"),
        (231, "MARKTIME"),
        (1130, "MARK1TIME"),
        (616, "MARK2TIME"),
        (233, "PASSCOM1"),
        (234, "PASSCOM2"),
        (235, "PASSCOM3"),
        (1384, "PASSCOM4"),
        (405, "PASSXCOM1"),
        (406, "PASSXCOM2"),
        (795, "PASSXCOM3"),
        (690, "PASSAUX"),
        (607, "PASSUSB1"),
        (1209, "PASSETH1"),
        (1342, "PASSTHROUGH"),
        (101, "TIME"),
        (37, "VERSION"),
        (93, "RXSTATUS"),
        (726, "BESTUTM"),
        (287, "RAWWAASFRAME"),
        (83, "TRACKSTAT"),
        (48, "SATVIS"),
        (723, "GLOEPHEMERIS"),
        (508, "INSPVAS"),
        (2264, "CORRIMUS"),
        (1362, "IMURATECORRIMUS"),
        (1163, "PSRDOP2"),
        (1335, "HEADING2"),
        (1465, "INSPVAX"),
        (1945, "INSCONFIG"),
        (2051, "INSSTDEV"),
        (99, "BESTVEL"),
        (1, "LOG"),
        (3, "INTERFACEMODE"),
        (4, "COM"),
        (18, "RESET"),
        (19, "SAVECONFIG"),
        (20, "FRESET"),
        (36, "UNLOG"),
        (38, "UNLOGALL"),
        (177, "SEND"),
        (178, "SENDHEX"),
        (614, "MARKCONTROL"),
        (1246, "SERIALCONFIG"),
        (1637, "EVENTINCONTROL"),
    ] {
        assert_eq!(message_name(id), Some(name), "{id}");
        assert_eq!(message_id(name), Some(id), "{name}");
    }
    assert_eq!(message_name(9999), None);
    assert_eq!(MessageName::Id(9999).to_string(), "#9999");
    for (id, name) in [
        (1, "POSB"),
        (4, "MKTB"),
        (5, "MKPB"),
        (14, "REPB"),
        (30, "COM1B"),
        (31, "COM2B"),
        (32, "RGEB"),
        (54, "FRMB"),
    ] {
        assert_eq!(oem3_message_name(id), Some(name));
        assert_eq!(oem3_message_id(name), Some(id));
    }
    assert_eq!(oem3_message_name(99), None);
}

#[test]
fn enumerations_print_names_or_unknown() {
    assert_eq!(TimeStatus(180).to_string(), "FINESTEERING");
    assert_eq!(TimeStatus(7).to_string(), "UNKNOWN_7");
    assert_eq!(TimeStatus::parse("UNKNOWN_7"), Some(TimeStatus(7)));
    assert_eq!(TimeStatus::parse("UNKNOWN"), Some(TimeStatus::UNKNOWN));
    assert_eq!(SolType(50).to_string(), "NARROW_INT");
    assert_eq!(SolType(4).to_string(), "UNKNOWN_4");
    assert_eq!(
        ClockModelStatus::from_name("VALID"),
        Some(ClockModelStatus(0))
    );
    assert_eq!(LogTrigger::ONTIME.code(), 2);
}

#[test]
fn escaping_of_all_256_byte_values() {
    let all: Vec<u8> = (0..=255).collect();
    let text = escape(&all);
    for b in 0u8..=255 {
        let one = escape(&[b]);
        let expected = match b {
            b'\\' => "\\\\".to_owned(),
            0x20..=0x7E => char::from(b).to_string(),
            _ => format!("\\x{b:02x}"),
        };
        assert_eq!(one, expected, "byte {b:#04x}");
    }
    assert_eq!(unescape(text.as_bytes()).unwrap(), all);
    // By count: N decoded bytes, then whatever follows is not data.
    let (data, used) = unescape_count(br"A\\*,\x01\x0d\x0a*465ee9c6", 7).unwrap();
    assert_eq!(data, [0x41, 0x5C, 0x2A, 0x2C, 0x01, 0x0D, 0x0A]);
    assert_eq!(used, 17);
    assert!(unescape(br"\q").is_err());
    assert!(unescape(br"\x4").is_err());
    assert!(unescape_count(b"ab", 3).is_err());
}
