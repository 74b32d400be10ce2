//! One MCAP segment as the writer thread sees it (recording.md §1.1, §2.2): the `mcap::Writer` over a
//! 64 KiB `BufWriter` over the fail-latch, every topic registered at open in table order, and the
//! flush = close the chunk + `sync_data()` of §2.3.
//!
//! Generic over the file, so the ENOSPC behaviour is tested with a wrapper that fails after N bytes
//! (`writer_enospc`); the file-system steps around it (O_EXCL, flock, rename) are in `segment.rs`.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{self, BufWriter, Seek, Write};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions, Writer};

use crate::record::{self, TOPICS};

use crate::record::latch::{FailLatch, LatchState};

/// §2.2: the timed flush closes chunks long before they reach this.
pub(crate) const CHUNK_SIZE: u64 = 1 << 20;
const BUFFER_SIZE: usize = 64 * 1024;

/// Why a segment stopped accepting writes.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    #[error("{file}: MCAP write failed: {source}")]
    Mcap {
        file: String,
        #[source]
        source: mcap::McapError,
    },
    #[error("{file}: fsync failed: {source}")]
    Sync {
        file: String,
        #[source]
        source: io::Error,
    },
}

/// Per-channel metadata of the raw channel (§1.1).
#[derive(Debug, Clone, Default)]
pub struct RawChannelInfo {
    pub(crate) port: String,
    pub(crate) baud: u32,
    pub(crate) receiver_family: String,
    pub(crate) receiver_port: String,
}

/// The `mcap` options of §2.2.
pub(crate) fn write_options(zstd: bool) -> WriteOptions {
    let library = format!(
        "packmap {}; {}",
        env!("CARGO_PKG_VERSION"),
        mcap::LIBRARY_IDENTIFIER.replace('/', " ")
    );
    WriteOptions::new()
        .profile("")
        .library(library)
        .compression(if zstd { Some(Compression::Zstd) } else { None })
        .compression_level(0)
        // One thread in all: compression stays on the mcap-writer thread (§2.2).
        .compression_threads(0)
        .chunk_size(Some(CHUNK_SIZE))
}

/// Register every schema and channel of the §1.1 table, in table order, so ids are fixed: schema 0
/// (none) for raw, channel id = the table id.
pub(crate) fn register_topics<W: Write + Seek>(
    writer: &mut Writer<W>,
    raw: &RawChannelInfo,
) -> mcap::McapResult<()> {
    for topic in TOPICS.iter() {
        let mut metadata = BTreeMap::new();
        let schema_id = match (topic.schema_name, topic.schema) {
            (Some(name), Some(schema)) => {
                metadata.insert(
                    "packmap.schema_version".to_string(),
                    record::SCHEMA_VERSION.to_string(),
                );
                writer.add_schema(name, record::SCHEMA_ENCODING, schema.as_bytes())?
            }
            _ => {
                metadata.insert("port".into(), raw.port.clone());
                metadata.insert("baud".into(), raw.baud.to_string());
                metadata.insert("receiver_family".into(), raw.receiver_family.clone());
                metadata.insert("receiver_port".into(), raw.receiver_port.clone());
                0
            }
        };
        writer.add_channel_with_id(
            topic.id,
            schema_id,
            topic.topic,
            topic.message_encoding,
            &metadata,
        )?;
    }
    Ok(())
}

pub struct McapSink<W: Write + Seek> {
    name: String,
    writer: Writer<BufWriter<FailLatch<W>>>,
    sync: Option<File>,
    latch: LatchState,
    pub(crate) messages: u64,
    pub(crate) raw_blocks: u64,
    pub(crate) raw_bytes: u64,
}

impl<W: Write + Seek> McapSink<W> {
    /// Start the file and register every topic. `sync` is a handle to the same file for
    /// `sync_data` (`File::try_clone`), `None` in tests.
    pub fn open(
        name: &str,
        file: W,
        sync: Option<File>,
        zstd: bool,
        raw: &RawChannelInfo,
    ) -> Result<Self, SinkError> {
        let latch = FailLatch::new(file);
        let state = latch.state();
        let mcap_err = |source| SinkError::Mcap {
            file: name.to_string(),
            source,
        };
        let buffered = BufWriter::with_capacity(BUFFER_SIZE, latch);
        let mut writer = write_options(zstd).create(buffered).map_err(mcap_err)?;
        register_topics(&mut writer, raw).map_err(mcap_err)?;
        Ok(McapSink {
            name: name.to_string(),
            writer,
            sync,
            latch: state,
            messages: 0,
            raw_blocks: 0,
            raw_bytes: 0,
        })
    }

    pub(crate) fn latch(&self) -> &LatchState {
        &self.latch
    }

    fn mcap_err(&self, source: mcap::McapError) -> SinkError {
        SinkError::Mcap {
            file: self.name.clone(),
            source,
        }
    }

    pub fn write_message(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), SinkError> {
        let header = MessageHeader {
            channel_id: channel,
            sequence,
            log_time,
            publish_time,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| self.mcap_err(e))?;
        self.messages += 1;
        if channel == record::RAW.id {
            self.raw_blocks += 1;
            self.raw_bytes += data.len() as u64;
        }
        Ok(())
    }

    pub(crate) fn write_metadata(
        &mut self,
        name: &str,
        values: &BTreeMap<String, String>,
    ) -> Result<(), SinkError> {
        let metadata = Metadata {
            name: name.to_string(),
            metadata: values.clone(),
        };
        self.writer
            .write_metadata(&metadata)
            .map_err(|e| self.mcap_err(e))
    }

    /// §2.3: close the chunk, push the buffer to the kernel, then `sync_data()`.
    pub fn flush(&mut self) -> Result<(), SinkError> {
        self.writer.flush().map_err(|e| self.mcap_err(e))?;
        if let Some(sync) = &self.sync {
            sync.sync_data().map_err(|source| SinkError::Sync {
                file: self.name.clone(),
                source,
            })?;
        }
        Ok(())
    }

    /// Write the summary and footer. The caller then syncs, renames and syncs the directory.
    pub fn finish(mut self) -> Result<Option<File>, SinkError> {
        self.writer.finish().map_err(|e| self.mcap_err(e))?;
        Ok(self.sync.take())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::latch::tests::FullAfter;
    use std::io::Cursor;

    fn raw_info() -> RawChannelInfo {
        RawChannelInfo {
            port: "/dev/novatel".into(),
            baud: 115_200,
            receiver_family: "oem7".into(),
            receiver_port: "COM1".into(),
        }
    }

    /// The bytes under a sink, whatever state it is in (no finish, no flush).
    fn bytes_of<W: Write + Seek>(sink: McapSink<W>) -> W {
        let McapSink { writer, .. } = sink;
        let (latch, _) = writer.into_inner().into_parts();
        latch.into_inner()
    }

    fn salvage_count(bytes: &[u8]) -> crate::recorder::salvage::Salvage {
        let mut out = write_options(false)
            .create(Cursor::new(Vec::new()))
            .unwrap();
        crate::recorder::salvage::salvage(bytes, bytes.len() as u64, &mut out).unwrap()
    }

    #[test]
    fn a_finished_sink_has_every_channel_with_fixed_ids() {
        let mut sink =
            McapSink::open("t.mcap", Cursor::new(Vec::new()), None, true, &raw_info()).unwrap();
        sink.write_message(1, 0, 5, 5, b"\xaa\x44\x12").unwrap();
        sink.write_message(10, 0, 6, 6, b"{}").unwrap();
        sink.flush().unwrap();
        assert_eq!((sink.messages, sink.raw_blocks, sink.raw_bytes), (2, 1, 3));
        let McapSink { mut writer, .. } = sink;
        writer.finish().unwrap();
        drop(writer);
        let mut sink =
            McapSink::open("t.mcap", Cursor::new(Vec::new()), None, true, &raw_info()).unwrap();
        sink.write_message(1, 0, 5, 5, b"\xaa\x44\x12").unwrap();
        sink.write_message(10, 0, 6, 6, b"{}").unwrap();
        let McapSink { mut writer, .. } = { sink };
        writer.finish().unwrap();
        let (latch, _) = writer.into_inner().into_parts();
        let bytes = latch.into_inner().into_inner();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let topics: Vec<(u16, String)> = summary
            .channels
            .values()
            .map(|c| (c.id, c.topic.clone()))
            .collect();
        assert_eq!(topics.len(), TOPICS.len());
        for t in TOPICS.iter() {
            assert!(topics.contains(&(t.id, t.topic.to_string())), "{}", t.topic);
        }
        let raw = &summary.channels[&1];
        assert_eq!(raw.metadata["baud"], "115200");
        assert!(raw.schema.is_none());
        assert_eq!(summary.stats.unwrap().message_count, 2);
    }

    /// `writer_enospc` (recording.md §2.5): after ENOSPC the file keeps exactly what the last
    /// successful flush put there, and every later call fails instead of appending.
    #[test]
    fn writer_enospc_keeps_the_file_intact_to_its_last_flush() {
        // Room for the header, schemas and channels, and a few kB of messages.
        let mut empty =
            McapSink::open("t", Cursor::new(Vec::new()), None, false, &raw_info()).unwrap();
        empty.flush().unwrap();
        let limit = bytes_of(empty).into_inner().len() as u64 + 3000;
        let full = FullAfter {
            inner: Cursor::new(Vec::new()),
            limit,
            written: 0,
        };
        let mut sink = McapSink::open("t.mcap.part", full, None, false, &raw_info()).unwrap();
        let mut flushed = 0u64;
        let mut failed = false;
        for i in 0..200u32 {
            let ok = sink
                .write_message(1, i, u64::from(i), u64::from(i), &[0x55; 100])
                .and_then(|_| sink.flush())
                .is_ok();
            if !ok {
                failed = true;
                break;
            }
            flushed += 1;
        }
        assert!(failed, "the wrapper must fill up");
        assert!(flushed > 5, "{flushed}");
        assert!(sink.latch().disk_full());
        assert!(sink.write_message(1, 999, 0, 0, b"x").is_err());
        let full = bytes_of(sink);
        let bytes = full.inner.into_inner();
        assert!(bytes.len() as u64 <= limit);
        let s = salvage_count(&bytes);
        assert_eq!(s.messages, flushed);
        assert_eq!(s.raw_bytes, flushed * 100);
    }

    /// What a SIGKILL leaves: flushed chunks then an open placeholder chunk. Recovery keeps exactly
    /// the flushed messages and counts the open chunk.
    #[test]
    fn salvage_keeps_flushed_messages_and_counts_the_open_chunk() {
        let mut sink = McapSink::open(
            "t.mcap.part",
            Cursor::new(Vec::new()),
            None,
            true,
            &raw_info(),
        )
        .unwrap();
        for i in 0..10u32 {
            sink.write_message(1, i, 1, 1, &[i as u8; 50]).unwrap();
        }
        sink.flush().unwrap();
        for i in 10..15u32 {
            sink.write_message(1, i, 1, 1, &[i as u8; 50]).unwrap();
        }
        // Push the open chunk's bytes to the "file" as the BufWriter would when it fills.
        let bytes = bytes_of(sink).into_inner();
        let s = salvage_count(&bytes);
        assert_eq!(s.messages, 10);
        assert_eq!(s.raw_blocks, 10);
        assert!(!s.complete);
    }
}
