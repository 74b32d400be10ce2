//! INSPVAX (1465): body 126 (novatel.md §2.15). Source: NovAtel OEM7 Commands and Logs Reference Manual,
//! SPAN logs "INSPVAX": INSPVA's solution with the solution type, MSL height and undulation, and the σ of
//! every state. The body is not padded: the last field is a u16 at 124.

use crate::novatel::bytes::{PutLe, Reader};
use crate::novatel::enums::{InsStatus, SolType};
use crate::novatel::error::DecodeError;
use crate::novatel::logs::insstdev::InsSigma;

/// INSPVAX. Its time is the header's (no body time).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InsPvax {
    pub status: InsStatus,
    /// INS position type (INS_PSRSP, INS_RTKFIXED, …).
    pub position_type: SolType,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// Height above MSL; ellipsoidal = height + undulation.
    pub height_msl_m: f64,
    pub undulation_m: f32,
    pub north_velocity_mps: f64,
    pub east_velocity_mps: f64,
    pub up_velocity_mps: f64,
    pub roll_deg: f64,
    pub pitch_deg: f64,
    pub azimuth_deg: f64,
    pub sigma: InsSigma,
    /// Extended solution status bits (manual, "Extended Solution Status" of SPAN).
    pub extended_status: u32,
    /// Seconds since the last ZUPT or position update.
    pub time_since_update_s: u16,
}

impl InsPvax {
    pub const LEN: usize = 126;

    pub fn decode(body: &[u8]) -> Result<Self, DecodeError> {
        let r = Reader::new(body, "INSPVAX body");
        r.require(Self::LEN)?;
        Ok(Self {
            status: InsStatus(r.u32(0)?),
            position_type: SolType(r.u32(4)?),
            latitude_deg: r.f64(8)?,
            longitude_deg: r.f64(16)?,
            height_msl_m: r.f64(24)?,
            undulation_m: r.f32(32)?,
            north_velocity_mps: r.f64(36)?,
            east_velocity_mps: r.f64(44)?,
            up_velocity_mps: r.f64(52)?,
            roll_deg: r.f64(60)?,
            pitch_deg: r.f64(68)?,
            azimuth_deg: r.f64(76)?,
            sigma: InsSigma::decode(&r, 84)?,
            extended_status: r.u32(120)?,
            time_since_update_s: r.u16(124)?,
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_u32(self.status.0);
        out.put_u32(self.position_type.0);
        out.put_f64(self.latitude_deg);
        out.put_f64(self.longitude_deg);
        out.put_f64(self.height_msl_m);
        out.put_f32(self.undulation_m);
        for v in [
            self.north_velocity_mps,
            self.east_velocity_mps,
            self.up_velocity_mps,
            self.roll_deg,
            self.pitch_deg,
            self.azimuth_deg,
        ] {
            out.put_f64(v);
        }
        self.sigma.encode(out);
        out.put_u32(self.extended_status);
        out.put_u16(self.time_since_update_s);
    }

    /// Ellipsoidal height (MSL height + undulation), comparable with INSPVA's height.
    pub fn ellipsoidal_height_m(&self) -> f64 {
        self.height_msl_m + f64::from(self.undulation_m)
    }
}
