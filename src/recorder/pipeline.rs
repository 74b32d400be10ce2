//! The reader's side of the pipeline (recording.md §1.2, §2.1): every block read from the port is
//! queued raw first, then pushed through the one decode path (`decode::Decoder` →
//! `records_from_logs::RecordBuilder`, exactly as `replay` does), and the records are serialised
//! here so the queue's byte count is exact. Above the soft queue limit decoding pauses (raw is still
//! queued); at the hard limit the daemon must stop (§2.1).

use bytes::Bytes;
use packmap_drivers::novatel::frame::ResponseForm;
use packmap_drivers::novatel::response::decode_response;

use crate::decode::Item as Decoded;
use crate::record::metadata::receiver_metadata;
use crate::record::{CommandResponse, Record};
use crate::records_from_logs::RecordsConfig;
use crate::records_from_logs::stream::RecordStream;

use super::handshake::{LinkSink, Reply};
use super::live::Live;
use super::queue::{Item, QueueSender};
use super::session::DecodeGap;
use super::session_handle::SessionHandle;

/// The handshake's view of one decoded item.
pub(crate) fn reply_of(item: &Decoded<'_>) -> Option<Reply> {
    match item {
        Decoded::Response(response) => {
            let decoded = decode_response(response).ok()?;
            let text = match decoded.form {
                // Shown as the receiver sent it: `<OK`, `<ERROR:…`.
                ResponseForm::Abbreviated => format!("<{}", decoded.text),
                _ => decoded.text.to_string(),
            };
            Some(Reply::Response {
                ok: decoded.ok,
                text,
            })
        }
        Decoded::Prompt(span) => Some(Reply::Prompt(
            String::from_utf8_lossy(span.bytes).trim().to_string(),
        )),
        Decoded::Message { .. } | Decoded::Undecodable { .. } => Some(Reply::Frame),
        // Printable text outside frames: how a MiLLennium reports a command error, before its prompt
        // (novatel.md §6.1). Binary debris is not text.
        Decoded::Unknown(span) => {
            let text = span
                .bytes
                .iter()
                .all(|&b| b.is_ascii_graphic() || matches!(b, b' ' | b'\r' | b'\n' | b'\t'));
            text.then(|| Reply::Text(String::from_utf8_lossy(span.bytes).into_owned()))
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    pub(crate) soft_bytes: usize,
    pub(crate) hard_bytes: usize,
}

pub(crate) struct Pipeline {
    queue: QueueSender,
    stream: RecordStream,
    records: Vec<Record>,
    limits: Limits,
    session: Option<SessionHandle>,
    pub(crate) live: Live,
    pub(crate) decode_suspended: bool,
    pub(crate) undecoded_bytes: u64,
    version_seen: bool,
    /// Set when the hard limit is reached or the writer is gone: the daemon exits 1.
    pub(crate) fatal: Option<String>,
}

impl Pipeline {
    pub(crate) fn new(
        queue: QueueSender,
        records_config: RecordsConfig,
        limits: Limits,
        session: Option<SessionHandle>,
    ) -> Result<Pipeline, packmap_drivers::attitude::config::PortConfigError> {
        let stream = RecordStream::new(records_config)?;
        Ok(Pipeline {
            queue,
            stream,
            records: Vec::new(),
            limits,
            session,
            live: Live::default(),
            decode_suspended: false,
            undecoded_bytes: 0,
            version_seen: false,
            fatal: None,
        })
    }

    pub(crate) fn queue(&self) -> &QueueSender {
        &self.queue
    }

    pub(crate) fn summary(&self) -> crate::decode::Summary {
        self.stream.summary()
    }

    fn send(&mut self, item: Item) {
        if self.queue.send(item).is_err() && self.fatal.is_none() {
            self.fatal = Some("the mcap-writer thread has stopped; cannot record".into());
        }
    }

    /// Queue one record (the daemon's own: responses, logs, stats, or decoded ones).
    pub(crate) fn record(&mut self, record: Record) {
        self.live.observe(&record);
        if let Record::ReceiverVersion(v) = &record {
            if !self.version_seen {
                self.version_seen = true;
                let values = receiver_metadata(v);
                self.send(Item::Metadata {
                    name: "receiver".into(),
                    values,
                });
            }
        }
        let topic = record.topic();
        let log_time = self.stream.builder().log_time_ns(&record);
        // The host clock against GPS (§1.3): TIME logs; a MiLLennium has none, so its POSB fixes.
        let clock_sample = match &record {
            Record::ReceiverTime(t) => Some(&t.time),
            Record::BestPos(b) if b.header.format == "oem3" => Some(&b.time),
            _ => None,
        };
        if let Some(t) = clock_sample {
            if t.time_source == crate::record::time::SOURCE_RECEIVER {
                let diff_ms = (t.host_time_ns as f64 - log_time as f64) / 1e6;
                self.live.host_minus_gps(diff_ms);
            }
        }
        let item = Item::Record {
            channel: topic.id,
            log_time,
            publish_time: record.time().host_time_ns,
            json: record.to_json(),
            flush_after: record.flush_after(),
        };
        self.send(item);
    }

    fn check_limits(&mut self, host_ns: u64) {
        let queued = self.queue.bytes();
        if queued >= self.limits.hard_bytes && self.fatal.is_none() {
            self.fatal = Some(format!(
                "the writer has fallen {queued} bytes behind (recording.queue_hard_limit_mib); \
                 stopping so systemd restarts the recorder; the current .part is kept for recovery"
            ));
            return;
        }
        if !self.decode_suspended && queued >= self.limits.soft_bytes {
            self.decode_suspended = true;
            tracing::error!(
                "the writer is {queued} bytes behind (recording.queue_limit_mib): decoding paused, \
                 raw bytes are still recorded"
            );
            if let Some(s) = &self.session {
                let _ = s.update(|f| {
                    f.decode_gaps.push(DecodeGap {
                        host_start_ns: host_ns,
                        host_end_ns: None,
                        undecoded_bytes: 0,
                    })
                });
            }
        } else if self.decode_suspended && queued < self.limits.soft_bytes / 4 {
            self.decode_suspended = false;
            // A fresh framer: the bytes in between were not seen by this one.
            self.stream.restart_decoder();
            let undecoded = self.undecoded_bytes;
            tracing::warn!(
                "decoding resumed after {undecoded} undecoded bytes; `packmap replay` the session \
                 to decode the gap"
            );
            if let Some(s) = &self.session {
                let _ = s.update(|f| {
                    if let Some(gap) = f.decode_gaps.last_mut() {
                        gap.host_end_ns = Some(host_ns);
                        gap.undecoded_bytes = undecoded;
                    }
                });
            }
        }
    }

    /// A link loss or baud change: a zero-length raw message, then a framer reset (§1.2, §3.3).
    pub(crate) fn link_lost(&mut self, host_ns: u64) {
        self.block(&[], host_ns);
    }
}

impl LinkSink for Pipeline {
    fn block(&mut self, bytes: &[u8], host_ns: u64) -> Vec<Reply> {
        self.live.bytes(bytes.len(), host_ns);
        // Raw first (§1.2): queued before it is decoded.
        self.send(Item::Raw {
            host_ns,
            bytes: Bytes::copy_from_slice(bytes),
        });
        self.check_limits(host_ns);
        if self.decode_suspended {
            self.undecoded_bytes += bytes.len() as u64;
            return Vec::new();
        }
        let mut replies = Vec::new();
        let Pipeline {
            stream, records, ..
        } = self;
        let _ = stream.push_with(bytes, host_ns, records, |item, _| {
            if let Some(reply) = reply_of(item) {
                replies.push(reply);
            }
            Ok::<(), std::convert::Infallible>(())
        });
        let mut out = std::mem::take(&mut self.records);
        for record in out.drain(..) {
            self.record(record);
        }
        self.records = out;
        replies
    }

    fn exchange(&mut self, record: CommandResponse) {
        self.record(Record::Response(record));
    }
}

impl Pipeline {
    /// End of recording: a candidate still pending is decided, and records the compass
    /// re-assembly holds back are released, as `replay` does at the end of its input.
    pub(crate) fn finish(&mut self, host_ns: u64) {
        self.stream.finish(host_ns, &mut self.records);
        let mut out = std::mem::take(&mut self.records);
        for record in out.drain(..) {
            self.record(record);
        }
    }
}
