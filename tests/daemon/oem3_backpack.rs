//! The thesis' own receiver end to end (issue 20): a NovAtel MiLLennium (OEM3) backpack, simulated
//! (`config/scenarios/demo-oem3.toml`: the demo survey, same sensors and seed, through a MiLLennium)
//! and recorded.
//!
//! - The simulated stream decodes to the simulator's truth: one MKTB per exposure, one COM2B per
//!   compass record (the MiLLennium closes a chunk on each CR, novatel.md §6.4), RGEB and POSB at
//!   1 Hz, a `Com1>` prompt per set-up command and nothing else unknown; the replayed session's
//!   marks carry the full GPS week (373 on the wire, 2421 unwrapped) and the truth's mark times.
//! - RTKLIB (`convbin -r oem3`) reads the simulated RGEB epochs exactly.
//! - `packmap log` sets up the fake MiLLennium with the plan `log --check` prints, records it byte
//!   for byte, and `project new` → `postprocess` → `adjust` give the check-point accuracy of the same
//!   survey recorded through an OEM7.
//! - A rejected MiLLennium command stops start-up naming it and the receiver's text; a replugged
//!   line is one gap and a second, complete set-up.

use crate::support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::support::daemon::*;
use nix::sys::signal::Signal;

const SCENARIO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/config/scenarios/demo-oem3.toml"
);
const CONFIG: &str = "[receiver]\nfamily = \"oem3\"\n\n[daemon]\nstatus_interval_ms = 200\n";
/// The set-up commands of the scenario's `stream.gps` (novatel.md §6.4), each answered `Com1>\r\n`.
const SETUP_COMMANDS: usize = 9;

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(
        &std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `simulate --scenario SCENARIO -o DIR/NAME` (the embedded OEM7 demo when `scenario` is `None`).
fn simulate(dir: &Path, name: &str, scenario: Option<&str>) -> PathBuf {
    let mut args = vec!["simulate", "-o", name];
    if let Some(s) = scenario {
        args.extend(["--scenario", s]);
    }
    let out = run_in(&args, dir);
    assert!(out.status.success(), "{}", text(&out));
    dir.join(name)
}

/// GPS seconds (whole weeks included) of the truth's `receiver` timeline entry `key`.
fn truth_time(truth: &serde_json::Value, key: &str) -> f64 {
    let t = &truth["receiver"][key];
    t[0].as_f64().expect("week") * 604_800.0 + t[1].as_f64().expect("seconds")
}

#[test]
fn simulated_millennium_stream_decodes_to_the_truth() {
    let tmp = test_dir("oem3-decode");
    let sim = simulate(tmp.path(), "sim", Some(SCENARIO));
    let truth = json(&sim.join("truth.json"));
    assert_eq!(truth["receiver"]["family"], "oem3");
    let out = run_in(["decode", "--json", "sim/stream.gps"], tmp.path());
    assert!(out.status.success(), "{}", text(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("decode JSON");
    let count = |name: &str| summary["by_message"][name].as_u64().unwrap_or(0);
    let exposures = truth["exposures"].as_array().unwrap().len() as u64;
    assert_eq!(exposures, 12);
    assert_eq!(count("MKTB"), exposures);
    assert_eq!(count("COM2B"), truth["attitude_records"].as_u64().unwrap());
    assert_eq!(
        summary["attitude"]["COM2"]["records"],
        truth["attitude_records"]
    );
    // RGEB at every whole second once the receiver knows the time; POSB at every whole second.
    let (start, known, end) = (
        truth_time(&truth, "start"),
        truth_time(&truth, "time_known"),
        truth_time(&truth, "end"),
    );
    let whole = |from: f64| (end.floor() - from.ceil()) as u64 + 1;
    assert_eq!(count("RGEB"), whole(known));
    assert_eq!(count("POSB"), whole(start));
    assert_eq!(summary["by_message"].as_object().unwrap().len(), 4);
    assert_eq!(summary["crc_errors"], 0);
    assert_eq!(summary["decode_errors"], 0);
    assert_eq!(
        summary["responses"], 0,
        "OEM3 has no <OK: a prompt acknowledges"
    );
    assert_eq!(
        summary["unknown_bytes"].as_u64(),
        Some(7 * SETUP_COMMANDS as u64),
        "Com1>\r\n per command"
    );

    // The replayed session: marks numbered 1…12 with the unwrapped week, at the truth's mark times
    // (MKTB seconds are on the 49 ns grid; GPS = receiver time − clock offset).
    let marks = records_of(&[sim.join("session.mcap")], "/camera/mark");
    assert_eq!(marks.len() as u64, exposures);
    for (m, t) in marks.iter().zip(truth["exposures"].as_array().unwrap()) {
        assert_eq!(m["header"]["format"], "oem3");
        assert_eq!(m["gps_week"], 2421, "{m}");
        assert_eq!(m["gps_week"], t["mark_gps_week"]);
        assert_eq!(m["clock_status"], "VALID");
        let got = m["gps_seconds"].as_f64().unwrap();
        let want = t["mark_gps_seconds"].as_f64().unwrap();
        assert!(
            (got - want).abs() <= 24.5e-9 + 1e-9,
            "mark {}: {got} vs {want}",
            m["mark_number"]
        );
    }
    let compass = records_of(&[sim.join("session.mcap")], "/attitude/record");
    assert_eq!(
        compass.len() as u64,
        truth["attitude_records"].as_u64().unwrap()
    );
    assert!(
        compass
            .iter()
            .all(|r| r["valid"] == true && r["gps_week"] == 2421)
    );
    let fixes = records_of(&[sim.join("session.mcap")], "/gnss/bestpos");
    assert_eq!(fixes.len() as u64, whole(start));
    assert!(fixes.iter().all(|f| f["gps_week"] == 2421));
}

/// `YYYY MM DD hh mm ss.sssssss` (GPS time) → GPS seconds since the GPS epoch.
fn rinex_epoch_seconds(fields: &[&str]) -> f64 {
    let n = |i: usize| fields[i].parse::<f64>().expect("epoch field");
    let (y, m, d) = (n(0) as i64, n(1) as i64, n(2) as i64);
    // Days from 1970-01-01 (Hinnant's civil algorithm), then from 1980-01-06.
    let (y, m) = if m <= 2 { (y - 1, m + 9) } else { (y, m - 3) };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let doy = (153 * m + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468 - 3657;
    days as f64 * 86_400.0 + n(3) * 3600.0 + n(4) * 60.0 + n(5)
}

#[test]
fn rtklib_convbin_reads_the_simulated_rgeb_epochs() {
    if Command::new("convbin").arg("-h").output().is_err() {
        support::external::missing(
            "the OEM3 RINEX check: convbin is not installed (apt-get install rtklib)",
        );
        return;
    }
    let tmp = test_dir("oem3-convbin");
    let sim = simulate(tmp.path(), "sim", Some(SCENARIO));
    let truth = json(&sim.join("truth.json"));
    let out = Command::new("convbin")
        .current_dir(&sim)
        .args(["-r", "oem3", "-v", "3.03", "-d", "rinex", "stream.gps"])
        .output()
        .expect("convbin runs");
    assert!(out.status.success(), "{}", text(&out));
    let obs = std::fs::read_dir(sim.join("rinex"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|x| x == "obs"))
        .expect("convbin wrote an observation file");
    let rinex = std::fs::read_to_string(&obs).unwrap();
    let epochs: Vec<f64> = rinex
        .lines()
        .filter_map(|l| l.strip_prefix("> "))
        .map(|l| rinex_epoch_seconds(&l.split_whitespace().take(6).collect::<Vec<_>>()))
        .collect();
    let (known, end) = (truth_time(&truth, "time_known"), truth_time(&truth, "end"));
    let want: Vec<f64> = (known.ceil() as i64..=end.floor() as i64)
        .map(|s| s as f64)
        .collect();
    assert_eq!(epochs.len(), want.len(), "RINEX epochs vs the RGEB truth");
    for (a, b) in epochs.iter().zip(&want) {
        assert!((a - b).abs() < 1e-6, "epoch {a} vs {b}");
    }
    // Every epoch holds the scenario's 12 satellites.
    let sats = rinex
        .lines()
        .filter(|l| l.starts_with("> "))
        .all(|l| l.split_whitespace().nth(8) == Some("12"));
    assert!(sats, "12 satellites per epoch");
}

/// The commands `packmap log --check` lists for a configuration.
fn planned_commands(dir: &Path, config_toml: &str) -> Vec<String> {
    let config = dir.join("check.toml");
    std::fs::write(&config, config_toml).unwrap();
    let out = run_in(
        ["log", "--check", "--config", config.to_str().unwrap()],
        dir,
    );
    assert!(out.status.success(), "{}", text(&out));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| {
            let (n, command) = l.trim_start().split_once("  ")?;
            n.parse::<u32>().ok().map(|_| command.trim().to_string())
        })
        .collect()
}

/// Project, post-processing and adjustment of `session` with the survey in `sim`; adjust's summary.
fn process(dir: &Path, session: &str, sim: &str, name: &str) -> serde_json::Value {
    let project = format!("{name}/project.toml");
    let steps: [Vec<String>; 3] = [
        [
            "project",
            "new",
            session,
            "--images",
            &format!("{sim}/images.txt"),
            "--trajectory",
            &format!("{sim}/trajectory.pos"),
            "--like",
            &format!("{sim}/project.toml"),
            "-o",
            &project,
        ]
        .map(String::from)
        .to_vec(),
        [
            "postprocess",
            "--project",
            &project,
            "-o",
            &format!("{name}/out"),
            "--quiet",
        ]
        .map(String::from)
        .to_vec(),
        [
            "adjust",
            "--project",
            &project,
            "-o",
            &format!("{name}/adjusted"),
        ]
        .map(String::from)
        .to_vec(),
    ];
    for args in steps {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = run_in(&args, dir);
        assert!(out.status.success(), "{args:?}: {}", text(&out));
    }
    json(&dir.join(name).join("adjusted/summary.json"))
}

#[test]
fn daemon_records_a_millennium_survey_and_it_adjusts_as_the_oem7_one() {
    let tmp = test_dir("oem3-survey");
    let dir = tmp.path().to_path_buf();
    simulate(&dir, "sim", Some(SCENARIO));
    simulate(&dir, "sim7", None);

    let fake = Fake::start(&dir, 10.0, &["--scenario", SCENARIO]);
    let mut daemon = Daemon::start(&dir, CONFIG, &fake.link);
    daemon.wait_status("recording", |s| s["state"] == "recording");
    daemon.wait_status("the 12 marks", |s| s["marks"] == 12);
    wait_for_end_of_scenario(&fake, &daemon);
    let status = daemon.status().expect("status.json");
    assert_eq!(status["receiver"]["family"], "oem3");
    let term = Instant::now();
    daemon.signal(Signal::SIGTERM);
    let (exit, _) = daemon.wait_exit(term);
    assert!(exit.success(), "{}", daemon.stderr_text());

    let session = daemon.session_dir();
    // No TIME log on a MiLLennium: the host clock is checked against POSB's GPS time.
    assert!(
        json(&session.join("session.json"))["host_minus_gps_ms"].is_number(),
        "host_minus_gps_ms from POSB"
    );
    let segments = files_ending(&session, ".mcap");
    let (raw, gaps) = raw_of(&segments);
    assert!(gaps.is_empty());
    assert!(raw == fake.tee_bytes(), "raw equals what the fake sent");

    // The set-up transcript is the plan, each command acknowledged by the prompt.
    let plan = planned_commands(&dir, CONFIG);
    assert_eq!(plan.len(), 10, "{plan:?}");
    let setup: Vec<serde_json::Value> = records_of(&segments, "/receiver/response")
        .into_iter()
        .filter(|r| r["phase"] == "setup" && r["index"].as_u64() > Some(0))
        .collect();
    let sent: Vec<&str> = setup
        .iter()
        .map(|r| r["command"].as_str().unwrap())
        .collect();
    assert_eq!(sent, plan);
    assert!(
        setup
            .iter()
            .all(|r| r["outcome"] == "ok" && r["response"] == "Com1>"),
        "{setup:?}"
    );

    let marks = records_of(&segments, "/camera/mark");
    let numbers: Vec<u64> = marks
        .iter()
        .map(|m| m["mark_number"].as_u64().unwrap())
        .collect();
    assert_eq!(numbers, (1..=12).collect::<Vec<_>>());
    assert!(marks.iter().all(|m| m["gps_week"] == 2421));

    // The same chain on the recorded OEM3 session and on the OEM7 recording of the same survey.
    let oem3 = process(&dir, &session.display().to_string(), "sim", "oem3");
    let oem7 = process(&dir, "sim7/session.mcap", "sim7", "oem7");
    assert_eq!(oem3["photos"], 12);
    assert_eq!(oem3["check_points"], 13);
    for key in ["sigma0", "horizontal_rmse_m", "vertical_rmse_m"] {
        let (a, b) = (oem3[key].as_f64().unwrap(), oem7[key].as_f64().unwrap());
        assert!((a - b).abs() < 1e-4, "{key}: OEM3 {a}, OEM7 {b}");
    }
    eprintln!(
        "OEM3: σ0 {:.4}, H {:.4} m, V {:.4} m; OEM7: σ0 {:.4}, H {:.4} m, V {:.4} m",
        oem3["sigma0"],
        oem3["horizontal_rmse_m"],
        oem3["vertical_rmse_m"],
        oem7["sigma0"],
        oem7["horizontal_rmse_m"],
        oem7["vertical_rmse_m"]
    );
}

#[test]
fn a_rejected_millennium_command_stops_start_up_naming_it() {
    let tmp = test_dir("oem3-reject");
    let dir = tmp.path().to_path_buf();
    let fake = Fake::start(
        &dir,
        1.0,
        &["--scenario", SCENARIO, "--fault", "error-on=LOG COM1 MKTB"],
    );
    let mut daemon = Daemon::start(&dir, CONFIG, &fake.link);
    let (exit, _) = daemon.wait_exit(daemon.started);
    assert_eq!(exit.code(), Some(1), "{}", daemon.stderr_text());
    let stderr = daemon.stderr_text();
    assert!(
        stderr.contains("receiver rejected \"LOG COM1 MKTB ONNEW\": Invalid Command Option")
            && stderr.contains("(command 8 of 10)"),
        "{stderr}"
    );
    let segments = files_ending(&daemon.session_dir(), ".mcap");
    let rejected = records_of(&segments, "/receiver/response")
        .into_iter()
        .find(|r| r["outcome"] == "error")
        .expect("the rejection is recorded");
    assert_eq!(rejected["command"], "LOG COM1 MKTB ONNEW");
    assert_eq!(rejected["prompt"], "Com1>");
}

#[test]
fn a_replugged_millennium_is_one_gap_and_a_second_set_up() {
    let tmp = test_dir("oem3-replug");
    let dir = tmp.path().to_path_buf();
    let mut fake = Fake::start(
        &dir,
        1.0,
        &[
            "--scenario",
            SCENARIO,
            "--fault",
            "drop-after=5",
            "--fault",
            "reappear-after=8",
        ],
    );
    let mut daemon = Daemon::start(&dir, CONFIG, &fake.link);
    daemon.wait_status("recording", |s| s["state"] == "recording");
    // Some data after the reconnection, then stop.
    wait_for_reconnection_and_data(&mut fake, &mut daemon);
    daemon.signal(Signal::SIGTERM);
    let (exit, _) = daemon.wait_exit(Instant::now());
    assert!(exit.success(), "{}", daemon.stderr_text());

    let session = daemon.session_dir();
    let segments = files_ending(&session, ".mcap");
    let session_json = json(&session.join("session.json"));
    assert_eq!(session_json["gaps"].as_array().unwrap().len(), 1);
    let responses = records_of(&segments, "/receiver/response");
    for phase in ["setup", "reconnect"] {
        assert!(
            responses.iter().any(|r| r["phase"] == phase
                && r["command"] == "LOG COM1 COM2B ONCHANGED"
                && r["outcome"] == "ok"),
            "a complete {phase} set-up"
        );
    }
    let tee = fake.tee_bytes();
    let (raw, gap_offsets) = raw_of(&segments);
    assert_eq!(gap_offsets.len(), 1);
    assert!(raw[..gap_offsets[0]] == tee[..gap_offsets[0]]);
    // Compass records continue after the reconnection.
    let gap_end = session_json["gaps"][0]["host_end_ns"].as_u64().unwrap();
    let after = records_of(&segments, "/attitude/record")
        .iter()
        .filter(|r| r["host_time_ns"].as_u64() > Some(gap_end))
        .count();
    assert!(after > 0, "compass records after the reconnection");
}
