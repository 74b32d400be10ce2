//! `packmap measure` refuses what it cannot measure, naming the file and what is wrong, and never
//! writes over an input (issue 19; the bad-input rules of issue 15). The project is the demo survey,
//! simulated without rendered photos and post-processed once for its exposures; each case gives it
//! other photos or arguments.

use crate::support;

use std::path::Path;
use std::process::Output;

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Exit 1 with every fragment on stderr and no panic.
fn refused(out: &Output, fragments: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for f in fragments {
        assert!(stderr.contains(f), "missing {f:?} in:\n{stderr}");
    }
}

fn blank_photos(dir: &Path, width: u32, height: u32) {
    std::fs::create_dir_all(dir.join("images")).expect("images");
    for k in 1..=12 {
        image::GrayImage::from_pixel(width, height, image::Luma([90]))
            .save(dir.join(format!("images/IMG_{k:04}.png")))
            .expect("png");
    }
}

#[test]
fn bad_photos_and_arguments_are_refused_by_name() {
    let tmp = support::external::temp_dir("measure-cli");
    let dir = tmp.path().join("s");
    let d = dir.to_str().expect("utf-8");
    ok(&support::cli::run(["simulate", "-o", d]));
    let project = dir.join("project.toml");
    let p = project.to_str().expect("utf-8");
    let out = dir.join("out");
    let o = out.to_str().expect("utf-8");
    ok(&support::cli::run(["postprocess", "--project", p, "-o", o]));
    let measurements = std::fs::read(dir.join("measurements.csv")).expect("measurements");

    // The photo list names photos that have no file.
    refused(
        &support::cli::run(["measure", "--project", p, "--from", o]),
        &["images.txt", "no image file for \"IMG_0001\""],
    );
    // Photos of another size than the camera's.
    blank_photos(&dir, 640, 480);
    refused(
        &support::cli::run(["measure", "--project", p, "--from", o]),
        &[
            "IMG_0001.png",
            "the photo is 640×480 px, but the camera file says 1536×1024 px",
        ],
    );
    // A file that is no image.
    blank_photos(&dir, 1536, 1024);
    std::fs::write(dir.join("images/IMG_0007.png"), b"not a PNG").expect("write");
    refused(
        &support::cli::run(["measure", "--project", p, "--from", o]),
        &["IMG_0007.png", "cannot decode the photo"],
    );
    // The output may not be an input.
    refused(
        &support::cli::run([
            "measure",
            "--project",
            p,
            "--from",
            o,
            "-o",
            out.join("exposures.csv").to_str().expect("utf-8"),
        ]),
        &["exposures.csv", "writing it would destroy the input"],
    );
    refused(
        &support::cli::run(["measure", "--project", p, "--from", o, "--threads", "0"]),
        &["--threads 0: expected at least 1"],
    );
    refused(
        &support::cli::run([
            "measure",
            "--project",
            p,
            "--from",
            o,
            "--sigma-floor-px=-1",
        ]),
        &["--sigma-floor-px -1: expected 1e-6 … 1000 px"],
    );
    // None of the refusals touched the measurements.
    assert_eq!(
        std::fs::read(dir.join("measurements.csv")).expect("measurements"),
        measurements
    );

    // Blank photos hold no target: the earlier rows are kept exactly, nothing is added, and the
    // report says the photos were measured.
    blank_photos(&dir, 1536, 1024);
    let summary: serde_json::Value = serde_json::from_str(&ok(&support::cli::run([
        "measure",
        "--project",
        p,
        "--from",
        o,
        "--json",
    ])))
    .expect("json");
    assert_eq!(summary["detections"], 0);
    assert_eq!(summary["auto_measurements"], 0);
    assert_eq!(summary["earlier_rows"], 156);
    let again = std::fs::read_to_string(dir.join("measurements.csv")).expect("measurements");
    let before = String::from_utf8(measurements).expect("utf-8");
    // The same rows with the same values, bit for bit (numbers are rewritten in their shortest exact
    // form: 665.350 becomes 665.35).
    let rows = |t: &str| -> Vec<(String, String, u64, u64, u64)> {
        t.lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                let bits = |k: usize| f[k].parse::<f64>().expect("number").to_bits();
                (
                    f[0].to_string(),
                    f[1].to_string(),
                    bits(2),
                    bits(3),
                    bits(4),
                )
            })
            .collect()
    };
    assert_eq!(rows(&again), rows(&before), "earlier rows kept");
    assert_eq!(rows(&before).len(), 156);
    let report = std::fs::read_to_string(dir.join("measurements.report.txt")).expect("report");
    assert!(
        report.contains("12 photos (12 with a navigation orientation), 0 detections"),
        "{report}"
    );
}
