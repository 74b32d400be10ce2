//! The record framing of an MCAP file checked before the `mcap` crate reads it. The crate trusts
//! the lengths a file gives: a chunk whose `uncompressed_size` has one flipped bit makes it
//! allocate exabytes and abort the process (a card pulled mid-write, a bad sector). Here every
//! top-level record's length is checked against the bytes left, and every chunk's sizes against
//! their bounds (MCAP specification, "Records": opcode u8, length u64; "Chunk": message_start_time
//! u64, message_end_time u64, uncompressed_size u64, uncompressed_crc u32, compression string,
//! records byte array). The reader is then given the sound prefix only, and told where and why the
//! rest was cut, the `packmap recover` rule: keep everything before the damage.

use mcap::records::op;

/// The largest chunk packmap reads when decompressed. packmap writes 1 MiB chunks
/// (`record::sink::CHUNK_SIZE`) and other writers a few MiB; a chunk claiming more is damaged.
pub(crate) const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// Top-level record header: opcode (1) + length (8).
const HEADER: usize = 9;

/// How many leading bytes of `bytes` have sound framing, and why the rest does not, or why the file
/// ends early ([`UNFINISHED`]: every record whole, but no footer). `None`: the whole file, footer
/// and end magic included, or not an MCAP file at all, which the reader then says itself.
pub(crate) fn sound_prefix(bytes: &[u8]) -> (usize, Option<String>) {
    if bytes.len() < 8 || bytes[..8] != mcap::MAGIC[..] {
        return (bytes.len(), None);
    }
    let mut pos = 8;
    while pos < bytes.len() {
        let left = bytes.len() - pos;
        if left < HEADER {
            return (
                pos,
                Some(format!("a record header cut short at byte {pos}")),
            );
        }
        let opcode = bytes[pos];
        let length = u64_at(bytes, pos + 1);
        let body_left = (left - HEADER) as u64;
        if length > body_left {
            return (
                pos,
                Some(format!(
                    "the record at byte {pos} (opcode 0x{opcode:02x}) claims {length} bytes, {body_left} are left"
                )),
            );
        }
        let body = &bytes[pos + HEADER..pos + HEADER + length as usize];
        if opcode == op::CHUNK
            && let Err(why) = check_chunk(body)
        {
            return (pos, Some(format!("the chunk at byte {pos} {why}")));
        }
        if opcode == op::FOOTER {
            let end = pos + HEADER + length as usize;
            if bytes.len() - end < 8 || bytes[end..end + 8] != mcap::MAGIC[..] {
                return (
                    end,
                    Some(format!(
                        "the footer at byte {pos} has no end magic after it"
                    )),
                );
            }
            return (bytes.len(), None);
        }
        pos += HEADER + length as usize;
    }
    (bytes.len(), Some(UNFINISHED.to_string()))
}

/// Why a file whose records are all whole stops before its footer.
pub(crate) const UNFINISHED: &str = "the file ends without its footer: the segment was not finished (cut short, or still being written)";

/// Every message of an MCAP file's sound prefix, in file order, to `visit`; the end magic is not
/// required. `Ok(Some(why))`: the file is damaged or cut there, and the messages before it were
/// visited. `mcap::MessageStream` is not used: it bounds no record inside a chunk, and a damaged
/// length there aborts the process; this reader bounds each by [`MAX_CHUNK_BYTES`].
pub(crate) fn for_each_message<E>(
    bytes: &[u8],
    mut visit: impl FnMut(&mcap::Message<'_>) -> Result<(), E>,
) -> Result<Option<String>, E> {
    use mcap::sans_io::{LinearReaderOptions, MessageReadEvent, MessageReader};
    let (sound, damage) = sound_prefix(bytes);
    let mut reader = MessageReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_record_length_limit(MAX_CHUNK_BYTES as usize),
    );
    let mut rest = &bytes[..sound];
    while let Some(event) = reader.next_event() {
        match event {
            Ok(MessageReadEvent::ReadRequest(need)) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            Ok(MessageReadEvent::Message(m)) => visit(&m)?,
            Err(e) => return Ok(Some(e.to_string())),
        }
    }
    Ok(damage)
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    let mut v = [0u8; 8];
    v.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(v)
}

/// A chunk body's own lengths: the compression name and the records fit the body, and the
/// uncompressed size is bounded (and equals the records' length when uncompressed).
fn check_chunk(body: &[u8]) -> Result<(), String> {
    const FIXED: usize = 8 + 8 + 8 + 4;
    if body.len() < FIXED + 4 {
        return Err(format!("is {} bytes, too short for its header", body.len()));
    }
    let uncompressed = u64_at(body, 16);
    if uncompressed > MAX_CHUNK_BYTES {
        return Err(format!(
            "claims {uncompressed} bytes uncompressed (at most {MAX_CHUNK_BYTES} are read)"
        ));
    }
    let name_len = u32::from_le_bytes([
        body[FIXED],
        body[FIXED + 1],
        body[FIXED + 2],
        body[FIXED + 3],
    ]) as usize;
    let records_at = FIXED + 4 + name_len;
    if records_at + 8 > body.len() {
        return Err(format!(
            "names a compression of {name_len} bytes, more than the chunk holds"
        ));
    }
    let records = u64_at(body, records_at);
    let room = (body.len() - records_at - 8) as u64;
    if records > room {
        return Err(format!(
            "claims {records} bytes of records, {room} are left"
        ));
    }
    let compression = &body[FIXED + 4..records_at];
    if compression.is_empty() && records != uncompressed {
        return Err(format!(
            "is uncompressed with {records} bytes of records but claims {uncompressed}"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chunked MCAP of three messages, as packmap writes it.
    fn file() -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        {
            let mut w = mcap::WriteOptions::new()
                .compression(Some(mcap::Compression::Zstd))
                .create(&mut out)
                .expect("writer");
            let channel = w
                .add_channel(0, "/t", "application/octet-stream", &Default::default())
                .expect("channel");
            for i in 0..3u32 {
                w.write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: channel,
                        sequence: i,
                        log_time: u64::from(i),
                        publish_time: u64::from(i),
                    },
                    &[1, 2, 3],
                )
                .expect("message");
            }
            w.finish().expect("finish");
        }
        out.into_inner()
    }

    fn first_chunk(b: &[u8]) -> usize {
        let mut pos = 8;
        while b[pos] != op::CHUNK {
            pos += HEADER + u64_at(b, pos + 1) as usize;
        }
        pos
    }

    #[test]
    fn a_sound_file_is_read_whole() {
        let b = file();
        assert_eq!(sound_prefix(&b), (b.len(), None));
        // Without its footer: every record read, and said to be unfinished.
        let footer = b.len() - 8 - (HEADER + 20);
        assert_eq!(b[footer], op::FOOTER);
        assert_eq!(
            sound_prefix(&b[..footer]),
            (footer, Some(UNFINISHED.into()))
        );
        // Cut mid-record: the prefix ends at the last whole record.
        let cut = &b[..first_chunk(&b) + 20];
        let (n, why) = sound_prefix(cut);
        assert_eq!(n, first_chunk(&b));
        assert!(why.expect("cut").contains("claims"));
    }

    #[test]
    fn a_flipped_bit_in_a_chunk_size_cuts_the_file_there() {
        let mut b = file();
        let chunk = first_chunk(&b);
        // The top byte of uncompressed_size: 2^56 more bytes.
        b[chunk + HEADER + 16 + 7] ^= 0x01;
        let (n, why) = sound_prefix(&b);
        assert_eq!(n, chunk);
        let why = why.expect("damaged");
        assert!(
            why.contains(&format!("the chunk at byte {chunk} claims")),
            "{why}"
        );
        assert!(why.contains("uncompressed"), "{why}");
        // The reader stops there, says why, and aborts nothing.
        let mut seen = 0;
        let cut = for_each_message(&b, |_| {
            seen += 1;
            Ok::<(), ()>(())
        });
        assert_eq!(seen, 0);
        assert_eq!(cut, Ok(Some(why)));
        // A whole file: every message, no cut.
        let mut seen = 0;
        let whole = for_each_message(&file(), |_| {
            seen += 1;
            Ok::<(), ()>(())
        });
        assert_eq!((seen, whole), (3, Ok(None)));
    }
}
