//! INSSTDEV (2051): body 52 (novatel.md §2.16). Source: NovAtel OEM7 Commands and Logs Reference Manual,
//! SPAN logs "INSSTDEV": the σ of the INS solution, the same nine floats INSPVAX carries at 84.

use crate::novatel::bytes::{PutLe, Reader};
use crate::novatel::error::DecodeError;

/// The nine σ of an INS solution (INSSTDEV @0, INSPVAX @84): position m, velocity m/s, attitude deg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InsSigma {
    pub latitude_m: f32,
    pub longitude_m: f32,
    pub height_m: f32,
    pub north_velocity_mps: f32,
    pub east_velocity_mps: f32,
    pub up_velocity_mps: f32,
    pub roll_deg: f32,
    pub pitch_deg: f32,
    pub azimuth_deg: f32,
}

impl InsSigma {
    pub const LEN: usize = 36;

    pub(crate) fn decode(r: &Reader<'_>, at: usize) -> Result<Self, DecodeError> {
        Ok(Self {
            latitude_m: r.f32(at)?,
            longitude_m: r.f32(at + 4)?,
            height_m: r.f32(at + 8)?,
            north_velocity_mps: r.f32(at + 12)?,
            east_velocity_mps: r.f32(at + 16)?,
            up_velocity_mps: r.f32(at + 20)?,
            roll_deg: r.f32(at + 24)?,
            pitch_deg: r.f32(at + 28)?,
            azimuth_deg: r.f32(at + 32)?,
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        for v in [
            self.latitude_m,
            self.longitude_m,
            self.height_m,
            self.north_velocity_mps,
            self.east_velocity_mps,
            self.up_velocity_mps,
            self.roll_deg,
            self.pitch_deg,
            self.azimuth_deg,
        ] {
            out.put_f32(v);
        }
    }
}

/// INSSTDEV. Its time is the header's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InsStdDev {
    pub sigma: InsSigma,
    pub extended_status: u32,
    pub time_since_update_s: u16,
    /// The three reserved fields (u16 @42, u32 @44, u32 @48), kept so the body re-encodes exactly: they
    /// are not zero on real receivers (`oem7_ins1.gps` has 8 376 767 at 44).
    pub reserved: (u16, u32, u32),
}

impl InsStdDev {
    pub const LEN: usize = 52;

    pub fn decode(body: &[u8]) -> Result<Self, DecodeError> {
        let r = Reader::new(body, "INSSTDEV body");
        r.require(Self::LEN)?;
        Ok(Self {
            sigma: InsSigma::decode(&r, 0)?,
            extended_status: r.u32(36)?,
            time_since_update_s: r.u16(40)?,
            reserved: (r.u16(42)?, r.u32(44)?, r.u32(48)?),
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        self.sigma.encode(out);
        out.put_u32(self.extended_status);
        out.put_u16(self.time_since_update_s);
        out.put_u16(self.reserved.0);
        out.put_u32(self.reserved.1);
        out.put_u32(self.reserved.2);
    }
}
