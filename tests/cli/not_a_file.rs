//! Only regular files are read where files are expected: a FIFO, a device or a directory in place of
//! a camera file, a status file, a recording segment or a project's table is refused at once, naming
//! it, instead of blocking on `open` or reading `/dev/zero` until memory runs out.

use crate::support;

use std::path::Path;
use std::time::{Duration, Instant};

/// Run packmap in `dir` and return (exit code, stderr), or `None` if it has not ended after 30 s (it
/// blocked: the failure this suite exists for).
fn run_bounded(dir: &Path, args: &[&str]) -> Option<(Option<i32>, String)> {
    let mut child = support::cli::command()
        .current_dir(dir)
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn packmap");
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let out = child.wait_with_output().expect("output");
            return Some((
                status.code(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
            ));
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn fifo(path: &Path) {
    nix::unistd::mkfifo(path, nix::sys::stat::Mode::S_IRWXU).expect("mkfifo");
}

#[test]
fn fifos_devices_and_directories_are_refused_without_blocking() {
    let tmp = support::external::temp_dir("not_a_file");
    let dir = tmp.path();
    fifo(&dir.join("camera_fifo.toml"));
    let state = dir.join("state");
    std::fs::create_dir_all(&state).expect("state");
    fifo(&state.join("status.json"));
    fifo(&dir.join("0001.mcap.part"));
    // A simulated project whose trajectory is a FIFO, and one whose project file is a directory.
    let scenario =
        packmap::sim::scenario::Scenario::parse(packmap::sim::scenario::DEMO_TOML, "demo.toml")
            .expect("demo scenario");
    let sim = dir.join("sim");
    packmap::sim::output::simulate_to_dir(&scenario, &sim).expect("simulate");
    std::fs::remove_file(sim.join("trajectory.pos")).expect("rm");
    fifo(&sim.join("trajectory.pos"));
    std::fs::create_dir_all(dir.join("project_dir.toml")).expect("dir");
    let fifo_text = "is a FIFO, not a regular file";
    let cases: Vec<(&str, Vec<&str>, Vec<&str>)> = vec![
        (
            "a FIFO as the camera file to convert",
            vec![
                "calibrate",
                "camera",
                "--convert",
                "camera_fifo.toml",
                "-o",
                "c.toml",
            ],
            vec!["camera_fifo.toml", fifo_text],
        ),
        (
            "/dev/zero as the camera file to convert",
            vec![
                "calibrate",
                "camera",
                "--convert",
                "/dev/zero",
                "-o",
                "z.toml",
            ],
            vec!["/dev/zero", "is a character device, not a regular file"],
        ),
        (
            "a FIFO as the daemon's status file",
            vec!["status", "--state-dir", "state"],
            vec!["status.json", fifo_text],
        ),
        (
            "a FIFO as a segment to recover",
            vec!["recover", "0001.mcap.part"],
            vec!["0001.mcap.part", fifo_text],
        ),
        (
            "a FIFO as the project's trajectory",
            vec!["postprocess", "--project", "sim/project.toml", "-o", "out"],
            vec!["trajectory.pos", fifo_text],
        ),
        (
            "a directory as the project file",
            vec!["adjust", "--project", "project_dir.toml", "-o", "out2"],
            vec!["project_dir.toml", "is a directory, not a regular file"],
        ),
    ];
    let mut failures = Vec::new();
    for (name, args, expect) in &cases {
        match run_bounded(dir, args) {
            None => failures.push(format!("{name}: still running after 30 s (blocked)")),
            Some((code, stderr)) => {
                let missing: Vec<_> = expect.iter().filter(|f| !stderr.contains(**f)).collect();
                if code != Some(1) || !missing.is_empty() || stderr.contains("panicked") {
                    failures.push(format!(
                        "{name}: exit {code:?}, missing {missing:?}\n{stderr}"
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
