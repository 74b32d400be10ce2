//! The typed decoder entry point: one check-passed [`Frame`] → [`Message`] (header + body), and the encoders
//! that are its exact inverse (novatel.md §1–§3, §6). The framer's throughput path calls [`decode`] for every
//! frame, so nothing here allocates for names and raw bodies are borrowed from the frame.

use super::ascii::{self, parse_ascii_header, parse_short_ascii_header, split_text_frame};
use super::bytes::PutLe;
use super::crc::{crc32, xor8};
use super::enums::{CommPort, Mark, TimeStatus};
use super::error::{DecodeError, EncodeError};
use super::frame::{Format, Frame};
use super::header::{
    Header, LONG_HEADER_LEN, LongHeader, NmeaHeader, OEM3_HEADER_LEN, Oem3Header, SHORT_HEADER_LEN,
    ShortHeader,
};
use super::logs::bestpos::BestPos;
use super::logs::bestxyz::BestXyz;
use super::logs::gpsephem::GpsEphem;
use super::logs::insconfig::InsConfig;
use super::logs::inspva::InsPva;
use super::logs::inspvax::InsPvax;
use super::logs::insstdev::InsStdDev;
use super::logs::ionutc::IonUtc;
use super::logs::mark::{MarkTime, mark_of_message};
use super::logs::pass::{PassCom, PassThrough, pass_source};
use super::logs::range::Range;
use super::logs::rangecmp::RangeCmp;
use super::logs::rawephem::RawEphem;
use super::logs::rxstatus::RxStatus;
use super::logs::time::Time;
use super::logs::version::Version;
use super::names::{MessageName, message_name};
use super::oem3::{self, Oem3MarkTime, Oem3PassThrough, Oem3Position, Oem3Range};

/// Message IDs with a typed body (novatel.md §2.1).
pub mod ids {
    pub const GPSEPHEM: u16 = 7;
    pub const IONUTC: u16 = 8;
    pub const VERSION: u16 = 37;
    pub const RAWEPHEM: u16 = 41;
    pub const BESTPOS: u16 = 42;
    pub const RANGE: u16 = 43;
    pub const RXSTATUS: u16 = 93;
    pub const TIME: u16 = 101;
    pub const RANGECMP: u16 = 140;
    pub const MARKPOS: u16 = 181;
    pub const MARKTIME: u16 = 231;
    pub const PASSCOM1: u16 = 233;
    pub const PASSCOM2: u16 = 234;
    pub const PASSCOM3: u16 = 235;
    pub const BESTXYZ: u16 = 241;
    pub const MARK2POS: u16 = 615;
    pub const MARK2TIME: u16 = 616;
    pub const MARK1TIME: u16 = 1130;
    pub const PASSTHROUGH: u16 = 1342;
    pub const MARK3POS: u16 = 1738;
    pub const INSPVA: u16 = 507;
    pub const INSPVAS: u16 = 508;
    pub const MARK1PVA: u16 = 1067;
    pub const MARK2PVA: u16 = 1068;
    pub const INSPVAX: u16 = 1465;
    pub const INSSTDEV: u16 = 2051;
    pub const INSCONFIG: u16 = 1945;
}

/// Largest frame the framer accepts (novatel.md §1.11, EDIE `MESSAGE_SIZE_MAX`).
pub const MAX_FRAME_LEN: usize = 0x8000;

/// A decoded body: one typed variant per log of novatel.md §2.1 / §6.2, `Raw` (the body bytes, or for text
/// frames the text between `;` and `*`) for every other message.
#[derive(Debug, Clone, PartialEq)]
pub enum Body<'a> {
    BestPos(BestPos),
    BestXyz(BestXyz),
    Range(Range),
    RangeCmp(RangeCmp),
    RawEphem(RawEphem),
    GpsEphem(GpsEphem),
    IonUtc(IonUtc),
    /// MARKPOS / MARK2POS / MARK3POS (which one: [`Message::mark_input`]).
    MarkPos(BestPos),
    /// MARKTIME / MARK1TIME / MARK2TIME.
    MarkTime(MarkTime),
    /// PASSCOMx / PASSXCOMx / PASSAUX / PASSUSB1 / PASSETH1 (source: [`Message::pass_source`]).
    PassCom(PassCom<'a>),
    PassThrough(PassThrough<'a>),
    Time(Time),
    Version(Version),
    RxStatus(RxStatus),
    /// INSPVA (long header) or INSPVAS (short header).
    InsPva(InsPva),
    /// MARK1PVA / MARK2PVA (which one: [`Message::mark_input`]).
    MarkPva(InsPva),
    InsPvax(InsPvax),
    InsStdDev(InsStdDev),
    InsConfig(InsConfig),
    /// OEM3 POSB / MKPB.
    Oem3Position(Oem3Position),
    Oem3MarkTime(Oem3MarkTime),
    /// OEM3 COM1B / COM2B.
    Oem3PassThrough(Oem3PassThrough<'a>),
    Oem3Range(Oem3Range),
    Raw(&'a [u8]),
}

impl Body<'_> {
    /// Whether this body may be sent under OEM4–OEM7 message `id` (typed bodies belong to their IDs).
    pub fn fits_id(&self, id: u16) -> bool {
        match self {
            Body::BestPos(_) => id == ids::BESTPOS,
            Body::BestXyz(_) => id == ids::BESTXYZ,
            Body::Range(_) => id == ids::RANGE,
            Body::RangeCmp(_) => id == ids::RANGECMP,
            Body::RawEphem(_) => id == ids::RAWEPHEM,
            Body::GpsEphem(_) => id == ids::GPSEPHEM,
            Body::IonUtc(_) => id == ids::IONUTC,
            Body::MarkPos(_) => matches!(id, ids::MARKPOS | ids::MARK2POS | ids::MARK3POS),
            Body::MarkTime(_) => matches!(id, ids::MARKTIME | ids::MARK1TIME | ids::MARK2TIME),
            Body::PassCom(_) => pass_source(id).is_some(),
            Body::PassThrough(_) => id == ids::PASSTHROUGH,
            Body::Time(_) => id == ids::TIME,
            Body::Version(_) => id == ids::VERSION,
            Body::RxStatus(_) => id == ids::RXSTATUS,
            Body::InsPva(_) => matches!(id, ids::INSPVA | ids::INSPVAS),
            Body::MarkPva(_) => matches!(id, ids::MARK1PVA | ids::MARK2PVA),
            Body::InsPvax(_) => id == ids::INSPVAX,
            Body::InsStdDev(_) => id == ids::INSSTDEV,
            Body::InsConfig(_) => id == ids::INSCONFIG,
            Body::Raw(_) => true,
            Body::Oem3Position(_)
            | Body::Oem3MarkTime(_)
            | Body::Oem3PassThrough(_)
            | Body::Oem3Range(_) => false,
        }
    }

    /// Whether this body may be sent under OEM3 log `id`.
    pub fn fits_oem3_id(&self, id: u32) -> bool {
        match self {
            Body::Oem3Position(_) => matches!(id, oem3::POSB | oem3::MKPB),
            Body::Oem3MarkTime(_) => id == oem3::MKTB,
            Body::Oem3PassThrough(_) => matches!(id, oem3::COM1B | oem3::COM2B),
            Body::Oem3Range(_) => id == oem3::RGEB,
            Body::Raw(_) => true,
            _ => false,
        }
    }

    /// Appends the binary body bytes.
    pub fn encode_body(&self, out: &mut Vec<u8>) {
        match self {
            Body::BestPos(b) | Body::MarkPos(b) => b.encode(out),
            Body::BestXyz(b) => b.encode(out),
            Body::Range(b) => b.encode(out),
            Body::RangeCmp(b) => b.encode(out),
            Body::RawEphem(b) => b.encode(out),
            Body::GpsEphem(b) => b.encode(out),
            Body::IonUtc(b) => b.encode(out),
            Body::MarkTime(b) => b.encode(out),
            Body::PassCom(b) => b.encode(out),
            Body::PassThrough(b) => b.encode(out),
            Body::Time(b) => b.encode(out),
            Body::Version(b) => b.encode(out),
            Body::RxStatus(b) => b.encode(out),
            Body::InsPva(b) | Body::MarkPva(b) => b.encode(out),
            Body::InsPvax(b) => b.encode(out),
            Body::InsStdDev(b) => b.encode(out),
            Body::InsConfig(b) => b.encode(out),
            Body::Oem3Position(b) => b.encode(out),
            Body::Oem3MarkTime(b) => b.encode(out),
            Body::Oem3PassThrough(b) => b.encode(out),
            Body::Oem3Range(b) => b.encode(out),
            Body::Raw(bytes) => out.put_bytes(bytes),
        }
    }
}

/// A decoded frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Message<'a> {
    pub header: Header<'a>,
    pub body: Body<'a>,
}

impl<'a> Message<'a> {
    pub fn message_id(&self) -> Option<u32> {
        self.header.message_id()
    }
    pub fn name(&self) -> Option<&'static str> {
        self.header.name()
    }
    /// Name or `#<id>`, without allocating.
    pub fn display_name(&self) -> MessageName<'a> {
        self.header.display_name()
    }
    pub fn time_status(&self) -> Option<TimeStatus> {
        self.header.time_status()
    }

    /// GPS week and seconds of the message: the header time for OEM4–OEM7 forms; the body time for OEM3
    /// logs (week still modulo 1024, see [`oem3::unwrap_week`]).
    pub fn gps_time(&self) -> Option<(u32, f64)> {
        if let (Some(week), Some(seconds)) = (self.header.week(), self.header.seconds()) {
            return Some((u32::from(week), seconds));
        }
        match &self.body {
            Body::Oem3Position(b) => Some((b.week as u32, b.seconds)),
            Body::Oem3MarkTime(b) => Some((b.week as u32, b.seconds)),
            Body::Oem3PassThrough(b) => Some((b.week, b.seconds)),
            Body::Oem3Range(b) => Some((b.week, b.seconds)),
            _ => None,
        }
    }

    /// The mark input of a MARKxPOS / MARKxTIME message.
    pub fn mark_input(&self) -> Option<Mark> {
        match self.header {
            Header::Binary(_) | Header::Ascii(_) => self
                .header
                .message_id()
                .and_then(|id| u16::try_from(id).ok())
                .and_then(mark_of_message),
            _ => None,
        }
    }

    /// The source port of pass-through data (§3): by log ID for PASSCOMx, from the body for PASSTHROUGH,
    /// by log ID for OEM3 COM1B/COM2B.
    pub fn pass_source(&self) -> Option<CommPort> {
        match (&self.body, self.header) {
            (Body::PassThrough(p), _) => Some(p.source),
            (Body::PassCom(_), h) => h
                .message_id()
                .and_then(|id| u16::try_from(id).ok())
                .and_then(pass_source),
            (Body::Oem3PassThrough(_), Header::Oem3(h)) => match h.message_id {
                oem3::COM1B => Some(CommPort::COM1),
                oem3::COM2B => Some(CommPort::COM2),
                _ => None,
            },
            _ => None,
        }
    }

    /// Pass-through data of any form.
    pub fn pass_data(&self) -> Option<&[u8]> {
        match &self.body {
            Body::PassCom(p) => Some(&p.data),
            Body::PassThrough(p) => Some(&p.data),
            Body::Oem3PassThrough(p) => Some(&p.data),
            _ => None,
        }
    }
}

/// Decodes one check-passed frame (any [`Format`]). Typed bodies for the logs of novatel.md §2.1 (binary;
/// ASCII for BESTPOS, BESTXYZ, MARKxPOS, MARKxTIME, PASSCOMx, PASSTHROUGH, TIME, VERSION) and §6.2 (OEM3
/// binary, and the `$MKTA` sentence); every other message keeps its body as [`Body::Raw`] (binary: the body
/// bytes; text: the bytes between `;` and `*`, or for `$` sentences between `$` and `*`).
pub fn decode<'a>(frame: &Frame<'a>) -> Result<Message<'a>, DecodeError> {
    let bytes = frame.bytes;
    match frame.format {
        Format::Binary => {
            let header = LongHeader::decode(bytes)?;
            let start = usize::from(header.header_length);
            let end = start + usize::from(header.message_length);
            let body = bytes
                .get(start..end)
                .filter(|_| end + 4 <= bytes.len())
                .ok_or(DecodeError::Header {
                    format: "binary",
                    detail: "message length runs past the CRC",
                })?;
            let body = if header.is_response() {
                Body::Raw(body)
            } else {
                decode_binary_body(header.message_id, body)?
            };
            Ok(Message {
                header: Header::Binary(header),
                body,
            })
        }
        Format::ShortBinary => {
            let header = ShortHeader::decode(bytes)?;
            let end = SHORT_HEADER_LEN + usize::from(header.message_length);
            let body = bytes
                .get(SHORT_HEADER_LEN..end)
                .filter(|_| end + 4 <= bytes.len())
                .ok_or(DecodeError::Header {
                    format: "short binary",
                    detail: "message length runs past the CRC",
                })?;
            Ok(Message {
                header: Header::ShortBinary(header),
                body: decode_short_binary_body(header.message_id, body)?,
            })
        }
        Format::Oem3Binary => {
            let header = Oem3Header::decode(bytes)?;
            let end = usize::try_from(header.byte_count).unwrap_or(usize::MAX);
            let body = bytes.get(OEM3_HEADER_LEN..end).ok_or(DecodeError::Header {
                format: "OEM3",
                detail: "byte count beyond the frame",
            })?;
            Ok(Message {
                header: Header::Oem3(header),
                body: decode_oem3_body(header.message_id, body)?,
            })
        }
        Format::Ascii => {
            let text = split_text_frame(bytes, "ASCII frame")?;
            let header = parse_ascii_header(text.header)?;
            let body = match header.message_id {
                Some(id) if !header.header.is_response() => decode_ascii_body(id, text.body)?,
                _ => Body::Raw(text.body),
            };
            Ok(Message {
                header: Header::Ascii(header),
                body,
            })
        }
        Format::ShortAscii => {
            let text = split_text_frame(bytes, "short ASCII frame")?;
            let header = parse_short_ascii_header(text.header)?;
            Ok(Message {
                header: Header::ShortAscii(header),
                body: Body::Raw(text.body),
            })
        }
        Format::Nmea => {
            let (name, content) = split_nmea(bytes)?;
            // MiLLennium's ASCII mark time is the one `$` sentence with a typed body (§6.1, §6.2).
            let body = match (name, content.get(name.len() + 1..)) {
                ("MKTA", Some(fields)) => Body::Oem3MarkTime(Oem3MarkTime::parse_ascii(fields)?),
                _ => Body::Raw(content),
            };
            Ok(Message {
                header: Header::Nmea(NmeaHeader { name }),
                body,
            })
        }
    }
}

/// `$NAME,…*hh`: the name and the bytes between `$` and `*`.
fn split_nmea(bytes: &[u8]) -> Result<(&str, &[u8]), DecodeError> {
    let star = bytes
        .iter()
        .rposition(|&b| b == b'*')
        .ok_or(DecodeError::Form {
            what: "NMEA sentence",
            detail: "no *hh checksum",
        })?;
    let content = bytes.get(1..star).unwrap_or(&[]);
    let name_end = content
        .iter()
        .position(|&b| b == b',')
        .unwrap_or(content.len());
    let name = std::str::from_utf8(content.get(..name_end).unwrap_or(&[])).map_err(|_| {
        DecodeError::NotText {
            what: "NMEA sentence name",
        }
    })?;
    Ok((name, content))
}

/// Decodes a binary body by message ID (typed for §2.1 logs, raw otherwise).
pub fn decode_binary_body(id: u16, body: &[u8]) -> Result<Body<'_>, DecodeError> {
    Ok(match id {
        ids::BESTPOS => Body::BestPos(BestPos::decode(body)?),
        ids::BESTXYZ => Body::BestXyz(BestXyz::decode(body)?),
        ids::RANGE => Body::Range(Range::decode(body)?),
        ids::RANGECMP => Body::RangeCmp(RangeCmp::decode(body)?),
        ids::RAWEPHEM => Body::RawEphem(RawEphem::decode(body)?),
        ids::GPSEPHEM => Body::GpsEphem(GpsEphem::decode(body)?),
        ids::IONUTC => Body::IonUtc(IonUtc::decode(body)?),
        ids::MARKPOS | ids::MARK2POS | ids::MARK3POS => Body::MarkPos(BestPos::decode(body)?),
        ids::MARKTIME | ids::MARK1TIME | ids::MARK2TIME => Body::MarkTime(MarkTime::decode(body)?),
        ids::PASSTHROUGH => Body::PassThrough(PassThrough::decode(body)?),
        ids::TIME => Body::Time(Time::decode(body)?),
        ids::VERSION => Body::Version(Version::decode(body)?),
        ids::RXSTATUS => Body::RxStatus(RxStatus::decode(body)?),
        ids::INSPVA => Body::InsPva(InsPva::decode(body, "INSPVA body")?),
        ids::MARK1PVA | ids::MARK2PVA => Body::MarkPva(InsPva::decode(body, "MARKxPVA body")?),
        ids::INSPVAX => Body::InsPvax(InsPvax::decode(body)?),
        ids::INSSTDEV => Body::InsStdDev(InsStdDev::decode(body)?),
        ids::INSCONFIG => Body::InsConfig(InsConfig::decode(body)?),
        id if pass_source(id).is_some() => Body::PassCom(PassCom::decode(body)?),
        _ => Body::Raw(body),
    })
}

/// Decodes a short-header binary body (§1.6) by message ID: INSPVAS typed, the other short logs
/// (CORRIMUS, IMURATECORRIMUS, …) raw.
pub fn decode_short_binary_body(id: u16, body: &[u8]) -> Result<Body<'_>, DecodeError> {
    Ok(match id {
        ids::INSPVAS => Body::InsPva(InsPva::decode(body, "INSPVAS body")?),
        _ => Body::Raw(body),
    })
}

/// Decodes an ASCII body (the text between `;` and `*`) by message ID.
pub fn decode_ascii_body(id: u16, body: &[u8]) -> Result<Body<'_>, DecodeError> {
    Ok(match id {
        ids::BESTPOS => Body::BestPos(BestPos::parse_ascii(body, "BESTPOSA body", true)?),
        ids::BESTXYZ => Body::BestXyz(BestXyz::parse_ascii(body)?),
        ids::MARKPOS | ids::MARK2POS | ids::MARK3POS => {
            Body::MarkPos(BestPos::parse_ascii(body, "MARKPOSA body", false)?)
        }
        ids::MARKTIME | ids::MARK1TIME | ids::MARK2TIME => {
            Body::MarkTime(MarkTime::parse_ascii(body)?)
        }
        ids::PASSTHROUGH => Body::PassThrough(PassThrough::parse_ascii(body)?),
        ids::MARK1PVA | ids::MARK2PVA => {
            Body::MarkPva(InsPva::parse_ascii(body, "MARKxPVAA body")?)
        }
        ids::TIME => Body::Time(Time::parse_ascii(body)?),
        ids::VERSION => Body::Version(Version::parse_ascii(body)?),
        id if pass_source(id).is_some() => Body::PassCom(PassCom::parse_ascii(body)?),
        _ => Body::Raw(body),
    })
}

/// Decodes an OEM3 body (the bytes after the 12-byte header) by log ID (§6.2).
pub fn decode_oem3_body(id: u32, body: &[u8]) -> Result<Body<'_>, DecodeError> {
    Ok(match id {
        oem3::POSB | oem3::MKPB => Body::Oem3Position(Oem3Position::decode(body)?),
        oem3::MKTB => Body::Oem3MarkTime(Oem3MarkTime::decode(body)?),
        oem3::COM1B | oem3::COM2B => Body::Oem3PassThrough(Oem3PassThrough::decode(body)?),
        oem3::RGEB => Body::Oem3Range(Oem3Range::decode(body)?),
        _ => Body::Raw(body),
    })
}

/// Encodes a long binary frame: header (message length computed), body, CRC-32 (§1.2, §1.5). The exact
/// inverse of [`decode`] for `Format::Binary`.
pub fn encode_binary(header: &LongHeader, body: &Body<'_>) -> Result<Vec<u8>, EncodeError> {
    if !body.fits_id(header.message_id) {
        return Err(EncodeError::Mismatch {
            what: "binary frame",
            detail: "body type does not belong to the message ID",
        });
    }
    let h = usize::from(header.header_length.max(LONG_HEADER_LEN as u8));
    let mut out = Vec::with_capacity(h + 128);
    header.encode(0, &mut out);
    body.encode_body(&mut out);
    let body_len = out.len() - h;
    let max = (MAX_FRAME_LEN - h - 4).min(usize::from(u16::MAX));
    let len16 = u16::try_from(body_len)
        .ok()
        .filter(|_| body_len <= max)
        .ok_or(EncodeError::TooLong {
            what: "binary frame",
            len: body_len,
            max,
        })?;
    if let Some(slot) = out.get_mut(8..10) {
        slot.copy_from_slice(&len16.to_le_bytes());
    }
    let crc = crc32(&out);
    out.put_u32(crc);
    Ok(out)
}

/// Encodes a short binary frame (§1.6) around a typed body (INSPVAS) or a raw one.
pub fn encode_short_binary_body(
    header: &ShortHeader,
    body: &Body<'_>,
) -> Result<Vec<u8>, EncodeError> {
    if !body.fits_id(header.message_id) {
        return Err(EncodeError::Mismatch {
            what: "short binary frame",
            detail: "body type does not belong to the message ID",
        });
    }
    let mut bytes = Vec::with_capacity(128);
    body.encode_body(&mut bytes);
    encode_short_binary(header, &bytes)
}

/// Encodes a short binary frame (§1.6) around a raw body.
pub fn encode_short_binary(header: &ShortHeader, body: &[u8]) -> Result<Vec<u8>, EncodeError> {
    let len = u8::try_from(body.len()).map_err(|_| EncodeError::TooLong {
        what: "short binary frame",
        len: body.len(),
        max: 255,
    })?;
    let mut out = Vec::with_capacity(SHORT_HEADER_LEN + body.len() + 4);
    header.encode(len, &mut out);
    out.put_bytes(body);
    let crc = crc32(&out);
    out.put_u32(crc);
    Ok(out)
}

/// Encodes an OEM3 binary frame (§6.1): byte count = whole frame, checksum chosen so the XOR of all bytes
/// is 0.
pub fn encode_oem3(message_id: u32, body: &Body<'_>) -> Result<Vec<u8>, EncodeError> {
    if !body.fits_oem3_id(message_id) {
        return Err(EncodeError::Mismatch {
            what: "OEM3 frame",
            detail: "body type does not belong to the log ID",
        });
    }
    let mut out = vec![0xAA, 0x44, 0x11, 0];
    out.put_u32(message_id);
    out.put_u32(0);
    body.encode_body(&mut out);
    if out.len() > MAX_FRAME_LEN {
        return Err(EncodeError::TooLong {
            what: "OEM3 frame",
            len: out.len(),
            max: MAX_FRAME_LEN,
        });
    }
    let count = (out.len() as u32).to_le_bytes();
    if let Some(slot) = out.get_mut(8..12) {
        slot.copy_from_slice(&count);
    }
    let checksum = xor8(&out);
    if let Some(slot) = out.get_mut(3) {
        *slot = checksum;
    }
    Ok(out)
}

/// Encodes the ASCII `#NAMEA,…;…*crc\r\n` form of a body with an ASCII form (BESTPOS, BESTXYZ, MARKxPOS,
/// MARKxTIME, PASSCOMx, PASSTHROUGH, TIME, VERSION) or of raw body text, byte-identical to the receiver's
/// lines of §5.2. The name comes from the message ID.
pub fn encode_ascii(header: &LongHeader, body: &Body<'_>) -> Result<Vec<u8>, EncodeError> {
    let name = message_name(header.message_id).ok_or(EncodeError::Mismatch {
        what: "ASCII frame",
        detail: "message ID has no name to print",
    })?;
    if !body.fits_id(header.message_id) {
        return Err(EncodeError::Mismatch {
            what: "ASCII frame",
            detail: "body type does not belong to the message ID",
        });
    }
    encode_ascii_named(name, header, body)
}

fn encode_ascii_named(
    name: &str,
    header: &LongHeader,
    body: &Body<'_>,
) -> Result<Vec<u8>, EncodeError> {
    let mut out = String::with_capacity(256);
    ascii::write_ascii_header(&mut out, name, header);
    match body {
        Body::BestPos(b) => {
            b.write_ascii(&mut out, true);
            ascii::trim_separator(&mut out);
        }
        Body::MarkPos(b) => {
            b.write_ascii(&mut out, false);
            ascii::trim_separator(&mut out);
        }
        Body::BestXyz(b) => {
            b.write_ascii(&mut out);
            ascii::trim_separator(&mut out);
        }
        Body::MarkTime(b) => {
            b.write_ascii(&mut out);
            ascii::trim_separator(&mut out);
        }
        Body::Time(b) => {
            b.write_ascii(&mut out);
            ascii::trim_separator(&mut out);
        }
        Body::Version(b) => {
            b.write_ascii(&mut out);
            ascii::trim_separator(&mut out);
        }
        Body::MarkPva(b) => {
            b.write_ascii(&mut out);
            ascii::trim_separator(&mut out);
        }
        // Pass-through data may end in a comma: never trimmed.
        Body::PassCom(b) => b.write_ascii(&mut out),
        Body::PassThrough(b) => b.write_ascii(&mut out),
        Body::Raw(text) => {
            let text = std::str::from_utf8(text).map_err(|_| EncodeError::Mismatch {
                what: "ASCII frame",
                detail: "raw body is not text",
            })?;
            out.push_str(text);
        }
        _ => {
            return Err(EncodeError::Mismatch {
                what: "ASCII frame",
                detail: "this log has no ASCII form here",
            });
        }
    }
    Ok(ascii::finish_line(out))
}

/// Encodes a message in the form its header names (binary, short binary, ASCII, short ASCII, OEM3, NMEA):
/// `encode(&decode(frame)?)` reproduces the frame for every form this crate writes (text frames end in
/// CR LF).
pub fn encode(message: &Message<'_>) -> Result<Vec<u8>, EncodeError> {
    let raw = |what| match message.body {
        Body::Raw(bytes) => Ok(bytes),
        _ => Err(EncodeError::Mismatch {
            what,
            detail: "only raw bodies exist in this form",
        }),
    };
    match &message.header {
        Header::Binary(h) => encode_binary(h, &message.body),
        Header::ShortBinary(h) => encode_short_binary_body(h, &message.body),
        Header::Oem3(h) => encode_oem3(h.message_id, &message.body),
        Header::Ascii(h) => encode_ascii_named(h.name, &h.header, &message.body),
        Header::ShortAscii(h) => {
            let body = std::str::from_utf8(raw("short ASCII frame")?).map_err(|_| {
                EncodeError::Mismatch {
                    what: "short ASCII frame",
                    detail: "raw body is not text",
                }
            })?;
            let line = format!(
                "%{}A,{},{}.{:03};{body}",
                h.name,
                h.week,
                h.milliseconds / 1000,
                h.milliseconds % 1000
            );
            Ok(ascii::finish_line(line))
        }
        Header::Nmea(_) => {
            let typed;
            let content = match &message.body {
                Body::Oem3MarkTime(t) => {
                    let mut text = String::with_capacity(80);
                    t.write_ascii(&mut text);
                    typed = text;
                    typed.as_bytes()
                }
                _ => raw("NMEA sentence")?,
            };
            let mut out = Vec::with_capacity(content.len() + 6);
            out.push(b'$');
            out.put_bytes(content);
            out.extend_from_slice(format!("*{:02X}\r\n", xor8(content)).as_bytes());
            Ok(out)
        }
    }
}
