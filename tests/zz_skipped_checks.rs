//! The last test binary of a `cargo test` run (binaries run in name order): it prints the checks
//! the earlier binaries of this run skipped because a shared capture or an external tool was
//! missing, and why. A passing test's own "skipping: …" line is never shown, so without this a
//! green run on a machine without `.venv` or convbin would look like a full one (issue 17).
//! Under `PACKMAP_REQUIRE_DATA=1` (CI) a skip fails its test instead, and this list is empty.
//!
//! `harness = false` (Cargo.toml): cargo shows this binary's output, not libtest's capture.

mod support;

fn main() {
    support::external::report_skips("packmap");
}
