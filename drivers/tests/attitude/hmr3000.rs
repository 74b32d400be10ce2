//! Honeywell HMR3000 decoder vectors (attitude.md §2.2).

use packmap_drivers::attitude::decoder::{Decoded, Measurement, RecordDecoder, RecordError};
use packmap_drivers::attitude::hmr3000::{AngleUnits, Hmr3000Decoder, HmrConfig, HmrSentence};

fn decode(sentence: &str) -> Result<Decoded, RecordError> {
    Hmr3000Decoder::default().decode(format!("{sentence}\r\n").as_bytes())
}

fn hpr(sentence: &str) -> (Option<f64>, Option<f64>, Option<f64>, Decoded) {
    let d = decode(sentence).unwrap();
    match &d.measurement {
        Measurement::Hmr(HmrSentence::Hpr {
            heading,
            pitch,
            roll,
            ..
        }) => (*heading, *pitch, *roll, d.clone()),
        other => panic!("{other:?}"),
    }
}

#[test]
fn hpr_vectors() {
    let (h, p, r, d) = hpr("$PTNTHPR,59.6,N,-0.2,N,-3.0,N*0F");
    assert_eq!((h, p, r), (Some(59.6), Some(-0.2), Some(-3.0)));
    assert!(d.valid && !d.warning);
    assert_eq!(
        (d.azimuth_deg, d.pitch_deg, d.roll_deg),
        (Some(59.6), Some(-0.2), Some(-3.0))
    );
    if let Measurement::Hmr(HmrSentence::Hpr {
        heading_status,
        pitch_status,
        roll_status,
        ..
    }) = d.measurement
    {
        assert_eq!([heading_status, pitch_status, roll_status], *b"NNN");
    }

    let (h, p, r, _) = hpr("$PTNTHPR,,N,-1.5,N,,P*03");
    assert_eq!((h, p, r), (None, Some(-1.5), None));
    let (h, p, r, _) = hpr("$PTNTHPR,,P,0.3,N,0.1,N*06");
    assert_eq!((h, p, r), (None, Some(0.3), Some(0.1)));
    let (_, _, r, d) = hpr("$PTNTHPR,123.4,N,5.0,N,-2.5,M*1C");
    assert_eq!(r, Some(-2.5));
    assert!(d.warning && d.valid);
}

#[test]
fn alarm_nulls_the_heading_too() {
    // Roll alarm P with a heading present: the heading is nulled as well (§2.2 status table).
    let body = "PTNTHPR,100.0,N,2.0,N,1.0,P";
    let sum = body.bytes().fold(0u8, |a, b| a ^ b);
    let (h, p, r, d) = hpr(&format!("${body}*{sum:02X}"));
    assert_eq!((h, p, r), (None, Some(2.0), None));
    assert!(d.valid);
}

#[test]
fn invalid_status_letters() {
    for s in [
        "$PTNTHPR,10.0,C,1.0,N,2.0,N*0B",
        "$PTNTHPR,10.0,N,1.0,V,2.0,N*1E",
    ] {
        let d = decode(s).unwrap();
        assert!(!d.valid, "{s}");
        assert_eq!((d.azimuth_deg, d.pitch_deg, d.roll_deg), (None, None, None));
    }
}

#[test]
fn checksums() {
    assert_eq!(
        decode("$PTNTHPR,59.6,N,-0.2,N,-3.0,N*0E"),
        Err(RecordError::Checksum {
            expected: "0F".into(),
            found: "0E".into()
        })
    );
    assert_eq!(
        decode("$PTNTHPR,59.6,N,-0.2,N,-3.0,N*0E")
            .unwrap_err()
            .status(),
        "checksum"
    );
    // Either case.
    assert!(decode("$HCHDT,86.2,T*15").is_ok());
    assert!(decode("$PTNTHPR,,P,0.3,N,0.1,N*06").is_ok());
    let lower =
        Hmr3000Decoder::default().decode(b"$PTNTCCD,522,-472,109,1841,677,1964,86.3*44\r\n");
    assert!(lower.is_ok());
    // Missing checksum: rejected by default, accepted when not required.
    assert_eq!(decode("$HCHDT,86.2,T"), Err(RecordError::MissingChecksum));
    let lenient = Hmr3000Decoder::new(HmrConfig {
        require_checksum: false,
        ..HmrConfig::default()
    });
    assert!(lenient.decode(b"$HCHDT,86.2,T\r\n").is_ok());
    // Malformed checksum digits.
    assert!(matches!(
        decode("$HCHDT,86.2,T*1"),
        Err(RecordError::Checksum { .. })
    ));
    assert!(matches!(
        decode("$HCHDT,86.2,T*ZZ"),
        Err(RecordError::Checksum { .. })
    ));
}

#[test]
fn heading_sentences() {
    let d = decode("$HCHDG,85.8,0.0,E,0.0,E*77").unwrap();
    assert_eq!(
        d.measurement,
        Measurement::Hmr(HmrSentence::Hdg {
            heading: Some(85.8),
            deviation: Some(0.0),
            variation: Some(0.0)
        })
    );
    assert_eq!(d.azimuth_deg, Some(85.8));
    let d = decode("$HCHDG,85.8,1.5,W,13.4,E*57").unwrap();
    assert_eq!(
        d.measurement,
        Measurement::Hmr(HmrSentence::Hdg {
            heading: Some(85.8),
            deviation: Some(-1.5),
            variation: Some(13.4)
        })
    );
    let d = decode("$HCHDT,86.2,T*15").unwrap();
    assert_eq!(
        d.measurement,
        Measurement::Hmr(HmrSentence::Hdt {
            heading: Some(86.2)
        })
    );
    // HDT is a cross-check only: not an azimuth observation.
    assert_eq!(d.azimuth_deg, None);
}

#[test]
fn ccd_tilts() {
    let d = decode("$PTNTCCD,522,-472,109,1841,677,1964,86.3*44").unwrap();
    assert!((d.pitch_deg.unwrap() - 0.9127).abs() < 5e-5, "{d:?}");
    assert!((d.roll_deg.unwrap() + 0.8252).abs() < 5e-5, "{d:?}");
    assert_eq!(d.azimuth_deg, Some(86.3));
    let Measurement::Hmr(HmrSentence::Ccd {
        tilt_x,
        tilt_y,
        mag,
        mag_total,
        ..
    }) = d.measurement
    else {
        panic!()
    };
    assert_eq!(
        (tilt_x, tilt_y, mag, mag_total),
        (522, -472, [109, 1841, 677], 1964)
    );
}

#[test]
fn raw_counts_and_transducers() {
    let d = decode("$PTNTRCD,1,2,3,4,5,6,7,8,9,10*7B").unwrap();
    assert_eq!(
        d.measurement,
        Measurement::Hmr(HmrSentence::Rcd {
            counts: (1..=10).collect()
        })
    );
    let d = decode("$HCXDR,A,-0.2,D,PITCH,A,-3.0,D,ROLL,G,123,,MAGX*7B").unwrap();
    assert_eq!((d.pitch_deg, d.roll_deg), (Some(-0.2), Some(-3.0)));
    let Measurement::Hmr(HmrSentence::Xdr { transducers }) = d.measurement else {
        panic!()
    };
    assert_eq!(transducers.len(), 3);
    assert_eq!(transducers[2].value, Some(123.0));
}

#[test]
fn mils() {
    let d = Hmr3000Decoder::new(HmrConfig {
        units: AngleUnits::Mils,
        ..HmrConfig::default()
    });
    let body = "PTNTHPR,1600.0,N,0.0,N,-800.0,N";
    let sum = body.bytes().fold(0u8, |a, b| a ^ b);
    let r = d
        .decode(format!("${body}*{sum:02X}\r\n").as_bytes())
        .unwrap();
    assert_eq!((r.azimuth_deg, r.roll_deg), (Some(90.0), Some(-45.0)));
}

#[test]
fn replies_and_unknown() {
    let d = decode("#BA?*3C").unwrap();
    assert_eq!(
        d.measurement,
        Measurement::Hmr(HmrSentence::Reply { text: "BA?".into() })
    );
    assert_eq!(
        decode("$GPGGA,1*4B"),
        Err(RecordError::UnknownSentence {
            name: "GPGGA".into()
        })
    );
}

#[test]
fn malformed_never_panics() {
    let d = Hmr3000Decoder::default();
    for frame in [
        &b""[..],
        b"\n",
        b"$\n",
        b"$*\r\n",
        b"$*00\r\n",
        b"$PTNTHPR*\r\n",
        b"$PTNTHPR,*38\r\n",
        b"$PTNTHPR,a,N,b,N,c,N\r\n",
        b"$PTNTHPR,1,Q,2,N,3,N\r\n",
        b"$PTNTRCD,1,2\r\n",
        b"$HCXDR,A\r\n",
        b"$\xff\xfe*01\r\n",
        b"no sync\r\n",
        b"$HCHDT,86.2,T*15\r",
    ] {
        assert!(d.decode(frame).is_err(), "{frame:?}");
        let lenient = Hmr3000Decoder::new(HmrConfig {
            require_checksum: false,
            ..HmrConfig::default()
        });
        assert!(lenient.decode(frame).is_err(), "{frame:?}");
    }
    assert!(matches!(
        Hmr3000Decoder::new(HmrConfig {
            require_checksum: false,
            ..HmrConfig::default()
        })
        .decode(b"$PTNTHPR,a,N,b,N,c,N\r\n"),
        Err(RecordError::BadField {
            field: "heading",
            ..
        })
    ));
}
