//! The drivers crate's last test binary: the checks its earlier binaries skipped in this run
//! (the root crate's `tests/zz_skipped_checks.rs` does the same for its own; each reports and
//! clears the list it finds). `harness = false`, so cargo shows what it prints.

#[path = "../../tests/support/external.rs"]
mod external;

fn main() {
    let log = external::skip_log();
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    let _ = std::fs::remove_file(&log);
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.is_empty() {
        println!("packmap-drivers tests: no check was skipped in this run");
        return;
    }
    println!(
        "packmap-drivers tests: {} check(s) were SKIPPED in this run (PACKMAP_REQUIRE_DATA=1 makes them fail):",
        lines.len()
    );
    for l in &lines {
        println!("  {l}");
    }
}
