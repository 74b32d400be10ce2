//! The typed decoders and encoders on every vector of novatel.md §5: ASCII lines (§5.2) decode to the
//! documented values and re-encode byte for byte; binary frames (§5.3) likewise, and the ASCII and binary
//! forms of the same content agree; command frames (§5.4) and responses (§4.3).

use crate::codec_support::{frame, hex, line, response};
use packmap_drivers::novatel::crc::crc32;
use packmap_drivers::novatel::enums::{
    ClockModelStatus, CommPort, Datum, PortAddress, SolStatus, SolType, TimeStatus, UtcStatus,
};
use packmap_drivers::novatel::frame::ResponseForm;
use packmap_drivers::novatel::header::Header;
use packmap_drivers::novatel::message::{
    Body, Message, decode, encode, encode_ascii, encode_binary,
};
use packmap_drivers::novatel::response::{
    decode_response, encode_ascii_response, encode_binary_response,
};

const BESTPOSA: &str = r#"#BESTPOSA,SPECIAL,0,72.5,FINESTEERING,2000,202512.000,02000020,b1f6,32768;SOL_COMPUTED,SINGLE,17.44306884140,78.37411522222,649.8119,-76.8000,WGS84,0.9206,1.0236,1.9887,"",0.000,0.000,34,34,34,34,00,06,39,33*42d4f5cc"#;
const BESTXYZA: &str = r#"#BESTXYZA,COM1,0,55.0,FINESTEERING,1419,340033.000,02000040,d821,2724;SOL_COMPUTED,NARROW_INT,-1634531.5683,-3664618.0326,4942496.3270,0.0099,0.0219,0.0115,SOL_COMPUTED,NARROW_INT,0.0011,-0.0049,-0.0001,0.0199,0.0439,0.0230,"AAAA",0.250,1.000,0.000,12,11,11,11,0,01,0,33*1fe2f509"#;
const PASSCOM3A_11: &str = r"#PASSCOM3A,COM1,0,58.0,FINESTEERING,2171,404283.962,02010000,4c23,16248;11,1843000570\x0d*51c2a4b6";
const PASSCOM3A_12: &str = r"#PASSCOM3A,COM1,0,45.5,FINESTEERING,2171,404283.635,02010000,4c23,16248;12,38400,8,N,1\x0d*c4052078";
const PASSTHROUGHA: &str = r"#PASSTHROUGHA,USB1,0,53.0,FINESTEERING,2209,509529.759,12000020,5fa3,16809;USB1,52,\xaaD\x12\x1c\xb2\x00\x00\xde\x14\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\xde\x00\x00\x00\x06\x00\x00\x00Sendhxdt\x00\x00\x00\x00\x19W\x10Z*72b6022f";
const KS_1: &str = r"#PASSCOM2A,COM1,0,74.0,FINESTEERING,1338,240389.226,00000000,2b46,1908;28,the heading at this time is *306c3986";
const KS_2: &str =
    r"#PASSCOM2A,COM1,0,76.5,FINESTEERING,1338,240390.555,00000000,2b46,1908;6,about *340f9d9b";
const KS_3: &str = r"#PASSCOM2A,COM1,0,74.5,FINESTEERING,1338,240395.068,00000000,2b46,1908;27,45 degrees, north of east\x0d\x0a*d6b2290a";
const MARK1TIMEA_SPAN: &str = r"#MARK1TIMEA,COM1,0,98.0,FINESTEERING,1521,336487.000,00000000,0000,149;1521,336487.000000025,0.000000000,0.000000000,-14.999999992,VALID*7597ecee";
const MARK1TIMEA_DOC7: &str = r"#MARK1TIMEA,COM1,0,77.5,FINESTEERING,1358,422621.000,02000000,292e,2214;1358,422621.000000500,-1.398163614e-08,7.812745577e-08,-14.000000002,VALID*b8815d3a";
const BESTUTMA: &str = r#"#BESTUTMA,USB1,0,73.0,FINESTEERING,2237,270605.000,1a000000,a40a,17007;SOL_COMPUTED,WAAS,11,U,5670746.0187,707662.0088,1098.7489,-17.0000,WGS84,0.8816,0.6843,1.9549,"131",4.000,0.000,30,9,9,9,0,06,00,03*16afb629"#;
const VERSIONA: &str = r#"#VERSIONA,USB1,0,70.5,FINESTEERING,2238,172189.053,1a000000,3681,17007;1,GPSCARD,"MFNRNNTBN","BMSB20190020T","OEM7500-1.00","OM7MR0814AN0004","OM7BR0100RBG000","2022/Oct/13","15:40:44"*6f0034dc"#;
const TIMEA: &str = r"#TIMEA,COM2,0,81.0,FINESTEERING,2070,241084.000,02004020,9924,32768;VALID,1.080863209e-09,1.134029041e-09,-18.00000000241,2019,9,10,18,57,46000,VALID*10b75ca5";
const PASSCOM2A_ESCAPES: &str = r"#PASSCOM2A,COM1,0,80.0,FINESTEERING,1562,515220.300,00000000,2b46,4807;7,A\\*,\x01\x0d\x0a*465ee9c6";
const MARKPOSA: &str = r#"#MARKPOSA,COM1,0,80.0,FINESTEERING,1562,515220.250,00000000,7068,4807;SOL_COMPUTED,WAAS,35.87299418487,138.38966169773,964.6399,39.2503,WGS84,1.5069,0.9191,2.1244,"129",3.000,0.000,16,9,0,0,0,06,00,03*56da16ca"#;
const LOGR_ERROR: &str =
    r"#LOGR,COM1,0,80.0,UNKNOWN,0,0.000,00000000,92b2,0;ERROR:Invalid Message ID*77821189";
const FRESETR: &str = r"#FRESETR,COM1,0,73.0,UNKNOWN,0,0.000,00000000,06e5,0;OK*55c70910";

const MARKTIME_BIN: &str = "aa44121ce7000020280000009bb44e0548af3019000000022e29a6084e0500008e21000074cb194176277b5a7c064ebe0b74b1bce0f8743e0c2e110000002cc000000000ab14acb6";
const MARK1TIME_BIN: &str = "aa44121c6a040020280000009bb44e0548af3019000000022e29a6084e0500008e21000074cb194176277b5a7c064ebe0b74b1bce0f8743e0c2e110000002cc000000000d8e4b47b";
const MARKPOS_BIN: &str = "aa44121cb500002048000000a0b41a061aa3b51e000000006870c7120000000012000000b3ce0046beef41402208cf1b784c6140af25e4831e258e404f001d423d00000019e2c03f234a6b3f2bf607403132390000004040000000001009000000060003a28731ad";
const PASSCOM3_BIN: &str = "aa44121ceb0000200f00000074b47b083ae2181800000102234c783f0b000000313834333030303537300d4693212a";
const PASSCOM2_KS3_BIN: &str = "aa44121cea0000201f00000095b43a053c23540e00000000462b74071b000000343520646567726565732c206e6f727468206f6620656173740d0a477c766c";
const PASSCOM2_ESCAPES_BIN: &str =
    "aa44121cea0000200b000000a0b41a064ca3b51e00000000462bc71207000000415c2a2c010d0a065730c8";
const FRESET_RESPONSE_BIN: &str =
    "aa44121c1400802006000000921400000000000000000000e5060000010000004f4b0c591f30";
const LOG_RESPONSE_BIN: &str = "aa44121c010080201c000000a01400000000000000000000b2920000060000004552524f523a496e76616c6964204d657373616765204944d883052f";
const TIME_BIN: &str = "aa44121c650000402c000000a2b4160860a65e0e2040000224990080000000003fdc41c9af91123e52580931837b133ece550a00000032c0e3070000090a1239b0b300000100000046ed42b9";
const BESTUTM_BIN: &str = "aa44121cd60200a05000000091b4bd0818cd0f100000001a0aa46f4200000000120000000b00000055000000e3ca9a89d6a15541d0b2ea2c9c982541006016cd30299140000088c13d0000009b5a423f378e163f794ab73f3133310000008040000000001f0a0a0a0006000393f15f62";
const CORRIMUS_BIN: &str = "aa44133cd80835081044da0816000000b46091118e51023f428a9c63d293d9be7b6b13a3dfd117bfc0e0e099037a4ebf33fc5f801bf93fbff8dd023c112fedbe90c2394100000000839409ed";

fn decode_line(text: &str) -> (Vec<u8>, Message<'static>) {
    let bytes = line(text);
    // Leak so the borrowed message can be returned; a few hundred bytes per test line.
    let leaked: &'static [u8] = Box::leak(bytes.clone().into_boxed_slice());
    let message = decode(&frame(leaked)).unwrap_or_else(|e| panic!("{text}: {e}"));
    (bytes, message)
}

/// Decoding then encoding an ASCII line gives back exactly the line (CR LF terminated).
fn assert_ascii_round_trip(text: &str) -> Message<'static> {
    let (bytes, message) = decode_line(text);
    let encoded = encode(&message).unwrap_or_else(|e| panic!("{text}: {e}"));
    assert_eq!(
        String::from_utf8_lossy(&encoded),
        String::from_utf8_lossy(&bytes),
        "re-encoding {text}"
    );
    message
}

fn ascii_long(message: &Message<'_>) -> packmap_drivers::novatel::header::LongHeader {
    match message.header {
        Header::Ascii(h) => h.header,
        other => panic!("not an ASCII header: {other:?}"),
    }
}

#[test]
fn bestposa_line() {
    let m = assert_ascii_round_trip(BESTPOSA);
    let h = ascii_long(&m);
    assert_eq!(m.name(), Some("BESTPOS"));
    assert_eq!(h.port, PortAddress::SPECIAL);
    assert_eq!(h.idle_time, 145);
    assert_eq!(h.time_status, TimeStatus::FINESTEERING);
    assert_eq!((h.week, h.milliseconds), (2000, 202_512_000));
    assert_eq!(h.gps_time_s(), 2000.0 * 604_800.0 + 202_512.0);
    assert!(h.is_time_known());
    assert_eq!(
        (h.receiver_status, h.reserved, h.sw_version),
        (0x0200_0020, 0xb1f6, 32768)
    );
    let Body::BestPos(p) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(p.solution_status, SolStatus::SOL_COMPUTED);
    assert_eq!(p.position_type, SolType::SINGLE);
    assert_eq!(p.latitude_deg, 17.443_068_841_40);
    assert_eq!(p.longitude_deg, 78.374_115_222_22);
    assert_eq!(p.height_msl_m, 649.8119);
    assert_eq!(p.undulation_m, -76.8);
    assert_eq!(p.datum, Datum::WGS84);
    assert_eq!(p.base_station_id.as_bytes(), b"");
    assert_eq!(
        (
            p.sats_tracked,
            p.sats_in_solution,
            p.sats_l1_in_solution,
            p.sats_multi_in_solution
        ),
        (34, 34, 34, 34)
    );
    assert_eq!(
        (
            p.reserved,
            p.extended_solution_status,
            p.galileo_beidou_signal_mask,
            p.gps_glonass_signal_mask
        ),
        (0, 6, 0x39, 0x33)
    );
}

#[test]
fn bestxyza_line() {
    let m = assert_ascii_round_trip(BESTXYZA);
    let Body::BestXyz(x) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(x.position_type, SolType::NARROW_INT);
    assert_eq!(
        x.position_m,
        [-1_634_531.568_3, -3_664_618.032_6, 4_942_496.327]
    );
    assert_eq!(x.velocity_m_s, [0.0011, -0.0049, -0.0001]);
    assert_eq!(x.base_station_id.as_bytes(), b"AAAA");
    assert_eq!(x.velocity_latency_s, 0.25);
    assert_eq!(x.gps_glonass_signal_mask, 0x33);
}

#[test]
fn passcom_lines_decode_by_count_and_re_encode() {
    let cases: &[(&str, u16, &[u8])] = &[
        (PASSCOM3A_11, 235, b"1843000570\r"),
        (PASSCOM3A_12, 235, b"38400,8,N,1\r"),
        (KS_1, 234, b"the heading at this time is "),
        (KS_2, 234, b"about "),
        (KS_3, 234, b"45 degrees, north of east\r\n"),
        (
            PASSCOM2A_ESCAPES,
            234,
            &[0x41, 0x5C, 0x2A, 0x2C, 0x01, 0x0D, 0x0A],
        ),
    ];
    for &(text, id, data) in cases {
        let m = assert_ascii_round_trip(text);
        assert_eq!(m.message_id(), Some(u32::from(id)), "{text}");
        assert_eq!(m.pass_data(), Some(data), "{text}");
        let expected_source = if id == 235 {
            CommPort::COM3
        } else {
            CommPort::COM2
        };
        assert_eq!(m.pass_source(), Some(expected_source));
    }
}

#[test]
fn passthrougha_line() {
    let m = assert_ascii_round_trip(PASSTHROUGHA);
    let Body::PassThrough(p) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(p.source, CommPort::USB1);
    assert_eq!(p.data.len(), 52);
    assert_eq!(&p.data[..4], &[0xAA, b'D', 0x12, 0x1C]);
    assert_eq!(&p.data[36..44], b"Sendhxdt");
    assert_eq!(m.pass_source(), Some(CommPort::USB1));
    assert_eq!(ascii_long(&m).port, PortAddress::USB1);
}

#[test]
fn mark1timea_lines_in_both_number_forms() {
    let m = assert_ascii_round_trip(MARK1TIMEA_SPAN);
    let Body::MarkTime(t) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!((t.week, t.seconds), (1521, 336_487.000_000_025));
    assert_eq!(
        (t.clock_offset_s, t.clock_offset_sigma_s, t.utc_offset_s),
        (0.0, 0.0, -14.999_999_992)
    );
    assert_eq!(t.clock_status, ClockModelStatus::VALID);

    let m = assert_ascii_round_trip(MARK1TIMEA_DOC7);
    let Body::MarkTime(t) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(t.clock_offset_s, -1.398_163_614e-8);
    assert_eq!(t.clock_offset_sigma_s, 7.812_745_577e-8);
    assert_eq!(m.mark_input().map(|k| k.to_string()), Some("MARK1".into()));
}

#[test]
fn mark1time_ascii_and_binary_forms_agree() {
    // §5.3: EDIE's binary encodings of the corrected DOC7 line, as MARK1TIME (1130) and MARKTIME (231).
    let (_, m) = decode_line(MARK1TIMEA_DOC7);
    let header = ascii_long(&m);
    assert_eq!(encode_binary(&header, &m.body).unwrap(), hex(MARK1TIME_BIN));
    let mut as_marktime = header;
    as_marktime.message_id = 231;
    assert_eq!(
        encode_binary(&as_marktime, &m.body).unwrap(),
        hex(MARKTIME_BIN)
    );
    // And back: the binary frames decode to the same body and re-encode to themselves.
    for bin in [MARK1TIME_BIN, MARKTIME_BIN] {
        let bytes = hex(bin);
        let decoded = decode(&frame(&bytes)).unwrap();
        assert_eq!(decoded.body, m.body);
        assert_eq!(encode(&decoded).unwrap(), bytes);
    }
}

#[test]
fn markposa_line_and_binary_agree() {
    let m = assert_ascii_round_trip(MARKPOSA);
    let Body::MarkPos(p) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(p.position_type, SolType::WAAS);
    assert_eq!(p.latitude_deg, 35.872_994_184_87);
    assert_eq!(p.base_station_id.as_bytes(), b"129");
    assert_eq!((p.sats_tracked, p.sats_in_solution), (16, 9));
    let bin = hex(MARKPOS_BIN);
    assert_eq!(encode_binary(&ascii_long(&m), &m.body).unwrap(), bin);
    let decoded = decode(&frame(&bin)).unwrap();
    assert_eq!(decoded.body, m.body);
    // The binary encoder's ASCII output for the binary frame is the synthetic line again.
    let Header::Binary(h) = decoded.header else {
        panic!()
    };
    assert_eq!(encode_ascii(&h, &decoded.body).unwrap(), line(MARKPOSA));
}

#[test]
fn passcom_ascii_and_binary_agree() {
    for (text, bin) in [
        (PASSCOM3A_11, PASSCOM3_BIN),
        (KS_3, PASSCOM2_KS3_BIN),
        (PASSCOM2A_ESCAPES, PASSCOM2_ESCAPES_BIN),
    ] {
        let (_, m) = decode_line(text);
        let bin = hex(bin);
        assert_eq!(
            encode_binary(&ascii_long(&m), &m.body).unwrap(),
            bin,
            "{text}"
        );
        let decoded = decode(&frame(&bin)).unwrap();
        assert_eq!(decoded.pass_data(), m.pass_data(), "{text}");
        assert_eq!(encode(&decoded).unwrap(), bin);
        let Header::Binary(h) = decoded.header else {
            panic!()
        };
        assert_eq!(encode_ascii(&h, &decoded.body).unwrap(), line(text));
    }
}

#[test]
fn timea_line_and_real_binary_time_agree() {
    let m = assert_ascii_round_trip(TIMEA);
    let Body::Time(t) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(t.clock_status, ClockModelStatus::VALID);
    assert_eq!(t.utc_offset_s, -18.000_000_002_41);
    assert_eq!(
        (
            t.utc_year,
            t.utc_month,
            t.utc_day,
            t.utc_hour,
            t.utc_minute,
            t.utc_ms
        ),
        (2019, 9, 10, 18, 57, 46_000)
    );
    assert_eq!(t.utc_status, UtcStatus::VALID);

    // The real frame carries full-precision doubles; its ASCII rendering is the EDIE line.
    let bin = hex(TIME_BIN);
    let decoded = decode(&frame(&bin)).unwrap();
    assert_eq!(encode(&decoded).unwrap(), bin);
    let Header::Binary(h) = decoded.header else {
        panic!()
    };
    assert_eq!(h.port, PortAddress::COM2);
    assert_eq!(
        String::from_utf8(encode_ascii(&h, &decoded.body).unwrap()).unwrap(),
        format!("{TIMEA}\r\n")
    );
    let Body::Time(real) = decoded.body else {
        panic!()
    };
    assert!((real.utc_offset_s - -18.000_000_002_406_345).abs() < 1e-15);
    assert!((real.clock_offset_s - 1.080_863_2e-9).abs() < 1e-16);
    assert_eq!(real.leap_seconds(), Some(18));
}

#[test]
fn versiona_line() {
    let m = assert_ascii_round_trip(VERSIONA);
    let Body::Version(v) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(v.components.len(), 1);
    let c = v.gps_card().unwrap();
    assert_eq!(c.model.as_bytes(), b"MFNRNNTBN");
    assert_eq!(c.psn.as_bytes(), b"BMSB20190020T");
    assert_eq!(c.hw_version.as_bytes(), b"OEM7500-1.00");
    assert_eq!(c.sw_version.as_bytes(), b"OM7MR0814AN0004");
    assert_eq!(c.boot_version.as_bytes(), b"OM7BR0100RBG000");
    assert_eq!(c.compile_date.as_bytes(), b"2022/Oct/13");
    assert_eq!(c.compile_time.as_bytes(), b"15:40:44");
    assert!(v.is_oem7());
    // Binary round trip of the same content.
    let bin = encode_binary(&ascii_long(&m), &m.body).unwrap();
    assert_eq!(bin.len(), 28 + 4 + 108 + 4);
    assert_eq!(decode(&frame(&bin)).unwrap().body, m.body);
}

#[test]
fn bestutm_is_raw_but_named() {
    let (bytes, m) = decode_line(BESTUTMA);
    assert_eq!(m.name(), Some("BESTUTM"));
    assert!(matches!(m.body, Body::Raw(_)));
    assert_eq!(encode(&m).unwrap(), bytes);
    let bin = hex(BESTUTM_BIN);
    let m = decode(&frame(&bin)).unwrap();
    assert_eq!(m.display_name().to_string(), "BESTUTM");
    assert_eq!(m.message_id(), Some(726));
    let Body::Raw(body) = m.body else { panic!() };
    assert_eq!(body.len(), 80);
    assert_eq!(encode(&m).unwrap(), bin);
}

#[test]
fn short_binary_corrimus_is_raw_with_short_header() {
    let bin = hex(CORRIMUS_BIN);
    let m = decode(&frame(&bin)).unwrap();
    let Header::ShortBinary(h) = m.header else {
        panic!("{:?}", m.header)
    };
    assert_eq!((h.message_id, h.message_length), (2264, 60));
    assert_eq!(m.name(), Some("CORRIMUS"));
    assert_eq!(m.time_status(), None);
    assert!(matches!(m.body, Body::Raw(b) if b.len() == 60));
    assert_eq!(encode(&m).unwrap(), bin);
}

#[test]
fn ascii_responses() {
    let bytes = line(LOGR_ERROR);
    let r = decode_response(&response(ResponseForm::Ascii, &bytes)).unwrap();
    assert!(!r.ok);
    assert_eq!(r.command_name(), Some("LOG"));
    assert_eq!(r.text, "ERROR:Invalid Message ID");
    assert_eq!(
        encode_ascii_response(&r.header.unwrap(), r.text).unwrap(),
        bytes
    );

    let bytes = line(FRESETR);
    let r = decode_response(&response(ResponseForm::Ascii, &bytes)).unwrap();
    assert!(r.ok);
    assert_eq!(r.command_name(), Some("FRESET"));
    assert_eq!(r.response_id, Some(1));
    assert_eq!(
        encode_ascii_response(&r.header.unwrap(), r.text).unwrap(),
        bytes
    );
}

#[test]
fn binary_responses() {
    let bytes = hex(FRESET_RESPONSE_BIN);
    let r = decode_response(&response(ResponseForm::Binary, &bytes)).unwrap();
    assert!(r.ok);
    assert_eq!(
        (r.command_id, r.response_id, r.text),
        (Some(20), Some(1), "OK")
    );
    assert_eq!(r.header.unwrap().port, PortAddress::COM1);
    assert_eq!(
        encode_binary_response(&r.header.unwrap(), 1, "OK").unwrap(),
        bytes
    );

    let bytes = hex(LOG_RESPONSE_BIN);
    let r = decode_response(&response(ResponseForm::Binary, &bytes)).unwrap();
    assert!(!r.ok);
    assert_eq!(
        (r.command_name(), r.response_id, r.text),
        (Some("LOG"), Some(6), "ERROR:Invalid Message ID")
    );
    assert_eq!(
        packmap_drivers::novatel::response::response_description(6),
        Some("invalid message ID")
    );
    assert_eq!(
        encode_binary_response(&r.header.unwrap(), 6, r.text).unwrap(),
        bytes
    );
}

#[test]
fn abbreviated_responses() {
    let r = decode_response(&response(ResponseForm::Abbreviated, b"<OK\r\n")).unwrap();
    assert!(r.ok && r.text == "OK" && r.command_id.is_none());
    let r = decode_response(&response(
        ResponseForm::Abbreviated,
        b"<ERROR:Invalid Message. Field = 2\n",
    ))
    .unwrap();
    assert!(!r.ok);
    assert_eq!(r.text, "ERROR:Invalid Message. Field = 2");
    assert_eq!(
        packmap_drivers::novatel::response::encode_abbreviated_response("OK"),
        b"<OK\r\n"
    );
}

#[test]
fn every_ascii_vector_crc_is_what_the_encoder_writes() {
    // §5.1: the CRC covers the bytes strictly between `#` and `*`.
    for text in [
        BESTPOSA,
        BESTXYZA,
        PASSTHROUGHA,
        TIMEA,
        VERSIONA,
        MARKPOSA,
        FRESETR,
    ] {
        let star = text.rfind('*').unwrap();
        assert_eq!(
            format!("{:08x}", crc32(&text.as_bytes()[1..star])),
            &text[star + 1..],
            "{text}"
        );
    }
}

#[test]
fn oem3_mkta_sentence() {
    // novatel.md §6.1 (MIL; XOR valid). Its space-padded sibling `…,0 *05` is a framer reject (§5.5).
    let text = "$MKTA,653,338214.773382376,0.000504070,0.000000013,-8.000000000,0*05";
    let bytes = line(text);
    let m = decode(&frame(&bytes)).unwrap();
    let Body::Oem3MarkTime(t) = &m.body else {
        panic!("{:?}", m.body)
    };
    assert_eq!(
        (
            t.week,
            t.seconds,
            t.clock_offset_s,
            t.utc_offset_s,
            t.clock_status
        ),
        (653, 338_214.773_382_376, 0.000_504_07, -8.0, 0)
    );
    assert!((t.gps_seconds() - 338_214.772_878_306).abs() < 1e-9);
    assert_eq!(m.gps_time(), Some((653, 338_214.773_382_376)));
    assert_eq!(encode(&m).unwrap(), bytes);
    // Other sentences stay raw and re-encode.
    let gga = line("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47");
    let m = decode(&frame(&gga)).unwrap();
    assert!(matches!(m.body, Body::Raw(_)));
    assert_eq!(m.display_name().to_string(), "GPGGA");
    assert_eq!(encode(&m).unwrap(), gga);
}

#[test]
fn short_ascii_frame_keeps_name_and_time() {
    // No short ASCII vector in §5: build one with the §1.5 CRC over the bytes between `%` and `*`.
    let content = "INSPVASA,2134,506710.000;2134,506710.000000000,51.15,-114.03,1077.1,0.0,0.0,0.0,0.0,0.0,0.0,INS_SOLUTION_GOOD";
    let text = format!("%{content}*{:08x}", crc32(content.as_bytes()));
    let bytes = line(&text);
    let m = decode(&frame(&bytes)).unwrap();
    let Header::ShortAscii(h) = m.header else {
        panic!("{:?}", m.header)
    };
    assert_eq!(
        (h.name, h.message_id, h.week, h.milliseconds),
        ("INSPVAS", Some(508), 2134, 506_710_000)
    );
    assert_eq!(m.name(), Some("INSPVAS"));
    assert_eq!(encode(&m).unwrap(), bytes);
}

#[test]
fn doc7_loga_line_with_terse_header_fields() {
    // DOC7's command example prints idle `0`, seconds `0.0`, rxstatus `0`: parse leniently, keep the body raw.
    let text = r"#LOGA,THISPORT,0,0,UNKNOWN,0,0.0,0,0,0;COM1,BESTPOSB,ONTIME,1.000000,0.000000,NOHOLD*ec9ce601";
    let (_, m) = decode_line(text);
    let h = ascii_long(&m);
    assert_eq!(
        (
            m.name(),
            h.port,
            h.idle_time,
            h.milliseconds,
            h.receiver_status
        ),
        (Some("LOG"), PortAddress::THISPORT, 0, 0, 0)
    );
    assert_eq!(
        m.body,
        Body::Raw(b"COM1,BESTPOSB,ONTIME,1.000000,0.000000,NOHOLD")
    );
}
