//! Set-up failures stop start-up (recording.md §3.2 step 5, §5 `setup_error`, `no_response`,
//! `exclusive_port`): exit 1 with a message naming the command (and the receiver's `<ERROR` text, or
//! the baud and path), no `READY`, a `failed` session whose exchange is kept in a finished segment;
//! a second daemon on the same state directory exits 1 naming the holder.

use crate::support;

use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::support::daemon::*;
use nix::sys::signal::Signal;

/// One at a time: the start-up time limit is about the daemon, not about three daemons and three
/// fake receivers sharing a loaded CI machine.
static SERIAL: Mutex<()> = Mutex::new(());

#[test]
fn a_rejected_command_stops_start_up_naming_it_and_keeps_the_exchange() {
    let _one = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let tmp = test_dir("setup-error");
    let dir = tmp.path().to_path_buf();
    let fake = Fake::start(&dir, 1.0, &["--fault", "error-on=LOG COM1 TIMEB"]);
    let mut daemon = Daemon::start(&dir, "", &fake.link);
    let (status, took) = daemon.wait_exit(daemon.started);
    assert_eq!(status.code(), Some(1), "{}", daemon.stderr_text());
    assert!(took < Duration::from_secs(5), "exit after {took:?}");
    let stderr = daemon.stderr_text();
    assert!(
        stderr.contains("packmap: receiver rejected \"LOG COM1 TIMEB ONTIME 1\": <ERROR:")
            && stderr.contains("(command 8 of 15)"),
        "{stderr}"
    );

    let session = daemon.session_dir();
    let session_json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(session.join("session.json")).unwrap()).unwrap();
    assert_eq!(session_json["state"], "failed");
    assert!(
        session_json["errors"][0]
            .as_str()
            .unwrap()
            .contains("LOG COM1 TIMEB")
    );
    let segments = files_ending(&session, ".mcap");
    assert_eq!(
        segments.len(),
        1,
        "the set-up is recorded in a finished segment"
    );
    let rejected = records_of(&segments, "/receiver/response")
        .into_iter()
        .find(|r| r["outcome"] == "error")
        .expect("the rejection is recorded");
    assert_eq!(rejected["command"], "LOG COM1 TIMEB ONTIME 1");
    assert!(
        rejected["response"]
            .as_str()
            .unwrap()
            .starts_with("<ERROR:")
    );
    // Nothing the daemon read is missing: raw is a byte-exact prefix of what the fake sent and
    // holds the rejection.
    let tee = fake.tee_bytes();
    let (raw, _) = raw_of(&segments);
    assert!(raw == tee[..raw.len()]);
    assert!(raw.windows(7).any(|w| w == b"<ERROR:"));
}

#[test]
fn silence_stops_start_up_after_three_attempts_naming_command_baud_and_path() {
    let _one = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let tmp = test_dir("no-response");
    let dir = tmp.path().to_path_buf();
    let fake = Fake::start(&dir, 1.0, &["--fault", "silent"]);
    let config = "[serial]\ndiscover_baud = false\n[receiver]\ncommand_timeout_ms = 300\n";
    let mut daemon = Daemon::start(&dir, config, &fake.link);
    let (status, _) = daemon.wait_exit(daemon.started);
    assert_eq!(status.code(), Some(1));
    let stderr = daemon.stderr_text();
    let expected = format!(
        "no response to \"UNLOGALL COM1 TRUE\" after 3 attempts at 115200 baud on {}",
        fake.link.display()
    );
    assert!(stderr.contains(&expected), "{stderr}");
    let segments = files_ending(&daemon.session_dir(), ".mcap");
    let attempts = records_of(&segments, "/receiver/response")
        .into_iter()
        .filter(|r| r["command"] == "UNLOGALL COM1 TRUE" && r["outcome"] == "timeout")
        .count();
    assert_eq!(attempts, 3);
}

#[test]
fn a_second_daemon_on_the_same_state_directory_is_refused_as_busy() {
    let _one = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let tmp = test_dir("exclusive");
    let dir = tmp.path().to_path_buf();
    let fake = Fake::start(&dir, 1.0, &[]);
    let mut first = Daemon::start(&dir, "", &fake.link);
    first.wait_status("recording", |s| s["state"] == "recording");
    // Same state directory: the lock holds.
    let mut second = command()
        .args(["log", "--port"])
        .arg(&fake.link)
        .arg("--state-dir")
        .arg(&first.state_dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let out = {
        let start = Instant::now();
        loop {
            if second.try_wait().unwrap().is_some() {
                break second.wait_with_output().unwrap();
            }
            assert!(start.elapsed() < DEADLINE, "the second daemon did not exit");
            std::thread::sleep(Duration::from_millis(20));
        }
    };
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("busy") && stderr.contains(&format!("pid {}", first.child.id())),
        "{stderr}"
    );
    first.signal(Signal::SIGTERM);
    let (status, _) = first.wait_exit(Instant::now());
    assert!(status.success());
}

#[test]
fn check_and_log_apply_the_same_domains_to_the_command_line() {
    let run = |args: &[&str]| command().args(args).output().expect("run packmap");
    let out = run(&["log", "--check", "--baud", "7"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("serial.baud: 7 is not a rate"), "{err}");
    // A buffer no machine can allocate is refused by --check, before `log` would try.
    let tmp = support::external::temp_dir("read-buffer");
    let config = tmp.path().join("packmap.toml");
    std::fs::write(&config, "[serial]\nread_buffer_bytes = 1000000000000\n").expect("write");
    for args in [
        &["log", "--check", "--config"][..],
        &["log", "--config"][..],
    ] {
        let mut args = args.to_vec();
        args.push(config.to_str().expect("utf-8"));
        let out = run(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("serial.read_buffer_bytes: 1000000000000 is outside 64 … 1048576"),
            "{err}"
        );
    }
}

#[test]
fn recover_names_a_path_it_cannot_read() {
    let out = command()
        .args(["recover", "/nonexistent/packmap-session"])
        .output()
        .expect("run packmap");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nonexistent/packmap-session: "), "{err}");
    assert!(err.contains("1 of 1 paths could not be read"), "{err}");
    assert!(!err.contains("of 0 files"), "{err}");
}
