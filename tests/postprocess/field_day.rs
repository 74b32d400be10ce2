//! The field day end to end with only the commands the README names, and no file edited by hand
//! (issue 17): `simulate -o` (the survey's photos, measurements, trajectory and settings), the fake
//! receiver serving the same survey, `log` recording it, `project new` from the recorded session,
//! `postprocess` and `adjust`. The project must process the *recorded* session, and every command
//! says which inputs it used.

use crate::support::daemon::*;

const CONFIG: &str = "[daemon]\nstatus_interval_ms = 200\n";

#[test]
fn recorded_session_to_coordinates_without_hand_editing() {
    let tmp = test_dir("field_day");
    let dir = tmp.path().to_path_buf();
    let out = run_in(["simulate", "-o", "sim"], &dir);
    assert!(out.status.success(), "{}", text(&out));

    // Record the survey from the fake receiver, as the README's tutorial does: both processes
    // stop by themselves (the fake 3 s after its scenario, the recorder after 1 s without a byte).
    let mut fake = Fake::start(&dir, 20.0, &["--exit-after-end", "3"]);
    let mut daemon = Daemon::start_with(&dir, CONFIG, &fake.link, &["--stop-after-idle", "1"]);
    let (status, _) = daemon.wait_exit(std::time::Instant::now());
    assert!(status.success(), "{}", daemon.stderr_text());
    assert!(
        daemon
            .stderr_text()
            .contains("(--stop-after-idle 1.0 s): ending the session"),
        "{}",
        daemon.stderr_text()
    );
    let fake_status = fake.wait_exit();
    assert!(fake_status.success(), "the fake receiver: {fake_status}");
    assert!(
        fake.stderr_text().contains("the line closes in 3 s"),
        "{}",
        fake.stderr_text()
    );
    // Every byte the fake sent is in the recording.
    assert_eq!(
        daemon.status().expect("status.json")["bytes"].as_u64(),
        Some(fake.tee_len()),
        "bytes recorded"
    );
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
    // The project names its files relative to itself, so it says where they are from there.
    let id = session.file_name().expect("session id").to_string_lossy();
    assert!(
        said.contains(&format!("sessions: survey/../state/sessions/{id}")),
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
    // Nothing left behind, not even the folder it made for the project.
    assert!(!dir.join("p").exists(), "p/ was left behind");
}
