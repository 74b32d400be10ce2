//! Typed NovAtel messages → the MCAP records of `record.rs` (recording.md §1.3, §1.5). Stateful only
//! where the contract needs memory: mark numbers per input for the session, the leap seconds last
//! reported by the receiver, the pairing of MARKPOS with its mark, and the compass re-assembly of
//! pass-through chunks (attitude.md §1). The daemon's reader, `replay` and post-processing of raw
//! streams use this one conversion after the one decode path (`decode.rs`).

mod ins;
pub(crate) mod ins_readback;
pub(crate) mod stream;

use std::collections::{BTreeMap, VecDeque};

use packmap_drivers::attitude::config::DecoderConfig;
use packmap_drivers::attitude::config::{PortConfig, PortConfigError};
use packmap_drivers::attitude::decoder::Measurement;
use packmap_drivers::attitude::dmc::{DmcConfig, TrailerCheck};
use packmap_drivers::attitude::port::CompassPort;
use packmap_drivers::attitude::reassembly::PassFamily;
use packmap_drivers::attitude::reassembly::{Chunk, GapEvidence};
use packmap_drivers::attitude::record::CompassRecord;
use packmap_drivers::attitude::sources::{oem3_pass_log_source, pass_log_source};
use packmap_drivers::novatel::enums::{SolStatus, TimeStatus};
use packmap_drivers::novatel::header::Header as WireHeader;
use packmap_drivers::novatel::logs::bestpos::BestPos as WireBestPos;
use packmap_drivers::novatel::logs::mark::{MarkTime as WireMarkTime, mark_of_message};
use packmap_drivers::novatel::logs::rxstatus::{GROUP_NAMES, RxStatus as WireRxStatus};
use packmap_drivers::novatel::logs::version::Version as WireVersion;
use packmap_drivers::novatel::oem3::{self, Oem3MarkTime, Oem3Position, unwrap_week};
use packmap_drivers::novatel::{Body, Message};
use serde_json::{Value, json};

use crate::config::{CompassDecoder, Config, Family};
use crate::geodesy::gpstime::GPS_EPOCH_UNIX_S;

use crate::record::time::{self, TimeFields};
use crate::record::{
    AttitudeRecord, BestPos, CameraMark, ChunkTag, FoxgloveTime, Header, InsPvaRecord, LocationFix,
    MarkPos, MarkPvaRecord, ReceiverStatus, ReceiverTime, ReceiverVersion, Record, StatusWord,
    VersionComponent,
};

/// What the conversion needs from the configuration.
#[derive(Debug, Clone)]
pub struct RecordsConfig {
    /// `mark.exposure_offset_ms`, in seconds (recording.md §1.5 `/camera/mark`).
    pub(crate) exposure_offset_s: f64,
    /// The compass port (`compass.port`) and its decoder; `None` when no compass is configured.
    pub(crate) compass: Option<(String, PortConfig)>,
    /// The full GPS week near which OEM3 weeks (modulo 1024) are unwrapped (`receiver.gps_week_era`);
    /// `None`: the week of the host time the block was received at, or of the host clock for files,
    /// whose blocks carry no receive time (recording.md §1.3, novatel.md §6.1).
    pub(crate) gps_week_era: Option<u32>,
    /// The SPAN offsets the set-up sends (`receiver.ins`), checked against each INSCONFIG.
    pub(crate) ins_expected: Option<ins_readback::InsExpected>,
}

impl Default for RecordsConfig {
    fn default() -> Self {
        RecordsConfig {
            exposure_offset_s: 0.0,
            compass: Some((
                "COM2".to_string(),
                PortConfig::leica_dmc(Default::default()),
            )),
            gps_week_era: None,
            ins_expected: None,
        }
    }
}

/// The receiver's time, as the last valid frame reported it.
#[derive(Debug, Clone, Copy)]
struct LastMark {
    input: &'static str,
    number: u64,
    week: u32,
    seconds: f64,
}

pub struct RecordBuilder {
    config: RecordsConfig,
    compass: Option<CompassPort>,
    marks: BTreeMap<&'static str, u64>,
    last_marks: Vec<LastMark>,
    /// From TIME (UTC VALID) or MARKTIME; `None` until the receiver said.
    leap_s: Option<i64>,
    /// Host receive time of the recent pass-through chunks, by their tag: a compass record's
    /// `host_time_ns` is that of the block that completed it (§1.3), though the anchored timing
    /// releases it later.
    chunk_hosts: VecDeque<(u32, f64, u64)>,
}

/// Chunks remembered for host times: more than the timing fit holds back (±2 s at 6 chunks/s).
const CHUNK_HOSTS: usize = 256;

fn mark_name(id: u16) -> &'static str {
    mark_of_message(id)
        .and_then(|m| m.name())
        .unwrap_or("MARK1")
}

impl RecordBuilder {
    pub fn new(config: RecordsConfig) -> Result<RecordBuilder, PortConfigError> {
        let compass = match &config.compass {
            Some((name, port)) => Some(CompassPort::new(name, port)?),
            None => None,
        };
        Ok(RecordBuilder {
            config,
            compass,
            marks: BTreeMap::new(),
            last_marks: Vec::new(),
            leap_s: None,
            chunk_hosts: VecDeque::new(),
        })
    }

    /// Leap seconds for the §1.3 conversion: the receiver's, else the built-in table for `week`.
    pub(crate) fn leap_seconds(&self, week: u32, seconds: f64) -> i64 {
        self.leap_s
            .unwrap_or_else(|| crate::geodesy::gpstime::builtin_leap_seconds(week, seconds))
    }

    /// Whether the receiver has reported the leap seconds (else the table is in use: the caller warns).
    pub(crate) fn leap_seconds_known(&self) -> bool {
        self.leap_s.is_some()
    }

    /// The MCAP `log_time` of a record (§1.3).
    pub(crate) fn log_time_ns(&self, record: &Record) -> u64 {
        let t = record.time();
        let leap = self.leap_seconds(t.gps_week.unwrap_or(0), t.gps_seconds.unwrap_or(0.0));
        t.log_time_ns(leap)
    }

    /// The records of one decoded message that arrived in the block received at `host_time_ns`.
    pub fn push(&mut self, message: &Message<'_>, host_time_ns: u64, out: &mut Vec<Record>) {
        let header = record_header(message);
        let time_fields = self.header_time(message, host_time_ns);
        let id = message.message_id().unwrap_or(0);
        match &message.body {
            Body::BestPos(b) => {
                let Some(header) = header else { return };
                let rec = bestpos(time_fields, header, b);
                if b.solution_status == SolStatus::SOL_COMPUTED {
                    out.push(Record::Fix(self.fix(&rec)));
                }
                out.push(Record::BestPos(rec));
            }
            Body::MarkPos(b) => {
                let Some(header) = header else { return };
                let input = mark_name(id as u16);
                let rec = bestpos(time_fields, header, b);
                let number = self.pair_mark(input, rec.time.gps_week, rec.time.gps_seconds);
                out.push(Record::MarkPos(MarkPos {
                    position: rec,
                    mark_input: input.to_string(),
                    mark_number: number,
                }));
            }
            Body::MarkTime(m) => {
                let Some(header) = header else { return };
                let input = mark_name(id as u16);
                let reading = MarkReading::of_marktime(m, message.time_status());
                let mark = self.camera_mark(&reading, input, header, host_time_ns);
                out.push(Record::CameraMark(mark));
            }
            // The MiLLennium has one mark input (novatel.md §6.2).
            Body::Oem3MarkTime(m) => {
                let Some(header) = header else { return };
                let week = unwrap_week(m.week.max(0) as u32, self.week_era(host_time_ns));
                let reading = MarkReading::of_mktb(m, week);
                let mark = self.camera_mark(&reading, "MARK1", header, host_time_ns);
                out.push(Record::CameraMark(mark));
            }
            // POSB only: MKPB's layout is inferred, so it stays raw (novatel.md §8).
            Body::Oem3Position(p) if id == oem3::POSB => {
                let Some(header) = header else { return };
                let rec = oem3_bestpos(time_fields, header, p);
                if p.solution_status == 0 {
                    out.push(Record::Fix(self.fix(&rec)));
                }
                out.push(Record::BestPos(rec));
            }
            Body::Time(b) => {
                let Some(header) = header else { return };
                if let Some(leap) = b.leap_seconds() {
                    self.leap_s = Some(i64::from(leap));
                }
                out.push(Record::ReceiverTime(ReceiverTime {
                    time: time_fields,
                    header,
                    clock_status: b.clock_status.to_string(),
                    clock_status_code: b.clock_status.0,
                    clock_offset_s: b.clock_offset_s,
                    clock_offset_sigma_s: b.clock_offset_sigma_s,
                    utc_offset_s: b.utc_offset_s,
                    utc_year: b.utc_year,
                    utc_month: u32::from(b.utc_month),
                    utc_day: u32::from(b.utc_day),
                    utc_hour: u32::from(b.utc_hour),
                    utc_minute: u32::from(b.utc_minute),
                    utc_ms: b.utc_ms,
                    utc_status: b.utc_status.to_string(),
                    utc_status_code: b.utc_status.0,
                    leap_seconds_in_use: b.leap_seconds().map(i64::from),
                }));
            }
            Body::RxStatus(b) => {
                let Some(header) = header else { return };
                out.push(Record::ReceiverStatus(receiver_status(
                    time_fields,
                    header,
                    b,
                )));
            }
            Body::Version(b) => {
                let Some(header) = header else { return };
                out.push(Record::ReceiverVersion(receiver_version(
                    time_fields,
                    header,
                    b,
                )));
            }
            Body::InsPva(p) => {
                let Some(header) = header else { return };
                // The solution epoch is the body's (equal to the header's on every real INSPVAS).
                let time = self.body_time(message, p.week, p.seconds, host_time_ns);
                self.push_pva(ins::pva_record(time, header, p), out);
            }
            Body::InsPvax(x) => {
                let Some(header) = header else { return };
                self.push_pva(ins::pvax_record(time_fields, header, x), out);
            }
            Body::InsStdDev(s) => {
                let Some(header) = header else { return };
                out.push(Record::InsStdDev(ins::stdev_record(time_fields, header, s)));
            }
            Body::MarkPva(p) => {
                let Some(header) = header else { return };
                let input = mark_name(id as u16);
                let time = self.body_time(message, p.week, p.seconds, host_time_ns);
                let number = self.pair_mark(input, time.gps_week, time.gps_seconds);
                out.push(Record::MarkPva(MarkPvaRecord {
                    time,
                    header,
                    mark_input: input.to_string(),
                    mark_number: number,
                    solution: ins::solution_of_pva(p),
                }));
            }
            Body::InsConfig(c) => {
                if let Some(want) = &self.config.ins_expected {
                    for message in ins_readback::mismatches(c, want) {
                        out.push(Record::Log(warning(message, &time_fields)));
                    }
                }
            }
            Body::PassCom(_) | Body::PassThrough(_) | Body::Oem3PassThrough(_) => {
                self.pass_through(message, host_time_ns, out);
            }
            _ => {}
        }
    }

    /// A camera mark from MARKTIME or MKTB: numbered per input for the session, its GPS event time
    /// normalised into the week and remembered for MARKPOS pairing; a valid clock gives the leap
    /// seconds until the receiver reports them.
    fn camera_mark(
        &mut self,
        e: &MarkReading,
        input: &'static str,
        header: Header,
        host_time_ns: u64,
    ) -> CameraMark {
        let number = {
            let n = self.marks.entry(input).or_insert(0);
            *n += 1;
            *n
        };
        // GPS event time = receiver seconds − clock offset, normalised into the week (§1.5).
        let mut week = e.week;
        let mut seconds = e.seconds - e.clock_offset_s;
        if seconds < 0.0 && week > 0 {
            seconds += 604_800.0;
            week -= 1;
        } else if seconds >= 604_800.0 {
            seconds -= 604_800.0;
            week += 1;
        }
        if e.clock_valid && self.leap_s.is_none() {
            self.leap_s = Some(crate::geodesy::gpstime::leap_seconds_from_utc_offset(
                e.utc_offset_s,
            ));
        }
        let t = TimeFields::receiver(
            week,
            seconds,
            &e.time_status,
            e.time_status_code,
            host_time_ns,
        );
        self.last_marks.push(LastMark {
            input,
            number,
            week,
            seconds,
        });
        if self.last_marks.len() > 16 {
            self.last_marks.remove(0);
        }
        CameraMark {
            time: t,
            header,
            mark_input: input.to_string(),
            mark_number: number,
            receiver_week: e.week,
            receiver_seconds: e.seconds,
            clock_offset_s: e.clock_offset_s,
            clock_offset_sigma_s: e.clock_offset_sigma_s,
            utc_offset_s: e.utc_offset_s,
            clock_status: e.clock_status.clone(),
            clock_status_code: e.clock_status_code,
            exposure_offset_s: self.config.exposure_offset_s,
            exposure_gps_seconds: seconds + self.config.exposure_offset_s,
        }
    }

    /// The full GPS week near which OEM3 weeks are unwrapped for a block received at `host_time_ns`.
    fn week_era(&self, host_time_ns: u64) -> u32 {
        if let Some(week) = self.config.gps_week_era {
            return week;
        }
        let host = if host_time_ns > 0 {
            host_time_ns
        } else {
            crate::record::clock::now_unix_ns()
        };
        let gps_s = (host / 1_000_000_000).saturating_sub(GPS_EPOCH_UNIX_S as u64);
        (gps_s / 604_800) as u32
    }

    /// GPS week and seconds of a message; OEM3 weeks (modulo 1024) unwrapped (novatel.md §6.1).
    fn gps_time(&self, message: &Message<'_>, host_time_ns: u64) -> Option<(u32, f64)> {
        let (week, seconds) = message.gps_time()?;
        Some(match message.header {
            WireHeader::Oem3(_) => (unwrap_week(week, self.week_era(host_time_ns)), seconds),
            _ => (week, seconds),
        })
    }

    /// §1.3 fields from the header time (OEM3: the body time, status UNREPORTED).
    fn header_time(&self, message: &Message<'_>, host_time_ns: u64) -> TimeFields {
        match (self.gps_time(message, host_time_ns), message.time_status()) {
            (Some((week, seconds)), Some(status)) => TimeFields::receiver(
                week,
                seconds,
                &status.to_string(),
                Some(u32::from(status.0)),
                host_time_ns,
            ),
            (Some((week, seconds)), None) => {
                TimeFields::receiver(week, seconds, time::STATUS_UNREPORTED, None, host_time_ns)
            }
            _ => TimeFields::host(host_time_ns),
        }
    }

    /// §1.3 fields at a body time (INSPVA, MARKxPVA) with the header's time status.
    fn body_time(
        &self,
        message: &Message<'_>,
        week: u32,
        seconds: f64,
        host_time_ns: u64,
    ) -> TimeFields {
        match message.time_status() {
            Some(status) => TimeFields::receiver(
                week,
                seconds,
                &status.to_string(),
                Some(u32::from(status.0)),
                host_time_ns,
            ),
            None => {
                TimeFields::receiver(week, seconds, time::STATUS_UNREPORTED, None, host_time_ns)
            }
        }
    }

    /// An INS solution record and its Foxglove pose.
    fn push_pva(&self, pva: InsPvaRecord, out: &mut Vec<Record>) {
        let record = Record::InsPva(pva);
        let log_time = self.log_time_ns(&record);
        let pose = match &record {
            Record::InsPva(pva) => Some(Record::InsPose(ins::pose_record(pva, log_time))),
            _ => None,
        };
        out.push(record);
        out.extend(pose);
    }

    /// MARKPOS takes the number of the same input's mark within 1 ms (§1.5), else none.
    fn pair_mark(&self, input: &str, week: Option<u32>, seconds: Option<f64>) -> Option<u64> {
        let (week, seconds) = (week?, seconds?);
        self.last_marks
            .iter()
            .rev()
            .find(|m| {
                m.input == input && m.week == week && (m.seconds - seconds).abs() <= 0.001 + 1e-9
            })
            .map(|m| m.number)
    }

    fn fix(&self, b: &BestPos) -> LocationFix {
        let log_time = self.log_time_ns(&Record::BestPos(b.clone()));
        LocationFix {
            timestamp: FoxgloveTime::from_unix_ns(log_time),
            frame_id: "gnss_antenna".to_string(),
            latitude: b.latitude_deg,
            longitude: b.longitude_deg,
            altitude: b.height_msl_m + b.undulation_m,
            // Diagonal ENU (type 2): east = longitude σ, north = latitude σ, up = height σ.
            position_covariance: [
                b.longitude_sigma_m.powi(2),
                0.0,
                0.0,
                0.0,
                b.latitude_sigma_m.powi(2),
                0.0,
                0.0,
                0.0,
                b.height_sigma_m.powi(2),
            ],
            position_covariance_type: 2,
            time: b.time.clone(),
            position_type: b.position_type.clone(),
            solution_status: b.solution_status.clone(),
        }
    }

    fn pass_through(&mut self, message: &Message<'_>, host_time_ns: u64, out: &mut Vec<Record>) {
        let time = self.gps_time(message, host_time_ns);
        let Some(port) = self.compass.as_mut() else {
            return;
        };
        let source = match message.header {
            WireHeader::Oem3(h) => oem3_pass_log_source(h.message_id),
            _ => match &message.body {
                Body::PassThrough(p) => p.source.name(),
                _ => message
                    .message_id()
                    .and_then(|id| u16::try_from(id).ok())
                    .and_then(pass_log_source),
            },
        };
        if source != Some(port.name()) {
            return;
        }
        let Some(data) = message.pass_data() else {
            return;
        };
        let Some((week, seconds)) = time else {
            return;
        };
        let chunk = Chunk {
            week,
            seconds,
            time_status: message.time_status().map(|s| s.0),
            data,
        };
        if self.chunk_hosts.len() == CHUNK_HOSTS {
            self.chunk_hosts.pop_front();
        }
        self.chunk_hosts.push_back((week, seconds, host_time_ns));
        let records = port.push_chunk(chunk);
        let hosts = &self.chunk_hosts;
        out.extend(records.into_iter().map(|r| {
            let host = completing_host(hosts, &r).unwrap_or(host_time_ns);
            Record::Attitude(attitude_record(&r, host))
        }));
    }

    /// A link loss or framer reset: the compass partial frame is cut, never joined across (attitude.md §1.4).
    pub(crate) fn link_lost(&mut self, host_time_ns: u64, out: &mut Vec<Record>) {
        if let Some(port) = self.compass.as_mut() {
            let records = port.report_gap(GapEvidence::NewSegment);
            out.extend(records.into_iter().map(|r| {
                let host = completing_host(&self.chunk_hosts, &r).unwrap_or(host_time_ns);
                Record::Attitude(attitude_record(&r, host))
            }));
        }
    }

    /// End of input: held-back compass records are released.
    pub(crate) fn finish(&mut self, host_time_ns: u64, out: &mut Vec<Record>) {
        if let Some(port) = self.compass.as_mut() {
            let records = port.finish();
            out.extend(records.into_iter().map(|r| {
                let host = completing_host(&self.chunk_hosts, &r).unwrap_or(host_time_ns);
                Record::Attitude(attitude_record(&r, host))
            }));
        }
    }
}

/// A WARN (level 3) on `/packmap/log` at the time of the log that raised it.
fn warning(message: String, time: &TimeFields) -> crate::record::LogRecord {
    crate::record::LogRecord {
        timestamp: FoxgloveTime::from_unix_ns(time.host_time_ns),
        level: 3,
        message,
        name: module_path!().to_string(),
        file: file!().to_string(),
        line: line!(),
        time: time.clone(),
    }
}

/// The RXSTATUS log as a record: the error word and each status group by its name.
fn receiver_status(time: TimeFields, header: Header, b: &WireRxStatus) -> ReceiverStatus {
    ReceiverStatus {
        time,
        header,
        error_word: b.error_word,
        status_words: b
            .groups
            .iter()
            .enumerate()
            .map(|(i, g)| StatusWord {
                group: GROUP_NAMES
                    .get(i)
                    .map_or_else(|| format!("group{i}"), |s| (*s).to_string()),
                status: g.status,
                priority_mask: g.priority_mask,
                set_mask: g.set_mask,
                clear_mask: g.clear_mask,
            })
            .collect(),
    }
}

/// The VERSION log as a record: one entry per hardware or software component.
fn receiver_version(time: TimeFields, header: Header, b: &WireVersion) -> ReceiverVersion {
    ReceiverVersion {
        time,
        header,
        components: b
            .components
            .iter()
            .map(|c| VersionComponent {
                kind: c.component_type.to_string(),
                type_code: c.component_type.0,
                model: c.model.to_string(),
                psn: c.psn.to_string(),
                hw_version: c.hw_version.to_string(),
                sw_version: c.sw_version.to_string(),
                boot_version: c.boot_version.to_string(),
                compile_date: c.compile_date.to_string(),
                compile_time: c.compile_time.to_string(),
            })
            .collect(),
    }
}

/// The §1.5 `header` of a binary or ASCII log (OEM3 logs carry ID and format only).
fn record_header(message: &Message<'_>) -> Option<Header> {
    let name = message.display_name().to_string();
    match &message.header {
        WireHeader::Binary(_) | WireHeader::Ascii(_) => {
            let h = message.header.long()?;
            Some(Header {
                message: name,
                message_id: u32::from(h.message_id),
                format: message.header.format_name().to_string(),
                port: h.port.to_string(),
                sequence: Some(u32::from(h.sequence)),
                idle_time_pct: Some(h.idle_time_pct()),
                receiver_status: Some(h.receiver_status),
                sw_version: Some(u32::from(h.sw_version)),
            })
        }
        WireHeader::Oem3(h) => Some(Header {
            message: name,
            message_id: h.message_id,
            format: "oem3".to_string(),
            port: "COM1".to_string(),
            sequence: None,
            idle_time_pct: None,
            receiver_status: None,
            sw_version: None,
        }),
        // The short header (SPAN logs, novatel.md §1.6) carries no port, sequence, idle or status.
        WireHeader::ShortBinary(h) => Some(Header {
            message: name,
            message_id: u32::from(h.message_id),
            format: "short_binary".to_string(),
            port: time::STATUS_UNREPORTED.to_string(),
            sequence: None,
            idle_time_pct: None,
            receiver_status: None,
            sw_version: None,
        }),
        _ => None,
    }
}

/// What a mark log says, whatever its family.
struct MarkReading {
    /// Full GPS week (OEM3: unwrapped).
    week: u32,
    seconds: f64,
    clock_offset_s: f64,
    clock_offset_sigma_s: f64,
    utc_offset_s: f64,
    clock_status: String,
    clock_status_code: i64,
    clock_valid: bool,
    time_status: String,
    time_status_code: Option<u32>,
}

impl MarkReading {
    fn of_marktime(m: &WireMarkTime, status: Option<TimeStatus>) -> MarkReading {
        let status = status.unwrap_or(TimeStatus::UNKNOWN);
        MarkReading {
            week: m.week.max(0) as u32,
            seconds: m.seconds,
            clock_offset_s: m.clock_offset_s,
            clock_offset_sigma_s: m.clock_offset_sigma_s,
            utc_offset_s: m.utc_offset_s,
            clock_status: m.clock_status.to_string(),
            clock_status_code: i64::from(m.clock_status.0),
            clock_valid: m.clock_status.0 == 0,
            time_status: status.to_string(),
            time_status_code: Some(u32::from(status.0)),
        }
    }

    /// MKTB: clock-model status 0 valid, −20 … −1 stabilising (novatel.md §6.2); no time status.
    fn of_mktb(m: &Oem3MarkTime, week: u32) -> MarkReading {
        MarkReading {
            week,
            seconds: m.seconds,
            clock_offset_s: m.clock_offset_s,
            clock_offset_sigma_s: m.clock_offset_sigma_s,
            utc_offset_s: m.utc_offset_s,
            clock_status: match m.clock_status {
                0 => "VALID".to_string(),
                -20..=-1 => "STABILISING".to_string(),
                other => format!("UNKNOWN({other})"),
            },
            clock_status_code: i64::from(m.clock_status),
            clock_valid: m.clock_status == 0,
            time_status: time::STATUS_UNREPORTED.to_string(),
            time_status_code: None,
        }
    }
}

/// POSB as `/gnss/bestpos`: the fields OEM3 lacks are `null` (recording.md §1.5). The MiLLennium's
/// height is above the geoid, like BESTPOS's; its solution status 0 is "solution computed" and is
/// named so, other codes by number.
fn oem3_bestpos(time: TimeFields, header: Header, p: &Oem3Position) -> BestPos {
    BestPos {
        time,
        header,
        solution_status: if p.solution_status == 0 {
            "SOL_COMPUTED".to_string()
        } else {
            format!("OEM3_{}", p.solution_status)
        },
        solution_status_code: p.solution_status.max(0) as u32,
        position_type: "UNREPORTED".to_string(),
        position_type_code: 0,
        latitude_deg: p.latitude_deg,
        longitude_deg: p.longitude_deg,
        height_msl_m: p.height_m,
        undulation_m: p.undulation_m,
        datum_id: p.datum.max(0) as u32,
        latitude_sigma_m: p.latitude_sigma_m,
        longitude_sigma_m: p.longitude_sigma_m,
        height_sigma_m: p.height_sigma_m,
        base_station_id: None,
        differential_age_s: None,
        solution_age_s: None,
        sats_tracked: None,
        sats_in_solution: None,
        sats_l1_in_solution: None,
        sats_multi_in_solution: None,
        extended_solution_status: None,
        galileo_beidou_signal_mask: None,
        gps_glonass_signal_mask: None,
    }
}

fn bestpos(time: TimeFields, header: Header, b: &WireBestPos) -> BestPos {
    BestPos {
        time,
        header,
        solution_status: b.solution_status.to_string(),
        solution_status_code: b.solution_status.0,
        position_type: b.position_type.to_string(),
        position_type_code: b.position_type.0,
        latitude_deg: b.latitude_deg,
        longitude_deg: b.longitude_deg,
        height_msl_m: b.height_msl_m,
        undulation_m: f64::from(b.undulation_m),
        datum_id: b.datum.0,
        latitude_sigma_m: f64::from(b.latitude_sigma_m),
        longitude_sigma_m: f64::from(b.longitude_sigma_m),
        height_sigma_m: f64::from(b.height_sigma_m),
        base_station_id: Some(b.base_station_id.to_string()),
        differential_age_s: Some(f64::from(b.differential_age_s)),
        solution_age_s: Some(f64::from(b.solution_age_s)),
        sats_tracked: Some(u32::from(b.sats_tracked)),
        sats_in_solution: Some(u32::from(b.sats_in_solution)),
        sats_l1_in_solution: Some(u32::from(b.sats_l1_in_solution)),
        sats_multi_in_solution: Some(u32::from(b.sats_multi_in_solution)),
        extended_solution_status: Some(u32::from(b.extended_solution_status)),
        galileo_beidou_signal_mask: Some(u32::from(b.galileo_beidou_signal_mask)),
        gps_glonass_signal_mask: Some(u32::from(b.gps_glonass_signal_mask)),
    }
}

/// Host time of the chunk that holds a record's last byte (its last chunk tag).
fn completing_host(hosts: &VecDeque<(u32, f64, u64)>, r: &CompassRecord) -> Option<u64> {
    let tag = r.chunk_tags.last()?;
    hosts
        .iter()
        .rev()
        .find(|(w, s, _)| *w == tag.gps_week && (s - tag.gps_seconds).abs() < 1e-6)
        .map(|(_, _, h)| *h)
}

/// `/attitude/record` from the drivers' compass record (attitude.md §1.3).
pub(crate) fn attitude_record(r: &CompassRecord, host_time_ns: u64) -> AttitudeRecord {
    let first = r.first_byte_time();
    let time = if r.timed {
        let code = r.time_status.map(u32::from);
        let status = r
            .time_status
            .map_or(time::STATUS_UNREPORTED.to_string(), |s| {
                TimeStatus(s).to_string()
            });
        TimeFields::receiver(first.week, first.seconds, &status, code, host_time_ns)
    } else {
        TimeFields::host(host_time_ns)
    };
    let mut raw = BTreeMap::new();
    if let Ok(d) = &r.result {
        match &d.measurement {
            Measurement::DmcAngles(a) => {
                raw.insert("azimuth_counts".to_string(), json!(a.azimuth_counts));
                raw.insert("elevation_counts".to_string(), json!(a.elevation_counts));
                raw.insert("bank_counts".to_string(), json!(a.bank_counts));
                raw.insert(
                    "trailer".to_string(),
                    json!(String::from_utf8_lossy(&a.trailer)),
                );
            }
            other => {
                raw.insert(
                    "measurement".to_string(),
                    Value::String(format!("{other:?}")),
                );
            }
        }
    }
    AttitudeRecord {
        time,
        decoder: r.decoder.to_string(),
        source_port: r.source_port.clone(),
        record_number: r.record_number,
        record_text: r.record_text(),
        valid: r.valid(),
        status: r.status().to_string(),
        warning: r.warning(),
        provisional: r.provisional(),
        azimuth_deg: r.azimuth_deg(),
        pitch_deg: r.pitch_deg(),
        roll_deg: r.roll_deg(),
        raw,
        last_byte_gps_seconds: r.timed.then(|| r.last_byte_time().seconds),
        timing: r.estimator().name().to_string(),
        timing_uncertainty_s: Some(r.timing.uncertainty_s),
        chunks: r.chunks() as u32,
        first_chunk_offset: r.first_chunk_offset as u32,
        chunk_tags: r
            .chunk_tags
            .iter()
            .map(|c| ChunkTag {
                gps_week: Some(c.gps_week),
                gps_seconds: Some(c.gps_seconds),
                chunk_bytes: c.chunk_bytes as u32,
                record_bytes: c.record_bytes as u32,
            })
            .collect(),
    }
}

/// The conversion settings of a configuration (recording.md §3.1 keys `mark`, `compass`, `attitude`).
pub fn records_config(config: &Config) -> RecordsConfig {
    let family = if config.receiver.family == Family::Oem3 {
        PassFamily::Oem3
    } else {
        PassFamily::Oem4Plus
    };
    let compass = match (config.compass.enabled, config.compass.decoder) {
        (false, _) | (_, CompassDecoder::Raw) => None,
        (true, CompassDecoder::LeicaDmc) => {
            let mut port = PortConfig::leica_dmc(family);
            port.decoder = DecoderConfig::LeicaDmc(DmcConfig {
                counts_per_rev: config.compass.dmc_counts_per_rev,
                trailer_check: match config.attitude.trailer_check {
                    crate::config::TrailerCheck::Sum8 => TrailerCheck::Sum8,
                    _ => TrailerCheck::Off,
                },
                ..DmcConfig::default()
            });
            port.reassembly.line.baud = config.compass.baud;
            Some((config.compass.port.clone(), port))
        }
        (true, CompassDecoder::Hmr3000) => Some((
            config.compass.port.clone(),
            PortConfig::hmr3000(family, config.compass.baud),
        )),
    };
    RecordsConfig {
        exposure_offset_s: config.mark.exposure_offset_ms / 1000.0,
        compass,
        // Validated at load: "auto" or a week number.
        gps_week_era: config.receiver.gps_week_era.parse().ok(),
        ins_expected: config.receiver.ins.then_some(ins_readback::InsExpected {
            antenna_lever_arm_m: config.ins.antenna_lever_arm_m,
            vehicle_rotation_deg: config.ins.vehicle_rotation_deg,
        }),
    }
}
