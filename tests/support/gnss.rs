//! The simulated GNSS session of `config/scenarios/demo-rtk.toml` solved by `packmap gnss` (RTKLIB),
//! and its accuracy against the simulator's true antenna track (tests/interop/gnss_rtklib.rs,
//! tests/slow/gnss_seeds.rs).

#![allow(dead_code)] // each test binary uses a different subset

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use packmap::geodesy::{ecef_to_enu_rotation, ecef_to_geodetic};
use packmap::postprocess::trajectory::Quality;
use packmap::postprocess::trajectory::pos::parse_pos;

use super::{cli, external};

pub fn scenario_text() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/scenarios/demo-rtk.toml");
    std::fs::read_to_string(&path).expect("demo-rtk.toml")
}

pub fn rtklib_available() -> bool {
    if std::process::Command::new("rnx2rtkp")
        .arg("-?")
        .output()
        .is_ok()
    {
        return true;
    }
    external::missing("rnx2rtkp is not installed (apt-get install rtklib)");
    false
}

/// Which rover observations `packmap gnss` reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rover {
    /// `sim/session.mcap`, the recorded stream's RANGECMP through `export raw` and `convbin`.
    Session,
    /// `sim/gnss/rover.obs`, the simulator's own RINEX writer.
    Rinex,
}

/// Simulate `scenario` into `dir` and run `packmap gnss` with the project: the summary JSON.
pub fn simulate_and_solve(
    dir: &Path,
    scenario: &str,
    rover: Rover,
    extra: &[&str],
) -> serde_json::Value {
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario).expect("scenario");
    let sim = dir.join("sim");
    cli::ok([
        "simulate".as_ref(),
        "--scenario".as_ref(),
        file.as_os_str(),
        "-o".as_ref(),
        sim.as_os_str(),
    ]);
    let g = sim.join("gnss");
    let mut args: Vec<PathBuf> = ["gnss", "--rover"].iter().map(PathBuf::from).collect();
    args.extend([
        match rover {
            Rover::Session => sim.join("session.mcap"),
            Rover::Rinex => g.join("rover.obs"),
        },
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
    let out = cli::ok(&args);
    serde_json::from_str(&out).expect("summary JSON")
}

/// (fixed, epochs, horizontal RMS, vertical RMS) of the fixed epochs of `sim/trajectory.pos`
/// against `sim/gnss/rover_truth.csv`.
pub fn accuracy(sim: &Path) -> (usize, usize, f64, f64) {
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

/// The demo-rtk scenario with slips on two satellites and a 30 s outage from 45 s.
pub fn slips_and_outage(text: &str) -> String {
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
