//! Leica DMC decoder vectors (attitude.md §2.1) and the table-driven layouts.

use packmap_drivers::attitude::decoder::{Measurement, RecordDecoder, RecordError};
use packmap_drivers::attitude::dmc::{
    self, DmcConfig, DmcConfigError, DmcDecoder, DmcReply, TrailerCheck,
};
use packmap_drivers::attitude::dmc_table::{FieldSpec, LayoutError, RecordLayout, Unit};

fn decoder(config: DmcConfig) -> DmcDecoder {
    DmcDecoder::new(config).unwrap()
}

fn angles(d: &DmcDecoder, frame: &[u8]) -> dmc::DmcAngles {
    match d.decode(frame).unwrap().measurement {
        Measurement::DmcAngles(a) => a,
        other => panic!("not angles: {other:?}"),
    }
}

#[test]
fn angle_vectors() {
    let d = decoder(DmcConfig::default());
    let cases: [(&[u8], f64, f64, f64, u8); 4] = [
        (b"S0320FFF60014cc\r", 45.0, -0.5625, 1.125, 0xE5),
        (b"S18FF00C8FF38cc\r", 359.943_75, 11.25, -11.25, 0x1A),
        (b"S0C80FC180190cc\r", 180.0, -56.25, 22.5, 0xEA),
        // The spec prints `S0000000000000cc\r` with sum8 C3: 13 zeros, a 17-byte frame (its C3 sums 14
        // bytes). The 16-byte all-zero record has 12 zeros and sum8 0x93.
        (b"S000000000000cc\r", 0.0, 0.0, 0.0, 0x93),
    ];
    for (frame, az, el, bank, sum) in cases {
        let a = angles(&d, frame);
        assert!((a.azimuth_deg - az).abs() < 1e-9, "{a:?}");
        assert!(
            (a.elevation_deg - el).abs() < 1e-9 && (a.bank_deg - bank).abs() < 1e-9,
            "{a:?}"
        );
        assert_eq!(dmc::sum8(frame), sum);
        assert_eq!(&a.trailer, b"cc");
        assert!(!a.trailer_matches_sum8);
        let decoded = d.decode(frame).unwrap();
        assert_eq!(decoded.azimuth_deg, Some(a.azimuth_deg));
        assert_eq!(decoded.pitch_deg, Some(el));
        assert_eq!(decoded.roll_deg, Some(bank));
        assert!(decoded.valid && !decoded.provisional);
    }
    assert_eq!(
        d.decode(b"S0000000000000cc\r"),
        Err(RecordError::UnknownLength {
            header: 'S',
            length: 17
        })
    );
    let a = angles(&d, b"S0320FFF60014cc\r");
    assert_eq!(
        (a.azimuth_counts, a.elevation_counts, a.bank_counts),
        (800, -10, 20)
    );
}

#[test]
fn hex_case_is_accepted() {
    let d = decoder(DmcConfig::default());
    assert_eq!(angles(&d, b"S18ff00c8ff38cc\r").azimuth_counts, 0x18FF);
}

#[test]
fn trailer_check() {
    let sum8 = decoder(DmcConfig {
        trailer_check: TrailerCheck::Sum8,
        ..DmcConfig::default()
    });
    assert!(angles(&sum8, b"S0320FFF60014E5\r").trailer_matches_sum8);
    assert!(angles(&sum8, b"S0320FFF60014e5\r").trailer_matches_sum8);
    assert_eq!(
        sum8.decode(b"S0320FFF60014E6\r"),
        Err(RecordError::TrailerMismatch {
            expected: "E5".into(),
            found: "E6".into()
        })
    );
    let off = decoder(DmcConfig::default());
    assert!(angles(&off, b"S0320FFF60014E5\r").trailer_matches_sum8);
    assert!(!angles(&off, b"S0320FFF60014E6\r").trailer_matches_sum8);
}

#[test]
fn bad_hex_and_unknown_length() {
    let d = decoder(DmcConfig::default());
    assert_eq!(
        d.decode(b"S0320FFG60014E5\r"),
        Err(RecordError::BadHex {
            position: 7,
            found: 'G'
        })
    );
    assert_eq!(
        d.decode(b"S0320FFG60014E5\r").unwrap_err().status(),
        "bad_hex"
    );
    let short = b"S0320FFF60014E\r";
    assert_eq!(short.len(), 15);
    assert_eq!(
        d.decode(short),
        Err(RecordError::UnknownLength {
            header: 'S',
            length: 15
        })
    );
    assert_eq!(d.decode(short).unwrap_err().status(), "unknown_length");
    // No panics on degenerate frames.
    for frame in [
        &b""[..],
        b"\r",
        b"S",
        b"X0320FFF60014E5\r",
        b"S0320FFF60014E5\n",
    ] {
        assert!(d.decode(frame).is_err(), "{frame:?}");
    }
}

#[test]
fn counts_per_revolution() {
    let d = decoder(DmcConfig {
        counts_per_rev: 3600,
        ..DmcConfig::default()
    });
    assert!((angles(&d, b"S0320FFF60014cc\r").azimuth_deg - 80.0).abs() < 1e-12);
    // Counts beyond one revolution wrap into [0, 360).
    assert!((angles(&d, b"S0E1100000000cc\r").azimuth_deg - 0.1).abs() < 1e-9);
    assert_eq!(
        DmcDecoder::new(DmcConfig {
            counts_per_rev: 0,
            ..DmcConfig::default()
        })
        .unwrap_err(),
        DmcConfigError::CountsPerRev
    );
}

#[test]
fn replies() {
    let d = decoder(DmcConfig::default());
    // S/27 status: bytes 20–21 are the flag byte.
    let status = b"S0000000000000000000A5xxxx\r";
    assert_eq!(status.len(), 27);
    match d.decode(status).unwrap().measurement {
        Measurement::DmcReply(DmcReply::Status { flags, cpu_ok }) => {
            assert_eq!((flags, cpu_ok), (0xA5, true))
        }
        other => panic!("{other:?}"),
    }
    match d.decode(b"S07 E\r").unwrap().measurement {
        Measurement::DmcReply(r) => assert_eq!(
            r,
            DmcReply::CompensationPoint {
                count: 7,
                error: true
            }
        ),
        other => panic!("{other:?}"),
    }
    let replies = [
        (
            &b"CS42\r"[..],
            DmcReply::CompensationResult {
                figure_of_merit: Some(42),
            },
        ),
        (
            b"CSxx\r",
            DmcReply::CompensationResult {
                figure_of_merit: None,
            },
        ),
        (b"CS--\r", DmcReply::StoreRecallOk),
    ];
    for (frame, expected) in replies {
        assert_eq!(
            d.decode(frame).unwrap().measurement,
            Measurement::DmcReply(expected)
        );
    }
    assert!(matches!(
        d.decode(b"CX42\r"),
        Err(RecordError::BadField { .. })
    ));
}

#[test]
fn placeholder_raw_layout() {
    let layout = RecordLayout::placeholder_raw();
    assert_eq!(layout.validate(), Ok(()));
    assert_eq!(layout.length, 30);
    let d = decoder(DmcConfig {
        layouts: vec![layout],
        ..DmcConfig::default()
    });
    // ax = 0x0064 = 100 → 0.01 g; ay = 0xFF9C = −100; az = 0xD8F0 = −10000 → −1 g (§2.1 "Sign");
    // bx = 0x0BB8 = 3000 → 30 000 nT; by = 0xF830 = −2000; bz = 0x1388 = 5000; t = 0x17 = 23 °C.
    let frame = b"S0064FF9CD8F00BB8F830138817cc\r";
    assert_eq!(frame.len(), 30);
    let decoded = d.decode(frame).unwrap();
    assert!(decoded.provisional && decoded.azimuth_deg.is_none());
    let Measurement::DmcTable(record) = decoded.measurement else {
        panic!("not a table record")
    };
    let expect = [
        ("ax", 0.01),
        ("ay", -0.01),
        ("az", -1.0),
        ("bx", 30_000.0),
        ("by", -20_000.0),
        ("bz", 50_000.0),
        ("t", 23.0),
    ];
    for (name, value) in expect {
        assert!(
            (record.value(name).unwrap() - value).abs() < 1e-9,
            "{name}: {record:?}"
        );
    }
    assert_eq!(record.trailer, b"cc");
    // A negative temperature in 2 hex digits.
    let cold = b"S0064FF9CD8F00BB8F8301388F6cc\r";
    let Measurement::DmcTable(r) = d.decode(cold).unwrap().measurement else {
        panic!()
    };
    assert_eq!(r.value("t"), Some(-10.0));
    assert!(matches!(
        d.decode(b"S0064FF9CD8F00BB8F83013881Zcc\r"),
        Err(RecordError::BadHex { position: 26, .. })
    ));
}

#[test]
fn configured_layout_with_sign_and_units() {
    let mut z = FieldSpec::new("az", 4, true, 1.0e-4, Unit::parse("g").unwrap());
    z.sign = -1.0;
    let layout = RecordLayout {
        name: "accel".into(),
        header: b'A',
        // header + 8 + 4 hex digits + no trailer + CR
        length: 14,
        trailer_chars: 0,
        fields: vec![FieldSpec::new("counter", 8, false, 1.0, Unit::Counts), z],
        provisional: false,
    };
    let d = decoder(DmcConfig {
        layouts: vec![layout],
        ..DmcConfig::default()
    });
    let decoded = d.decode(b"AFFFFFFFFD8F0\r").unwrap();
    assert!(!decoded.provisional);
    let Measurement::DmcTable(r) = decoded.measurement else {
        panic!()
    };
    assert_eq!(r.value("counter"), Some(4_294_967_295.0));
    assert!((r.value("az").unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn layout_load_checks() {
    let mut bad_len = RecordLayout::placeholder_raw();
    bad_len.length = 29;
    assert!(matches!(
        bad_len.validate(),
        Err(LayoutError::Length { expected: 30, .. })
    ));
    let mut bad_hex = RecordLayout::placeholder_raw();
    bad_hex.fields[0].hex = 3;
    bad_hex.length = 29;
    assert!(matches!(
        bad_hex.validate(),
        Err(LayoutError::HexWidth { hex: 3, .. })
    ));
    let mut clash = RecordLayout::placeholder_raw();
    clash.fields.truncate(3);
    clash.length = 16;
    clash.trailer_chars = 2;
    assert!(matches!(
        DmcDecoder::new(DmcConfig {
            layouts: vec![clash],
            ..DmcConfig::default()
        }),
        Err(DmcConfigError::Layout(LayoutError::Duplicate { .. }))
    ));
    let twice = vec![
        RecordLayout::placeholder_raw(),
        RecordLayout::placeholder_raw(),
    ];
    assert!(matches!(
        DmcDecoder::new(DmcConfig {
            layouts: twice,
            ..DmcConfig::default()
        }),
        Err(DmcConfigError::Layout(LayoutError::Duplicate { .. }))
    ));
    assert_eq!(Unit::parse("furlongs"), None);
    assert_eq!(Unit::parse("nT").map(Unit::name), Some("nT"));
}

#[test]
fn arbitrary_frames_never_panic() {
    let d = decoder(DmcConfig {
        layouts: vec![RecordLayout::placeholder_raw()],
        ..DmcConfig::default()
    });
    let mut state = 0x1234_5678_u32;
    for len in 0..40 {
        for _ in 0..200 {
            let frame: Vec<u8> = (0..len)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 17;
                    state ^= state << 5;
                    b"S0123456789ABCDEFGxC\r\n"[(state % 22) as usize]
                })
                .collect();
            let _ = d.decode(&frame);
        }
    }
}
