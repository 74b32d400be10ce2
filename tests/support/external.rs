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
