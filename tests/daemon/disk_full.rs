//! The state directory's disk fills up while recording, then frees (issue 15, recording.md §2.3): on
//! a small tmpfs the test can mount (as root; otherwise it skips with a message).
//! - While the disk is full, `packmap status` does not claim a healthy `recording`: it shows
//!   `disk_full`, or warns that status.json has not been updated.
//! - After space returns, the daemon writes again, and session.json lists the abandoned segment as
//!   recovered to its `.mcap`, with the messages it holds (it said `abandoned, messages 0`).
//! - The raw stream across the episode is a byte-exact prefix of what the receiver sent.

use crate::support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::support::daemon::*;
use nix::sys::signal::Signal;

const CONFIG: &str = r#"
[recording]
# the test fills the disk itself; the free-space floor would stop the daemon first
min_free_mib = 0.0

[daemon]
status_interval_ms = 200
"#;

/// A tmpfs mounted on a directory, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(at: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(at).ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(at)
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Tmpfs(at.to_path_buf()))
    }

    fn resize(&self, size: &str) {
        let ok = Command::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(&self.0)
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "remount {} with size {size}", self.0.display());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

/// Fills the file system of `path` until a write fails.
fn fill(path: &Path) {
    use std::io::Write;
    let mut f = std::fs::File::create(path).expect("filler");
    let block = vec![0u8; 64 << 10];
    while f.write_all(&block).is_ok() {}
    let _ = f.sync_all();
}

/// The `/novatel/raw` payloads of `segments` in file order, each sequence once; a repeated sequence
/// with other bytes fails the test.
fn raw_by_sequence(segments: &[PathBuf]) -> Vec<u8> {
    let mut seen = std::collections::HashMap::new();
    let mut raw = Vec::new();
    for seg in segments {
        let data = std::fs::read(seg).expect("read a segment");
        for message in mcap::MessageStream::new(&data).expect("a finished MCAP") {
            let message = message.expect("a readable message");
            if message.channel.topic != "/novatel/raw" {
                continue;
            }
            match seen.get(&message.sequence) {
                Some(earlier) => assert_eq!(
                    earlier,
                    &message.data.to_vec(),
                    "sequence {} recorded twice with different bytes",
                    message.sequence
                ),
                None => {
                    seen.insert(message.sequence, message.data.to_vec());
                    raw.extend_from_slice(&message.data);
                }
            }
        }
    }
    raw
}

fn status_text(state: &Path) -> String {
    let out = command()
        .args(["status", "--state-dir"])
        .arg(state)
        .output()
        .expect("packmap status");
    String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr)
}

#[test]
fn a_full_disk_is_shown_and_the_recovered_segment_is_listed() {
    let tmp = test_dir("diskfull");
    let dir = tmp.path().to_path_buf();
    let state = dir.join("state");
    let Some(tmpfs) = Tmpfs::mount(&state, "4m") else {
        eprintln!("skipping: cannot mount a tmpfs here (needs root and CAP_SYS_ADMIN)");
        support::external::log_skip("cannot mount a tmpfs here (needs root and CAP_SYS_ADMIN)");
        return;
    };
    let fake = Fake::start(&dir, 1.0, &[]);
    let mut daemon = Daemon::start(&dir, CONFIG, &fake.link);
    daemon.wait_status("recording", |s| s["state"] == "recording");
    let session = daemon.session_dir();

    fill(&state.join("filler"));
    wait_until("the daemon meets the full disk", DEADLINE, || {
        daemon.stderr_text().contains("disk full")
    });
    wait_until(
        "packmap status says the disk is full or its file is stale",
        Duration::from_secs(40),
        || {
            let text = status_text(&state);
            text.contains("disk_full") || text.contains("status.json not updated for")
        },
    );

    std::fs::remove_file(state.join("filler")).expect("remove the filler");
    tmpfs.resize("256m");
    wait_until("the daemon writes again", DEADLINE, || {
        daemon.stderr_text().contains("writing again")
    });
    daemon.wait_status("recording again", |s| s["state"] == "recording");
    daemon.signal(Signal::SIGTERM);
    let (exit, _) = daemon.wait_exit(Instant::now());
    assert!(exit.success(), "{exit}\n{}", daemon.stderr_text());

    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(session.join("session.json")).expect("session.json"),
    )
    .expect("session JSON");
    let segments = json["segments"].as_array().expect("segments");
    let recovered: Vec<_> = segments
        .iter()
        .filter(|s| s["state"] == "recovered")
        .collect();
    assert_eq!(recovered.len(), 1, "{segments:?}");
    let r = recovered[0];
    assert!(
        r["file"].as_str().is_some_and(|f| f.ends_with(".mcap")),
        "{r}"
    );
    assert!(r["messages"].as_u64().is_some_and(|m| m > 0), "{r}");
    assert!(
        session.join(r["file"].as_str().expect("file")).is_file(),
        "{r}"
    );
    assert!(
        segments.iter().all(|s| s["state"] != "abandoned"),
        "{segments:?}"
    );

    // Byte-exact across the episode: the recorded raw is a prefix of what the receiver sent. Items
    // that were not flushed when the disk filled are written again into the next segment with their
    // sequence (writer.rs), and the recovered `.part` may hold some of them too: a repeated sequence
    // must be an exact copy, and counts once (as readers count it).
    let parts = files_ending(&session, ".mcap");
    let raw = raw_by_sequence(&parts);
    let sent = fake.tee_bytes();
    assert!(!raw.is_empty());
    assert!(
        sent.starts_with(&raw),
        "recorded {} bytes are not a prefix of the {} sent",
        raw.len(),
        sent.len()
    );
    drop(tmpfs);
}
