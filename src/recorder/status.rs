//! The operator's view (recording.md §3.4; cli.md `packmap status`): the status file every
//! `status_interval_ms`, the `STATUS=` line, `/packmap/stats` every `stats_interval_s`, and the
//! warnings an operator must not miss — no fix, compass silent, marks without a fix, receiver
//! silent — logged once when they begin (journald and `/packmap/log`) and listed while they last.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::config::Config;
use crate::record::{Stats, TimeFields};

use super::pipeline::Pipeline;
use super::procstat;
use super::session_handle::SessionHandle;
use super::status_file::{
    DiskStatus, DurabilityStatus, FIX_STALE_NS, QueueStatus, ReceiverStatus, SerialStatus,
    StatusFile,
};
use super::writer::WriterShared;
use crate::record::clock::{self, now_unix_ns};

/// Grace after set-up before "no fix" / "compass silent" are raised (novatel.md §4.4 step 16:
/// TIMEB within 3 s, PASSCOM within 5 s).
const WARN_GRACE: Duration = Duration::from_secs(10);
/// Receiver silence without systemd's watchdog (§3.3: WatchdogSec/2, else 10 s).
const DEFAULT_SILENCE: Duration = Duration::from_secs(10);

pub(crate) struct StatusInputs<'a> {
    pub(crate) pipeline: &'a mut Pipeline,
    pub(crate) writer: &'a WriterShared,
    pub(crate) session: &'a SessionHandle,
}

pub(crate) struct Operator {
    pub(crate) state: String,
    pub(crate) link_up: bool,
    pub(crate) baud: u32,
    pub(crate) reconnects: u64,
    pub(crate) setup_warnings: Vec<String>,
    pub(crate) ready_at: Option<Instant>,
    session: String,
    session_dir: String,
    family: String,
    port: String,
    path: String,
    compass_enabled: bool,
    stats_interval: Duration,
    last_stats: Instant,
    bytes_at_last_stats: u64,
    started: Instant,
    no_fix: bool,
    compass_silent: bool,
    silent: bool,
    marks_without_fix_warned: u64,
}

impl Operator {
    pub(crate) fn new(config: &Config, session: &str, dir: &Path) -> Operator {
        Operator {
            state: "starting".into(),
            link_up: false,
            baud: config.serial.baud,
            reconnects: 0,
            setup_warnings: Vec::new(),
            ready_at: None,
            session: session.into(),
            session_dir: dir.display().to_string(),
            family: format!("{:?}", config.receiver.family).to_lowercase(),
            port: config.receiver.port.clone(),
            path: config.serial.path.clone(),
            compass_enabled: config.compass.enabled,
            stats_interval: Duration::from_secs_f64(config.daemon.stats_interval_s),
            last_stats: Instant::now(),
            bytes_at_last_stats: 0,
            started: Instant::now(),
            no_fix: false,
            compass_silent: false,
            silent: false,
            marks_without_fix_warned: 0,
        }
    }

    pub(crate) fn stats_due(&self) -> bool {
        self.last_stats.elapsed() >= self.stats_interval
    }

    fn recording(&self) -> bool {
        self.state == "recording"
    }

    /// Raise a warning when its condition begins; note when it ends.
    pub(crate) fn check_warnings(&mut self, inputs: StatusInputs<'_>, watchdog: Option<Duration>) {
        let now = now_unix_ns();
        let live = &mut inputs.pipeline.live;
        let settled = self.ready_at.is_some_and(|t| t.elapsed() >= WARN_GRACE) && self.recording();
        let silence = watchdog.map_or(DEFAULT_SILENCE, |p| p / 2);
        let silent = self.recording()
            && now.saturating_sub(live.last_bytes_ns) > silence.as_nanos() as u64
            && self.ready_at.is_some_and(|t| t.elapsed() >= silence);
        if silent && !self.silent {
            tracing::warn!(
                "receiver silent: no bytes from {} for {:.0} s",
                self.path,
                silence.as_secs_f64()
            );
        } else if !silent && self.silent {
            tracing::info!("receiver talking again on {}", self.path);
        }
        self.silent = silent;

        let fix_ok = live
            .last_fix
            .as_ref()
            .is_some_and(|f| f.is_fix() && now.saturating_sub(f.host_time_ns) < FIX_STALE_NS);
        let no_fix = settled && !fix_ok;
        if no_fix && !self.no_fix {
            let what = match &live.last_fix {
                Some(f) => format!("last BESTPOS {} {}", f.solution_status, f.position_type),
                None => "no BESTPOS received".into(),
            };
            tracing::warn!("no GNSS fix: {what}");
        } else if !no_fix && self.no_fix {
            if let Some(f) = &live.last_fix {
                tracing::info!(
                    "GNSS fix: {} with {} satellites",
                    f.position_type,
                    f.sats.unwrap_or(0)
                );
            }
        }
        self.no_fix = no_fix;

        let compass_silent = settled && self.compass_enabled && live.attitude_hz(now) == 0.0;
        if compass_silent && !self.compass_silent {
            tracing::warn!(
                "compass silent: no valid compass record in the last 5 s (check the compass \
                 cable, its power and compass.baud)"
            );
        } else if !compass_silent && self.compass_silent {
            tracing::info!("compass records arriving again");
        }
        self.compass_silent = compass_silent;

        if live.marks_without_fix > self.marks_without_fix_warned {
            if let Some(m) = &live.last_mark {
                tracing::warn!(
                    "mark {} #{} without a GNSS fix ({} such marks so far)",
                    m.mark_input,
                    m.mark_number,
                    live.marks_without_fix
                );
            }
            self.marks_without_fix_warned = live.marks_without_fix;
        }
    }

    fn warnings(&self, marks_without_fix: u64) -> Vec<String> {
        let mut out = self.setup_warnings.clone();
        if !self.recording() {
            // A stopped or reconnecting daemon's live conditions are no longer true (status.json
            // must not say "silent" after SIGTERM).
            return out;
        }
        if self.silent {
            out.push("receiver silent".into());
        }
        if self.no_fix {
            out.push("no GNSS fix".into());
        }
        if self.compass_silent {
            out.push("compass silent".into());
        }
        if marks_without_fix > 0 {
            out.push(format!("{marks_without_fix} marks without fix"));
        }
        out
    }

    fn shown_state(&self, disk_full: bool) -> String {
        if disk_full {
            "disk_full".into()
        } else if self.silent && self.recording() {
            "silent".into()
        } else {
            self.state.clone()
        }
    }

    pub(crate) fn status_file(&mut self, inputs: StatusInputs<'_>) -> StatusFile {
        let now = now_unix_ns();
        let writer = inputs.writer.status();
        let summary = inputs.pipeline.summary();
        let pipeline = &mut *inputs.pipeline;
        let queue_bytes = pipeline.queue().bytes() as u64;
        let live = &mut pipeline.live;
        let attitude_hz = live.attitude_hz(now);
        let session = inputs.session.snapshot();
        StatusFile {
            state: self.shown_state(writer.disk_full),
            pid: std::process::id(),
            session: Some(self.session.clone()),
            session_dir: Some(self.session_dir.clone()),
            file: writer.segment.clone(),
            bytes: live.bytes_total,
            crc_errors: summary.crc_errors,
            frames: summary.frames,
            marks: live.marks,
            marks_without_fix: live.marks_without_fix,
            last_mark: live.last_mark.clone(),
            last_fix: live.last_fix.clone(),
            attitude_hz,
            attitude_records: live.attitude_records,
            receiver: ReceiverStatus {
                family: self.family.clone(),
                port: self.port.clone(),
                model: live.model.clone(),
            },
            serial: SerialStatus {
                path: self.path.clone(),
                baud: self.baud,
                link_up: self.link_up,
            },
            queue: QueueStatus {
                bytes: queue_bytes,
                decode_suspended: pipeline.decode_suspended,
            },
            disk: DiskStatus {
                free_bytes: writer.disk_free_bytes,
            },
            durability: DurabilityStatus {
                durable_lag_max_ms: writer.durable_lag_max_ms,
                fsync_max_ms: writer.fsync_max_ms,
                overruns: writer.durability_overruns,
            },
            gaps: session.gaps.len() as u64,
            reconnects: self.reconnects,
            warnings: self.warnings(pipeline.live.marks_without_fix),
            errors: session.errors.clone(),
            updated_utc: clock::utc_text(now),
            updated_unix_ns: now,
        }
    }

    /// The journal's last word on a session: what it holds, and the next command.
    pub(crate) fn session_summary(
        &self,
        live: &super::live::Live,
        session: &SessionHandle,
    ) -> String {
        let snapshot = session.snapshot();
        let duration = self.started.elapsed().as_secs_f64();
        format!(
            "session {} ended ({}): {:.0} s, {} bytes, {} marks ({} without a fix), {} fixes, {} \
             compass records, {} gaps; next: packmap project new {} --images PHOTO_DIR \
             --trajectory TRAJECTORY.pos -o project.toml",
            self.session,
            self.state,
            duration,
            live.bytes_total,
            live.marks,
            live.marks_without_fix,
            live.fixes,
            live.attitude_records,
            snapshot.gaps.len(),
            self.session_dir
        )
    }

    /// `/packmap/stats` (§1.5).
    pub(crate) fn stats(&mut self, inputs: StatusInputs<'_>) -> Stats {
        let now = now_unix_ns();
        let writer = inputs.writer.status();
        let summary = inputs.pipeline.summary();
        let pipeline = &mut *inputs.pipeline;
        let queue = pipeline.queue().clone();
        let live = &mut pipeline.live;
        let bytes_interval = live.bytes_total - self.bytes_at_last_stats;
        self.bytes_at_last_stats = live.bytes_total;
        self.last_stats = Instant::now();
        Stats {
            time: TimeFields::host(now),
            uptime_s: self.started.elapsed().as_secs_f64(),
            segment: writer.segment.clone().unwrap_or_default(),
            link_up: self.link_up,
            baud: self.baud,
            reconnects: self.reconnects,
            bytes_total: live.bytes_total,
            bytes_interval,
            frames_ok: summary.frames,
            crc_errors: summary.crc_errors,
            unknown_bytes: summary.unknown_bytes,
            responses: summary.responses,
            by_message: summary.by_message.0.iter().cloned().collect(),
            marks: live.marks,
            attitude_hz: live.attitude_hz(now),
            queue_bytes: queue.bytes() as u64,
            queue_peak_bytes: queue.peak_bytes() as u64,
            decode_suspended: pipeline.decode_suspended,
            undecoded_bytes: pipeline.undecoded_bytes,
            durable_lag_max_ms: writer.durable_lag_max_ms,
            fsync_max_ms: writer.fsync_max_ms,
            durability_overruns: writer.durability_overruns,
            disk_free_bytes: writer.disk_free_bytes,
            host_minus_gps_ms: pipeline.live.host_minus_gps_median(),
            cpu_s: procstat::cpu_seconds(),
            rss_bytes: procstat::rss_bytes(),
        }
    }

    /// `STATUS=recording 0003.mcap: NARROW_INT 14 sats, 212 marks, compass 29.8 Hz` (§3.3).
    pub(crate) fn status_line(&self, pipeline: &mut Pipeline, writer: &WriterShared) -> String {
        let w = writer.status();
        if w.disk_full {
            return format!(
                "DISK FULL on {}: holding {:.1} MiB in memory, retrying",
                self.session_dir,
                (w.holding_bytes + pipeline.queue().bytes() as u64) as f64 / (1u64 << 20) as f64
            );
        }
        let now = now_unix_ns();
        let live = &mut pipeline.live;
        let fix = match &live.last_fix {
            Some(f) => format!("{} {} sats", f.position_type, f.sats.unwrap_or(0)),
            None => "no fix".into(),
        };
        let file = w
            .segment
            .as_deref()
            .map(|s| s.trim_end_matches(".part").to_string())
            .unwrap_or_else(|| "-".into());
        let hz = live.attitude_hz(now);
        format!(
            "{} {file}: {fix}, {} marks, compass {hz:.1} Hz",
            self.shown_state(false),
            live.marks,
        )
    }
}
