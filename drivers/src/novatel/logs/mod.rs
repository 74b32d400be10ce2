//! Typed log bodies (novatel.md §2). Each type decodes from the body bytes with explicit offsets and
//! encodes back to exactly those bytes; ASCII forms exist where the receiver's text is specified (§5.2).

pub mod bestpos;
pub mod bestxyz;
pub mod gpsephem;
pub mod insconfig;
pub mod inspva;
pub mod inspvax;
pub mod insstdev;
pub mod ionutc;
pub mod mark;
pub mod pass;
pub mod range;
pub mod rangecmp;
pub mod rawephem;
pub mod rxstatus;
pub mod time;
pub mod version;
