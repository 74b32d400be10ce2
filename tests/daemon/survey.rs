//! A simulated survey recorded end to end through a pseudo-terminal (recording.md §5
//! `raw_byte_exact`, `marks_count`, `rotation`, `sigterm_clean`): the fake receiver plays the demo
//! scenario at 10× and then idles; the daemon records it across several segments; SIGTERM finishes
//! the last one within 2 s. Then:
//! - the concatenated `/novatel/raw` equals the fake's `--tee` byte for byte;
//! - marks, fixes, BESTPOS, compass and time records equal what `packmap replay` makes of the tee,
//!   and the 12 marks of the scenario are numbered 1…12;
//! - every segment opens with Python's `make_reader`, its summary count equals the messages
//!   iterated, every JSON record passes its schema, sequences run on across segments;
//! - `packmap status` reports the session while recording and after the stop.

use std::time::{Duration, Instant};

use crate::support::daemon::*;
use nix::sys::signal::Signal;

const CONFIG: &str = r#"
[recording]
# a new segment every 1.8 s: the ~9 s survey spans at least 3 segments
rotate_duration_min = 0.03

[daemon]
status_interval_ms = 200
stats_interval_s = 1.0
"#;

#[test]
fn survey_recorded_exactly_across_segments_and_sigterm_finishes_cleanly() {
    let tmp = test_dir("survey");
    let dir = tmp.path().to_path_buf();
    let fake = Fake::start(&dir, 10.0, &[]);
    let mut daemon = Daemon::start(&dir, CONFIG, &fake.link);
    daemon.wait_status("recording", |s| s["state"] == "recording");

    // While recording: `packmap status --json` shows the session.
    let out = command()
        .args(["status", "--json", "--state-dir"])
        .arg(&daemon.state_dir)
        .output()
        .expect("packmap status");
    assert!(out.status.success());
    let status: serde_json::Value = serde_json::from_slice(&out.stdout).expect("status JSON");
    assert_eq!(status["state"], "recording");
    assert_eq!(status["receiver"]["family"], "oem7");
    assert!(
        status["file"]
            .as_str()
            .is_some_and(|f| f.ends_with(".mcap.part"))
    );

    // The scenario is over when all 12 marks are in and the tee has stopped growing; then the
    // daemon has everything once its byte count equals the tee's.
    // Mid-survey the compass rate `status` shows is the stream's (issue 17: 18 Hz was shown for
    // a 30 Hz compass). Read at the 6th mark, compared with the recorded records below.
    daemon.wait_status("the 6th mark", |s| s["marks"].as_u64() >= Some(6));
    let live_rate = daemon.status().expect("status.json")["attitude_hz"]
        .as_f64()
        .expect("attitude_hz");

    // The scenario is over when the fake says so; then the daemon has everything once its byte
    // count equals the tee's.
    daemon.wait_status("the 12 marks", |s| s["marks"] == 12);
    wait_for_end_of_scenario(&fake, &daemon);
    let term = Instant::now();
    daemon.signal(Signal::SIGTERM);
    let (status, took) = daemon.wait_exit(term);
    assert!(
        status.success(),
        "exit {status}; stderr:\n{}",
        daemon.stderr_text()
    );
    assert!(
        took <= Duration::from_secs(2),
        "SIGTERM → exit took {took:?}"
    );

    let session = daemon.session_dir();
    assert!(
        files_ending(&session, ".part").is_empty(),
        "no .part after a clean stop"
    );
    let segments = files_ending(&session, ".mcap");
    assert!(segments.len() >= 3, "rotation: {segments:?}");

    let tee = fake.tee_bytes();
    let (raw, gaps) = raw_of(&segments);
    assert!(gaps.is_empty(), "no link loss in this run");
    assert_eq!(raw.len(), tee.len(), "raw bytes vs tee bytes");
    assert!(
        raw == tee,
        "the raw channel equals the bytes the fake receiver sent"
    );

    let session_json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(session.join("session.json")).unwrap()).unwrap();
    assert_eq!(session_json["state"], "stopped");
    assert!(session_json["stopped_utc"].is_string());
    let entries = session_json["segments"].as_array().unwrap();
    assert_eq!(entries.len(), segments.len());
    assert!(entries.iter().all(|e| e["state"] == "finished"));
    assert_eq!(session_json["marks"], 12);

    let marks = records_of(&segments, "/camera/mark");
    let numbers: Vec<u64> = marks
        .iter()
        .map(|m| m["mark_number"].as_u64().unwrap())
        .collect();
    assert_eq!(numbers, (1..=12).collect::<Vec<_>>());

    // The rate of the recorded compass records, on their receiver time, is what status showed.
    let times: Vec<f64> = records_of(&segments, "/attitude/record")
        .iter()
        .filter(|r| r["valid"] == true)
        .filter_map(|r| r["gps_seconds"].as_f64())
        .collect();
    let span = times.last().unwrap() - times.first().unwrap();
    let recorded_rate = (times.len() - 1) as f64 / span;
    assert!(
        (recorded_rate - 30.0).abs() < 0.3,
        "the scenario's compass runs at 30 Hz; recorded {recorded_rate:.2} Hz"
    );
    assert!(
        (live_rate - recorded_rate).abs() < 0.02 * recorded_rate,
        "status showed {live_rate:.2} Hz while the recorded rate is {recorded_rate:.2} Hz"
    );

    // The journal's last word: a summary and the next step; plain text in a file.
    let stderr = daemon.stderr_text();
    let summary = stderr
        .lines()
        .find(|l| l.contains(" ended (stopped): "))
        .unwrap_or_else(|| panic!("no end-of-session summary in:\n{stderr}"));
    assert!(summary.contains("12 marks (0 without a fix)"), "{summary}");
    assert!(
        summary.contains(&format!("{} bytes", tee.len())),
        "{summary}"
    );
    assert!(summary.contains("next: packmap project new "), "{summary}");
    assert!(!stderr.contains('\x1b'), "no colour codes in a log file");
    // status.json itself says stopped, not only `packmap status` (issue 17).
    assert_eq!(daemon.status().expect("status.json")["state"], "stopped");

    // The same bytes through `packmap replay`: the decoded topics count the same.
    let replayed = dir.join("replayed.mcap");
    let out = command()
        .arg("replay")
        .arg(&fake.tee)
        .arg("-o")
        .arg(&replayed)
        .arg("--quiet")
        .output()
        .expect("packmap replay");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for topic in [
        "/camera/mark",
        "/gnss/markpos",
        "/gnss/fix",
        "/gnss/bestpos",
        "/attitude/record",
        "/receiver/time",
    ] {
        let live = records_of(&segments, topic).len();
        let again = records_of(std::slice::from_ref(&replayed), topic).len();
        assert_eq!(
            live, again,
            "{topic}: recorded {live}, replay of the tee {again}"
        );
        assert!(live > 0, "{topic} recorded");
    }

    // After the stop, `packmap status` says so.
    let out = command()
        .args(["status", "--json", "--state-dir"])
        .arg(&daemon.state_dir)
        .output()
        .expect("packmap status");
    let status: serde_json::Value = serde_json::from_slice(&out.stdout).expect("status JSON");
    assert_eq!(status["state"], "stopped");
    assert_eq!(status["marks"], 12);

    if let Some(python) = python() {
        let mut args = vec!["--tee".to_string(), fake.tee.display().to_string()];
        args.extend(segments.iter().map(|s| s.display().to_string()));
        let check = python_check(&python, &args);
        assert_eq!(check["raw_bytes"].as_u64(), Some(tee.len() as u64));
        assert_eq!(check["counts"]["/camera/mark"], 12);
        assert_eq!(check["zero_length_raw"], 0);
    }
}
