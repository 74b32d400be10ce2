//! The field day end to end with only the commands the README names, and no file edited by hand
//! (issue 17): `simulate -o` (the survey's photos, measurements, trajectory and settings), the fake
//! receiver serving the same survey, `log` recording it, `project new` from the recorded session,
//! `postprocess` and `adjust`. The project must process the *recorded* session, and every command
//! says which inputs it used.

use crate::support::daemon::*;
use nix::sys::signal::Signal;

const CONFIG: &str = "[daemon]\nstatus_interval_ms = 200\n";

#[test]
fn recorded_session_to_coordinates_without_hand_editing() {
    let tmp = test_dir("field_day");
    let dir = tmp.path().to_path_buf();
    let out = run_in(["simulate", "-o", "sim"], &dir);
    assert!(out.status.success(), "{}", text(&out));

    // Record the survey from the fake receiver.
    let fake = Fake::start(&dir, 20.0, &[]);
    let mut daemon = Daemon::start(&dir, CONFIG, &fake.link);
    daemon.wait_status("recording", |s| s["state"] == "recording");
    wait_for_end_of_scenario(&fake, &daemon);
    let term = std::time::Instant::now();
    daemon.signal(Signal::SIGTERM);
    let (status, _) = daemon.wait_exit(term);
    assert!(status.success(), "{}", daemon.stderr_text());
    let session = daemon.session_dir();
    let session_arg = session.display().to_string();

    // A project from the recording, with the survey's settings.
    let args = [
        "project",
        "new",
        &session_arg,
        "--images",
        "sim/images.txt",
        "--trajectory",
        "sim/trajectory.pos",
        "--like",
        "sim/project.toml",
        "-o",
        "survey/project.toml",
    ];
    let out = run_in(args, &dir);
    let said = text(&out);
    assert!(out.status.success(), "{said}");
    assert!(
        said.contains("12 marks on MARK1, 12 images, 12 paired"),
        "{said}"
    );
    assert!(said.contains("91 epochs"), "{said}");
    assert!(
        said.contains("next: packmap postprocess --project survey/project.toml -o survey/out"),
        "{said}"
    );
    // Never over an existing project.
    let again = run_in(args, &dir);
    assert_eq!(again.status.code(), Some(1));
    assert!(
        text(&again).contains("survey/project.toml: exists"),
        "{}",
        text(&again)
    );

    // The commands it names, as printed.
    let out = run_in(
        [
            "postprocess",
            "--project",
            "survey/project.toml",
            "-o",
            "survey/out",
            "--quiet",
        ],
        &dir,
    );
    let said = text(&out);
    assert!(out.status.success(), "{said}");
    assert!(
        said.contains(&format!("sessions: {session_arg}")),
        "postprocess names the recorded session: {said}"
    );
    assert!(
        said.contains("exposures: survey/out/exposures.csv"),
        "{said}"
    );
    let out = run_in(
        [
            "adjust",
            "--project",
            "survey/project.toml",
            "-o",
            "survey/adjusted",
        ],
        &dir,
    );
    let said = text(&out);
    assert!(out.status.success(), "{said}");
    assert!(
        said.contains("exposures: survey/out/exposures.csv"),
        "{said}"
    );

    // The coordinates: 12 photos, 13 check points, the thesis' target met, and the adjustment of
    // `adjust` equal to the one `postprocess` ran.
    let summary = |p: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.join(p)).expect("summary.json"))
            .expect("summary JSON")
    };
    let (pp, adj) = (
        summary("survey/out/summary.json"),
        summary("survey/adjusted/summary.json"),
    );
    assert_eq!(adj["photos"], 12);
    assert_eq!(adj["check_points"], 13);
    assert_eq!(adj["control_points"], 0);
    let h = adj["horizontal_rmse_m"].as_f64().expect("horizontal RMSE");
    let v = adj["vertical_rmse_m"].as_f64().expect("vertical RMSE");
    assert!(h < 0.3 && v < 0.3, "check-point RMSE {h:.3} / {v:.3} m");
    for key in ["sigma0", "horizontal_rmse_m", "vertical_rmse_m"] {
        let (a, b) = (pp[key].as_f64().unwrap(), adj[key].as_f64().unwrap());
        assert!((a - b).abs() < 1e-9, "{key}: postprocess {a}, adjust {b}");
    }
}

#[test]
fn project_new_names_a_missing_input_and_writes_nothing() {
    let tmp = test_dir("project_new_missing");
    let dir = tmp.path().to_path_buf();
    let out = run_in(["simulate", "-o", "sim"], &dir);
    assert!(out.status.success(), "{}", text(&out));
    let out = run_in(
        [
            "project",
            "new",
            "sim/session.mcap",
            "--images",
            "sim/images.txt",
            "--trajectory",
            "sim/no-such.pos",
            "-o",
            "p/project.toml",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out).contains("--trajectory sim/no-such.pos: no such file or directory"),
        "{}",
        text(&out)
    );
    assert!(!dir.join("p/project.toml").exists());

    // Images that do not pair with the marks: refused by post-processing's own check, and the
    // camera template and empty measurements written for it are removed again.
    let list: String = (1..=11).map(|i| format!("IMG_{i:04}\n")).collect();
    std::fs::write(dir.join("sim/eleven.txt"), list).unwrap();
    let out = run_in(
        [
            "project",
            "new",
            "sim/session.mcap",
            "--images",
            "sim/eleven.txt",
            "--trajectory",
            "sim/trajectory.pos",
            "-o",
            "p/project.toml",
        ],
        &dir,
    );
    let said = text(&out);
    assert_eq!(out.status.code(), Some(1), "{said}");
    assert!(said.contains("does not post-process"), "{said}");
    assert!(
        said.contains("p/project.toml: pairing by order: 11 images but 12 marks"),
        "{said}"
    );
    let left: Vec<_> = std::fs::read_dir(dir.join("p"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(left.is_empty(), "nothing left behind: {left:?}");
}
