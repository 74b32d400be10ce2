//! OEM3 / MiLLennium binary logs (novatel.md §6): POSB, MKTB, MKPB, COM1B/COM2B, RGEB. Times are in the body
//! (week modulo 1024, §6.1). Offsets below are body offsets = novatel.md §6.3's frame offsets − 12.

use std::borrow::Cow;

use super::ascii::{self, Fields};
use super::bytes::{PutLe, Reader};
use super::error::DecodeError;

pub const POSB: u32 = 1;
pub const MKTB: u32 = 4;
pub const MKPB: u32 = 5;
pub const COM1B: u32 = 30;
pub const COM2B: u32 = 31;
pub const RGEB: u32 = 32;

/// Unwraps a MiLLennium week (modulo 1024) with an approximate full GPS week (from the session's host time
/// or configuration): `w + 1024 · round((approx − w) / 1024)` (§6.1; RGEB week 502 in 2009 → 1526).
pub fn unwrap_week(week_mod_1024: u32, approx_full_week: u32) -> u32 {
    let w = f64::from(week_mod_1024);
    let k = ((f64::from(approx_full_week) - w) / 1024.0)
        .round()
        .max(0.0);
    week_mod_1024 + 1024 * k as u32
}

/// POSB (1) and MKPB (5), 76-byte body (frame 88). The MKPB layout is inferred [?] (§6.2, §8): decoded as
/// POSB's, to be confirmed on hardware.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Oem3Position {
    pub week: i32,
    pub seconds: f64,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub height_m: f64,
    pub undulation_m: f64,
    pub datum: i32,
    pub latitude_sigma_m: f64,
    pub longitude_sigma_m: f64,
    pub height_sigma_m: f64,
    pub solution_status: i32,
}

impl Oem3Position {
    pub const LEN: usize = 76;

    pub fn decode(body: &[u8]) -> Result<Self, DecodeError> {
        let r = Reader::new(body, "OEM3 POSB/MKPB body");
        r.require(Self::LEN)?;
        Ok(Self {
            week: r.i32(0)?,
            seconds: r.f64(4)?,
            latitude_deg: r.f64(12)?,
            longitude_deg: r.f64(20)?,
            height_m: r.f64(28)?,
            undulation_m: r.f64(36)?,
            datum: r.i32(44)?,
            latitude_sigma_m: r.f64(48)?,
            longitude_sigma_m: r.f64(56)?,
            height_sigma_m: r.f64(64)?,
            solution_status: r.i32(72)?,
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_i32(self.week);
        for v in [
            self.seconds,
            self.latitude_deg,
            self.longitude_deg,
            self.height_m,
            self.undulation_m,
        ] {
            out.put_f64(v);
        }
        out.put_i32(self.datum);
        for v in [
            self.latitude_sigma_m,
            self.longitude_sigma_m,
            self.height_sigma_m,
        ] {
            out.put_f64(v);
        }
        out.put_i32(self.solution_status);
    }
}

/// MKTB (4), 40-byte body (frame 52). GPS = receiver time − offset; offsets are ms-level on the unsteered
/// MiLLennium clock: always apply (§6.2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Oem3MarkTime {
    pub week: i32,
    pub seconds: f64,
    pub clock_offset_s: f64,
    pub clock_offset_sigma_s: f64,
    pub utc_offset_s: f64,
    /// 0 valid, −20 … −1 stabilising.
    pub clock_status: i32,
}

impl Oem3MarkTime {
    pub const LEN: usize = 40;

    pub fn decode(body: &[u8]) -> Result<Self, DecodeError> {
        let r = Reader::new(body, "OEM3 MKTB body");
        r.require(Self::LEN)?;
        Ok(Self {
            week: r.i32(0)?,
            seconds: r.f64(4)?,
            clock_offset_s: r.f64(12)?,
            clock_offset_sigma_s: r.f64(20)?,
            utc_offset_s: r.f64(28)?,
            clock_status: r.i32(36)?,
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_i32(self.week);
        for v in [
            self.seconds,
            self.clock_offset_s,
            self.clock_offset_sigma_s,
            self.utc_offset_s,
        ] {
            out.put_f64(v);
        }
        out.put_i32(self.clock_status);
    }

    pub fn gps_seconds(&self) -> f64 {
        self.seconds - self.clock_offset_s
    }

    /// The fields of the ASCII form `$MKTA,week,seconds,offset,σ,utc_offset,status*hh` (§6.1), after
    /// `MKTA,`.
    pub(crate) fn parse_ascii(fields: &[u8]) -> Result<Self, DecodeError> {
        let mut f = Fields::new(fields, "OEM3 $MKTA");
        let out = Self {
            week: f.parse("week", "an integer")?,
            seconds: f.parse("seconds", "a number")?,
            clock_offset_s: f.parse("clock offset", "a number")?,
            clock_offset_sigma_s: f.parse("clock offset sigma", "a number")?,
            utc_offset_s: f.parse("UTC offset", "a number")?,
            clock_status: f.parse("clock model status", "an integer")?,
        };
        f.finish()?;
        Ok(out)
    }

    /// `MKTA,…` with nine decimals, as the MIL example prints (the caller adds `$` and `*hh`).
    pub(crate) fn write_ascii(&self, out: &mut String) {
        out.push_str("MKTA,");
        ascii::field(out, self.week);
        for v in [
            self.seconds,
            self.clock_offset_s,
            self.clock_offset_sigma_s,
            self.utc_offset_s,
        ] {
            ascii::fixed(out, v, 9);
        }
        ascii::field(out, self.clock_status);
        ascii::trim_separator(out);
    }
}

/// COM1B / COM2B (30 / 31): week, seconds, then the data; **no count**: N = byte count − 24 (§6.2).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Oem3PassThrough<'a> {
    pub week: u32,
    pub seconds: f64,
    pub data: Cow<'a, [u8]>,
}

impl<'a> Oem3PassThrough<'a> {
    pub fn decode(body: &'a [u8]) -> Result<Self, DecodeError> {
        let r = Reader::new(body, "OEM3 COMxB body");
        let week = r.u32(0)?;
        let seconds = r.f64(4)?;
        Ok(Self {
            week,
            seconds,
            data: Cow::Borrowed(body.get(12..).unwrap_or(&[])),
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_u32(self.week);
        out.put_f64(self.seconds);
        out.put_bytes(&self.data);
    }
}

/// One RGEB observation (44 bytes, §6.3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Oem3RangeObservation {
    pub prn: u32,
    pub pseudorange_m: f64,
    pub pseudorange_sigma_m: f32,
    /// Accumulated Doppler range, cycles (negative, NovAtel sign).
    pub adr_cycles: f64,
    pub adr_sigma_cycles: f32,
    pub doppler_hz: f32,
    pub cn0_dbhz: f32,
    pub lock_time_s: f32,
    pub tracking_status: i32,
}

impl Oem3RangeObservation {
    pub const LEN: usize = 44;

    /// Bit 20: 0 L1, 1 L2 (RTKLIB).
    pub fn is_l2(&self) -> bool {
        self.tracking_status & (1 << 20) != 0
    }
    /// Bits 15–17: 0 GPS, 1 GLONASS, 2 WAAS.
    pub fn system(&self) -> u32 {
        (self.tracking_status as u32 >> 15) & 0x7
    }
    pub fn parity_known(&self) -> bool {
        self.tracking_status & (1 << 10) != 0
    }
}

/// RGEB (32): week, seconds, # obs, self-test status, observations (§6.3).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Oem3Range {
    pub week: u32,
    pub seconds: f64,
    pub self_test_status: u32,
    pub observations: Vec<Oem3RangeObservation>,
}

impl Oem3Range {
    pub fn decode(body: &[u8]) -> Result<Self, DecodeError> {
        let r = Reader::new(body, "OEM3 RGEB body");
        let week = r.u32(0)?;
        let seconds = r.f64(4)?;
        let self_test_status = r.u32(16)?;
        let n = r.array_count(12, Oem3RangeObservation::LEN)?;
        // The self-test word sits between the count and the records.
        let start = 20;
        if start + n * Oem3RangeObservation::LEN > body.len() {
            return Err(DecodeError::Count {
                what: "OEM3 RGEB body",
                count: n,
                element_size: Oem3RangeObservation::LEN,
                len: body.len(),
            });
        }
        let observations = (0..n)
            .map(|i| {
                let p = start + i * Oem3RangeObservation::LEN;
                Ok(Oem3RangeObservation {
                    prn: r.u32(p)?,
                    pseudorange_m: r.f64(p + 4)?,
                    pseudorange_sigma_m: r.f32(p + 12)?,
                    adr_cycles: r.f64(p + 16)?,
                    adr_sigma_cycles: r.f32(p + 24)?,
                    doppler_hz: r.f32(p + 28)?,
                    cn0_dbhz: r.f32(p + 32)?,
                    lock_time_s: r.f32(p + 36)?,
                    tracking_status: r.i32(p + 40)?,
                })
            })
            .collect::<Result<_, DecodeError>>()?;
        Ok(Self {
            week,
            seconds,
            self_test_status,
            observations,
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_u32(self.week);
        out.put_f64(self.seconds);
        out.put_u32(self.observations.len() as u32);
        out.put_u32(self.self_test_status);
        for o in &self.observations {
            out.put_u32(o.prn);
            out.put_f64(o.pseudorange_m);
            out.put_f32(o.pseudorange_sigma_m);
            out.put_f64(o.adr_cycles);
            out.put_f32(o.adr_sigma_cycles);
            out.put_f32(o.doppler_hz);
            out.put_f32(o.cn0_dbhz);
            out.put_f32(o.lock_time_s);
            out.put_i32(o.tracking_status);
        }
    }
}
