//! The framer on the published test vectors of novatel.md §5 (ASCII lines, binary frames, command
//! frames, traps) and the CRC vectors of §1.5 / §5.1.

use crate::framer_support::{Owned, assert_accounts_for, frame_bytewise, frame_whole};
use packmap_drivers::novatel::crc::crc32;
use packmap_drivers::novatel::frame::{Format, ResponseForm};

/// novatel.md §5.2 ASCII lines (CRC valid) and the ASCII command encodings of §5.4, verbatim.
const ASCII_LINES: &[&str] = &[
    r#"#BESTPOSA,SPECIAL,0,72.5,FINESTEERING,2000,202512.000,02000020,b1f6,32768;SOL_COMPUTED,SINGLE,17.44306884140,78.37411522222,649.8119,-76.8000,WGS84,0.9206,1.0236,1.9887,"",0.000,0.000,34,34,34,34,00,06,39,33*42d4f5cc"#,
    r#"#BESTXYZA,COM1,0,55.0,FINESTEERING,1419,340033.000,02000040,d821,2724;SOL_COMPUTED,NARROW_INT,-1634531.5683,-3664618.0326,4942496.3270,0.0099,0.0219,0.0115,SOL_COMPUTED,NARROW_INT,0.0011,-0.0049,-0.0001,0.0199,0.0439,0.0230,"AAAA",0.250,1.000,0.000,12,11,11,11,0,01,0,33*1fe2f509"#,
    r"#PASSCOM3A,COM1,0,58.0,FINESTEERING,2171,404283.962,02010000,4c23,16248;11,1843000570\x0d*51c2a4b6",
    r"#PASSCOM3A,COM1,0,45.5,FINESTEERING,2171,404283.635,02010000,4c23,16248;12,38400,8,N,1\x0d*c4052078",
    r"#PASSTHROUGHA,USB1,0,53.0,FINESTEERING,2209,509529.759,12000020,5fa3,16809;USB1,52,\xaaD\x12\x1c\xb2\x00\x00\xde\x14\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\xde\x00\x00\x00\x06\x00\x00\x00Sendhxdt\x00\x00\x00\x00\x19W\x10Z*72b6022f",
    r"#PASSCOM2A,COM1,0,74.0,FINESTEERING,1338,240389.226,00000000,2b46,1908;28,the heading at this time is *306c3986",
    r"#PASSCOM2A,COM1,0,76.5,FINESTEERING,1338,240390.555,00000000,2b46,1908;6,about *340f9d9b",
    r"#PASSCOM2A,COM1,0,74.5,FINESTEERING,1338,240395.068,00000000,2b46,1908;27,45 degrees, north of east\x0d\x0a*d6b2290a",
    r"#MARK1TIMEA,COM1,0,98.0,FINESTEERING,1521,336487.000,00000000,0000,149;1521,336487.000000025,0.000000000,0.000000000,-14.999999992,VALID*7597ecee",
    r"#MARK1TIMEA,COM1,0,77.5,FINESTEERING,1358,422621.000,02000000,292e,2214;1358,422621.000000500,-1.398163614e-08,7.812745577e-08,-14.000000002,VALID*b8815d3a",
    r"#LOGA,THISPORT,0,0,UNKNOWN,0,0.0,0,0,0;COM1,BESTPOSB,ONTIME,1.000000,0.000000,NOHOLD*ec9ce601",
    r#"#BESTUTMA,USB1,0,73.0,FINESTEERING,2237,270605.000,1a000000,a40a,17007;SOL_COMPUTED,WAAS,11,U,5670746.0187,707662.0088,1098.7489,-17.0000,WGS84,0.8816,0.6843,1.9549,"131",4.000,0.000,30,9,9,9,0,06,00,03*16afb629"#,
    r#"#VERSIONA,USB1,0,70.5,FINESTEERING,2238,172189.053,1a000000,3681,17007;1,GPSCARD,"MFNRNNTBN","BMSB20190020T","OEM7500-1.00","OM7MR0814AN0004","OM7BR0100RBG000","2022/Oct/13","15:40:44"*6f0034dc"#,
    r"#TIMEA,COM2,0,81.0,FINESTEERING,2070,241084.000,02004020,9924,32768;VALID,1.080863209e-09,1.134029041e-09,-18.00000000241,2019,9,10,18,57,46000,VALID*10b75ca5",
    r"#PASSCOM2A,COM1,0,80.0,FINESTEERING,1562,515220.300,00000000,2b46,4807;7,A\\*,\x01\x0d\x0a*465ee9c6",
    r#"#MARKPOSA,COM1,0,80.0,FINESTEERING,1562,515220.250,00000000,7068,4807;SOL_COMPUTED,WAAS,35.87299418487,138.38966169773,964.6399,39.2503,WGS84,1.5069,0.9191,2.1244,"129",3.000,0.000,16,9,0,0,0,06,00,03*56da16ca"#,
    r"#LOGR,COM1,0,80.0,UNKNOWN,0,0.000,00000000,92b2,0;ERROR:Invalid Message ID*77821189",
    r"#LOGA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,92b2,0;COM1,PASSCOM2B,ONCHANGED,0.000000,0.000000,NOHOLD*1860ee19",
    r"#INTERFACEMODEA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,7a68,0;COM2,GENERIC,NONE,OFF*0ffda18f",
    r"#SERIALCONFIGA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,6be8,0;COM2,9600,N,8,1,N,OFF*1adcbd8b",
    r"#MARKCONTROLA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,db60,0;MARK1,ENABLE,NEGATIVE,0,4*aa1ac4b8",
    r"#UNLOGALLA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,3629,0;THISPORT,FALSE*32d8cb10",
    r"#SAVECONFIGA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,a83d,0*fc543efc",
    r"#FRESETR,COM1,0,73.0,UNKNOWN,0,0.000,00000000,06e5,0;OK*55c70910",
];

/// novatel.md §5.3 binary frames: (what, size, hex).
const BINARY_FRAMES: &[(&str, usize, &str)] = &[
    (
        r"MARKTIME from the corrected DOC7 line (week 1358, s 422621.0000005, offset −1.398163614e-08, σ 7.812745577e-08, UTC −14.000000002, VALID)",
        72,
        "aa44121ce7000020280000009bb44e0548af3019000000022e29a6084e0500008e21000074cb194176277b5a7c064ebe0b74b1bce0f8743e0c2e110000002cc000000000ab14acb6",
    ),
    (
        r"MARK1TIME, same content",
        72,
        "aa44121c6a040020280000009bb44e0548af3019000000022e29a6084e0500008e21000074cb194176277b5a7c064ebe0b74b1bce0f8743e0c2e110000002cc000000000d8e4b47b",
    ),
    (
        r"MARKPOS (synthetic line)",
        104,
        "aa44121cb500002048000000a0b41a061aa3b51e000000006870c7120000000012000000b3ce0046beef41402208cf1b784c6140af25e4831e258e404f001d423d00000019e2c03f234a6b3f2bf607403132390000004040000000001009000000060003a28731ad",
    ),
    (
        r"PASSCOM3, N 11 (length 15, no padding)",
        47,
        "aa44121ceb0000200f00000074b47b083ae2181800000102234c783f0b000000313834333030303537300d4693212a",
    ),
    (
        r"PASSCOM2 (KS line 3), N 27",
        63,
        "aa44121cea0000201f00000095b43a053c23540e00000000462b74071b000000343520646567726565732c206e6f727468206f6620656173740d0a477c766c",
    ),
    (
        r"PASSCOM2 escaping test, N 7",
        43,
        "aa44121cea0000200b000000a0b41a064ca3b51e00000000462bc71207000000415c2a2c010d0a065730c8",
    ),
    (
        r"binary response to FRESET (ID 20, type 0x80, COM1, response 1 + OK)",
        38,
        "aa44121c1400802006000000921400000000000000000000e5060000010000004f4b0c591f30",
    ),
    (
        r"binary response to LOG (ID 1, response 6 + ERROR:Invalid Message ID; EDIE keeps the prefix, real text unverified)",
        60,
        "aa44121c010080201c000000a01400000000000000000000b2920000060000004552524f523a496e76616c6964204d657373616765204944d883052f",
    ),
    (
        r"real TIME (oem7_time.gps offset 0)",
        76,
        "aa44121c650000402c000000a2b4160860a65e0e2040000224990080000000003fdc41c9af91123e52580931837b133ece550a00000032c0e3070000090a1239b0b300000100000046ed42b9",
    ),
    (
        r"real BESTUTM (oem7_bestutm_responses.gps offset 11)",
        112,
        "aa44121cd60200a05000000091b4bd0818cd0f100000001a0aa46f4200000000120000000b00000055000000e3ca9a89d6a15541d0b2ea2c9c982541006016cd30299140000088c13d0000009b5a423f378e163f794ab73f3133310000008040000000001f0a0a0a0006000393f15f62",
    ),
    (
        r"real short binary CORRIMUS (oem7_ins1.gps offset 26708)",
        76,
        "aa44133cd80835081044da0816000000b46091118e51023f428a9c63d293d9be7b6b13a3dfd117bfc0e0e099037a4ebf33fc5f801bf93fbff8dd023c112fedbe90c2394100000000839409ed",
    ),
];

/// novatel.md §5.4 binary command frames: (command, hex).
const COMMAND_FRAMES: &[(&str, &str)] = &[
    (
        r"LOG COM1 PASSCOM2B ONCHANGED 0 0 NOHOLD",
        "aa44121c010000c020000000000000000000000000000000b292000020000000ea00000001000000000000000000000000000000000000000000000018e62c1d",
    ),
    (
        r"LOG COM1 MARK1TIMEB ONNEW 0 0 NOHOLD",
        "aa44121c010000c020000000000000000000000000000000b2920000200000006a040000000000000000000000000000000000000000000000000000fa66b627",
    ),
    (
        r"LOG COM1 MARKTIMEB ONNEW 0 0 NOHOLD",
        "aa44121c010000c020000000000000000000000000000000b292000020000000e7000000000000000000000000000000000000000000000000000000be62c496",
    ),
    (
        r"LOG COM1 BESTPOSB ONTIME 1 0 NOHOLD",
        "aa44121c010000c020000000000000000000000000000000b2920000200000002a00000002000000000000000000f03f0000000000000000000000004de2a6bb",
    ),
    (
        r"same command, DOC7 example (time status byte 0xFF, reserved 0)",
        "aa44121c010000c02000000000ff0000000000000000000000000000200000002a00000002000000000000000000f03f00000000000000000000000034d32dc1",
    ),
    (
        r"INTERFACEMODE COM2 GENERIC NONE OFF",
        "aa44121c030000c010000000000000000000000000000000687a000002000000120000000000000000000000fee43253",
    ),
    (
        r"SERIALCONFIG COM2 9600 N 8 1 N OFF",
        "aa44121cde0400c01c000000000000000000000000000000e86b00000200000080250000000000000800000001000000000000000000000012ae5335",
    ),
    (
        r"COM COM2 9600 N 8 1 N OFF ON",
        "aa44121c040000c020000000000000000000000000000000f65b00000200000080250000000000000800000001000000000000000000000001000000f7ab2560",
    ),
    (
        r"MARKCONTROL MARK1 ENABLE NEGATIVE 0 4",
        "aa44121c660200c01400000000000000000000000000000060db00000000000001000000000000000000000004000000b899d20e",
    ),
    (
        r"UNLOGALL COM1 TRUE",
        "aa44121c260000c00800000000000000000000000000000029360000200000000100000086ed5470",
    ),
    (
        r"UNLOGALL THISPORT FALSE",
        "aa44121c260000c00800000000000000000000000000000029360000c00000000000000082af384b",
    ),
    (
        r"SAVECONFIG",
        "aa44121c130000c0000000000000000000000000000000003da80000743bd325",
    ),
    (
        r#"SEND COM2 "hello world""#,
        "aa44121cb10000c010000000000000000000000000000000e21900000200000068656c6c6f20776f726c64003e597bfa",
    ),
    (
        r"SENDHEX COM2 4 0d0a4142",
        "aa44121cb20000c00c000000000000000000000000000000197e000002000000040000000d0a414294d243ee",
    ),
];

fn hex(text: &str) -> Vec<u8> {
    (0..text.len())
        .step_by(2)
        .map(|k| u8::from_str_radix(&text[k..k + 2], 16).unwrap())
        .collect()
}

#[test]
fn crc_check_value_and_spec_vectors() {
    // novatel.md §1.5 / §5.1.
    assert_eq!(crc32(b"123456789"), 0x2DFD_2D88);
    assert_eq!(crc32(b""), 0);
    let fresetr = b"FRESETR,COM1,0,73.0,UNKNOWN,0,0.000,00000000,06e5,0;OK";
    assert_eq!(crc32(fresetr), 0x55c7_0910);
    // Every binary vector ends in the CRC of what precedes it, little-endian.
    for (what, hex_text) in BINARY_FRAMES
        .iter()
        .map(|(w, _, h)| (w, h))
        .chain(COMMAND_FRAMES.iter().map(|(w, h)| (w, h)))
    {
        let frame = hex(hex_text);
        let (body, check) = frame.split_at(frame.len() - 4);
        assert_eq!(crc32(body).to_le_bytes(), check, "{what}");
    }
}

#[test]
fn ascii_lines_are_single_frames_with_crlf_or_lf() {
    for line in ASCII_LINES {
        for ending in ["\r\n", "\n"] {
            let data = format!("{line}{ending}").into_bytes();
            let framed = frame_whole(&data);
            assert_eq!(framed.crc_errors, 0, "{line}");
            assert_eq!(
                framed.events.len(),
                1,
                "{line}{ending:?}: {:?}",
                framed.events
            );
            let expect_response = line.starts_with("#LOGR") || line.starts_with("#FRESETR");
            match &framed.events[0] {
                Owned::Frame {
                    format: Format::Ascii,
                    ..
                } => assert!(!expect_response, "{line}"),
                Owned::Response {
                    form: ResponseForm::Ascii,
                    ..
                } => assert!(expect_response, "{line}"),
                other => panic!("{line}: {other:?}"),
            }
            assert_accounts_for(&data, &framed);
        }
    }
}

#[test]
fn binary_vectors_are_frames_or_responses() {
    for (what, size, hex_text) in BINARY_FRAMES {
        let data = hex(hex_text);
        assert_eq!(data.len(), *size, "{what}");
        let framed = frame_whole(&data);
        assert_eq!(framed.events.len(), 1, "{what}: {:?}", framed.events);
        match &framed.events[0] {
            Owned::Response {
                form: ResponseForm::Binary,
                ..
            } => assert!(what.starts_with("binary response"), "{what}"),
            Owned::Frame {
                format: Format::Binary,
                ..
            } => assert!(!what.contains("short"), "{what}"),
            Owned::Frame {
                format: Format::ShortBinary,
                ..
            } => assert!(what.contains("short"), "{what}"),
            other => panic!("{what}: {other:?}"),
        }
    }
}

#[test]
fn command_frames_are_binary_frames() {
    // Commands sent by packmap have the response bit clear (novatel.md §4.2).
    for (what, hex_text) in COMMAND_FRAMES {
        let data = hex(hex_text);
        let framed = frame_whole(&data);
        assert!(
            matches!(
                framed.events.as_slice(),
                [Owned::Frame {
                    format: Format::Binary,
                    offset: 0,
                    ..
                }]
            ),
            "{what}: {:?}",
            framed.events
        );
    }
}

#[test]
fn all_vectors_back_to_back_byte_at_a_time() {
    let mut data = Vec::new();
    for line in ASCII_LINES {
        data.extend_from_slice(line.as_bytes());
        data.extend_from_slice(b"\r\n");
    }
    for (_, _, hex_text) in BINARY_FRAMES {
        data.extend(hex(hex_text));
    }
    for (_, hex_text) in COMMAND_FRAMES {
        data.extend(hex(hex_text));
    }
    let whole = frame_whole(&data);
    assert_eq!(
        whole.events.len(),
        ASCII_LINES.len() + BINARY_FRAMES.len() + COMMAND_FRAMES.len()
    );
    assert_eq!(whole.crc_errors, 0);
    assert_accounts_for(&data, &whole);
    assert_eq!(frame_bytewise(&data), whole);
}

#[test]
fn traps_of_section_5_5_are_rejected() {
    // DOC7 prints MARK1TIMEA with a wrong CRC: a complete candidate that fails its check (one crc_error).
    let correct = ASCII_LINES
        .iter()
        .find(|l| l.ends_with("*b8815d3a"))
        .unwrap();
    let printed = format!(
        "{}*d8502226\r\n",
        correct.strip_suffix("*b8815d3a").unwrap()
    );
    let framed = frame_whole(printed.as_bytes());
    assert_eq!(framed.crc_errors, 1);
    assert_eq!(framed.frames().count(), 0);
    assert_eq!(framed.unknown_bytes(), printed.len());

    // MIL `$MKPA,…*3C` has XOR 0x04; `$MKTA,…,0 *05` is valid only without the space (novatel.md §5.5).
    let mkta = b"$MKTA,653,338214.773382376,0.000504070,0.000000013,-8.000000000,0*05\r\n";
    let framed = frame_whole(mkta);
    assert!(
        matches!(
            framed.events.as_slice(),
            [Owned::Frame {
                format: Format::Nmea,
                ..
            }]
        ),
        "{:?}",
        framed.events
    );
    let spaced = b"$MKTA,653,338214.773382376,0.000504070,0.000000013,-8.000000000,0 *05\r\n";
    let framed = frame_whole(spaced);
    assert_eq!((framed.frames().count(), framed.crc_errors), (0, 1));
    assert_eq!(framed.unknown_bytes(), spaced.len());
}

#[test]
fn crlf_checkout_corruption_breaks_binary_frames() {
    // novatel.md §5.5: a text checkout turns 0x0A into 0x0D 0x0A inside binary frames; the frame must be
    // rejected (its CRC fails), never accepted in a damaged form.
    let frame = hex(BINARY_FRAMES
        .iter()
        .find(|(w, _, _)| w.starts_with("real TIME"))
        .unwrap()
        .2);
    assert!(frame.contains(&0x0A));
    let mut damaged = Vec::new();
    for &b in &frame {
        if b == 0x0A {
            damaged.push(0x0D);
        }
        damaged.push(b);
    }
    let framed = frame_whole(&damaged);
    assert_eq!(framed.frames().count(), 0);
    assert_eq!(framed.crc_errors, 1);
    assert_accounts_for(&damaged, &framed);
}
