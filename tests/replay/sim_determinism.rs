//! Issue 4: the same scenario and seed give byte-identical files; another seed gives other bytes.

use crate::support;

use std::path::{Path, PathBuf};

use packmap::sim::output::simulate_to_dir;
use packmap::sim::scenario::Scenario;

const FILES: &[&str] = &[
    "stream.gps",
    "trajectory.pos",
    "measurements.csv",
    "control.csv",
    "project.toml",
    "session.mcap",
    "truth.json",
    "camera.toml",
    "images.txt",
];

/// A fresh directory (not yet created) inside a temporary directory that is removed on drop.
fn temp(name: &str) -> (tempfile::TempDir, PathBuf) {
    let tmp = support::external::temp_dir(name);
    let dir = tmp.path().join("out");
    (tmp, dir)
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}/{name}: {e}", dir.display()))
}

#[test]
fn same_seed_same_bytes() {
    let scenario = Scenario::demo().expect("demo");
    let ((_ta, a), (_tb, b)) = (temp("det-a"), temp("det-b"));
    simulate_to_dir(&scenario, &a).expect("first run");
    simulate_to_dir(&scenario, &b).expect("second run");
    for name in FILES {
        let (x, y) = (read(&a, name), read(&b, name));
        assert!(!x.is_empty(), "{name} is empty");
        assert!(
            x == y,
            "{name} differs between two runs of the same scenario and seed"
        );
    }
    let mut other = scenario.clone();
    other.scenario.seed += 1;
    let (_tc, c) = temp("det-c");
    simulate_to_dir(&other, &c).expect("other seed");
    for name in [
        "stream.gps",
        "measurements.csv",
        "trajectory.pos",
        "truth.json",
    ] {
        assert_ne!(
            read(&a, name),
            read(&c, name),
            "{name} did not change with the seed"
        );
    }
    // The noise-free parts do not depend on the seed.
    assert_eq!(read(&a, "control.csv"), read(&c, "control.csv"));
    for d in [a, b, c] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn scenario_file_errors_name_line_and_column() {
    let (_tmp, dir) = temp("scenario-error");
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("bad.toml");
    let text = packmap::sim::scenario::DEMO_TOML.replacen("[mark]\n", "[mark]\nflash = true\n", 1);
    std::fs::write(&path, text).expect("write");
    let err = Scenario::load(&path).expect_err("unknown key").to_string();
    assert!(err.contains("bad.toml"), "{err}");
    assert!(err.contains("line ") && err.contains("column"), "{err}");
    assert!(err.contains("flash"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}
