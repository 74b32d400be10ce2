//! The real SPAN captures through `packmap replay` into MCAP, read back by the Python `mcap` package
//! (issue 33, recording.md §1.5 "INS"): exact counts per INS topic, the first records' values, every
//! record valid against its schema, and every `/ins/pose` the ECEF pose of its `/ins/pva` (position to
//! 1 µm, up axis tilted by exactly the roll and pitch).

use std::ffi::OsStr;
use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

use crate::support;

fn replay_and_check(capture: &str) -> Option<Value> {
    let path = support::external::data_file(&format!("novatel/{capture}"))?;
    let python = support::daemon::python()?;
    let tmp = support::external::temp_dir("ins-mcap");
    let out = tmp.path().join("ins.mcap");
    let run = support::cli::run([
        OsStr::new("replay"),
        path.as_os_str(),
        OsStr::new("-o"),
        out.as_os_str(),
        OsStr::new("--quiet"),
    ]);
    assert!(
        run.status.success(),
        "replay {capture}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_ins_mcap.py");
    let check = Command::new(&python)
        .arg(&script)
        .arg(&out)
        .output()
        .expect("python");
    assert!(
        check.status.success(),
        "{capture}: {}",
        String::from_utf8_lossy(&check.stderr)
    );
    Some(serde_json::from_slice(&check.stdout).expect("JSON"))
}

fn count(v: &Value, topic: &str) -> u64 {
    v["counts"][topic].as_u64().unwrap_or(0)
}

#[test]
fn ins1_capture_gives_pva_pose_and_stdev_records() {
    let Some(v) = replay_and_check("oem7_ins1.gps") else {
        return;
    };
    assert_eq!(
        (
            count(&v, "/ins/pva"),
            count(&v, "/ins/pose"),
            count(&v, "/ins/stdev"),
            count(&v, "/ins/markpva")
        ),
        (243, 243, 29, 0)
    );
    assert_eq!(v["pose_checks"], 243);
    assert!(v["max_tilt_error_deg"].as_f64().unwrap() < 1e-9, "{v}");
    let pva = &v["first"]["/ins/pva"];
    assert_eq!(pva["header"]["format"], "short_binary");
    assert_eq!(pva["header"]["message"], "INSPVAS");
    assert_eq!(pva["time_status"], "UNREPORTED");
    assert_eq!(
        (pva["gps_week"].as_u64(), pva["gps_seconds"].as_f64()),
        (Some(2101), Some(148_472.9))
    );
    assert_eq!(pva["ins_status"], "INS_ALIGNMENT_COMPLETE");
    assert_eq!(pva["latitude_deg"], 51.150_438_187_388_01);
    assert_eq!(pva["azimuth_deg"], 338.128_279_128_477_1);
    assert_eq!(pva["sigma"], Value::Null);
    let sd = &v["first"]["/ins/stdev"];
    assert_eq!(sd["header"]["message"], "INSSTDEV");
    assert_eq!(sd["time_status"], "FINESTEERING");
    assert_eq!(sd["gps_seconds"], 148_473.0);
    // f32 on the wire, widened exactly.
    assert_eq!(sd["sigma"]["azimuth_deg"], f64::from(14.409_559_f32));
    assert_eq!(sd["sigma"]["roll_deg"], f64::from(0.070_654_37_f32));
    let pose = &v["first"]["/ins/pose"];
    assert_eq!(pose["frame_id"], "ecef");
}

#[test]
fn ins2_capture_inspvax_carries_its_sigma() {
    let Some(v) = replay_and_check("oem7_ins2.gps") else {
        return;
    };
    // 62 INSPVAS + 6 INSPVAX.
    assert_eq!(
        (
            count(&v, "/ins/pva"),
            count(&v, "/ins/pose"),
            count(&v, "/ins/stdev")
        ),
        (68, 68, 0)
    );
    assert_eq!(v["pose_checks"], 68);
    assert!(v["max_tilt_error_deg"].as_f64().unwrap() < 1e-9, "{v}");
}

#[test]
fn insconfig_read_back_warns_when_the_set_up_did_not_take() {
    let Some(path) = support::external::data_file("novatel/oem7_ins1.gps") else {
        return;
    };
    let tmp = support::external::temp_dir("ins-readback");
    let config = tmp.path().join("packmap.toml");
    // The capture's receiver has no ANT1 translation and RBV 0 0 0: the lever arm asked for here was
    // never applied, the rotation was.
    std::fs::write(
        &config,
        "[receiver]\nins = true\n[ins]\nantenna_lever_arm_m = [0.1, -0.25, 0.9]\n",
    )
    .expect("write config");
    let out = tmp.path().join("ins.mcap");
    let run = support::cli::run([
        OsStr::new("replay"),
        path.as_os_str(),
        OsStr::new("-o"),
        out.as_os_str(),
        OsStr::new("--config"),
        config.as_os_str(),
        OsStr::new("--quiet"),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let data = std::fs::read(&out).expect("mcap");
    let warnings: Vec<String> = mcap::MessageStream::new(&data)
        .expect("mcap")
        .map(|m| m.expect("message"))
        .filter(|m| m.channel.topic == "/packmap/log")
        .map(|m| serde_json::from_slice::<Value>(&m.data).expect("JSON"))
        .filter(|v| v["level"] == 3)
        .map(|v| v["message"].as_str().unwrap_or_default().to_string())
        .filter(|m| m.starts_with("INSCONFIG"))
        .collect();
    // One per INSCONFIG in the capture (2), each naming the missing translation only.
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings
            .iter()
            .all(|w| w.contains("no SETINSTRANSLATION ANT1") && w.contains("0.1000 -0.2500 0.9000")),
        "{warnings:?}"
    );
}
