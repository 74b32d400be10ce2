//! Reading what a killed writer left (recording.md §2.4 "Recovery").
//!
//! A segment killed mid-write has no summary and ends in an open chunk whose length field is still
//! the `u64::MAX` placeholder (or in a record cut short). The file is walked record by record at the
//! top level; each chunk is decoded on its own by the `mcap` crate's linear reader with chunk CRCs
//! checked, so a chunk that fails its CRC is skipped and counted while the chunks after it are kept.
//! Every Schema, Channel, Message, Metadata and Attachment is copied to the output writer; the open
//! chunk at the end is what is lost, and is counted.

use std::io::{self, Read, Seek, Write};

use mcap::records::{MessageHeader, Record, op};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::{Attachment, Writer};

use crate::record::RAW;

/// Top-level record header: opcode (1) + length (8).
const RECORD_HEADER: u64 = 9;

#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Salvage {
    pub(crate) messages: u64,
    pub(crate) raw_blocks: u64,
    pub(crate) raw_bytes: u64,
    /// Chunks left open by the kill (placeholder length, or cut short): their content is lost.
    pub(crate) unfinished_chunks: u64,
    /// Chunks whose CRC or compression failed: skipped.
    pub(crate) bad_chunks: u64,
    /// A non-chunk record was cut short at the end.
    pub(crate) truncated_records: u64,
    /// The file ended with a footer (it was finished after all).
    pub(crate) complete: bool,
}

#[derive(Debug, thiserror::Error)]
pub(crate) enum SalvageError {
    #[error("not an MCAP file (no magic at the start)")]
    NotMcap,
    #[error("read failed: {0}")]
    Read(#[source] io::Error),
    #[error("writing the recovered file failed: {0}")]
    Write(#[source] mcap::McapError),
}

/// Copy everything readable from `input` (of `len` bytes) into `out`.
pub(crate) fn salvage<R: Read, W: Write + Seek>(
    mut input: R,
    len: u64,
    out: &mut Writer<W>,
) -> Result<Salvage, SalvageError> {
    let mut magic = [0u8; 8];
    if len < 8 || input.read_exact(&mut magic).is_err() || magic != mcap::MAGIC {
        return Err(SalvageError::NotMcap);
    }
    let mut pos = 8u64;
    let mut report = Salvage::default();
    let mut body = Vec::new();
    loop {
        if pos == len {
            break;
        }
        let mut head = [0u8; RECORD_HEADER as usize];
        if len - pos < RECORD_HEADER || input.read_exact(&mut head).is_err() {
            report.truncated_records += 1;
            break;
        }
        pos += RECORD_HEADER;
        let opcode = head[0];
        let length = u64::from_le_bytes(head[1..9].try_into().unwrap_or([0xff; 8]));
        if length > len - pos {
            // The placeholder chunk (u64::MAX) or a record the kill cut short.
            if opcode == op::CHUNK {
                report.unfinished_chunks += 1;
            } else {
                report.truncated_records += 1;
            }
            break;
        }
        body.clear();
        body.resize(length as usize, 0);
        input.read_exact(&mut body).map_err(SalvageError::Read)?;
        pos += length;
        match opcode {
            op::FOOTER => {
                report.complete = true;
                break;
            }
            op::CHUNK => {
                let mut framed = Vec::with_capacity(body.len() + RECORD_HEADER as usize);
                framed.extend_from_slice(&head);
                framed.extend_from_slice(&body);
                match chunk_records(&framed) {
                    Ok(records) => {
                        for (opcode, data) in records {
                            copy_record(opcode, &data, out, &mut report)?;
                        }
                    }
                    Err(_) => report.bad_chunks += 1,
                }
            }
            _ => copy_record(opcode, &body, out, &mut report)?,
        }
    }
    Ok(report)
}

/// The records inside one chunk (opcode, body), or an error if the chunk fails its CRC or cannot be
/// decompressed. Decoded completely before anything is copied, so a bad chunk contributes nothing.
fn chunk_records(framed: &[u8]) -> mcap::McapResult<Vec<(u8, Vec<u8>)>> {
    let options = LinearReaderOptions::default()
        .with_skip_start_magic(true)
        .with_skip_end_magic(true)
        .with_validate_chunk_crcs(true);
    let mut reader = LinearReader::new_with_options(options);
    let mut fed = false;
    let mut records = Vec::new();
    while let Some(event) = reader.next_event() {
        match event? {
            LinearReadEvent::ReadRequest(_) => {
                let n = if fed { 0 } else { framed.len() };
                reader.insert(n).copy_from_slice(&framed[..n]);
                reader.notify_read(n);
                fed = true;
            }
            LinearReadEvent::Record { data, opcode } => records.push((opcode, data.to_vec())),
        }
    }
    Ok(records)
}

fn copy_record<W: Write + Seek>(
    opcode: u8,
    data: &[u8],
    out: &mut Writer<W>,
    report: &mut Salvage,
) -> Result<(), SalvageError> {
    let record = match mcap::parse_record(opcode, data) {
        Ok(record) => record,
        // A record the crate cannot parse inside an intact chunk: count it as cut short.
        Err(_) => {
            report.truncated_records += 1;
            return Ok(());
        }
    };
    match record {
        Record::Schema { header, data } => {
            out.add_schema_with_id(header.id, &header.name, &header.encoding, &data)
                .map_err(SalvageError::Write)?;
        }
        Record::Channel(channel) => {
            out.add_channel_with_id(
                channel.id,
                channel.schema_id,
                &channel.topic,
                &channel.message_encoding,
                &channel.metadata,
            )
            .map_err(SalvageError::Write)?;
        }
        Record::Message { header, data } => {
            let h = MessageHeader { ..header };
            out.write_to_known_channel(&h, &data)
                .map_err(SalvageError::Write)?;
            report.messages += 1;
            if header.channel_id == RAW.id {
                report.raw_blocks += 1;
                report.raw_bytes += data.len() as u64;
            }
        }
        Record::Metadata(metadata) => {
            out.write_metadata(&metadata).map_err(SalvageError::Write)?;
        }
        Record::Attachment { header, data, .. } => {
            out.attach(&Attachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data,
            })
            .map_err(SalvageError::Write)?;
        }
        // Indexes, statistics and the rest are rebuilt by the new file's own summary.
        _ => {}
    }
    Ok(())
}
