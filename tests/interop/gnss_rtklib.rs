//! `packmap gnss` and RTKLIB's `rnx2rtkp` on simulated RINEX from orbits (docs/postprocess.md §8):
//! the walk of `config/scenarios/demo-rtk.toml` at 0.5 m/s, RTKLIB's fixed solution against the
//! simulator's true antenna track; cycle slips and a 30 s outage as float stretches and gaps in the
//! summary and the post-processing report, and the exposures in them flagged as the project's
//! settings say.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use packmap::geodesy::{ecef_to_enu_rotation, ecef_to_geodetic};
use packmap::postprocess::trajectory::Quality;
use packmap::postprocess::trajectory::pos::parse_pos;

use crate::support;

pub(crate) fn scenario_text() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/scenarios/demo-rtk.toml");
    std::fs::read_to_string(&path).expect("demo-rtk.toml")
}

pub(crate) fn rtklib_available() -> bool {
    if std::process::Command::new("rnx2rtkp")
        .arg("-?")
        .output()
        .is_ok()
    {
        return true;
    }
    support::external::missing("rnx2rtkp is not installed (apt-get install rtklib)");
    false
}

/// Simulate `scenario` into `dir` and run `packmap gnss` with the project: the summary JSON.
pub(crate) fn simulate_and_solve(dir: &Path, scenario: &str, extra: &[&str]) -> serde_json::Value {
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario).expect("scenario");
    let sim = dir.join("sim");
    support::cli::ok([
        "simulate".as_ref(),
        "--scenario".as_ref(),
        file.as_os_str(),
        "-o".as_ref(),
        sim.as_os_str(),
    ]);
    let g = sim.join("gnss");
    let mut args: Vec<PathBuf> = ["gnss", "--rover"].iter().map(PathBuf::from).collect();
    args.extend([
        g.join("rover.obs"),
        "--base".into(),
        g.join("base.obs"),
        "--nav".into(),
        g.join("nav.rnx"),
        "-o".into(),
        g.clone(),
        "--project".into(),
        sim.join("project.toml"),
        "--force".into(),
        "--json".into(),
    ]);
    args.extend(extra.iter().map(PathBuf::from));
    let out = support::cli::ok(&args);
    serde_json::from_str(&out).expect("summary JSON")
}

/// (fixed, epochs, horizontal RMS, vertical RMS) of the fixed epochs of `sim/trajectory.pos`
/// against `sim/gnss/rover_truth.csv`.
pub(crate) fn accuracy(sim: &Path) -> (usize, usize, f64, f64) {
    let pos = sim.join("trajectory.pos");
    let text = std::fs::read_to_string(&pos).expect("pos");
    let tr = parse_pos(&text, &pos, None).expect("RTKLIB's .pos parses");
    let truth_text = std::fs::read_to_string(sim.join("gnss/rover_truth.csv")).expect("truth");
    let truth: BTreeMap<i64, nalgebra::Vector3<f64>> = truth_text
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            let key = (v[0] * 604_800.0 + v[1]).round() as i64;
            (key, nalgebra::Vector3::new(v[2], v[3], v[4]))
        })
        .collect();
    let (mut h2, mut v2, mut fixed) = (0.0, 0.0, 0);
    for e in &tr.epochs {
        if e.quality != Quality::Fix {
            continue;
        }
        let key = (f64::from(e.t.week()) * 604_800.0 + e.t.tow()).round() as i64;
        let t = truth
            .get(&key)
            .expect("a true position at every solution epoch");
        let g = ecef_to_geodetic(t);
        let d = ecef_to_enu_rotation(g.lat_deg, g.lon_deg) * (e.ecef - t);
        h2 += d.x * d.x + d.y * d.y;
        v2 += d.z * d.z;
        fixed += 1;
    }
    let n = fixed.max(1) as f64;
    (fixed, tr.epochs.len(), (h2 / n).sqrt(), (v2 / n).sqrt())
}

#[test]
fn a_walk_at_half_a_metre_per_second_fixes_to_centimetres() {
    if !rtklib_available() {
        return;
    }
    let dir = support::external::temp_dir("gnss-walk");
    let summary = simulate_and_solve(dir.path(), &scenario_text(), &[]);
    let (fixed, epochs, h, v) = accuracy(&dir.path().join("sim"));
    println!("{fixed}/{epochs} fixed, horizontal RMS {h:.4} m, vertical {v:.4} m");
    // The summary counts what the .pos holds.
    assert_eq!(summary["fixed"], fixed);
    assert_eq!(summary["epochs"], epochs);
    assert_eq!(epochs, 122, "one solution per second of the 122 s session");
    assert!(
        fixed as f64 >= 0.95 * epochs as f64,
        "{fixed}/{epochs} fixed"
    );
    assert!(h <= 0.02, "horizontal RMS {h:.4} m");
    assert!(v <= 0.04, "vertical RMS {v:.4} m");
    assert!(summary["ratio_min"].as_f64().expect("ratio") >= 3.0);
    // The configuration RTKLIB ran with is kept beside it, with its reasons.
    let conf = std::fs::read_to_string(dir.path().join("sim/gnss/rtklib.conf")).expect("conf");
    assert!(conf.contains("pos2-arthres       =3 "), "{conf}");
    assert!(conf.contains("pos1-posmode       =kinematic"));
}

/// The demo-rtk scenario with slips on two satellites and a 30 s outage from 45 s.
pub(crate) fn slips_and_outage(text: &str) -> String {
    text.replacen(
        "cycle_slips = []",
        "cycle_slips = [{ t_s = 20.0, prn = 6, l1_cycles = 3, l2_cycles = 2 }, \
         { t_s = 90.0, prn = 13, l1_cycles = -5, l2_cycles = 1 }]",
        1,
    )
    .replacen(
        "outages = []",
        "outages = [{ t_s = 45.0, duration_s = 30.0 }]",
        1,
    )
}

fn tow_of(row: &str, header: &[&str], column: &str) -> f64 {
    let i = header.iter().position(|h| *h == column).expect("column");
    row.split(',')
        .nth(i)
        .and_then(|v| v.parse().ok())
        .expect("tow")
}

#[test]
fn slips_and_an_outage_show_as_float_stretches_and_flag_the_exposures_in_them() {
    if !rtklib_available() {
        return;
    }
    let dir = support::external::temp_dir("gnss-outage");
    let summary = simulate_and_solve(dir.path(), &slips_and_outage(&scenario_text()), &[]);
    let sim = dir.path().join("sim");
    // The outage: 30 epochs missing, one gap of 31 s between the solutions around it.
    let gaps = summary["gaps"].as_array().expect("gaps");
    assert_eq!(gaps.len(), 1, "{summary}");
    assert_eq!(gaps[0]["duration_s"], 31.0);
    assert_eq!(gaps[0]["from_tow_s"], 147_648.0);
    assert_eq!(summary["epochs"], 122 - 30);
    let stretches = summary["float_stretches"].as_array().expect("stretches");
    assert!(
        !stretches.is_empty(),
        "re-fixing after the outage takes epochs: {summary}"
    );
    let float: u64 = stretches
        .iter()
        .map(|s| s["epochs"].as_u64().expect("n"))
        .sum();
    assert_eq!(summary["float"].as_u64(), Some(float));
    // Post-processing with on_gap = "flag": the report gives the stretch, the exposures in the
    // outage are flagged gap, those in a float stretch float.
    let project = sim.join("project.toml");
    let text = std::fs::read_to_string(&project).expect("project");
    let flagged = text.replacen(
        "[postprocess.interpolation]\n",
        "[postprocess.interpolation]\non_gap = \"flag\"\n",
        1,
    );
    std::fs::write(&project, &flagged).expect("project");
    let out = sim.join("pp");
    support::cli::ok([
        "postprocess".as_ref(),
        "--project".as_ref(),
        project.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    let report = std::fs::read_to_string(out.join("report.txt")).expect("report");
    let first = &stretches[0];
    let line = format!(
        "float stretch: 2421 {:.3} … {:.3} ({} epochs",
        first["from_tow_s"].as_f64().expect("t"),
        first["to_tow_s"].as_f64().expect("t"),
        first["epochs"]
    );
    assert!(report.contains(&line), "{line} not in the report");
    assert!(report.contains("gap: 31.000 s between 2421 147648"));
    let in_stretch = |t: f64| {
        stretches.iter().any(|s| {
            // An exposure between two float epochs, or next to one, has a float epoch in its window.
            t > s["from_tow_s"].as_f64().expect("t") - 2.0
                && t < s["to_tow_s"].as_f64().expect("t") + 2.0
        })
    };
    let csv = std::fs::read_to_string(out.join("exposures.csv")).expect("exposures");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let (mut gap, mut float_rows) = (0, 0);
    for row in lines {
        let t = tow_of(row, &header, "gps_tow_s");
        let flags = row.rsplit(',').next().unwrap_or("");
        let in_outage = t > 147_648.0 && t < 147_679.0;
        assert_eq!(flags.contains("gap"), in_outage, "{row}");
        if flags.contains("gap") {
            gap += 1;
        } else if in_stretch(t) {
            assert!(flags.contains("float"), "{row}");
        }
        if flags.contains("float") {
            float_rows += 1;
        }
    }
    assert_eq!(gap, 4, "IMG_0005 … IMG_0008 fall in the outage");
    // accept_quality = [1]: the float epochs are dropped, so their exposures fall in gaps instead.
    let fixed_only = flagged.replacen("accept_quality = [1, 2]", "accept_quality = [1]", 1);
    std::fs::write(&project, fixed_only).expect("project");
    let out2 = sim.join("pp-fixed-only");
    support::cli::ok([
        "postprocess".as_ref(),
        "--project".as_ref(),
        project.as_os_str(),
        "-o".as_ref(),
        out2.as_os_str(),
    ]);
    let csv2 = std::fs::read_to_string(out2.join("exposures.csv")).expect("exposures");
    let gap2 = csv2
        .lines()
        .skip(1)
        .filter(|r| r.rsplit(',').next().unwrap_or("").contains("gap"))
        .count();
    let float2 = csv2
        .lines()
        .skip(1)
        .filter(|r| r.rsplit(',').next().unwrap_or("").contains("float"))
        .count();
    assert_eq!(float2, 0);
    assert_eq!(
        gap2,
        gap + float_rows,
        "every float exposure became a gap exposure"
    );
}

#[test]
fn without_rtklib_the_error_names_the_debian_package() {
    let dir = support::external::temp_dir("gnss-no-rtklib");
    let sim = dir.path().join("sim");
    std::fs::create_dir_all(&sim).expect("dir");
    for f in ["rover.obs", "base.obs", "nav.rnx"] {
        std::fs::write(sim.join(f), "").expect("file");
    }
    let out = support::cli::command()
        .env("PATH", dir.path())
        .args([
            "gnss",
            "--rover",
            "rover.obs",
            "--base",
            "base.obs",
            "--nav",
            "nav.rnx",
            "-o",
            "out",
        ])
        .current_dir(&sim)
        .output()
        .expect("run");
    let (ok, _, stderr) = support::cli::parts(&out);
    assert!(!ok);
    assert!(stderr.contains("rnx2rtkp not found on PATH"), "{stderr}");
    assert!(stderr.contains("apt install rtklib"), "{stderr}");
    assert!(!sim.join("out/trajectory.pos").exists());
    // A bad flag is refused before anything runs, naming the flag and what is allowed.
    let out = support::cli::run_in(
        [
            "gnss",
            "--rover",
            "rover.obs",
            "--base",
            "base.obs",
            "--nav",
            "nav.rnx",
            "-o",
            "out",
            "--ratio",
            "0.5",
        ],
        &sim,
    );
    let (ok, _, stderr) = support::cli::parts(&out);
    assert!(!ok);
    assert!(stderr.contains("--ratio 0.5: allowed 1 … 100"), "{stderr}");
}
