//! Benchmark (not a test), issue 30 item 4: `packmap adjust`'s whole run against its solve on simulated
//! facades (tests/support/facade_project.rs: 60 photos, GNSS and attitude, 6 control and 8 check
//! points) of 1k / 10k / 26k / 30k points. Each project is written first (not timed), then adjusted by
//! `packmap::project::adjust_project`, what `packmap adjust` runs: load, initial values, solve, and
//! every output file. The solve (`seconds`) and each file's write time (`write_seconds`) are read back
//! from the summary.json written; `other_s` is the rest of the run (reading the project, initial
//! values, the results gathered once for the files). Prints one JSON line per network.
//!
//! Run: `cargo bench --bench adjust_output` (release profile), optionally `-- POINTS...`,
//! `--photos N` and `--keep DIR` (the projects and their outputs stay in DIR/POINTS, to run another
//! build of `packmap adjust` on the same networks).

#[path = "../tests/support/bundle_sim.rs"]
mod bundle_sim;
#[path = "support/cpu_time.rs"]
mod cpu_time;
#[path = "../tests/support/facade_project.rs"]
mod facade_project;

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut photos = 60;
    let mut sizes = Vec::new();
    let mut keep: Option<std::path::PathBuf> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--photos" {
            photos = it.next().and_then(|n| n.parse().ok()).unwrap_or(photos);
        } else if a == "--keep" {
            keep = it.next().map(Into::into);
        } else if let Ok(n) = a.parse::<usize>() {
            sizes.push(n);
        }
    }
    if sizes.is_empty() {
        sizes = vec![1000, 10_000, 26_000, 30_000];
    }
    for points in sizes {
        let tmp = tempfile::Builder::new()
            .prefix("packmap-adjust-output-")
            .tempdir()
            .expect("a temporary directory");
        let dir = keep
            .as_ref()
            .map_or_else(|| tmp.path().to_path_buf(), |k| k.join(points.to_string()));
        let written = facade_project::write(&dir, photos, points, 30).expect("write project");
        let out = dir.join("out");
        let (t0, c0) = (Instant::now(), cpu_time::cpu_seconds().unwrap_or(f64::NAN));
        let result = packmap::project::adjust_project(&dir.join("project.toml"), None, &out, true);
        let (total, cpu) = (
            t0.elapsed().as_secs_f64(),
            cpu_time::cpu_seconds().unwrap_or(f64::NAN) - c0,
        );
        if let Err(e) = result {
            eprintln!("{points} points: {e}");
            std::process::exit(1);
        }
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
        )
        .expect("summary.json is JSON");
        let solve = summary["seconds"].as_f64().unwrap_or(f64::NAN);
        let writes = summary["write_seconds"]
            .as_object()
            .cloned()
            .unwrap_or_default();
        let write_total: f64 = writes.values().filter_map(|v| v.as_f64()).sum();
        let size = |f: &str| std::fs::metadata(out.join(f)).map_or(0, |m| m.len());
        println!(
            "{}",
            serde_json::json!({
                "points": summary["points"],
                "photos": summary["photos"],
                "image_points": written.measurements,
                "sigma0": summary["sigma0"],
                "solve_s": solve,
                "write_s": writes,
                "write_total_s": write_total,
                "other_s": total - solve - write_total,
                "total_s": total,
                "cpu_s": cpu,
                "total_over_solve": total / solve,
                "report_txt_bytes": size("report.txt"),
                "report_html_bytes": size("report.html"),
            })
        );
    }
}
