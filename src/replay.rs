//! `packmap replay`: a recorded byte stream → an MCAP session file through the daemon's own decode path
//! (architecture.md: `decode.rs` frames and decodes, `records_from_logs.rs` makes the records,
//! `recorder::sink` writes the MCAP contract of recording.md §1). Nothing here decodes by itself.
//!
//! Inputs: a raw byte file (`stream.gps`), cut into blocks as the daemon's reads would be, or an MCAP
//! session whose `/novatel/raw` blocks are replayed with their recorded host times (a zero-length
//! block resets the framer, §1.2).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

use crate::config::Config;
use crate::decode::{Decoder, Item};
use crate::record::metadata::{raw_channel_info, receiver_metadata, sensors_metadata};
use crate::record::sink::{McapSink, SinkError};
use crate::record::{RAW, Record, TOPICS};
use crate::records_from_logs::stream::RecordStream;
use crate::records_from_logs::{RecordsConfig, records_config};

/// Bytes per raw block for byte files: the daemon's `serial.read_buffer_bytes` default.
pub(crate) const BLOCK_BYTES: usize = 4096;

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("{path}: cannot read")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: cannot create")]
    Create {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not a readable MCAP file: {message}")]
    Mcap { path: String, message: String },
    #[error(transparent)]
    Sink(#[from] SinkError),
    #[error("compass configuration: {0}")]
    Compass(String),
}

/// Counts of what a replay wrote.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReplaySummary {
    pub(crate) bytes: u64,
    pub(crate) raw_blocks: u64,
    /// Messages per topic, raw included.
    pub(crate) by_topic: BTreeMap<String, u64>,
    /// The receiver never reported its leap seconds: the built-in table was used (§1.3 WARN).
    pub(crate) leap_seconds_from_table: bool,
}

/// The decode path plus the sink: one block in, raw message and records out.
pub(crate) struct Replayer<W: Write + Seek> {
    stream: RecordStream,
    sink: McapSink<W>,
    sequences: [u32; 13],
    summary: ReplaySummary,
    version_written: bool,
}

impl<W: Write + Seek> Replayer<W> {
    pub(crate) fn new(sink: McapSink<W>, records: RecordsConfig) -> Result<Self, ReplayError> {
        let stream = RecordStream::new(records).map_err(|e| ReplayError::Compass(e.to_string()))?;
        Ok(Replayer {
            stream,
            sink,
            sequences: [0; 13],
            summary: ReplaySummary::default(),
            version_written: false,
        })
    }

    fn next_sequence(&mut self, channel: u16) -> u32 {
        let slot = &mut self.sequences[usize::from(channel).min(12)];
        let s = *slot;
        *slot = slot.wrapping_add(1);
        s
    }

    fn write_records(
        &mut self,
        records: Vec<Record>,
        host_time_ns: u64,
    ) -> Result<(), ReplayError> {
        for rec in records {
            let topic = rec.topic();
            let log_time = self.stream.builder().log_time_ns(&rec);
            let seq = self.next_sequence(topic.id);
            self.sink
                .write_message(topic.id, seq, log_time, host_time_ns, &rec.to_json())?;
            *self
                .summary
                .by_topic
                .entry(topic.topic.to_string())
                .or_insert(0) += 1;
            if let Record::ReceiverVersion(v) = &rec {
                if !self.version_written {
                    self.sink
                        .write_metadata("receiver", &receiver_metadata(v))?;
                    self.version_written = true;
                }
            }
        }
        Ok(())
    }

    /// One block as read from the port, received at `host_time_ns`. The raw message is written first
    /// (recording.md §1.2: a block is queued before it is decoded); an empty block marks a link loss.
    pub(crate) fn block(&mut self, bytes: &[u8], host_time_ns: u64) -> Result<(), ReplayError> {
        let seq = self.next_sequence(RAW.id);
        self.sink
            .write_message(RAW.id, seq, host_time_ns, host_time_ns, bytes)?;
        self.summary.bytes += bytes.len() as u64;
        self.summary.raw_blocks += 1;
        *self
            .summary
            .by_topic
            .entry(RAW.topic.to_string())
            .or_insert(0) += 1;
        let mut records = Vec::new();
        self.stream.push(bytes, host_time_ns, &mut records);
        self.write_records(records, host_time_ns)
    }

    /// End of input: held-back compass records, then the MCAP summary.
    pub(crate) fn finish(mut self, host_time_ns: u64) -> Result<ReplaySummary, ReplayError> {
        let mut records = Vec::new();
        self.stream.finish(host_time_ns, &mut records);
        self.write_records(records, host_time_ns)?;
        self.summary.leap_seconds_from_table = !self.stream.builder().leap_seconds_known();
        for t in TOPICS.iter() {
            self.summary
                .by_topic
                .entry(t.topic.to_string())
                .or_insert(0);
        }
        self.sink.finish()?;
        Ok(self.summary)
    }
}

/// Host times for the blocks of a byte file, which has none: each block gets the receiver time (Unix
/// ns, built-in leap seconds) of the last validly timed frame that ended in it or before; blocks before
/// the first such frame get the first one's time. Deterministic, so the same file gives the same MCAP
/// bytes, and Foxglove shows one timeline.
pub(crate) fn synthetic_host_times(data: &[u8], block: usize) -> Vec<u64> {
    let mut decoder = Decoder::new();
    let mut times: Vec<Option<u64>> = Vec::new();
    let mut last: Option<u64> = None;
    for chunk in data.chunks(block.max(1)) {
        decoder.push(chunk);
        while let Some(item) = decoder.next_item() {
            if let Item::Message { message, .. } = item {
                let (Some((week, seconds)), Some(status)) =
                    (message.gps_time(), message.time_status())
                else {
                    continue;
                };
                if status.0 >= 100 {
                    let leap = crate::geodesy::gpstime::builtin_leap_seconds(week, seconds);
                    if let Some(t) = crate::geodesy::gpstime::gps_to_unix_ns(week, seconds, leap) {
                        last = Some(last.map_or(t, |l: u64| l.max(t)));
                    }
                }
            }
        }
        times.push(last);
    }
    let first = times.iter().flatten().next().copied().unwrap_or(0);
    times.into_iter().map(|t| t.unwrap_or(first)).collect()
}

/// `packmap replay FILE -o OUT.mcap`: a raw byte file or an MCAP session → MCAP. `progress` is called
/// with (bytes done, bytes total).
pub fn replay_file(
    input: &Path,
    output: &Path,
    config: &Config,
    config_text: &str,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<ReplaySummary, ReplayError> {
    let data = crate::input::read(input).map_err(|source| ReplayError::Read {
        path: input.display().to_string(),
        source,
    })?;
    let file = File::create(output).map_err(|source| ReplayError::Create {
        path: output.display().to_string(),
        source,
    })?;
    let out_name = output.display().to_string();
    let sink = McapSink::open(
        &out_name,
        BufWriter::new(file),
        None,
        true,
        &raw_channel_info(config),
    )?;
    let mut replayer = Replayer::new(sink, records_config(config))?;
    let blocks: Vec<(Vec<u8>, u64)> = if data.starts_with(b"\x89MCAP") {
        raw_blocks_of_mcap(&data).map_err(|message| ReplayError::Mcap {
            path: input.display().to_string(),
            message,
        })?
    } else {
        let times = synthetic_host_times(&data, BLOCK_BYTES);
        data.chunks(BLOCK_BYTES)
            .map(<[u8]>::to_vec)
            .zip(times)
            .collect()
    };
    let first_host = blocks.first().map_or(0, |b| b.1);
    replayer.sink.write_metadata(
        "session",
        &session_metadata(input, config, config_text, first_host),
    )?;
    replayer
        .sink
        .write_metadata("sensors", &sensors_metadata(config))?;
    let total: u64 = blocks.iter().map(|b| b.0.len() as u64).sum();
    let mut done = 0u64;
    let mut last_host = first_host;
    for (bytes, host) in &blocks {
        replayer.block(bytes, *host)?;
        done += bytes.len() as u64;
        last_host = *host;
        progress(done, total);
    }
    replayer.finish(last_host)
}

fn session_metadata(
    input: &Path,
    config: &Config,
    config_text: &str,
    started_ns: u64,
) -> BTreeMap<String, String> {
    let raw = raw_channel_info(config);
    // The file name only: the same stream replayed from another directory gives the same bytes.
    let name = input.file_name().map_or_else(
        || input.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    BTreeMap::from([
        (
            "packmap_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
        ("session".to_string(), format!("replay of {name}")),
        ("segment".to_string(), "1".to_string()),
        ("hostname".to_string(), String::new()),
        (
            "started_utc".to_string(),
            crate::record::clock::utc_text(started_ns),
        ),
        ("started_unix_ns".to_string(), started_ns.to_string()),
        ("config_path".to_string(), String::new()),
        ("config_toml".to_string(), config_text.to_string()),
        ("config_sha256".to_string(), String::new()),
        ("serial_path".to_string(), raw.port),
        ("baud".to_string(), raw.baud.to_string()),
        ("receiver_family".to_string(), raw.receiver_family),
        ("receiver_port".to_string(), raw.receiver_port),
        ("source_file".to_string(), name),
    ])
}

/// The `/novatel/raw` payloads of an MCAP file with their host times, in file order.
/// A damaged file is refused with the place and the cause (`packmap recover` keeps what precedes
/// it), and nothing is allocated from a damaged length (record/framing.rs).
pub(crate) fn raw_blocks_of_mcap(data: &[u8]) -> Result<Vec<(Vec<u8>, u64)>, String> {
    let mut out = Vec::new();
    let cut = crate::record::framing::for_each_message(data, |m| {
        if m.channel.topic == RAW.topic {
            out.push((m.data.to_vec(), m.log_time));
        }
        Ok::<(), String>(())
    })?;
    match cut {
        Some(why) => Err(format!(
            "{why} (after {} raw blocks; packmap recover keeps what precedes the damage)",
            out.len()
        )),
        None => Ok(out),
    }
}
