//! `packmap decode` as cli.md defines it, run as a process on the shared captures: the `--json` summary
//! (with the corrections of novatel.md §7), `--records` NDJSON, the text summary, and exit status 1
//! with a message naming the file on I/O errors.

use crate::support;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use serde_json::Value;

fn capture(name: &str) -> Option<PathBuf> {
    support::external::data_file(&format!("novatel/{name}"))
}

fn decode_json(path: &Path) -> Value {
    let output = support::cli::run([OsStr::new("decode"), path.as_os_str(), "--json".as_ref()]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("one JSON object")
}

#[test]
fn oemv_summary_matches_the_corrected_cli_example() {
    let Some(path) = capture("oemv_200911218.gps") else {
        return;
    };
    let summary = decode_json(&path);
    let expected: Value = serde_json::json!({
        "bytes": 262144, "frames": 317, "crc_errors": 0, "unknown_bytes": 53, "responses": 5, "decode_errors": 0,
        "by_message": {"TRACKSTAT": 50, "BESTPOS": 49, "SATVIS": 49, "RANGECMP": 46, "RAWEPHEM": 25,
                       "RAWWAASFRAME": 90, "GLOEPHEMERIS": 8}
    });
    assert_eq!(summary, expected);
}

#[test]
fn every_capture_adds_up() {
    // (file, frames, responses, unknown bytes) from novatel.md §7.
    let table = [
        ("oem3_20090410.gps", 73, 0, 933),
        ("oem7_bestutm_responses.gps", 3, 3, 21),
        ("oem7_time.gps", 6, 0, 0),
        ("oem7_rxstatus.gps", 3, 0, 0),
        ("oem7_bestpos.gps", 26, 8, 64),
        ("oem7_align.gps", 12, 0, 0),
        ("oem7_ins1.gps", 284, 0, 0),
        ("oem7_ins2.gps", 835, 0, 0),
        ("oem7_icom_bestpos_bestvel_psrdop2.gps", 109, 0, 7),
    ];
    for (name, frames, responses, unknown) in table {
        let Some(path) = capture(name) else { return };
        let summary = decode_json(&path);
        assert_eq!(summary["frames"], frames, "{name}");
        assert_eq!(summary["responses"], responses, "{name}");
        assert_eq!(summary["unknown_bytes"], unknown, "{name}");
        assert_eq!(summary["crc_errors"], 0, "{name}");
        assert_eq!(summary["decode_errors"], 0, "{name}");
        let size = std::fs::metadata(&path).unwrap().len();
        assert_eq!(summary["bytes"], size, "{name}");
        let by_message: u64 = summary["by_message"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_u64().unwrap())
            .sum();
        assert_eq!(by_message, frames, "{name}: by_message adds up to frames");
    }
    let Some(path) = capture("oem3_20090410.gps") else {
        return;
    };
    assert_eq!(decode_json(&path)["by_message"]["RGEB"], 7);
    let Some(path) = capture("oem7_bestpos.gps") else {
        return;
    };
    assert_eq!(decode_json(&path)["by_message"]["INSPVAS"], 10);
}

#[test]
fn records_are_ndjson_covering_every_byte() {
    let Some(path) = capture("oem7_bestutm_responses.gps") else {
        return;
    };
    let output = support::cli::run([
        OsStr::new("decode"),
        path.as_os_str(),
        "--records".as_ref(),
        "--json".as_ref(),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8(output.stdout).unwrap();
    let lines: Vec<Value> = text
        .lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect();
    let (summary, records) = lines.split_last().unwrap();
    assert_eq!(summary["frames"], 3);
    // Converted records (the MCAP contract's JSON) follow the items they came from; the items alone
    // tile the stream.
    let (converted, records): (Vec<&Value>, Vec<&Value>) =
        records.iter().partition(|r| r["kind"] == "record");
    assert_eq!(
        converted.len(),
        1,
        "the VERSION log becomes a /receiver/version record"
    );
    assert_eq!(converted[0]["topic"], "/receiver/version");
    assert_eq!(
        converted[0]["record"]["components"][0]["sw_version"],
        "OM7MR0814AN0004"
    );
    let mut at = 0;
    for record in &records {
        assert_eq!(record["offset"], at, "{record}");
        at += record["len"].as_u64().unwrap();
    }
    assert_eq!(at, 551);
    let kinds: Vec<&str> = records
        .iter()
        .map(|r| r["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        [
            "unknown", "response", "prompt", "frame", "unknown", "response", "prompt", "frame",
            "unknown", "response", "prompt", "frame"
        ]
    );
    let frame = &records[3];
    assert_eq!(frame["message"], "BESTUTM");
    assert_eq!(frame["format"], "binary");
    assert_eq!(frame["week"], 2237);
    assert_eq!(records[1]["text"], "OK");
    assert_eq!(records[11]["message"], "VERSION");
    assert_eq!(records[11]["format"], "ascii");
}

#[test]
fn text_summary_names_the_counts() {
    let Some(path) = capture("oem7_time.gps") else {
        return;
    };
    let output = support::cli::run([OsStr::new("decode"), path.as_os_str()]);
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(text.contains("frames         6"), "{text}");
    assert!(text.contains("TIME"), "{text}");
}

#[test]
fn a_missing_file_exits_1_naming_it() {
    let missing = std::env::temp_dir().join("packmap-no-such-capture.gps");
    let output = support::cli::run([OsStr::new("decode"), missing.as_os_str(), "--json".as_ref()]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("packmap-no-such-capture.gps"), "{stderr}");
}

#[test]
fn a_directory_is_an_io_error_naming_it() {
    let dir = std::env::temp_dir();
    let output = support::cli::run([OsStr::new("decode"), dir.as_os_str()]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains(dir.to_string_lossy().trim_end_matches('/')),
        "{stderr}"
    );
}

#[test]
fn garbage_and_truncation_are_counted_not_fatal() {
    let tmp = support::external::temp_dir("cli-decode");
    let dir = tmp.path().to_path_buf();
    let path = dir.join("bad.gps");
    // A bad-CRC ASCII line, garbage, an oversized binary length, a truncated binary header at the end.
    let mut data = b"#TIMEA,COM1,0,80.0,FINESTEERING,1,1.000,0,0,0;VALID*00000000\r\n".to_vec();
    data.extend_from_slice(&[
        0x00, 0xFF, b'<', b'X', 0xAA, 0x44, 0x12, 0x1C, 0, 0, 0, 0, 0xFF, 0xFF, 0, 0,
    ]);
    data.extend_from_slice(&[0xAA, 0x44, 0x12, 0x1C, 0x2A, 0x00]);
    std::fs::write(&path, &data).unwrap();
    let summary = decode_json(&path);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(summary["frames"], 0);
    assert_eq!(summary["crc_errors"], 1);
    assert_eq!(summary["unknown_bytes"], data.len());
    assert_eq!(summary["bytes"], data.len());
}

/// A simulated survey (`packmap simulate`) carries compass records in PASSCOM2 chunks: `decode` reports
/// them per source port, exactly as many as the simulator wrote, and `--records` prints each one.
#[test]
fn simulated_pass_through_reports_compass_records_per_port() {
    let tmp = support::external::temp_dir("decode-sim");
    let dir = tmp.path().join("sim");
    let _ = std::fs::remove_dir_all(&dir);
    let status = support::cli::command()
        .arg("simulate")
        .arg("-o")
        .arg(&dir)
        .status()
        .expect("run packmap simulate");
    assert!(status.success(), "packmap simulate failed");
    let truth: Value =
        serde_json::from_slice(&std::fs::read(dir.join("truth.json")).unwrap()).unwrap();
    let simulated = truth["attitude_records"]
        .as_u64()
        .expect("attitude_records");
    assert!(simulated > 100, "the demo scenario streams compass records");

    let stream = dir.join("stream.gps");
    let summary = decode_json(&stream);
    assert_eq!(summary["crc_errors"], 0);
    // The demo receiver streams compass bytes before it knows the time (week 0); the moment it learns
    // GPS time is no gap (no byte is missing, attitude.md §1.4), so every simulated record decodes.
    assert_eq!(
        summary["attitude"],
        serde_json::json!({"COM2": {"records": simulated, "errors": 0}}),
        "{summary}"
    );

    let output = support::cli::run([
        OsStr::new("decode"),
        stream.as_os_str(),
        "--records".as_ref(),
    ]);
    assert!(output.status.success());
    let compass_lines = String::from_utf8_lossy(&output.stdout)
        .lines()
        .filter_map(|line| serde_json::from_str::<Value>(line).ok())
        .filter(|v| v["kind"] == "record" && v["topic"] == "/attitude/record")
        .inspect(|v| assert_eq!(v["record"]["source_port"], "COM2"))
        .filter(|v| v["record"]["valid"] == true)
        .count() as u64;
    assert_eq!(compass_lines, simulated);
    let _ = std::fs::remove_dir_all(&dir);
}
