//! Sessions → time series (postprocess.md §1.1): segments in number order, unfinished `*.mcap.part`
//! included, read by the streaming reader that skips the end magic and stops cleanly at a truncated
//! record; decoded records through the `record.rs` types, ordered by GPS time, duplicates dropped by
//! (channel, sequence).

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::geodesy::gpstime::GpsTime;
use crate::record::session_ins::InsSeries;
use crate::record::{
    self, BestPos, CameraMark, InsPvaRecord, InsStdDevRecord, MarkPos, MarkPvaRecord, ReceiverTime,
};

/// A session that cannot be read; each message names the file.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("{path}: {message}")]
    InFile { path: String, message: String },
    // The I/O error is part of the message and not a `#[source]`, so that `{:#}` at the CLI does not
    // print it twice.
    #[error("{path}: cannot read: {error}")]
    Read { path: String, error: std::io::Error },
}

impl SessionError {
    fn in_file(path: &Path, message: impl Into<String>) -> Self {
        SessionError::InFile {
            path: path.display().to_string(),
            message: message.into(),
        }
    }

    fn read(path: &Path, error: std::io::Error) -> Self {
        SessionError::Read {
            path: path.display().to_string(),
            error,
        }
    }
}

type Result<T, E = SessionError> = std::result::Result<T, E>;

/// One message of a segment, as the streaming reader yields it.
pub(crate) struct SegmentMessage<'a> {
    pub(crate) topic: &'a str,
    pub(crate) channel_id: u16,
    pub(crate) sequence: u32,
    pub(crate) log_time: u64,
    pub(crate) data: &'a [u8],
}

/// How reading one segment ended (postprocess.md §1.1 "Per segment the report gives …").
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentReport {
    pub(crate) path: PathBuf,
    pub messages: u64,
    /// Why the reader stopped early: a truncated record, a bad chunk. `None` for a clean end.
    pub truncated: Option<String>,
    pub(crate) first: Option<GpsTime>,
    pub(crate) last: Option<GpsTime>,
}

/// The segments a session argument names: a segment file as is, a directory as all its `NNNN.mcap` and
/// `NNNN.mcap.part` in number order (cli.md "SESSION"). Raw `.gps` streams are returned as they are.
pub fn expand_session_paths(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let entries = std::fs::read_dir(input).map_err(|e| SessionError::read(input, e))?;
            let mut segments: Vec<(u64, PathBuf)> = Vec::new();
            for entry in entries {
                let path = entry.map_err(|e| SessionError::read(input, e))?.path();
                let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
                    continue;
                };
                let stem = name
                    .strip_suffix(".mcap.part")
                    .or_else(|| name.strip_suffix(".mcap"));
                if let Some(number) = stem.and_then(|s| s.parse::<u64>().ok()) {
                    segments.push((number, path));
                }
            }
            if segments.is_empty() {
                return Err(SessionError::in_file(input, no_segments_hint(input)));
            }
            segments.sort();
            out.extend(segments.into_iter().map(|(_, p)| p));
        } else if input.exists() {
            out.push(input.clone());
        } else {
            return Err(SessionError::in_file(
                input,
                "no such session file or directory",
            ));
        }
    }
    Ok(out)
}

/// Why a folder without segments is not a session, with the sessions to name when it is the
/// recorder's state folder (it holds `sessions/<ID>/`) or its `sessions/` folder.
fn no_segments_hint(input: &Path) -> String {
    let plain = "no segments (NNNN.mcap or NNNN.mcap.part) in this session directory".to_string();
    let sessions_dir = if input.join("sessions").is_dir() {
        input.join("sessions")
    } else {
        input.to_path_buf()
    };
    let Ok(entries) = std::fs::read_dir(&sessions_dir) else {
        return plain;
    };
    let mut ids: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .filter_map(|e| e.file_name().to_str().map(str::to_string))
        .collect();
    if ids.is_empty() {
        return plain;
    }
    ids.sort();
    let shown: Vec<String> = ids
        .iter()
        .rev()
        .take(3)
        .map(|id| sessions_dir.join(id).display().to_string())
        .collect();
    format!(
        "{plain}; name a session in it, {}/<ID> ({} there, the latest: {})",
        sessions_dir.display(),
        ids.len(),
        shown.join(", ")
    )
}

/// Stream every message of one segment in file order. The end magic is not required, so finished and
/// unfinished segments read alike; the first read error ends the segment and is returned as the
/// truncation reason (the `packmap recover` rule: keep everything before the cut).
pub(crate) fn for_each_message<E, F>(path: &Path, mut visit: F) -> Result<Option<String>, E>
where
    E: From<SessionError>,
    F: FnMut(SegmentMessage<'_>) -> Result<(), E>,
{
    let bytes = crate::input::read(path).map_err(|e| SessionError::read(path, e))?;
    super::framing::for_each_message(&bytes, |m| {
        visit(SegmentMessage {
            topic: &m.channel.topic,
            channel_id: m.channel.id,
            sequence: m.sequence,
            log_time: m.log_time,
            data: &m.data,
        })
    })
}

/// One compass record reduced to what post-processing uses: a projection of
/// [`record::AttitudeRecord`] (same field names; a test holds the two together). Full records with
/// their strings, maps and chunk tags cost several µs each to decode, and an 8-hour session at 30 Hz
/// has 864 000 of them.
#[derive(Debug, Clone, Deserialize)]
struct AttitudeProjection {
    gps_week: Option<u32>,
    gps_seconds: Option<f64>,
    time_status: String,
    time_status_code: Option<u32>,
    valid: bool,
    warning: bool,
    azimuth_deg: Option<f64>,
    pitch_deg: Option<f64>,
    roll_deg: Option<f64>,
    #[serde(default)]
    raw: RawProjection,
}

/// The raw-mode fields of the DMC field table (attitude.md §2.1), when the record has them.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
struct RawProjection {
    ax: Option<f64>,
    ay: Option<f64>,
    az: Option<f64>,
    bx: Option<f64>,
    by: Option<f64>,
    bz: Option<f64>,
    t: Option<f64>,
}

/// A timed compass record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompassSample {
    /// First-byte time (recording.md §1.5), before `sensor_latency_s`.
    pub(crate) t: GpsTime,
    pub(crate) valid: bool,
    pub(crate) warning: bool,
    /// Device angles (attitude.md §2.4): magnetic azimuth, elevation, bank, degrees.
    pub(crate) azimuth_deg: Option<f64>,
    pub(crate) elevation_deg: Option<f64>,
    pub(crate) bank_deg: Option<f64>,
    /// Raw-mode accelerometers (g, device axes) and magnetometers (nT), attitude.md §2.1.
    pub(crate) accel_g: Option<[f64; 3]>,
    pub(crate) mag_nt: Option<[f64; 3]>,
    pub(crate) temperature_c: Option<f64>,
}

/// What to decode besides marks and compass records (the big topics are skipped when not needed).
#[derive(Debug, Clone, Copy, Default)]
pub struct ReadOptions {
    pub(crate) bestpos: bool,
    pub(crate) markpos: bool,
    /// The SPAN topics (`/ins/pva`, `/ins/stdev`, `/ins/markpva`), for `[attitude] source = "ins"`.
    pub(crate) ins: bool,
}

/// A session as time series, each sorted by GPS time.
#[derive(Debug, Default)]
pub struct Session {
    pub segments: Vec<SegmentReport>,
    pub marks: Vec<CameraMark>,
    pub compass: Vec<CompassSample>,
    /// The first compass record of the session, valid or not: t_power_on of the warm-up rule
    /// (attitude.md §4.4).
    pub(crate) first_compass: Option<GpsTime>,
    pub(crate) bestpos: Vec<BestPos>,
    pub(crate) markpos: Vec<MarkPos>,
    pub(crate) receiver_times: Vec<ReceiverTime>,
    pub(crate) ins: InsSeries,
    pub duplicates: u64,
    /// Compass records without a receiver time (cannot be placed on the GPS time line).
    pub(crate) untimed_compass: u64,
}

fn parse_json<'a, T: Deserialize<'a>>(path: &Path, m: &SegmentMessage<'a>) -> Result<T> {
    serde_json::from_slice(m.data).map_err(|e| {
        SessionError::in_file(
            path,
            format!(
                "{} message {} (channel {}): not a valid record: {e}",
                m.topic, m.sequence, m.channel_id
            ),
        )
    })
}

fn gps(week: Option<u32>, seconds: Option<f64>) -> Option<GpsTime> {
    GpsTime::from_week_seconds(week?, seconds?)
}

/// The GPS time of a record when its receiver time is valid (recording.md §1.3: COARSE or better, or
/// UNREPORTED with a week other than 0); records timed before the receiver knew the time are not
/// placed on the GPS time line.
fn valid_gps(t: &record::TimeFields) -> Option<GpsTime> {
    if t.receiver_time_valid() {
        gps(t.gps_week, t.gps_seconds)
    } else {
        None
    }
}

/// Read segments (already expanded, see [`expand_session_paths`]) into a [`Session`]. `progress`
/// receives the number of segments done.
pub fn read_session(
    segments: &[PathBuf],
    options: ReadOptions,
    mut progress: impl FnMut(usize),
) -> Result<Session> {
    let mut session = Session::default();
    let mut seen: HashSet<(u16, u32)> = HashSet::new();
    let mut marks: Vec<(GpsTime, CameraMark)> = Vec::new();
    for (index, path) in segments.iter().enumerate() {
        if path.extension().is_some_and(|e| e == "gps") {
            return Err(SessionError::in_file(
                path,
                "a raw byte stream: replay it first (`packmap replay FILE -o OUT.mcap`) and list the .mcap",
            ));
        }
        let mut report = SegmentReport {
            path: path.clone(),
            messages: 0,
            truncated: None,
            first: None,
            last: None,
        };
        let span = |t: Option<GpsTime>, report: &mut SegmentReport| {
            if let Some(t) = t {
                report.first = Some(report.first.map_or(t, |f| f.min(t)));
                report.last = Some(report.last.map_or(t, |l| l.max(t)));
            }
        };
        let truncated = for_each_message(path, |m| {
            report.messages += 1;
            if m.topic == record::RAW.topic {
                return Ok(());
            }
            if !seen.insert((m.channel_id, m.sequence)) {
                session.duplicates += 1;
                return Ok(());
            }
            match m.topic {
                t if t == record::ATTITUDE_RECORD.topic => {
                    let a: AttitudeProjection = parse_json(path, &m)?;
                    let fields = record::TimeFields {
                        gps_week: a.gps_week,
                        gps_seconds: a.gps_seconds,
                        time_status: a.time_status,
                        time_status_code: a.time_status_code,
                        host_time_ns: 0,
                        time_source: String::new(),
                    };
                    let Some(t) = valid_gps(&fields) else {
                        session.untimed_compass += 1;
                        return Ok(());
                    };
                    span(Some(t), &mut report);
                    session.first_compass = Some(session.first_compass.map_or(t, |f| f.min(t)));
                    let r = a.raw;
                    let triple =
                        |x: Option<f64>, y: Option<f64>, z: Option<f64>| Some([x?, y?, z?]);
                    session.compass.push(CompassSample {
                        t,
                        valid: a.valid,
                        warning: a.warning,
                        azimuth_deg: a.azimuth_deg,
                        elevation_deg: a.pitch_deg,
                        bank_deg: a.roll_deg,
                        accel_g: triple(r.ax, r.ay, r.az),
                        mag_nt: triple(r.bx, r.by, r.bz),
                        temperature_c: r.t,
                    });
                }
                t if t == record::CAMERA_MARK.topic => {
                    let mark: CameraMark = parse_json(path, &m)?;
                    let t = gps(mark.time.gps_week, mark.time.gps_seconds).or_else(|| {
                        GpsTime::from_week_seconds(mark.receiver_week, mark.receiver_seconds)
                    });
                    span(t, &mut report);
                    if let Some(t) = t {
                        marks.push((t, mark));
                    }
                }
                t if t == record::GNSS_BESTPOS.topic && options.bestpos => {
                    let b: BestPos = parse_json(path, &m)?;
                    span(valid_gps(&b.time), &mut report);
                    session.bestpos.push(b);
                }
                t if t == record::GNSS_MARKPOS.topic && options.markpos => {
                    let b: MarkPos = parse_json(path, &m)?;
                    span(
                        gps(b.position.time.gps_week, b.position.time.gps_seconds),
                        &mut report,
                    );
                    session.markpos.push(b);
                }
                t if t == record::INS_PVA.topic && options.ins => {
                    let r: InsPvaRecord = parse_json(path, &m)?;
                    span(session.ins.push_pva(&r), &mut report);
                }
                t if t == record::INS_STDEV.topic && options.ins => {
                    let r: InsStdDevRecord = parse_json(path, &m)?;
                    span(session.ins.push_stdev(&r), &mut report);
                }
                t if t == record::INS_MARKPVA.topic && options.ins => {
                    let r: MarkPvaRecord = parse_json(path, &m)?;
                    span(session.ins.push_mark_pva(&r), &mut report);
                }
                t if t == record::RECEIVER_TIME.topic => {
                    let r: ReceiverTime = parse_json(path, &m)?;
                    span(valid_gps(&r.time), &mut report);
                    session.receiver_times.push(r);
                }
                _ => {}
            }
            Ok(())
        })?;
        report.truncated = truncated;
        session.segments.push(report);
        progress(index + 1);
    }
    // Files are in arrival order, not time order (recording.md §1.1): sort by GPS time.
    marks.sort_by_key(|(t, m)| (*t, m.mark_number));
    session.marks = marks.into_iter().map(|(_, m)| m).collect();
    session.compass.sort_by_key(|c| c.t);
    let key = valid_gps;
    session.bestpos.sort_by_key(|b| key(&b.time));
    session.markpos.sort_by_key(|b| key(&b.position.time));
    session.receiver_times.sort_by_key(|r| key(&r.time));
    session.ins.sort();
    Ok(session)
}

/// The half-open index range of the sorted times that lie in `[from, to]`: the indexed time-window
/// read, a binary search on the GPS-sorted series.
pub(crate) fn window<T>(
    series: &[T],
    time: impl Fn(&T) -> GpsTime,
    from: GpsTime,
    to: GpsTime,
) -> std::ops::Range<usize> {
    let start = series.partition_point(|x| time(x) < from);
    let end = series.partition_point(|x| time(x) <= to);
    start..end.max(start)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    #[test]
    fn projection_reads_a_full_attitude_record() {
        let mut raw = BTreeMap::new();
        raw.insert("azimuth_counts".to_string(), serde_json::json!(800));
        raw.insert("ax".to_string(), serde_json::json!(0.01));
        let r = record::AttitudeRecord {
            time: record::TimeFields::receiver(2398, 412_345.283_375, "FINESTEERING", Some(180), 1),
            decoder: "leica_dmc".into(),
            source_port: "COM2".into(),
            record_number: 52113,
            record_text: "S0320FFF600145B\\x0d".into(),
            valid: true,
            status: "ok".into(),
            warning: false,
            provisional: false,
            azimuth_deg: Some(45.0),
            pitch_deg: Some(-0.5625),
            roll_deg: Some(1.125),
            raw,
            last_byte_gps_seconds: Some(412_345.299),
            timing: "anchor".into(),
            timing_uncertainty_s: Some(0.0),
            chunks: 1,
            first_chunk_offset: 64,
            chunk_tags: vec![],
        };
        let json = serde_json::to_vec(&r).expect("json");
        let p: AttitudeProjection = serde_json::from_slice(&json).expect("projection");
        assert_eq!(p.gps_week, Some(2398));
        assert_eq!(p.gps_seconds, Some(412_345.283_375));
        assert!(p.valid && !p.warning);
        assert_eq!(
            (p.azimuth_deg, p.pitch_deg, p.roll_deg),
            (Some(45.0), Some(-0.5625), Some(1.125))
        );
        assert_eq!(p.raw.ax, Some(0.01));
        assert_eq!(p.raw.ay, None);
    }

    #[test]
    fn window_is_inclusive() {
        let ts: Vec<GpsTime> = (0..10).map(|i| GpsTime(i * 10)).collect();
        assert_eq!(window(&ts, |t| *t, GpsTime(15), GpsTime(40)), 2..5);
        assert_eq!(window(&ts, |t| *t, GpsTime(95), GpsTime(99)), 10..10);
        assert_eq!(window(&ts, |t| *t, GpsTime(50), GpsTime(10)), 5..5);
    }
}
