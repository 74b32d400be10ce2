//! `STATE_DIR/status.json` (recording.md §3.4; cli.md `packmap status --json`): replaced (write,
//! rename) every `status_interval_ms` by the daemon, read by `packmap status`.

use std::io;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::fsutil::replace_file_quick;
use super::live::{LastFix, LastMark};
use super::session::{SessionFile, pid_alive};

pub(crate) const STATUS_FILE: &str = "status.json";

/// A fix older than this is no fix (BESTPOS comes at 1 Hz or faster).
pub(crate) const FIX_STALE_NS: u64 = 5_000_000_000;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ReceiverStatus {
    pub(crate) family: String,
    pub(crate) port: String,
    pub(crate) model: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SerialStatus {
    pub(crate) path: String,
    pub(crate) baud: u32,
    pub(crate) link_up: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct QueueStatus {
    pub(crate) bytes: u64,
    pub(crate) decode_suspended: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct DiskStatus {
    pub(crate) free_bytes: u64,
}

/// How far behind the disk is (recording.md §2.3): arrival → flushed and fsynced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct DurabilityStatus {
    pub(crate) durable_lag_max_ms: f64,
    pub(crate) fsync_max_ms: f64,
    pub(crate) overruns: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct StatusFile {
    /// `starting|configuring|recording|reconnecting|silent|disk_full|stopped|failed`; `packmap
    /// status` shows a dead pid as `stopped`, or `killed` if this said `recording`.
    pub(crate) state: String,
    pub(crate) pid: u32,
    pub(crate) session: Option<String>,
    pub(crate) session_dir: Option<String>,
    /// The segment being written.
    pub(crate) file: Option<String>,
    pub(crate) bytes: u64,
    pub(crate) crc_errors: u64,
    pub(crate) frames: u64,
    pub(crate) marks: u64,
    pub(crate) marks_without_fix: u64,
    pub(crate) last_mark: Option<LastMark>,
    pub(crate) last_fix: Option<LastFix>,
    pub(crate) attitude_hz: f64,
    pub(crate) attitude_records: u64,
    pub(crate) receiver: ReceiverStatus,
    pub(crate) serial: SerialStatus,
    pub(crate) queue: QueueStatus,
    pub(crate) disk: DiskStatus,
    pub(crate) durability: DurabilityStatus,
    pub(crate) gaps: u64,
    pub(crate) reconnects: u64,
    pub(crate) warnings: Vec<String>,
    pub(crate) errors: Vec<String>,
    pub(crate) updated_utc: String,
    pub(crate) updated_unix_ns: u64,
}

/// A state in which the daemon still runs (not `stopped`, `failed` or `killed`).
pub(crate) fn is_live_state(state: &str) -> bool {
    !matches!(state, "stopped" | "failed" | "killed")
}

impl StatusFile {
    pub(crate) fn write(&self, state_dir: &Path) -> io::Result<()> {
        let mut text = serde_json::to_vec_pretty(self).map_err(io::Error::other)?;
        text.push(b'\n');
        replace_file_quick(&state_dir.join(STATUS_FILE), &text)
    }

    pub(crate) fn read(state_dir: &Path) -> io::Result<StatusFile> {
        let path = state_dir.join(STATUS_FILE);
        // A status file is a few hundred bytes; 1 MiB bounds a damaged or foreign one.
        let text = crate::input::read_at_most(&path, 1 << 20)
            .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
        serde_json::from_slice(&text).map_err(|e| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {e}", path.display()),
            )
        })
    }

    /// Seconds since a live daemon last wrote this file, when that is longer than `limit_s`: the
    /// daemon writes it every `status_interval_ms`, so a stale file means it cannot (the state
    /// directory's disk is full) or is stuck. `None` for a stopped daemon or a fresh file.
    pub(crate) fn stale_s(&self, now_unix_ns: u64, limit_s: f64) -> Option<f64> {
        let live = is_live_state(&self.state);
        if !live || self.updated_unix_ns == 0 || !pid_alive(self.pid) {
            return None;
        }
        let age = now_unix_ns.saturating_sub(self.updated_unix_ns) as f64 * 1e-9;
        (age > limit_s).then_some(age)
    }

    /// The state as `packmap status` shows it: a dead daemon's `recording` is `killed`, any other
    /// live state of a dead daemon is `stopped` (§3.4).
    pub(crate) fn shown_state(&self) -> String {
        let live = is_live_state(&self.state);
        if live && !pid_alive(self.pid) {
            if self.state == "recording" {
                "killed".into()
            } else {
                "stopped".into()
            }
        } else {
            self.state.clone()
        }
    }
}

/// The newest session directory under `STATE_DIR/sessions` (names sort by time).
pub(crate) fn last_session_dir(state_dir: &Path) -> Option<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(state_dir.join("sessions"))
        .ok()?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join(super::session::SESSION_FILE).is_file())
        .collect();
    dirs.sort();
    dirs.pop()
}

/// `packmap status` without a status file: the last session's `session.json`.
pub(crate) fn from_session(session: &SessionFile, dir: &Path) -> StatusFile {
    let file = session.segments.last().map(|s| s.file.clone());
    StatusFile {
        state: session.state.as_str().into(),
        pid: session.pid,
        session: Some(session.session.clone()),
        session_dir: Some(dir.display().to_string()),
        file,
        bytes: session.segments.iter().map(|s| s.raw_bytes).sum(),
        crc_errors: 0,
        frames: 0,
        marks: session.marks,
        marks_without_fix: 0,
        last_mark: None,
        last_fix: None,
        attitude_hz: 0.0,
        attitude_records: 0,
        receiver: ReceiverStatus {
            family: session.receiver.family.clone(),
            port: session.receiver.port.clone(),
            model: session.receiver.model.clone(),
        },
        serial: SerialStatus {
            path: session.serial.path.clone(),
            baud: session.serial.baud,
            link_up: false,
        },
        queue: QueueStatus {
            bytes: 0,
            decode_suspended: false,
        },
        disk: DiskStatus { free_bytes: 0 },
        durability: DurabilityStatus {
            durable_lag_max_ms: 0.0,
            fsync_max_ms: 0.0,
            overruns: 0,
        },
        gaps: session.gaps.len() as u64,
        reconnects: session.gaps.len() as u64,
        warnings: Vec::new(),
        errors: session.errors.clone(),
        updated_utc: session
            .stopped_utc
            .clone()
            .unwrap_or_else(|| session.started_utc.clone()),
        updated_unix_ns: 0,
    }
}

/// Seconds from the last BESTPOS to `now_ns` (a live daemon) or to the file's last update.
pub(crate) fn fix_age_s(status: &StatusFile, now_ns: u64, live: bool) -> Option<f64> {
    let f = status.last_fix.as_ref()?;
    let until = if live { now_ns } else { status.updated_unix_ns };
    (until > 0 && f.host_time_ns > 0).then(|| until.saturating_sub(f.host_time_ns) as f64 * 1e-9)
}

/// The fix line: the current fix, or, when it is stale or not a fix, the last one and its age, so
/// `NARROW_INT 14 sats` never stands beside "no GNSS fix" unexplained.
fn fix_text(status: &StatusFile, shown_state: &str, now_ns: u64) -> String {
    let Some(f) = &status.last_fix else {
        return "none yet".into();
    };
    let live = is_live_state(shown_state);
    let age = fix_age_s(status, now_ns, live);
    let what = format!(
        "{} {} sats ({}) {:.7} {:.7} {:.2} m",
        f.position_type,
        f.sats.map_or("?".into(), |s| s.to_string()),
        f.solution_status,
        f.latitude_deg,
        f.longitude_deg,
        f.height_msl_m
    );
    let stale = age.is_some_and(|a| a * 1e9 >= FIX_STALE_NS as f64);
    match age {
        Some(a) if !live => format!("last {what}, {a:.0} s before the stop"),
        Some(a) if stale || !f.is_fix() => format!("none now: last {what}, {a:.0} s ago"),
        Some(a) => format!("{what}, {a:.1} s ago"),
        None => what,
    }
}

/// `text` with every control character escaped (`\u{1b}`), so that a file's text cannot drive the
/// terminal it is printed on.
pub(crate) fn escape_control(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_unicode().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// A rate as read from the file: a damaged one (negative, huge, not finite) is shown as such, not as
/// 300 digits.
fn rate_text(hz: f64) -> String {
    if hz.is_finite() && (0.0..=1e6).contains(&hz) {
        format!("{hz:.1}")
    } else {
        format!("{hz:e} (not a rate: the status file is damaged)")
    }
}

/// The human form of `packmap status`; `now_ns` dates the last fix.
pub(crate) fn render(status: &StatusFile, shown_state: &str, now_ns: u64) -> String {
    let mut out = String::new();
    // Text from the file (a session name, a port, a warning) reaches a terminal: its control
    // characters are shown escaped, never sent (an escape sequence in a session name).
    let mut line = |k: &str, v: String| out.push_str(&format!("{k:<10} {}\n", escape_control(&v)));
    line("state", format!("{shown_state} (pid {})", status.pid));
    line(
        "session",
        status.session.clone().unwrap_or_else(|| "-".into()),
    );
    line("file", status.file.clone().unwrap_or_else(|| "-".into()));
    line(
        "receiver",
        format!(
            "{} {} on {} at {} baud, link {}",
            status.receiver.family,
            status
                .receiver
                .model
                .as_deref()
                .unwrap_or("(model unknown)"),
            status.serial.path,
            status.serial.baud,
            if status.serial.link_up { "up" } else { "down" }
        ),
    );
    line("fix", fix_text(status, shown_state, now_ns));
    line(
        "marks",
        match &status.last_mark {
            Some(m) => format!(
                "{} in this session (last: {} #{} at GPS {} {:.3}{})",
                status.marks,
                m.mark_input,
                m.mark_number,
                m.gps_week.map_or("?".into(), |w| w.to_string()),
                m.gps_seconds.unwrap_or(f64::NAN),
                if m.with_fix { "" } else { ", without fix" }
            ),
            None => format!("{} in this session", status.marks),
        },
    );
    line(
        "compass",
        format!(
            "{} Hz over the last {:.0} s of receiver time ({} records)",
            rate_text(status.attitude_hz),
            super::live::RATE_WINDOW_S,
            status.attitude_records
        ),
    );
    line(
        "bytes",
        format!(
            "{} ({} frames, {} CRC errors)",
            status.bytes, status.frames, status.crc_errors
        ),
    );
    line(
        "gaps",
        format!("{} (reconnects {})", status.gaps, status.reconnects),
    );
    line(
        "disk",
        format!(
            "{:.1} GiB free",
            status.disk.free_bytes as f64 / (1u64 << 30) as f64
        ),
    );
    for w in &status.warnings {
        line("warning", w.clone());
    }
    for e in &status.errors {
        line("error", e.clone());
    }
    line("updated", status.updated_utc.clone());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_from_the_file_is_shown_with_its_control_characters_escaped() {
        assert_eq!(escape_control("survey\u{1b}[2Jday"), "survey\\u{1b}[2Jday");
        assert_eq!(escape_control("plain 0001.mcap"), "plain 0001.mcap");
        assert_eq!(rate_text(5.04), "5.0");
        assert!(rate_text(-1e308).starts_with("-1e308 (not a rate"));
    }
}
