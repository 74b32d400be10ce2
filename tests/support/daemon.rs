//! Shared harness of the `daemon_*` integration tests (recording.md §5): the real binary as the fake
//! receiver (`packmap simulate --serve`) on a real pseudo-terminal and as the daemon (`packmap
//! log`), in a temporary state directory. Every wait polls a condition with a generous deadline;
//! nothing sleeps to synchronise.

#![allow(dead_code)]

use super::external;

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

pub const DEADLINE: Duration = Duration::from_secs(60);
const POLL: Duration = Duration::from_millis(25);

// The binary and its runner are support's one CLI runner, here for the `use support::daemon::*` of
// the daemon tests.
#[allow(unused_imports)] // each test binary uses a different subset
pub use super::cli::{bin, command, run_in, text};

/// A fresh directory for one test, removed when the returned guard drops.
pub fn test_dir(name: &str) -> tempfile::TempDir {
    external::temp_dir(name)
}

/// Poll `cond` until it holds; panic with `what` after `deadline`.
pub fn wait_until(what: &str, deadline: Duration, mut cond: impl FnMut() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(
            start.elapsed() < deadline,
            "timed out after {deadline:?} waiting for {what}"
        );
        std::thread::sleep(POLL);
    }
}

/// `packmap simulate --serve --speed SPEED --link LINK --tee TEE EXTRA…` and a thread forwarding
/// each line it prints (its "fake receiver on /dev/pts/N" announcements) until it exits.
pub fn spawn_fake_receiver(
    link: &Path,
    tee: &Path,
    speed: f64,
    extra: &[&str],
) -> (Child, mpsc::Receiver<String>) {
    let mut child = command()
        .args([
            "simulate",
            "--serve",
            "--speed",
            &speed.to_string(),
            "--link",
        ])
        .arg(link)
        .arg("--tee")
        .arg(tee)
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(fake_stderr(link))
        .spawn()
        .expect("spawn packmap simulate --serve");
    let stdout = child.stdout.take().expect("stdout");
    let (tx, announcements) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    (child, announcements)
}

/// The fake receiver's stderr goes to `fake.stderr` beside its link (its "scenario ended" line).
fn fake_stderr(link: &Path) -> Stdio {
    let path = link.with_file_name("fake.stderr");
    std::fs::File::create(&path).map_or_else(|_| Stdio::inherit(), Stdio::from)
}

pub struct Fake {
    pub child: Child,
    pub link: PathBuf,
    pub tee: PathBuf,
    announcements: mpsc::Receiver<String>,
    pub announced: usize,
}

impl Fake {
    /// `packmap simulate --serve --link DIR/novatel --tee DIR/tee.gps --speed SPEED EXTRA…`, once it
    /// has announced its pseudo-terminal.
    pub fn start(dir: &Path, speed: f64, extra: &[&str]) -> Fake {
        let link = dir.join("novatel");
        let tee = dir.join("tee.gps");
        let (child, announcements) = spawn_fake_receiver(&link, &tee, speed, extra);
        let mut fake = Fake {
            child,
            link,
            tee,
            announcements,
            announced: 0,
        };
        fake.wait_announcement();
        fake
    }

    /// Wait for the next "fake receiver on /dev/pts/N" line (start, and reappearing after a drop).
    pub fn wait_announcement(&mut self) {
        let line = self
            .announcements
            .recv_timeout(DEADLINE)
            .expect("the fake receiver announces its pseudo-terminal");
        assert!(line.starts_with("fake receiver on /dev/"), "{line:?}");
        self.announced += 1;
    }

    /// What the fake receiver has written to stderr so far.
    pub fn stderr_text(&self) -> String {
        std::fs::read_to_string(self.link.with_file_name("fake.stderr")).unwrap_or_default()
    }

    pub fn tee_bytes(&self) -> Vec<u8> {
        std::fs::read(&self.tee).unwrap_or_default()
    }

    pub fn tee_len(&self) -> u64 {
        std::fs::metadata(&self.tee).map_or(0, |m| m.len())
    }

    /// Wait for the fake to exit by itself (`--exit-after-end`).
    pub fn wait_exit(&mut self) -> ExitStatus {
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().expect("try_wait") {
                return status;
            }
            assert!(
                start.elapsed() < DEADLINE,
                "the fake receiver did not exit; stderr:\n{}",
                self.stderr_text()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Fake {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub struct Daemon {
    pub child: Child,
    pub state_dir: PathBuf,
    pub stderr: PathBuf,
    pub stdout: PathBuf,
    pub started: Instant,
}

impl Daemon {
    /// `packmap log --config CONFIG --port LINK --state-dir DIR/state`.
    pub fn start(dir: &Path, config_toml: &str, port: &Path) -> Daemon {
        Daemon::start_with(dir, config_toml, port, &[])
    }

    /// [`Daemon::start`] with more arguments (`--stop-after-idle S`).
    pub fn start_with(dir: &Path, config_toml: &str, port: &Path, extra: &[&str]) -> Daemon {
        let config = dir.join("packmap.toml");
        std::fs::write(&config, config_toml).expect("write the config");
        let state_dir = dir.join("state");
        let stderr = dir.join("daemon.stderr");
        let stdout = dir.join("daemon.stdout");
        let child = command()
            .args(["log", "--config"])
            .arg(&config)
            .arg("--port")
            .arg(port)
            .arg("--state-dir")
            .arg(&state_dir)
            .args(extra)
            .env_remove("NOTIFY_SOCKET")
            .env_remove("JOURNAL_STREAM")
            .env("RUST_LOG", "info")
            .stdout(File::create(&stdout).expect("stdout file"))
            .stderr(File::create(&stderr).expect("stderr file"))
            .spawn()
            .expect("spawn packmap log");
        Daemon {
            child,
            state_dir,
            stderr,
            stdout,
            started: Instant::now(),
        }
    }

    pub fn pid(&self) -> nix::unistd::Pid {
        nix::unistd::Pid::from_raw(self.child.id() as i32)
    }

    pub fn signal(&self, signal: nix::sys::signal::Signal) {
        nix::sys::signal::kill(self.pid(), signal).expect("signal the daemon");
    }

    /// Wait for the exit; returns the status and how long after `from` it came.
    pub fn wait_exit(&mut self, from: Instant) -> (ExitStatus, Duration) {
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().expect("try_wait") {
                return (status, from.elapsed());
            }
            assert!(
                start.elapsed() < DEADLINE,
                "the daemon did not exit; stderr:\n{}",
                self.stderr_text()
            );
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    pub fn stderr_text(&self) -> String {
        std::fs::read_to_string(&self.stderr).unwrap_or_default()
    }

    pub fn status(&self) -> Option<serde_json::Value> {
        let text = std::fs::read(self.state_dir.join("status.json")).ok()?;
        serde_json::from_slice(&text).ok()
    }

    pub fn status_field(&self, f: impl Fn(&serde_json::Value) -> bool) -> bool {
        self.status().is_some_and(|s| f(&s))
    }

    /// Wait for `status.json` to satisfy `f`.
    pub fn wait_status(&mut self, what: &str, f: impl Fn(&serde_json::Value) -> bool) {
        let start = Instant::now();
        loop {
            if self.status_field(&f) {
                return;
            }
            if let Some(status) = self.child.try_wait().expect("try_wait") {
                panic!(
                    "the daemon exited ({status}) while waiting for {what}; stderr:\n{}",
                    self.stderr_text()
                );
            }
            assert!(
                start.elapsed() < DEADLINE,
                "timed out waiting for {what}; status: {:?}\nstderr:\n{}",
                self.status(),
                self.stderr_text()
            );
            std::thread::sleep(POLL);
        }
    }

    /// The one session directory.
    pub fn session_dir(&self) -> PathBuf {
        let mut dirs: Vec<PathBuf> = std::fs::read_dir(self.state_dir.join("sessions"))
            .expect("sessions directory")
            .flatten()
            .map(|e| e.path())
            .collect();
        assert_eq!(dirs.len(), 1, "one session: {dirs:?}");
        dirs.pop().expect("one session")
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Files of a session directory ending in `suffix`, sorted.
pub fn files_ending(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("read the session directory")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect();
    out.sort();
    out
}

/// The Python interpreter with `mcap` and `jsonschema`: `$PACKMAP_PYTHON`, else
/// `<workspace>/.venv/bin/python`. Missing: a failure under CI, else a skip message and `None`.
pub fn python() -> Option<PathBuf> {
    let path = std::env::var_os("PACKMAP_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python"));
    if path.exists() {
        return Some(path);
    }
    external::missing(&format!(
        "the Python mcap checks: {} not found (set PACKMAP_PYTHON or install \
         tests/python/requirements.txt into .venv)",
        path.display()
    ));
    None
}

/// Run `tests/python/daemon_check.py ARGS…`; its JSON output.
pub fn python_check(python: &Path, args: &[String]) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/daemon_check.py");
    let out = Command::new(python)
        .arg(&script)
        .args(args)
        .output()
        .expect("run daemon_check.py");
    assert!(
        out.status.success(),
        "daemon_check.py {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("daemon_check.py prints JSON")
}

/// The raw channel of finished segments, concatenated, and the zero-length messages' offsets,
/// read with the Rust `mcap` crate (independent of the Python check).
pub fn raw_of(segments: &[PathBuf]) -> (Vec<u8>, Vec<usize>) {
    let mut raw = Vec::new();
    let mut gaps = Vec::new();
    for seg in segments {
        let data = std::fs::read(seg).expect("read a segment");
        for message in mcap::MessageStream::new(&data).expect("a finished MCAP") {
            let message = message.expect("a readable message");
            if message.channel.topic == "/novatel/raw" {
                if message.data.is_empty() {
                    gaps.push(raw.len());
                }
                raw.extend_from_slice(&message.data);
            }
        }
    }
    (raw, gaps)
}

/// JSON messages of one topic across segments.
pub fn records_of(segments: &[PathBuf], topic: &str) -> Vec<serde_json::Value> {
    let mut out = Vec::new();
    for seg in segments {
        let data = std::fs::read(seg).expect("read a segment");
        for message in mcap::MessageStream::new(&data).expect("a finished MCAP") {
            let message = message.expect("a readable message");
            if message.channel.topic == topic {
                out.push(serde_json::from_slice(&message.data).expect("JSON"));
            }
        }
    }
    out
}

/// Wait until the fake has said its scenario is over and the daemon has received every byte it sent.
pub fn wait_for_end_of_scenario(fake: &Fake, daemon: &Daemon) {
    wait_until(
        "the fake to announce the end and the daemon to catch up",
        DEADLINE,
        || {
            fake.stderr_text().contains("scenario ended: ")
                && daemon.status_field(|s| s["bytes"].as_u64() == Some(fake.tee_len()))
        },
    );
}

/// After a `drop-after`/`reappear-after` fault: wait for the fake's new pseudo-terminal, the daemon's
/// reconnection, and 3000 bytes recorded after it.
pub fn wait_for_reconnection_and_data(fake: &mut Fake, daemon: &mut Daemon) {
    fake.wait_announcement();
    daemon.wait_status("the reconnection", |s| {
        s["state"] == "recording" && s["reconnects"] == 1 && s["serial"]["link_up"] == true
    });
    let bytes_back = daemon.status().expect("status.json")["bytes"]
        .as_u64()
        .expect("bytes");
    daemon.wait_status("data after the reconnection", |s| {
        s["bytes"].as_u64().is_some_and(|b| b > bytes_back + 3000)
    });
}
