//! systemd notification (recording.md §3.3 `notify_protocol`, with issue 17's start-up): with
//! `NOTIFY_SOCKET` bound to a datagram socket and `WATCHDOG_USEC=2000000`, the daemon sends
//! `READY=1` with `STATUS=waiting for <port>` while no receiver is plugged in (so `systemctl start`
//! returns at once), pings the watchdog while it waits (each open attempt is progress), tells the
//! end of the set-up by `STATUS=set-up done…` after the last set-up `<OK`, then `STATUS=recording…`
//! lines, `WATCHDOG=1` while bytes arrive — and none while the receiver pauses for 3 s (the pings
//! stop once nothing arrived for half the period) — and `STOPPING=1`.

use std::os::unix::net::UnixDatagram;
use std::process::Stdio;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use crate::support::daemon::*;
use nix::sys::signal::Signal;

fn unix_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64
}

#[test]
fn ready_while_waiting_for_the_port_set_up_told_by_status_watchdog_while_bytes_arrive() {
    let tmp = test_dir("notify");
    let dir = tmp.path().to_path_buf();
    let socket_path = dir.join("notify.sock");
    let socket = UnixDatagram::bind(&socket_path).expect("bind the notify socket");
    socket
        .set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    let received: Arc<Mutex<Vec<(u64, String)>>> = Arc::default();
    {
        let received = received.clone();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            loop {
                match socket.recv(&mut buf) {
                    Ok(n) => {
                        let text = String::from_utf8_lossy(&buf[..n]).into_owned();
                        received.lock().unwrap().push((unix_ns(), text));
                    }
                    Err(e)
                        if e.kind() == std::io::ErrorKind::WouldBlock
                            || e.kind() == std::io::ErrorKind::TimedOut => {}
                    Err(_) => break,
                }
            }
        });
    }
    // Open attempts every 0.1–0.5 s: progress within half the 2 s watchdog period while waiting.
    let config = dir.join("packmap.toml");
    std::fs::write(
        &config,
        "[serial]\nreopen_min_ms = 100\nreopen_max_ms = 500\n",
    )
    .unwrap();
    // The fake receiver's link (Fake::start), absent until the fake starts.
    let link = dir.join("novatel");
    let state_dir = dir.join("state");
    let mut child = command()
        .arg("log")
        .arg("--config")
        .arg(&config)
        .arg("--port")
        .arg(&link)
        .arg("--state-dir")
        .arg(&state_dir)
        .env("NOTIFY_SOCKET", &socket_path)
        .env("WATCHDOG_USEC", "2000000")
        .env_remove("WATCHDOG_PID")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn packmap log");
    let has = |what: &str| {
        received
            .lock()
            .unwrap()
            .iter()
            .any(|(_, m)| m.contains(what))
    };
    // No receiver yet: ready, saying what it waits for, and the watchdog is served meanwhile.
    wait_until("READY=1 without a receiver", DEADLINE, || has("READY=1"));
    let waiting = format!("STATUS=waiting for {}", link.display());
    {
        let messages = received.lock().unwrap();
        let ready = messages
            .iter()
            .find(|(_, m)| m.contains("READY=1"))
            .unwrap();
        assert!(
            ready.1.contains(&waiting),
            "READY=1 without {waiting}: {ready:?}"
        );
    }
    let ready_at = unix_ns();
    wait_until("pings while waiting for the port", DEADLINE, || {
        received
            .lock()
            .unwrap()
            .iter()
            .any(|(t, m)| *t > ready_at && m.contains("WATCHDOG=1"))
    });
    assert!(
        !state_dir.join("sessions").exists(),
        "a session before the port appeared"
    );
    let spawned = unix_ns();
    // The fake stops sending from 8 s to 11 s after it starts.
    let fake = Fake::start(&dir, 1.0, &["--fault", "pause=8+3"]);
    assert_eq!(fake.link, link);
    let announced = unix_ns();
    wait_until("STATUS=set-up done", DEADLINE, || has("STATUS=set-up done"));
    // Past the pause, with pings again afterwards.
    let pause_end = announced + 11_000_000_000;
    wait_until("pings after the pause", DEADLINE, || {
        received
            .lock()
            .unwrap()
            .iter()
            .any(|(t, m)| *t > pause_end + 1_000_000_000 && m.contains("WATCHDOG=1"))
    });
    let pid = nix::unistd::Pid::from_raw(child.id() as i32);
    nix::sys::signal::kill(pid, Signal::SIGTERM).unwrap();
    assert!(child.wait().unwrap().success());
    wait_until("STOPPING=1", DEADLINE, || has("STOPPING=1"));
    let messages = received.lock().unwrap().clone();

    // READY=1 came before the first set-up exchange, the set-up's end after the last one (their host
    // times are in the recording).
    let session = std::fs::read_dir(state_dir.join("sessions"))
        .unwrap()
        .flatten()
        .next()
        .unwrap()
        .path();
    let segments = files_ending(&session, ".mcap");
    let responses = records_of(&segments, "/receiver/response");
    let setup_times = || {
        responses
            .iter()
            .filter(|r| r["phase"] == "setup")
            .map(|r| r["host_time_ns"].as_u64().unwrap())
    };
    let first_response = setup_times().min().unwrap();
    let last_ok = responses
        .iter()
        .filter(|r| r["phase"] == "setup" && r["outcome"] == "ok")
        .map(|r| r["host_time_ns"].as_u64().unwrap())
        .max()
        .unwrap();
    let at = |what: &str| {
        messages
            .iter()
            .find(|(_, m)| m.contains(what))
            .unwrap_or_else(|| panic!("no {what} in {messages:?}"))
            .0
    };
    assert!(
        at("READY=1") < first_response,
        "READY=1 after the set-up began"
    );
    assert_eq!(
        messages
            .iter()
            .filter(|(_, m)| m.contains("READY=1"))
            .count(),
        1,
        "READY=1 more than once: {messages:?}"
    );
    assert!(
        at("STATUS=set-up done") >= last_ok,
        "set-up told done before the last <OK"
    );
    assert!(
        messages
            .iter()
            .any(|(_, m)| m.starts_with("STATUS=setting up the receiver on")),
        "{messages:?}"
    );
    assert!(
        messages
            .iter()
            .any(|(_, m)| m.starts_with("STATUS=recording")),
        "{messages:?}"
    );
    // Pings before the pause, none from pause start + half the period (+ one 0.5 s tick) to its end.
    let quiet = (
        announced + 8_000_000_000 + 1_600_000_000,
        spawned + 11_000_000_000,
    );
    assert!(
        messages
            .iter()
            .any(|(t, m)| *t < announced + 8_000_000_000 && m.contains("WATCHDOG=1")),
        "pings while bytes arrive"
    );
    let during: Vec<_> = messages
        .iter()
        .filter(|(t, m)| *t > quiet.0 && *t < quiet.1 && m.contains("WATCHDOG=1"))
        .collect();
    assert!(during.is_empty(), "pings during the pause: {during:?}");
    let _ = Instant::now();
}
