//! Leica DMC angle-record encoder (attitude.md §2.1): the inverse of [`super::dmc`]'s angle decoding,
//! for the simulator and for tests. `S` + azimuth, elevation, bank as 4 uppercase hex digits each +
//! a 2-character trailer + CR = 16 bytes.

use super::dmc::{ANGLE_RECORD_LEN, sum8};

/// Counts of an angle (degrees) at `counts_per_rev`, rounded to the nearest count.
fn counts(deg: f64, counts_per_rev: u32) -> i64 {
    (deg * f64::from(counts_per_rev) / 360.0).round() as i64
}

/// An angle record. The azimuth wraps into [0, counts_per_rev); elevation and bank saturate at the
/// i16 range. The trailer is the sum8 hypothesis (Σ bytes[0..13) mod 256, two hex digits), which the
/// decoder accepts under both `trailer_check` settings.
pub fn encode_angles(
    azimuth_deg: f64,
    elevation_deg: f64,
    bank_deg: f64,
    counts_per_rev: u32,
) -> [u8; ANGLE_RECORD_LEN] {
    let rev = i64::from(counts_per_rev.max(1));
    let az = counts(azimuth_deg, counts_per_rev)
        .rem_euclid(rev)
        .min(i64::from(u16::MAX)) as u16;
    let el = counts(elevation_deg, counts_per_rev).clamp(i64::from(i16::MIN), i64::from(i16::MAX))
        as i16;
    let bk =
        counts(bank_deg, counts_per_rev).clamp(i64::from(i16::MIN), i64::from(i16::MAX)) as i16;
    encode_counts(az, el, bk)
}

/// An angle record from raw counts.
pub fn encode_counts(azimuth: u16, elevation: i16, bank: i16) -> [u8; ANGLE_RECORD_LEN] {
    let mut out = [0u8; ANGLE_RECORD_LEN];
    let text = format!(
        "S{:04X}{:04X}{:04X}",
        azimuth, elevation as u16, bank as u16
    );
    out[..13].copy_from_slice(text.as_bytes());
    let trailer = format!("{:02X}", sum8(&out[..13]));
    out[13..15].copy_from_slice(trailer.as_bytes());
    out[15] = b'\r';
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::decoder::{Measurement, RecordDecoder};
    use crate::attitude::dmc::{DmcConfig, DmcDecoder, TrailerCheck};

    #[test]
    fn spec_vectors() {
        // attitude.md §2.1 test vectors, with the sum8 trailer.
        assert_eq!(
            &encode_angles(45.0, -0.5625, 1.125, 6400),
            b"S0320FFF60014E5\r"
        );
        assert_eq!(&encode_counts(0x18FF, 0x00C8, -200), b"S18FF00C8FF381A\r");
        assert_eq!(
            &encode_angles(180.0, -56.25, 22.5, 6400),
            b"S0C80FC180190EA\r"
        );
        // attitude.md §2.1's row `S0000000000000cc` has 13 zeros (17 bytes); its sum8 C3 is that of
        // 13 zeros.
        // A 16-byte record has 12, whose sum8 is 0x53 + 12·0x30 = 0x293 → 93.
        assert_eq!(&encode_angles(0.0, 0.0, 0.0, 6400), b"S00000000000093\r");
        assert_eq!(&encode_angles(360.0, 0.0, 0.0, 6400)[1..5], b"0000");
    }

    #[test]
    fn decoder_inverts_encoder() {
        let decoder = DmcDecoder::new(DmcConfig {
            trailer_check: TrailerCheck::Sum8,
            ..DmcConfig::default()
        })
        .expect("config");
        for &(a, e, b) in &[
            (45.0, -0.5625, 1.125),
            (359.94375, 11.25, -11.25),
            (123.4, 7.3, -2.2),
        ] {
            let frame = encode_angles(a, e, b, 6400);
            let decoded = decoder.decode(&frame).expect("decodes");
            let Measurement::DmcAngles(angles) = decoded.measurement else {
                panic!("not an angle record: {:?}", decoded.measurement);
            };
            let q = 360.0 / 6400.0;
            assert!((angles.azimuth_deg - a).abs() <= q / 2.0 + 1e-12);
            assert!((angles.elevation_deg - e).abs() <= q / 2.0 + 1e-12);
            assert!((angles.bank_deg - b).abs() <= q / 2.0 + 1e-12);
            assert!(angles.trailer_matches_sum8);
        }
    }
}
