//! The hex digits of the DMC records (attitude.md §2.1) and of NMEA checksums (§2.2).

use super::decoder::RecordError;

/// Value of one hex digit, either case (§2.1: hex case unverified, so accept both).
pub(crate) fn hex_digit(b: u8) -> Option<u32> {
    (b as char).to_digit(16)
}

/// Parse `digits` as unsigned hex; `offset` is the position of `digits[0]` in the frame, for the error.
pub(crate) fn parse_hex(digits: &[u8], offset: usize) -> Result<u32, RecordError> {
    digits
        .iter()
        .enumerate()
        .try_fold(0u32, |acc, (i, b)| match hex_digit(*b) {
            Some(d) => Ok((acc << 4) | d),
            None => Err(RecordError::BadHex {
                position: offset + i,
                found: *b as char,
            }),
        })
}
