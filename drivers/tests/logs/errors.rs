//! Decode errors name what was expected: the log, field, offset and length (architecture.md "Errors that
//! help").

use crate::codec_support::frame;
use packmap_drivers::novatel::error::DecodeError;
use packmap_drivers::novatel::header::LongHeader;
use packmap_drivers::novatel::message::{Body, decode, encode_ascii, encode_binary};

fn binary_error(id: u16, body: &[u8]) -> DecodeError {
    let bytes = encode_binary(&LongHeader::new(id), &Body::Raw(body)).unwrap();
    decode(&frame(&bytes)).unwrap_err()
}

fn ascii_error(id: u16, body: &str) -> DecodeError {
    let bytes = encode_ascii(&LongHeader::new(id), &Body::Raw(body.as_bytes())).unwrap();
    decode(&frame(&bytes)).unwrap_err()
}

#[test]
fn short_fixed_body_names_log_and_size() {
    let e = binary_error(42, &[0; 71]);
    assert_eq!(
        e,
        DecodeError::Short {
            what: "BESTPOS body",
            offset: 0,
            need: 72,
            len: 71
        }
    );
    assert_eq!(
        e.to_string(),
        "BESTPOS body: need 72 byte(s) at offset 0, but only 71 byte(s) are present"
    );
}

#[test]
fn overstated_counts_name_the_array() {
    let mut body = 1000u32.to_le_bytes().to_vec();
    body.extend_from_slice(&[0; 24]);
    let e = binary_error(140, &body);
    assert_eq!(
        e,
        DecodeError::Count {
            what: "RANGECMP body",
            count: 1000,
            element_size: 24,
            len: 28
        }
    );
    // PASSCOM: N beyond the body.
    let mut body = 10u32.to_le_bytes().to_vec();
    body.extend_from_slice(b"abc");
    assert_eq!(
        binary_error(234, &body),
        DecodeError::Short {
            what: "PASSCOM body",
            offset: 4,
            need: 10,
            len: 7
        }
    );
}

#[test]
fn ascii_errors_name_the_field() {
    let line = r#"SOL_COMPUTED,SINGLE,north,78.37411522222,649.8119,-76.8000,WGS84,0.9206,1.0236,1.9887,"",0.000,0.000,34,34,34,34,00,06,39,33"#;
    match ascii_error(42, line) {
        DecodeError::AsciiField {
            what,
            index,
            field,
            found,
            ..
        } => {
            assert_eq!(
                (what, index, field, found.as_str()),
                ("BESTPOSA body", 2, "latitude", "north")
            );
        }
        other => panic!("{other:?}"),
    }
    match ascii_error(101, "VALID,0,0,-18,2019,9,10,18,57,46000,VALID,extra,more") {
        DecodeError::AsciiFieldCount {
            what,
            expected,
            found,
        } => {
            assert_eq!((what, expected, found), ("TIMEA body", 11, 13));
        }
        other => panic!("{other:?}"),
    }
    match ascii_error(234, r"5,abc") {
        DecodeError::AsciiField { field, .. } => assert_eq!(field, "data"),
        other => panic!("{other:?}"),
    }
    match ascii_error(234, r"2,abc") {
        DecodeError::AsciiField { expected, .. } => {
            assert_eq!(expected, "exactly N escaped bytes before the CRC")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_header_length_is_a_header_error() {
    let mut bytes = encode_binary(&LongHeader::new(42), &Body::Raw(&[0; 72])).unwrap();
    bytes[3] = 20;
    assert!(matches!(
        decode(&frame(&bytes)),
        Err(DecodeError::Header { .. })
    ));
}
