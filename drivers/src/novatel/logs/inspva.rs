//! INSPVA (507), INSPVAS (508, short header), MARK1PVA (1067) and MARK2PVA (1068): body 88
//! (novatel.md §2.14). Source: NovAtel OEM7 Commands and Logs Reference Manual, SPAN logs "INSPVA",
//! "INSPVAS" and "MARKxPVA": the same fields at the same offsets; INSPVAS differs only by its short header,
//! MARKxPVA is the solution at the mark's leading edge instead of at a 1 ms epoch.

use crate::novatel::ascii::{self, Fields};
use crate::novatel::bytes::{PutLe, Reader};
use crate::novatel::enums::InsStatus;
use crate::novatel::error::DecodeError;

/// The INS position, velocity and attitude at the body time (GPS week and seconds, not the header time:
/// for MARKxPVA the header carries the time the log was made, the body the mark's time).
///
/// Attitude (manual, SPAN "Definition of Reference Frames"): roll about the IMU body y axis (forward),
/// pitch about x (right), azimuth = heading clockwise from **true** north about −z, in the local level
/// frame; the angles describe the vehicle (user) frame set by `SETINSROTATION RBV`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InsPva {
    pub week: u32,
    pub seconds: f64,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// Ellipsoidal height (WGS84), m — unlike BESTPOS and INSPVAX, which give height above MSL.
    pub height_m: f64,
    pub north_velocity_mps: f64,
    pub east_velocity_mps: f64,
    pub up_velocity_mps: f64,
    pub roll_deg: f64,
    pub pitch_deg: f64,
    /// Clockwise from true north, 0…360.
    pub azimuth_deg: f64,
    pub status: InsStatus,
}

impl InsPva {
    pub const LEN: usize = 88;

    pub fn decode(body: &[u8], what: &'static str) -> Result<Self, DecodeError> {
        let r = Reader::new(body, what);
        r.require(Self::LEN)?;
        Ok(Self {
            week: r.u32(0)?,
            seconds: r.f64(4)?,
            latitude_deg: r.f64(12)?,
            longitude_deg: r.f64(20)?,
            height_m: r.f64(28)?,
            north_velocity_mps: r.f64(36)?,
            east_velocity_mps: r.f64(44)?,
            up_velocity_mps: r.f64(52)?,
            roll_deg: r.f64(60)?,
            pitch_deg: r.f64(68)?,
            azimuth_deg: r.f64(76)?,
            status: InsStatus(r.u32(84)?),
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_u32(self.week);
        for v in [
            self.seconds,
            self.latitude_deg,
            self.longitude_deg,
            self.height_m,
            self.north_velocity_mps,
            self.east_velocity_mps,
            self.up_velocity_mps,
            self.roll_deg,
            self.pitch_deg,
            self.azimuth_deg,
        ] {
            out.put_f64(v);
        }
        out.put_u32(self.status.0);
    }

    /// Parses the ASCII body (DOC7 `SPAN_Logs/MARKxPVA.htm` example `#MARK1PVAA,…;1732,247231.454623850,…`).
    pub(crate) fn parse_ascii(body: &[u8], what: &'static str) -> Result<Self, DecodeError> {
        let mut f = Fields::new(body, what);
        let out = Self {
            week: f.parse("week", "an integer")?,
            seconds: f.parse("seconds", "a number")?,
            latitude_deg: f.parse("latitude", "a number")?,
            longitude_deg: f.parse("longitude", "a number")?,
            height_m: f.parse("height", "a number")?,
            north_velocity_mps: f.parse("north velocity", "a number")?,
            east_velocity_mps: f.parse("east velocity", "a number")?,
            up_velocity_mps: f.parse("up velocity", "a number")?,
            roll_deg: f.parse("roll", "a number")?,
            pitch_deg: f.parse("pitch", "a number")?,
            azimuth_deg: f.parse("azimuth", "a number")?,
            status: f.name("INS status", InsStatus::parse)?,
        };
        f.finish()?;
        Ok(out)
    }

    /// The receiver's print form (the DOC7 example): seconds and angles 9 decimals, latitude and
    /// longitude 11, height and velocities 4.
    pub(crate) fn write_ascii(&self, out: &mut String) {
        ascii::field(out, self.week);
        ascii::fixed(out, self.seconds, 9);
        ascii::fixed(out, self.latitude_deg, 11);
        ascii::fixed(out, self.longitude_deg, 11);
        ascii::fixed(out, self.height_m, 4);
        ascii::fixed(out, self.north_velocity_mps, 4);
        ascii::fixed(out, self.east_velocity_mps, 4);
        ascii::fixed(out, self.up_velocity_mps, 4);
        ascii::fixed(out, self.roll_deg, 9);
        ascii::fixed(out, self.pitch_deg, 9);
        ascii::fixed(out, self.azimuth_deg, 9);
        ascii::field(out, self.status);
    }

    /// GPS time of the solution, s since the GPS epoch (full week on OEM7).
    pub fn gps_time_s(&self) -> f64 {
        f64::from(self.week) * 604_800.0 + self.seconds
    }
}
