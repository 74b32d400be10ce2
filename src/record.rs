//! The typed records, their MCAP topics and JSON schemas: the contract between logging and
//! post-processing (recording.md §1; architecture.md "One contract"). The recorder, `replay` and
//! post-processing all read and write these types; nothing else defines a topic or a schema.

pub(crate) mod clock;
pub(crate) mod framing;
pub mod ins;
pub mod latch;
pub(crate) mod metadata;
pub(crate) mod schemas;
pub mod session;
pub(crate) mod session_ins;
pub mod sink;
pub(crate) mod time;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use ins::{InsPoseRecord, InsPvaRecord, InsStdDevRecord, MarkPvaRecord};
pub use time::TimeFields;

/// `packmap.schema_version` on decoded channels (§1.1, §1.4).
pub(crate) const SCHEMA_VERSION: &str = "1";
/// The MCAP schema encoding of every decoded channel.
pub(crate) const SCHEMA_ENCODING: &str = "jsonschema";

/// One row of the §1.1 topic table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Topic {
    /// The fixed channel id.
    pub id: u16,
    pub topic: &'static str,
    pub(crate) message_encoding: &'static str,
    /// `None` for raw (schema 0).
    pub schema_name: Option<&'static str>,
    pub schema: Option<&'static str>,
}

macro_rules! topic {
    ($id:expr, $topic:expr, $name:expr, $schema:expr) => {
        Topic {
            id: $id,
            topic: $topic,
            message_encoding: "json",
            schema_name: Some($name),
            schema: Some($schema),
        }
    };
}

pub const RAW: Topic = Topic {
    id: 1,
    topic: "/novatel/raw",
    message_encoding: "application/octet-stream",
    schema_name: None,
    schema: None,
};
pub(crate) const GNSS_FIX: Topic = topic!(
    2,
    "/gnss/fix",
    "foxglove.LocationFix",
    schemas::LOCATION_FIX
);
pub(crate) const GNSS_BESTPOS: Topic =
    topic!(3, "/gnss/bestpos", "packmap.BestPos", schemas::BEST_POS);
pub(crate) const GNSS_MARKPOS: Topic =
    topic!(4, "/gnss/markpos", "packmap.MarkPos", schemas::MARK_POS);
pub const CAMERA_MARK: Topic = topic!(
    5,
    "/camera/mark",
    "packmap.CameraMark",
    schemas::CAMERA_MARK
);
pub const ATTITUDE_RECORD: Topic = topic!(
    6,
    "/attitude/record",
    "packmap.AttitudeRecord",
    schemas::ATTITUDE_RECORD
);
pub(crate) const RECEIVER_TIME: Topic = topic!(
    7,
    "/receiver/time",
    "packmap.ReceiverTime",
    schemas::RECEIVER_TIME
);
pub(crate) const RECEIVER_STATUS: Topic = topic!(
    8,
    "/receiver/status",
    "packmap.ReceiverStatus",
    schemas::RECEIVER_STATUS
);
pub(crate) const RECEIVER_VERSION: Topic = topic!(
    9,
    "/receiver/version",
    "packmap.ReceiverVersion",
    schemas::RECEIVER_VERSION
);
pub(crate) const RECEIVER_RESPONSE: Topic = topic!(
    10,
    "/receiver/response",
    "packmap.CommandResponse",
    schemas::COMMAND_RESPONSE
);
pub(crate) const PACKMAP_LOG: Topic = topic!(11, "/packmap/log", "foxglove.Log", schemas::LOG);
pub(crate) const PACKMAP_STATS: Topic =
    topic!(12, "/packmap/stats", "packmap.Stats", schemas::STATS);

pub const INS_PVA: Topic = topic!(13, "/ins/pva", "packmap.InsPva", schemas::INS_PVA);
pub const INS_STDEV: Topic = topic!(14, "/ins/stdev", "packmap.InsStdDev", schemas::INS_STDEV);
pub const INS_MARKPVA: Topic = topic!(15, "/ins/markpva", "packmap.MarkPva", schemas::MARK_PVA);
pub const INS_POSE: Topic = topic!(
    16,
    "/ins/pose",
    "foxglove.PoseInFrame",
    schemas::POSE_IN_FRAME
);

/// Every topic in table order: the order in which each segment registers them (§1.1).
pub const TOPICS: [Topic; 16] = [
    RAW,
    GNSS_FIX,
    GNSS_BESTPOS,
    GNSS_MARKPOS,
    CAMERA_MARK,
    ATTITUDE_RECORD,
    RECEIVER_TIME,
    RECEIVER_STATUS,
    RECEIVER_VERSION,
    RECEIVER_RESPONSE,
    PACKMAP_LOG,
    PACKMAP_STATS,
    INS_PVA,
    INS_STDEV,
    INS_MARKPVA,
    INS_POSE,
];

/// The topic with this name, if it is one of the table's.
pub fn topic_by_name(name: &str) -> Option<&'static Topic> {
    TOPICS.iter().find(|t| t.topic == name)
}

/// `header` of records decoded from logs (§1.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    pub message: String,
    pub message_id: u32,
    /// `binary|short_binary|ascii|oem3`.
    pub format: String,
    pub port: String,
    pub sequence: Option<u32>,
    pub idle_time_pct: Option<f64>,
    pub receiver_status: Option<u32>,
    pub sw_version: Option<u32>,
}

/// foxglove.Time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoxgloveTime {
    pub(crate) sec: u64,
    pub(crate) nsec: u32,
}

impl FoxgloveTime {
    pub fn from_unix_ns(ns: u64) -> Self {
        FoxgloveTime {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `/gnss/fix`: foxglove.LocationFix with the §1.3 fields (Foxglove's Map panel draws it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocationFix {
    pub(crate) timestamp: FoxgloveTime,
    pub(crate) frame_id: String,
    pub(crate) latitude: f64,
    pub(crate) longitude: f64,
    /// Ellipsoidal: height above MSL + undulation.
    pub(crate) altitude: f64,
    /// Row-major 3×3, diagonal ENU variances (m²).
    pub(crate) position_covariance: [f64; 9],
    /// 2 = diagonal known.
    pub(crate) position_covariance_type: u8,
    #[serde(flatten)]
    pub(crate) time: TimeFields,
    pub(crate) position_type: String,
    pub(crate) solution_status: String,
}

/// `/gnss/bestpos`: every BESTPOS; OEM3 leaves the fields it lacks `null`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestPos {
    #[serde(flatten)]
    pub(crate) time: TimeFields,
    pub(crate) header: Header,
    pub(crate) solution_status: String,
    pub(crate) solution_status_code: u32,
    pub(crate) position_type: String,
    pub(crate) position_type_code: u32,
    pub(crate) latitude_deg: f64,
    pub(crate) longitude_deg: f64,
    pub(crate) height_msl_m: f64,
    pub(crate) undulation_m: f64,
    pub(crate) datum_id: u32,
    pub(crate) latitude_sigma_m: f64,
    pub(crate) longitude_sigma_m: f64,
    pub(crate) height_sigma_m: f64,
    pub(crate) base_station_id: Option<String>,
    pub(crate) differential_age_s: Option<f64>,
    pub(crate) solution_age_s: Option<f64>,
    pub(crate) sats_tracked: Option<u32>,
    pub(crate) sats_in_solution: Option<u32>,
    pub(crate) sats_l1_in_solution: Option<u32>,
    pub(crate) sats_multi_in_solution: Option<u32>,
    pub(crate) extended_solution_status: Option<u32>,
    pub(crate) galileo_beidou_signal_mask: Option<u32>,
    pub(crate) gps_glonass_signal_mask: Option<u32>,
}

/// `/gnss/markpos` = BestPos + the mark fields; the header time is the mark time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarkPos {
    #[serde(flatten)]
    pub(crate) position: BestPos,
    /// `MARK1`, `MARK2`, …
    pub(crate) mark_input: String,
    /// From the same input's `/camera/mark` within 1 ms, else `null` (§1.5).
    pub mark_number: Option<u64>,
}

/// `/camera/mark`: a MARKxTIME. `gps_*` and `log_time` hold the GPS event time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraMark {
    #[serde(flatten)]
    pub time: TimeFields,
    pub header: Header,
    pub mark_input: String,
    /// Counts per input from 1 for the whole session (`exposures.csv` `mark`).
    pub mark_number: u64,
    pub receiver_week: u32,
    pub receiver_seconds: f64,
    pub clock_offset_s: f64,
    pub clock_offset_sigma_s: f64,
    pub utc_offset_s: f64,
    pub clock_status: String,
    /// NovAtel's code; OEM3 MKTB's may be negative (−20 … −1: stabilising, novatel.md §6.2).
    pub clock_status_code: i64,
    /// `mark.exposure_offset_ms` in seconds (rtklibexplorer/RTKLIB#71).
    pub exposure_offset_s: f64,
    pub exposure_gps_seconds: f64,
}

/// The tag of one pass-through chunk that holds part of a compass record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChunkTag {
    pub gps_week: Option<u32>,
    pub gps_seconds: Option<f64>,
    pub chunk_bytes: u32,
    pub record_bytes: u32,
}

/// `/attitude/record`: one compass record (or fragment) re-framed from pass-through bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttitudeRecord {
    #[serde(flatten)]
    pub time: TimeFields,
    /// `leica_dmc|hmr3000|raw`.
    pub decoder: String,
    pub source_port: String,
    pub record_number: u64,
    /// Escaped reversibly: see [`escape_record_text`].
    pub record_text: String,
    pub valid: bool,
    /// `ok`, or the fragment reason (`gap`, `too_long`, `bad_hex`, `checksum`, …).
    pub status: String,
    pub warning: bool,
    pub provisional: bool,
    pub azimuth_deg: Option<f64>,
    pub pitch_deg: Option<f64>,
    pub roll_deg: Option<f64>,
    /// Decoder-specific raw values (DMC counts and trailer; HMR3000 status letters).
    pub raw: BTreeMap<String, serde_json::Value>,
    pub last_byte_gps_seconds: Option<f64>,
    /// `anchor|fitted|back_to_back|upper_bound|after_gap`.
    pub timing: String,
    pub timing_uncertainty_s: Option<f64>,
    pub chunks: u32,
    pub first_chunk_offset: u32,
    pub chunk_tags: Vec<ChunkTag>,
}

/// `/receiver/time`: a TIME log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReceiverTime {
    #[serde(flatten)]
    pub(crate) time: TimeFields,
    pub(crate) header: Header,
    pub(crate) clock_status: String,
    pub(crate) clock_status_code: u32,
    pub(crate) clock_offset_s: f64,
    pub(crate) clock_offset_sigma_s: f64,
    pub(crate) utc_offset_s: f64,
    pub(crate) utc_year: u32,
    pub(crate) utc_month: u32,
    pub(crate) utc_day: u32,
    pub(crate) utc_hour: u32,
    pub(crate) utc_minute: u32,
    pub(crate) utc_ms: u32,
    pub(crate) utc_status: String,
    pub(crate) utc_status_code: u32,
    /// −round(utc_offset) when UTC is VALID, else `null`.
    pub(crate) leap_seconds_in_use: Option<i64>,
}

/// One RXSTATUS status group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StatusWord {
    pub(crate) group: String,
    pub(crate) status: u32,
    pub(crate) priority_mask: u32,
    pub(crate) set_mask: u32,
    pub(crate) clear_mask: u32,
}

/// `/receiver/status`: an RXSTATUS log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReceiverStatus {
    #[serde(flatten)]
    pub(crate) time: TimeFields,
    pub(crate) header: Header,
    pub(crate) error_word: u32,
    pub(crate) status_words: Vec<StatusWord>,
}

/// One VERSION component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct VersionComponent {
    #[serde(rename = "type")]
    pub(crate) kind: String,
    pub(crate) type_code: u32,
    pub(crate) model: String,
    pub(crate) psn: String,
    pub(crate) hw_version: String,
    pub(crate) sw_version: String,
    pub(crate) boot_version: String,
    pub(crate) compile_date: String,
    pub(crate) compile_time: String,
}

/// `/receiver/version`: a VERSION log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReceiverVersion {
    #[serde(flatten)]
    pub(crate) time: TimeFields,
    pub(crate) header: Header,
    pub(crate) components: Vec<VersionComponent>,
}

/// `/receiver/response`: one command attempt and its answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommandResponse {
    #[serde(flatten)]
    pub time: TimeFields,
    /// `baud_discovery|setup|reconnect|operator`.
    pub phase: String,
    pub index: u32,
    pub command: String,
    pub attempt: u32,
    pub sent_host_time_ns: u64,
    /// `ok|error|timeout|late`.
    pub outcome: String,
    pub response: Option<String>,
    pub prompt: Option<String>,
    pub latency_ms: Option<f64>,
    pub baud: u32,
}

/// `/packmap/log`: foxglove.Log (levels 1 DEBUG … 5 FATAL).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogRecord {
    pub timestamp: FoxgloveTime,
    pub level: u8,
    pub message: String,
    pub name: String,
    pub file: String,
    pub line: u32,
    #[serde(flatten)]
    pub time: TimeFields,
}

/// `/packmap/stats`: the daemon's counters every `stats_interval_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    #[serde(flatten)]
    pub time: TimeFields,
    pub uptime_s: f64,
    pub segment: String,
    pub link_up: bool,
    pub baud: u32,
    pub reconnects: u64,
    pub bytes_total: u64,
    pub bytes_interval: u64,
    pub frames_ok: u64,
    pub crc_errors: u64,
    pub unknown_bytes: u64,
    pub responses: u64,
    pub by_message: BTreeMap<String, u64>,
    pub marks: u64,
    pub attitude_hz: f64,
    pub queue_bytes: u64,
    pub queue_peak_bytes: u64,
    pub decode_suspended: bool,
    pub undecoded_bytes: u64,
    pub durable_lag_max_ms: f64,
    pub fsync_max_ms: f64,
    pub durability_overruns: u64,
    pub disk_free_bytes: u64,
    pub host_minus_gps_ms: Option<f64>,
    pub cpu_s: f64,
    pub rss_bytes: u64,
}

/// A decoded record with its topic: what the decode path hands to a sink.
#[derive(Debug, Clone, PartialEq)]
pub enum Record {
    Fix(LocationFix),
    BestPos(BestPos),
    MarkPos(MarkPos),
    CameraMark(CameraMark),
    Attitude(AttitudeRecord),
    ReceiverTime(ReceiverTime),
    ReceiverStatus(ReceiverStatus),
    ReceiverVersion(ReceiverVersion),
    Response(CommandResponse),
    Log(LogRecord),
    Stats(Stats),
    InsPva(InsPvaRecord),
    InsStdDev(InsStdDevRecord),
    MarkPva(MarkPvaRecord),
    InsPose(InsPoseRecord),
}

impl Record {
    pub fn topic(&self) -> &'static Topic {
        match self {
            Record::Fix(_) => &GNSS_FIX,
            Record::BestPos(_) => &GNSS_BESTPOS,
            Record::MarkPos(_) => &GNSS_MARKPOS,
            Record::CameraMark(_) => &CAMERA_MARK,
            Record::Attitude(_) => &ATTITUDE_RECORD,
            Record::ReceiverTime(_) => &RECEIVER_TIME,
            Record::ReceiverStatus(_) => &RECEIVER_STATUS,
            Record::ReceiverVersion(_) => &RECEIVER_VERSION,
            Record::Response(_) => &RECEIVER_RESPONSE,
            Record::Log(_) => &PACKMAP_LOG,
            Record::Stats(_) => &PACKMAP_STATS,
            Record::InsPva(_) => &INS_PVA,
            Record::InsStdDev(_) => &INS_STDEV,
            Record::MarkPva(_) => &INS_MARKPVA,
            Record::InsPose(_) => &INS_POSE,
        }
    }

    pub(crate) fn time(&self) -> &TimeFields {
        match self {
            Record::Fix(r) => &r.time,
            Record::BestPos(r) => &r.time,
            Record::MarkPos(r) => &r.position.time,
            Record::CameraMark(r) => &r.time,
            Record::Attitude(r) => &r.time,
            Record::ReceiverTime(r) => &r.time,
            Record::ReceiverStatus(r) => &r.time,
            Record::ReceiverVersion(r) => &r.time,
            Record::Response(r) => &r.time,
            Record::Log(r) => &r.time,
            Record::Stats(r) => &r.time,
            Record::InsPva(r) => &r.time,
            Record::InsStdDev(r) => &r.time,
            Record::MarkPva(r) => &r.time,
            Record::InsPose(r) => &r.time,
        }
    }

    /// The JSON payload as written to MCAP.
    pub fn to_json(&self) -> Vec<u8> {
        // Serialising these plain structs cannot fail (no maps with non-string keys, no custom
        // serialisers); fall back to an empty object rather than panic.
        let r = match self {
            Record::Fix(r) => serde_json::to_vec(r),
            Record::BestPos(r) => serde_json::to_vec(r),
            Record::MarkPos(r) => serde_json::to_vec(r),
            Record::CameraMark(r) => serde_json::to_vec(r),
            Record::Attitude(r) => serde_json::to_vec(r),
            Record::ReceiverTime(r) => serde_json::to_vec(r),
            Record::ReceiverStatus(r) => serde_json::to_vec(r),
            Record::ReceiverVersion(r) => serde_json::to_vec(r),
            Record::Response(r) => serde_json::to_vec(r),
            Record::Log(r) => serde_json::to_vec(r),
            Record::Stats(r) => serde_json::to_vec(r),
            Record::InsPva(r) => serde_json::to_vec(r),
            Record::InsStdDev(r) => serde_json::to_vec(r),
            Record::MarkPva(r) => serde_json::to_vec(r),
            Record::InsPose(r) => serde_json::to_vec(r),
        };
        r.unwrap_or_else(|_| b"{}".to_vec())
    }

    /// Marks and mark positions are flushed promptly by the recorder (§2.3 `flush_after`).
    pub(crate) fn flush_after(&self) -> bool {
        matches!(
            self,
            Record::CameraMark(_) | Record::MarkPos(_) | Record::MarkPva(_)
        )
    }
}

/// `record_text` escaping (§1.5): printable ASCII as is, `\` as `\\`, other bytes as `\xNN`.
pub fn escape_record_text(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len());
    for &b in bytes {
        match b {
            b'\\' => out.push_str("\\\\"),
            0x20..=0x7e => out.push(b as char),
            _ => out.push_str(&format!("\\x{b:02x}")),
        }
    }
    out
}

/// The inverse of [`escape_record_text`]; `None` on a malformed escape.
pub fn unescape_record_text(text: &str) -> Option<Vec<u8>> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != b'\\' {
            out.push(bytes[i]);
            i += 1;
            continue;
        }
        match bytes.get(i + 1)? {
            b'\\' => {
                out.push(b'\\');
                i += 2;
            }
            b'x' => {
                let hex = std::str::from_utf8(bytes.get(i + 2..i + 4)?).ok()?;
                out.push(u8::from_str_radix(hex, 16).ok()?);
                i += 4;
            }
            _ => return None,
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topic_ids_follow_table_order() {
        for (i, t) in TOPICS.iter().enumerate() {
            assert_eq!(usize::from(t.id), i + 1, "{}", t.topic);
            assert_eq!(t.schema.is_none(), t.id == 1);
        }
        assert_eq!(topic_by_name("/camera/mark").map(|t| t.id), Some(5));
    }

    #[test]
    fn record_text_escaping_is_reversible() {
        let raw = b"S0320FFF600145B\r\\\x00\xff";
        let text = escape_record_text(raw);
        assert_eq!(text, "S0320FFF600145B\\x0d\\\\\\x00\\xff");
        assert_eq!(unescape_record_text(&text).as_deref(), Some(&raw[..]));
        assert_eq!(unescape_record_text("\\q"), None);
        assert_eq!(unescape_record_text("\\x1"), None);
    }
}
