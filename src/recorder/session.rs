//! The session directory and `session.json` (recording.md §2.4, §2.6).
//!
//! `session.json` is replaced atomically on every state change, rotation, gap and stop, so a reader
//! (`packmap status`, post-processing, a person after a crash) always finds a whole document.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::fsutil::{replace_file, sync_dir};
use crate::record::clock;

pub(crate) const SESSION_FILE: &str = "session.json";

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum State {
    Starting,
    Configuring,
    Recording,
    Reconnecting,
    DiskFull,
    Stopped,
    Failed,
    Recovered,
}

impl State {
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            State::Starting => "starting",
            State::Configuring => "configuring",
            State::Recording => "recording",
            State::Reconnecting => "reconnecting",
            State::DiskFull => "disk_full",
            State::Stopped => "stopped",
            State::Failed => "failed",
            State::Recovered => "recovered",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SerialInfo {
    pub(crate) path: String,
    pub(crate) baud: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ReceiverInfo {
    pub(crate) family: String,
    pub(crate) port: String,
    pub(crate) model: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SegmentEntry {
    pub(crate) file: String,
    /// `recording|finished|abandoned|recovered`.
    pub(crate) state: String,
    pub(crate) messages: u64,
    pub(crate) raw_bytes: u64,
    pub(crate) recovered_messages: Option<u64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Gap {
    pub(crate) host_start_ns: u64,
    pub(crate) host_end_ns: Option<u64>,
    pub(crate) reason: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct DecodeGap {
    pub(crate) host_start_ns: u64,
    pub(crate) host_end_ns: Option<u64>,
    pub(crate) undecoded_bytes: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SessionFile {
    pub(crate) session: String,
    pub(crate) packmap_version: String,
    pub(crate) hostname: String,
    pub(crate) pid: u32,
    pub(crate) state: State,
    pub(crate) started_utc: String,
    pub(crate) stopped_utc: Option<String>,
    pub(crate) config_sha256: String,
    pub(crate) serial: SerialInfo,
    pub(crate) receiver: ReceiverInfo,
    pub(crate) segments: Vec<SegmentEntry>,
    pub(crate) gaps: Vec<Gap>,
    pub(crate) decode_gaps: Vec<DecodeGap>,
    pub(crate) marks: u64,
    pub(crate) host_minus_gps_ms: Option<f64>,
    pub(crate) errors: Vec<String>,
}

impl SessionFile {
    pub(crate) fn write(&self, dir: &Path) -> io::Result<()> {
        let mut text = serde_json::to_vec_pretty(self).map_err(io::Error::other)?;
        text.push(b'\n');
        replace_file(&dir.join(SESSION_FILE), &text)
    }

    pub(crate) fn read(dir: &Path) -> io::Result<SessionFile> {
        let text = crate::input::read(dir.join(SESSION_FILE))?;
        serde_json::from_slice(&text).map_err(|e| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {e}", dir.join(SESSION_FILE).display()),
            )
        })
    }

    pub(crate) fn segment_mut(&mut self, file: &str) -> &mut SegmentEntry {
        if let Some(i) = self.segments.iter().position(|s| s.file == file) {
            return &mut self.segments[i];
        }
        self.segments.push(SegmentEntry {
            file: file.to_string(),
            state: "recording".into(),
            messages: 0,
            raw_bytes: 0,
            recovered_messages: None,
        });
        let last = self.segments.len() - 1;
        &mut self.segments[last]
    }
}

/// `STATE_DIR/sessions/YYYYMMDDTHHMMSSZ/`, with `-2`, `-3`… on a clash (§2.4). Created with
/// `create_dir` (not `_all`) on the last component so two daemons can never share one.
pub(crate) fn create_session_dir(state_dir: &Path, unix_ns: u64) -> io::Result<(String, PathBuf)> {
    let sessions = state_dir.join("sessions");
    fs::create_dir_all(&sessions)?;
    let base = clock::session_name(unix_ns);
    for n in 1.. {
        let name = if n == 1 {
            base.clone()
        } else {
            format!("{base}-{n}")
        };
        let dir = sessions.join(&name);
        match fs::create_dir(&dir) {
            Ok(()) => {
                sync_dir(&sessions)?;
                return Ok((name, dir));
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    unreachable!("the loop above returns")
}

/// Whether a process with this pid is alive (signal 0).
pub(crate) fn pid_alive(pid: u32) -> bool {
    let Ok(pid) = i32::try_from(pid) else {
        return false;
    };
    match nix::sys::signal::kill(nix::unistd::Pid::from_raw(pid), None) {
        Ok(()) => true,
        // EPERM: it exists but belongs to someone else.
        Err(nix::errno::Errno::EPERM) => true,
        Err(_) => false,
    }
}

/// After recovering segments of a dead daemon's session: it becomes `recovered` (§2.4, §2.6), and
/// each recovered segment records how many messages were kept.
pub(crate) fn mark_recovered(dir: &Path, file: &str, messages: u64) -> io::Result<()> {
    let mut session = match SessionFile::read(dir) {
        Ok(s) => s,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e),
    };
    if matches!(
        session.state,
        State::Starting
            | State::Configuring
            | State::Recording
            | State::Reconnecting
            | State::DiskFull
    ) && !pid_alive(session.pid)
    {
        session.state = State::Recovered;
    }
    // The live entry is named after the `.part` it was while being written.
    let part = format!("{file}.part");
    if let Some(e) = session.segments.iter_mut().find(|e| e.file == part) {
        e.file = file.to_string();
    }
    let entry = session.segment_mut(file);
    entry.state = "recovered".into();
    entry.recovered_messages = Some(messages);
    session.write(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn session_dirs_get_a_suffix_on_a_clash() {
        let state = tempfile::tempdir().unwrap();
        let ns = 1_766_687_400_000_000_000;
        let (a, _) = create_session_dir(state.path(), ns).unwrap();
        let (b, dir_b) = create_session_dir(state.path(), ns).unwrap();
        assert_eq!(a, "20251225T183000Z");
        assert_eq!(b, "20251225T183000Z-2");
        assert!(dir_b.is_dir());
    }
}
