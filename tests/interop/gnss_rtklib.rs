//! `packmap gnss` and RTKLIB's `rnx2rtkp` on simulated RINEX from orbits (docs/postprocess.md §8):
//! the walk of `config/scenarios/demo-rtk.toml` at 0.5 m/s, RTKLIB's fixed solution against the
//! simulator's true antenna track, from the recorded session's RANGECMP (`export raw`, `convbin`);
//! the simulator's RINEX writer against what convbin reads and converts; cycle slips and a 30 s outage as float stretches and gaps in the
//! summary and the post-processing report, and the exposures in them flagged as the project's
//! settings say.

use std::collections::BTreeMap;

use packmap::postprocess::trajectory::pos::parse_pos;

use crate::support;
use crate::support::gnss::{
    Rover, accuracy, rtklib_available, scenario_text, simulate_and_solve, slips_and_outage,
};

#[test]
fn a_walk_at_half_a_metre_per_second_fixes_to_centimetres() {
    if !rtklib_available() {
        return;
    }
    let dir = support::external::temp_dir("gnss-walk");
    // The recorded session, as `packmap log` would have it: RANGECMP → export raw → convbin.
    let summary = simulate_and_solve(dir.path(), &scenario_text(), Rover::Session, &[]);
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
    // The same solution with UTC time columns (`rnx2rtkp -u`) reads back to the same GPS epochs with
    // the session's 18 leap seconds: the .pos time scale and packmap's agree.
    let sim = dir.path().join("sim");
    let utc = dir.path().join("utc.pos");
    let out = std::process::Command::new("rnx2rtkp")
        .arg("-k")
        .arg(sim.join("gnss/rtklib.conf"))
        .arg("-u")
        .arg("-o")
        .arg(&utc)
        .arg(sim.join("gnss/rover_session.obs"))
        .arg(sim.join("gnss/base.obs"))
        .arg(sim.join("gnss/nav.rnx"))
        .output()
        .expect("rnx2rtkp runs");
    assert!(out.status.success());
    let read = |p: &std::path::Path| {
        let text = std::fs::read_to_string(p).expect("pos");
        parse_pos(&text, p, Some(18)).expect("parses")
    };
    let (gpst, utc) = (read(&sim.join("trajectory.pos")), read(&utc));
    assert!(utc.variant.contains("UTC"), "{}", utc.variant);
    assert_eq!(gpst.epochs.len(), utc.epochs.len());
    for (a, b) in gpst.epochs.iter().zip(&utc.epochs) {
        assert_eq!(a.t, b.t, "GPST {} vs UTC + 18 s {}", a.t, b.t);
        assert!((a.ecef - b.ecef).norm() < 1e-4);
    }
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
    let summary = simulate_and_solve(
        dir.path(),
        &slips_and_outage(&scenario_text()),
        Rover::Rinex,
        &[],
    );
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
        std::fs::write(
            sim.join(f),
            format!("{:<60}RINEX VERSION / TYPE\n", "     3.04"),
        )
        .expect("file");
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

/// Every observation of a RINEX 3 file: (epoch line, satellite, type) → value.
fn rinex_values(text: &str) -> BTreeMap<(String, String, String), f64> {
    let mut types: Vec<String> = Vec::new();
    let mut out = BTreeMap::new();
    let mut epoch = String::new();
    let mut in_header = true;
    for line in text.lines() {
        if in_header {
            if line
                .get(60..)
                .is_some_and(|l| l.starts_with("SYS / # / OBS TYPES"))
            {
                types = line[7..60].split_whitespace().map(String::from).collect();
            }
            in_header = !line.contains("END OF HEADER");
            continue;
        }
        if let Some(rest) = line.strip_prefix('>') {
            // The date and time as numbers: " 4.0000000" and "04.0000000" are one epoch.
            let fields: Vec<f64> = rest
                .split_whitespace()
                .take(6)
                .map(|f| f.parse().expect("time"))
                .collect();
            epoch = format!("{fields:?}");
            continue;
        }
        let sat = line[..3].to_string();
        for (k, ty) in types.iter().enumerate() {
            let field = line.get(3 + 16 * k..3 + 16 * k + 14).unwrap_or("").trim();
            if !field.is_empty() {
                let v: f64 = field.parse().expect("a number");
                out.insert((epoch.clone(), sat.clone(), ty.clone()), v);
            }
        }
    }
    out
}

#[test]
fn convbin_reads_the_simulators_rinex_as_written() {
    if !rtklib_available() {
        return;
    }
    let dir = support::external::temp_dir("gnss-convbin");
    let file = dir.path().join("scenario.toml");
    std::fs::write(&file, slips_and_outage(&scenario_text())).expect("scenario");
    let sim = dir.path().join("sim");
    support::cli::ok([
        "simulate".as_ref(),
        "--scenario".as_ref(),
        file.as_os_str(),
        "-o".as_ref(),
        sim.as_os_str(),
    ]);
    // The recorded RANGECMP, through export raw and convbin -r nov, against the writer's rover.obs:
    // equal to RANGECMP's resolution (code 1/128 m, phase and Doppler 1/256, RINEX's 0.001).
    let gnss_dir = dir.path().join("from-session");
    std::fs::create_dir_all(&gnss_dir).expect("dir");
    let out = support::cli::run([
        "gnss".as_ref(),
        "--rover".as_ref(),
        sim.join("session.mcap").as_os_str(),
        "--base".as_ref(),
        sim.join("gnss/base.obs").as_os_str(),
        "--nav".as_ref(),
        sim.join("gnss/nav.rnx").as_os_str(),
        "-o".as_ref(),
        gnss_dir.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", support::cli::text(&out));
    let ours = rinex_values(&std::fs::read_to_string(sim.join("gnss/rover.obs")).expect("ours"));
    let converted = rinex_values(
        &std::fs::read_to_string(gnss_dir.join("rover_session.obs")).expect("convbin's"),
    );
    assert_eq!(
        ours.len(),
        converted.len(),
        "observations in rover.obs and from the session"
    );
    for (key, v) in &ours {
        let w = converted
            .get(key)
            .unwrap_or_else(|| panic!("{key:?} not in the session's RINEX"));
        let tolerance = match key.2.as_bytes()[0] {
            b'C' => 0.005,
            b'L' | b'D' => 0.0035,
            _ => 0.51, // C/N0: RANGECMP carries whole dB-Hz
        };
        assert!(
            (v - w).abs() <= tolerance,
            "{key:?}: {v} written, {w} from RANGECMP"
        );
    }
    for name in ["rover.obs", "base.obs"] {
        let ours = sim.join("gnss").join(name);
        let theirs = dir.path().join(format!("convbin-{name}"));
        let out = std::process::Command::new("convbin")
            .args(["-r", "rinex", "-v", "3.03", "-od", "-os", "-o"])
            .arg(&theirs)
            .arg(&ours)
            .output()
            .expect("convbin runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let a = rinex_values(&std::fs::read_to_string(&ours).expect("ours"));
        let b = rinex_values(&std::fs::read_to_string(&theirs).expect("convbin's"));
        let epochs = a
            .keys()
            .map(|k| &k.0)
            .collect::<std::collections::BTreeSet<_>>()
            .len();
        assert_eq!(epochs, if name == "rover.obs" { 92 } else { 122 }, "{name}");
        assert_eq!(a.len(), b.len(), "{name}: observation counts");
        for (key, v) in &a {
            let w = b
                .get(key)
                .unwrap_or_else(|| panic!("{name}: {key:?} missing in convbin's file"));
            assert!((v - w).abs() < 5e-4, "{name} {key:?}: {v} vs {w}");
        }
    }
}
