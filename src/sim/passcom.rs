//! The compass on the receiver's COM2: the DMC records as bytes on a 9600-baud line, and the
//! receiver's pass-through chunking of them (novatel.md §3, attitude.md §1.1): a chunk closes at
//! `passcom_max_bytes` (80), on CR LF, or `passcom_timeout_s` (0.5 s) after it opened. DMC records end
//! in a bare CR, so at 30 Hz only the size rule closes chunks and records straddle chunk boundaries.

use packmap_drivers::attitude::dmc_encode::encode_angles;

use super::survey::{GpsSeconds, Survey};

/// One byte of the compass line and when its stop bit ended (its receive time, attitude.md §1.2).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LineByte {
    pub(crate) byte: u8,
    pub(crate) time: GpsSeconds,
}

/// A closed pass-through chunk and its time tag (the close time, to the receiver's ms).
#[derive(Debug, Clone)]
pub struct Chunk {
    pub(crate) tag: GpsSeconds,
    pub(crate) data: Vec<u8>,
}

/// Seconds per character at `baud` for 8N1 (10 bits).
pub(crate) fn char_time(baud: u32) -> f64 {
    10.0 / f64::from(baud.max(1))
}

/// Every compass byte in order. Record j's first byte is received at the sample time; the rest follow
/// back to back, one character time apart.
pub(crate) fn compass_line(v: &Survey) -> Vec<LineByte> {
    let c = &v.scenario.compass;
    let tau = char_time(c.baud);
    let mut out = Vec::with_capacity(v.compass.len() * 16);
    for sample in &v.compass {
        // DMC elevation is the pitch of the line of sight, bank the roll (attitude.md §2.4, signs +1).
        let record = encode_angles(
            sample.magnetic_azimuth_deg,
            sample.pitch_deg,
            sample.roll_deg,
            c.counts_per_rev,
        );
        for (i, &byte) in record.iter().enumerate() {
            out.push(LineByte {
                byte,
                time: sample.time + i as f64 * tau,
            });
        }
    }
    out
}

/// Rounds a time up to the next millisecond: the receiver tags a chunk after it closes, and header
/// times have ms resolution (novatel.md §1.2).
pub(crate) fn ceil_ms(t: GpsSeconds) -> GpsSeconds {
    (t * 1000.0 - 1e-6).ceil() / 1000.0
}

/// What closes a pass-through chunk besides the size and the timer (attitude.md §1.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Terminator {
    /// OEM4+: a CR LF pair.
    CrLf,
    /// OEM3: each CR and each LF (MiLLennium Command Descriptions Manual §5): one chunk per DMC record.
    EachCrOrLf,
}

/// The receiver's chunking of the line (OEM4+ rules).
pub(crate) fn chunks(line: &[LineByte], max_bytes: usize, timeout_s: f64) -> Vec<Chunk> {
    chunks_closing_on(line, max_bytes, timeout_s, Terminator::CrLf)
}

/// The receiver's chunking of the line, with the family's terminator rule.
pub(crate) fn chunks_closing_on(
    line: &[LineByte],
    max_bytes: usize,
    timeout_s: f64,
    terminator: Terminator,
) -> Vec<Chunk> {
    let mut out = Vec::new();
    let mut data: Vec<u8> = Vec::new();
    let mut opened = 0.0;
    let mut last_time = 0.0;
    for b in line {
        if !data.is_empty() && b.time > opened + timeout_s {
            out.push(Chunk {
                tag: ceil_ms(opened + timeout_s),
                data: std::mem::take(&mut data),
            });
        }
        if data.is_empty() {
            opened = b.time;
        }
        data.push(b.byte);
        last_time = b.time;
        let ends = match terminator {
            Terminator::CrLf => data.len() >= 2 && data[data.len() - 2..] == *b"\r\n",
            Terminator::EachCrOrLf => b.byte == b'\r' || b.byte == b'\n',
        };
        if data.len() >= max_bytes || ends {
            out.push(Chunk {
                tag: ceil_ms(b.time),
                data: std::mem::take(&mut data),
            });
        }
    }
    if !data.is_empty() {
        out.push(Chunk {
            tag: ceil_ms((opened + timeout_s).max(last_time)),
            data,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scenario::Scenario;

    #[test]
    fn size_rule_closes_dmc_chunks() {
        let v = Survey::generate(&Scenario::demo().expect("demo")).expect("survey");
        let line = compass_line(&v);
        assert_eq!(line.len(), v.compass.len() * 16);
        let cs = chunks(&line, 80, 0.5);
        let total: usize = cs.iter().map(|c| c.data.len()).sum();
        assert_eq!(total, line.len());
        // All but the last are full: 30 Hz × 16 B never idles 0.5 s.
        assert!(cs[..cs.len() - 1].iter().all(|c| c.data.len() == 80));
        assert!(cs.windows(2).all(|w| w[0].tag <= w[1].tag));
        // A tag is within a millisecond after its chunk's last byte.
        let last_of_first = line[79].time;
        assert!(cs[0].tag >= last_of_first && cs[0].tag - last_of_first < 0.001 + 1e-9);
    }

    #[test]
    fn timeout_and_crlf_rules() {
        let mk = |bytes: &[u8], t0: f64, dt: f64| -> Vec<LineByte> {
            bytes
                .iter()
                .enumerate()
                .map(|(i, &b)| LineByte {
                    byte: b,
                    time: t0 + i as f64 * dt,
                })
                .collect()
        };
        let mut line = mk(b"ab\r\ncd", 10.0, 0.001);
        line.extend(mk(b"ef", 12.0, 0.001));
        let cs = chunks(&line, 80, 0.5);
        let parts: Vec<&[u8]> = cs.iter().map(|c| c.data.as_slice()).collect();
        assert_eq!(parts, vec![&b"ab\r\n"[..], b"cd", b"ef"]);
        assert!((cs[1].tag - 10.504).abs() < 1e-9, "{}", cs[1].tag);
        // OEM3 closes on each CR and each LF.
        let cs = chunks_closing_on(&line, 80, 0.5, Terminator::EachCrOrLf);
        let parts: Vec<&[u8]> = cs.iter().map(|c| c.data.as_slice()).collect();
        assert_eq!(parts, vec![&b"ab\r"[..], b"\n", b"cd", b"ef"]);
    }

    #[test]
    fn oem3_gives_one_chunk_per_dmc_record() {
        let v = Survey::generate(&Scenario::demo().expect("demo")).expect("survey");
        let line = compass_line(&v);
        let cs = chunks_closing_on(&line, 80, 0.5, Terminator::EachCrOrLf);
        assert_eq!(cs.len(), v.compass.len());
        assert!(cs.iter().all(|c| c.data.len() == 16 && c.data[15] == b'\r'));
    }
}
