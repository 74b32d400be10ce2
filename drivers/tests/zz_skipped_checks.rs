//! The drivers crate's last test binary: the checks its earlier binaries skipped in this run
//! (the root crate's `tests/zz_skipped_checks.rs` does the same for its own; each reports and
//! clears the list it finds). `harness = false`, so cargo shows what it prints.

#[path = "../../tests/support/external.rs"]
mod external;

fn main() {
    external::report_skips("packmap-drivers");
}
