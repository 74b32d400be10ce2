//! MARKTIME (231), MARK1TIME (1130), MARK2TIME (616): body 40 (novatel.md §2.9). MARKxPOS shares the
//! BESTPOS body (`bestpos.rs`).

use crate::novatel::ascii::{self, Fields};
use crate::novatel::bytes::{PutLe, Reader};
use crate::novatel::enums::{ClockModelStatus, Mark};
use crate::novatel::error::DecodeError;

/// Time of a mark event's leading edge. GPS time = `seconds − clock_offset_s`; UTC = that + `utc_offset_s`
/// (DOC7). Use this body time (10 ns resolution on OEM7), not the header's milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MarkTime {
    pub week: i32,
    /// Receiver-clock seconds of week at the mark.
    pub seconds: f64,
    /// Receiver clock offset, s (positive = receiver ahead).
    pub clock_offset_s: f64,
    pub clock_offset_sigma_s: f64,
    /// UTC − GPS, s (≈ −18).
    pub utc_offset_s: f64,
    pub clock_status: ClockModelStatus,
}

impl MarkTime {
    pub const LEN: usize = 40;

    pub fn decode(body: &[u8]) -> Result<Self, DecodeError> {
        let r = Reader::new(body, "MARKTIME body");
        r.require(Self::LEN)?;
        Ok(Self {
            week: r.i32(0)?,
            seconds: r.f64(4)?,
            clock_offset_s: r.f64(12)?,
            clock_offset_sigma_s: r.f64(20)?,
            utc_offset_s: r.f64(28)?,
            clock_status: ClockModelStatus(r.u32(36)?),
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_i32(self.week);
        out.put_f64(self.seconds);
        out.put_f64(self.clock_offset_s);
        out.put_f64(self.clock_offset_sigma_s);
        out.put_f64(self.utc_offset_s);
        out.put_u32(self.clock_status.0);
    }

    /// GPS seconds of week of the event: receiver time − clock offset (§2.9).
    pub fn gps_seconds(&self) -> f64 {
        self.seconds - self.clock_offset_s
    }

    pub(crate) fn parse_ascii(body: &[u8]) -> Result<Self, DecodeError> {
        let mut f = Fields::new(body, "MARKTIMEA body");
        let out = Self {
            week: f.parse("week", "an integer")?,
            seconds: f.parse("seconds", "a number")?,
            clock_offset_s: f.parse("clock offset", "a number")?,
            clock_offset_sigma_s: f.parse("clock offset sigma", "a number")?,
            utc_offset_s: f.parse("UTC offset", "a number")?,
            clock_status: f.name("clock model status", ClockModelStatus::parse)?,
        };
        f.finish()?;
        Ok(out)
    }

    /// The receiver's print forms (§5.2 MARK1TIMEA lines): seconds `%.9f`, offsets EDIE `%2.9k` (exponent
    /// form below 0.01, so `0.000000000` and `-1.398163614e-08` both occur).
    pub(crate) fn write_ascii(&self, out: &mut String) {
        ascii::field(out, self.week);
        ascii::fixed(out, self.seconds, 9);
        ascii::k_format(out, self.clock_offset_s, 2, 9, f64::EPSILON);
        ascii::k_format(out, self.clock_offset_sigma_s, 2, 9, f64::EPSILON);
        ascii::k_format(out, self.utc_offset_s, 2, 9, f64::EPSILON);
        ascii::field(out, self.clock_status);
    }
}

/// The mark input a MARKxPOS / MARKxTIME / MARKxPVA message ID refers to (§2.1, §2.9: MARKTIME and MARK1TIME both mean
/// mark 1).
pub fn mark_of_message(id: u16) -> Option<Mark> {
    match id {
        181 | 231 | 1130 | 1067 => Some(Mark::MARK1),
        615 | 616 | 1068 => Some(Mark::MARK2),
        1738 | 1075 => Some(Mark::MARK3),
        1076 => Some(Mark::MARK4),
        _ => None,
    }
}
