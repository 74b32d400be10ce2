//! Test support shared by every test binary: temporary directories, and what the tests need from
//! outside the repository: the shared captures and BAL problems
//! (`$PACKMAP_DATA`, default `shared/data` beside the workspace) and the tools the interoperability
//! tests run (convbin, Chromium, the Python `mcap` reader, systemd-analyze).
//!
//! On a stranger's machine a missing file or tool makes the test say so and pass. With
//! `PACKMAP_REQUIRE_DATA=1` (set by `.ci/run`) it fails instead, so a CI run cannot pass while
//! checking nothing. The one copy for the root crate's and the drivers crate's tests (the drivers
//! include it with `#[path]`).

#![allow(dead_code)] // each test binary (root and drivers crates) uses a different subset

use std::path::{Path, PathBuf};

/// A fresh temporary directory named after the test (`packmap-NAME-…`), removed when dropped.
pub fn temp_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("packmap-{name}-"))
        .tempdir()
        .expect("create a temporary directory")
}

/// True when missing data or tools must fail the test: `PACKMAP_REQUIRE_DATA=1`, or a CI runner
/// (`CI` set).
pub fn required() -> bool {
    std::env::var("PACKMAP_REQUIRE_DATA").is_ok_and(|v| v == "1")
        || std::env::var_os("CI").is_some()
}

/// Report something missing: a panic when it is required, else a line saying what is skipped.
pub fn missing(what: &str) {
    if required() {
        panic!("{what} (PACKMAP_REQUIRE_DATA=1 or CI: nothing a test needs may be missing)");
    }
    println!("skipping: {what}");
    log_skip(what);
}

/// Where this run's skipped checks are listed: one file per `cargo test` run (the test binaries'
/// common parent is cargo), read and printed by `tests/zz_skipped_checks.rs` at the end of the run,
/// because a passing test's output is never shown.
pub fn skip_log() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("packmap-skips")
        .join(format!("{}.txt", std::os::unix::process::parent_id()))
}

/// Add a skipped check to this run's list (best effort: the list is a report, not a result).
pub fn log_skip(what: &str) {
    use std::io::Write;
    let path = skip_log();
    let test = std::thread::current().name().unwrap_or("?").to_string();
    let binary = std::env::args()
        .next()
        .and_then(|a| {
            Path::new(&a)
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
        })
        .unwrap_or_default();
    let binary = binary
        .rsplit_once('-')
        .map_or(binary.as_str(), |(b, _)| b)
        .to_string();
    if let Some(dir) = path.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
    {
        // One write per line: O_APPEND keeps lines of parallel tests whole.
        let line = format!("{binary}::{test}: {}\n", what.replace('\n', " "));
        let _ = f.write_all(line.as_bytes());
    }
}

/// The workspace root: the nearest ancestor of this crate's manifest directory holding `.ci/`.
fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.ancestors()
        .find(|d| d.join(".ci").is_dir())
        .unwrap_or(here)
        .to_path_buf()
}

/// The shared data folder: `PACKMAP_DATA`, else `../shared/data` beside the workspace root.
pub fn data_dir() -> PathBuf {
    match std::env::var_os("PACKMAP_DATA") {
        Some(dir) => PathBuf::from(dir),
        None => workspace_root().join("../shared/data"),
    }
}

/// `data_dir()/relative` when it is a file; otherwise `missing` and `None`.
pub fn data_file(relative: &str) -> Option<PathBuf> {
    let path = data_dir().join(relative);
    if path.is_file() {
        Some(path)
    } else {
        missing(&format!("{} not found (set PACKMAP_DATA)", path.display()));
        None
    }
}

/// The bytes of `data_dir()/relative`, or `None` after `missing`.
pub fn data_bytes(relative: &str) -> Option<Vec<u8>> {
    let path = data_file(relative)?;
    Some(std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

/// The end-of-run report of `zz_skipped_checks` (root and drivers crates): print this run's list of
/// skipped checks for `crate_name`, then clear it, so each crate reports what its own binaries
/// skipped.
pub fn report_skips(crate_name: &str) {
    let log = skip_log();
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    let _ = std::fs::remove_file(&log);
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.is_empty() {
        println!("{crate_name} tests: no check was skipped in this run");
        return;
    }
    println!(
        "{crate_name} tests: {} check(s) were SKIPPED in this run (PACKMAP_REQUIRE_DATA=1 makes them fail):",
        lines.len()
    );
    for l in &lines {
        println!("  {l}");
    }
}
