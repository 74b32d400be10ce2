//! INSCONFIG (1945): the receiver's own record of its SPAN settings (novatel.md §2.17), read back after
//! `SETINSTRANSLATION` / `SETINSROTATION`. Source: NovAtel OEM7 Commands and Logs Reference Manual, SPAN
//! logs "INSCONFIG": 60 fixed bytes (IMU type @0, mapping @4, alignment velocity, heave window, profile,
//! enabled updates, alignment mode, relative-INS settings, receiver status, seed and reserved fields), then
//! a counted array of translations at 60 and one of rotations after it, 36 bytes each.

use crate::novatel::bytes::{PutLe, Reader};
use crate::novatel::enums::{InsFrame, InsOffsetType};
use crate::novatel::error::DecodeError;

/// One translation or rotation of INSCONFIG: which offset (`offset_type`, the SETINSTRANSLATION /
/// SETINSROTATION type), its input frame, the three values (m or deg) with σ, and where the receiver
/// took them from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InsOffset {
    pub offset_type: InsOffsetType,
    pub frame: InsFrame,
    pub values: [f32; 3],
    pub sigma: [f32; 3],
    pub source: u32,
}

impl InsOffset {
    pub const LEN: usize = 36;

    fn decode(r: &Reader<'_>, at: usize) -> Result<Self, DecodeError> {
        Ok(Self {
            offset_type: InsOffsetType(r.u32(at)?),
            frame: InsFrame(r.u32(at + 4)?),
            values: [r.f32(at + 8)?, r.f32(at + 12)?, r.f32(at + 16)?],
            sigma: [r.f32(at + 20)?, r.f32(at + 24)?, r.f32(at + 28)?],
            source: r.u32(at + 32)?,
        })
    }

    fn encode(&self, out: &mut Vec<u8>) {
        out.put_u32(self.offset_type.0);
        out.put_u32(self.frame.0);
        for v in self.values.iter().chain(&self.sigma) {
            out.put_f32(*v);
        }
        out.put_u32(self.source);
    }
}

/// INSCONFIG. The fixed fields other than the IMU type are kept as bytes (packmap reads only the
/// offsets), so the body re-encodes exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct InsConfig {
    pub imu_type: u32,
    pub fixed: [u8; 56],
    pub translations: Vec<InsOffset>,
    pub rotations: Vec<InsOffset>,
    /// Bytes after the rotations (none on the firmware seen), kept for an exact re-encode.
    pub trailing: Vec<u8>,
}

impl InsConfig {
    pub const FIXED_LEN: usize = 60;

    pub fn decode(body: &[u8]) -> Result<Self, DecodeError> {
        let r = Reader::new(body, "INSCONFIG body");
        r.require(Self::FIXED_LEN + 8)?;
        let n = r.array_count(Self::FIXED_LEN, InsOffset::LEN)?;
        let translations = (0..n)
            .map(|i| InsOffset::decode(&r, Self::FIXED_LEN + 4 + i * InsOffset::LEN))
            .collect::<Result<Vec<_>, _>>()?;
        let at = Self::FIXED_LEN + 4 + n * InsOffset::LEN;
        let tail = Reader::new(
            r.slice(at, body.len().saturating_sub(at))?,
            "INSCONFIG rotations",
        );
        let m = tail.array_count(0, InsOffset::LEN)?;
        let rotations = (0..m)
            .map(|i| InsOffset::decode(&tail, 4 + i * InsOffset::LEN))
            .collect::<Result<Vec<_>, _>>()?;
        let end = at + 4 + m * InsOffset::LEN;
        Ok(Self {
            imu_type: r.u32(0)?,
            fixed: r.array(4)?,
            translations,
            rotations,
            trailing: body.get(end..).unwrap_or(&[]).to_vec(),
        })
    }

    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_u32(self.imu_type);
        out.put_bytes(&self.fixed);
        out.put_u32(self.translations.len() as u32);
        for t in &self.translations {
            t.encode(out);
        }
        out.put_u32(self.rotations.len() as u32);
        for r in &self.rotations {
            r.encode(out);
        }
        out.put_bytes(&self.trailing);
    }

    /// The translation of this type, if the receiver reports one.
    pub fn translation(&self, kind: InsOffsetType) -> Option<&InsOffset> {
        self.translations.iter().find(|t| t.offset_type == kind)
    }

    /// The rotation of this type, if the receiver reports one.
    pub fn rotation(&self, kind: InsOffsetType) -> Option<&InsOffset> {
        self.rotations.iter().find(|t| t.offset_type == kind)
    }
}
