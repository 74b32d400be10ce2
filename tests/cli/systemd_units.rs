//! Lint of the systemd deliverables (recording.md §4.4). `systemd-analyze` only prints "…, ignoring" for
//! typos, bad values and inline comments and still exits 0, so these tests fail on any stderr output too.

use crate::support;

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The tool's path, or `None` after saying why the test passes over it. Under CI a missing tool fails.
fn tool(name: &str) -> Option<PathBuf> {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|dir| dir.join(name))
            .find(|candidate| candidate.is_file())
    });
    if found.is_none() {
        support::external::missing(&format!(
            "{name} not found on PATH (.ci/run installs the systemd package)"
        ));
    }
    found
}

/// The unit as shipped, with `ExecStart=` pointing at the binary cargo built (verify checks it exists).
fn unit_copy(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("systemd/packmap.service")).unwrap();
    let binary = env!("CARGO_BIN_EXE_packmap");
    let patched: String = text
        .lines()
        .map(|line| {
            if line.starts_with("ExecStart=") {
                format!("ExecStart={binary} log --config /etc/packmap/packmap.toml\n")
            } else {
                format!("{line}\n")
            }
        })
        .collect();
    assert_ne!(patched, text, "the unit has an ExecStart= line");
    let path = dir.join("packmap.service");
    std::fs::write(&path, patched).unwrap();
    path
}

#[test]
fn unit_verifies_without_any_complaint() {
    let Some(analyze) = tool("systemd-analyze") else {
        return;
    };
    let _dir_tmp = support::external::temp_dir("verify");
    let dir = _dir_tmp.path().to_path_buf();
    let unit = unit_copy(&dir);
    let out = Command::new(analyze)
        .args(["verify", "--man=no"])
        .arg(&unit)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "systemd-analyze verify failed: {stderr}"
    );
    assert!(
        stderr.trim().is_empty(),
        "systemd-analyze verify printed: {stderr}"
    );
}

#[test]
fn unit_exposure_is_at_most_3_5() {
    let Some(analyze) = tool("systemd-analyze") else {
        return;
    };
    let _dir_tmp = support::external::temp_dir("security");
    let dir = _dir_tmp.path().to_path_buf();
    let unit = unit_copy(&dir);
    let out = Command::new(analyze)
        .args(["security", "--offline=true", "--threshold=15", "--no-pager"])
        .arg(&unit)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "security check failed: {stdout}");
    let line = stdout
        .lines()
        .find(|l| l.contains("Overall exposure level"))
        .unwrap_or_else(|| panic!("no exposure line in: {stdout}"));
    let level: f64 = line
        .split(':')
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|value| value.parse().ok())
        .unwrap_or_else(|| panic!("unparsable exposure line: {line}"));
    assert!(level <= 3.5, "exposure {level} > 3.5: {line}");
}

#[test]
fn sysusers_file_is_accepted() {
    let Some(sysusers) = tool("systemd-sysusers") else {
        return;
    };
    let _root_tmp = support::external::temp_dir("sysusers");
    let root = _root_tmp.path().to_path_buf();
    let file = repo().join("systemd/packmap.sysusers");
    let out = Command::new(sysusers)
        .arg("--dry-run")
        .arg(format!("--root={}", root.display()))
        .arg(&file)
        .output()
        .unwrap();
    // Dry runs narrate on stderr ("Creating user …"); complaints name the file, or say "ignoring".
    let stderr = String::from_utf8_lossy(&out.stderr);
    let complaints: Vec<&str> = stderr
        .lines()
        .filter(|l| {
            l.contains("packmap.sysusers") || l.contains("ignoring") || l.contains("Failed")
        })
        .collect();
    assert!(
        out.status.success() && complaints.is_empty(),
        "sysusers: {stderr}"
    );
    assert!(
        stderr.contains("Creating user 'packmap'"),
        "sysusers did not create the user: {stderr}"
    );
}

/// systemd 252 has no offline udev verifier (recording.md §4.4), so check the rule's shape.
#[test]
fn udev_rule_shape() {
    let text = std::fs::read_to_string(repo().join("systemd/70-packmap.rules")).unwrap();
    let rules: Vec<&str> = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .collect();
    assert_eq!(rules.len(), 2, "two device rules");
    for rule in rules {
        assert!(
            rule.contains("SYMLINK+=\"novatel\""),
            "rule without the symlink: {rule}"
        );
        assert!(
            rule.contains("ENV{ID_MM_DEVICE_IGNORE}=\"1\""),
            "rule without ModemManager opt-out: {rule}"
        );
        assert!(
            rule.contains("SUBSYSTEM==\"tty\""),
            "rule not limited to ttys: {rule}"
        );
        assert!(
            !rule.contains('#'),
            "a comment after a key is part of the value: {rule}"
        );
    }
}

/// Issue 17: `systemctl start` (and the package's install) must not wait for a receiver. The daemon
/// sends READY=1 before it waits for the port (tests/daemon/notify.rs), so start-up is bounded by a
/// short timeout; a unit still sized for the set-up (180 s) would hide a regression to the old READY.
#[test]
fn start_up_timeout_is_short_and_the_documentation_is_packaged() {
    let text = std::fs::read_to_string(repo().join("systemd/packmap.service")).unwrap();
    let value = |key: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(key).map(str::trim))
            .unwrap_or_else(|| panic!("no {key} in the unit"))
            .to_string()
    };
    assert_eq!(value("Type="), "notify");
    let timeout = value("TimeoutStartSec=");
    let seconds: u64 = timeout
        .strip_suffix('s')
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("TimeoutStartSec={timeout}: expected N s"));
    assert!(
        (5..=30).contains(&seconds),
        "TimeoutStartSec={timeout}: at most 30 s"
    );
    // Documentation= names the README the Debian package installs (Cargo.toml's assets).
    assert_eq!(
        value("Documentation="),
        "file:///usr/share/doc/packmap/README.md"
    );
    let manifest = std::fs::read_to_string(repo().join("Cargo.toml")).unwrap();
    assert!(
        manifest.contains(r#"["README.md", "usr/share/doc/packmap/", "644"]"#),
        "Cargo.toml's [package.metadata.deb] assets do not install README.md"
    );
}
