//! `packmap demo --scenario config/scenarios/demo-span.toml` end to end (issue 33): the fake receiver in
//! SPAN mode, `packmap log` with `receiver.ins = true` (its set-up sends SETINSTRANSLATION /
//! SETINSROTATION and requests the INS logs), post-processing with `[attitude] source = "ins"` and the
//! adjustment. The recorded session holds every mark's MARK1PVA paired with its mark, and the exposures
//! carry the INS attitude with the outage flagged.

use crate::support;

use std::path::PathBuf;

use serde_json::Value;

#[test]
fn span_demo_records_ins_logs_and_adjusts_with_ins_attitude() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let out = dir.path().join("demo");
    let scenario =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/scenarios/demo-span.toml");
    let run = support::cli::command()
        .args(["demo", "-o"])
        .arg(&out)
        .arg("--scenario")
        .arg(&scenario)
        .env_remove("NOTIFY_SOCKET")
        .output()
        .expect("run packmap demo");
    assert!(
        run.status.success(),
        "packmap demo failed ({}):\n{}\n{}",
        run.status,
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    let sessions = out.join("state/sessions");
    let session = std::fs::read_dir(&sessions)
        .expect("sessions")
        .flatten()
        .next()
        .expect("one session")
        .path();
    let data = std::fs::read(session.join("0001.mcap")).expect("0001.mcap");
    let mut mark_numbers = Vec::new();
    let (mut pva, mut short, mut setins) = (0, 0, Vec::new());
    for m in mcap::MessageStream::new(&data).expect("mcap") {
        let m = m.expect("message");
        let topic = m.channel.topic.as_str();
        if topic == "/novatel/raw" {
            continue;
        }
        let v: Value = serde_json::from_slice(&m.data).expect("JSON");
        match topic {
            "/ins/markpva" => mark_numbers.push(v["mark_number"].as_u64()),
            "/ins/pva" => {
                pva += 1;
                short += usize::from(v["header"]["format"] == "short_binary");
            }
            "/receiver/response" => {
                let command = v["command"].as_str().unwrap_or_default();
                if command.starts_with("SETINS") {
                    setins.push((
                        command.to_string(),
                        v["outcome"].as_str().unwrap_or_default().to_string(),
                    ));
                }
            }
            _ => {}
        }
    }
    // Each MARK1PVA carries the number of its MARK1TIME. The log is requested late in the set-up, which
    // the fake receiver plays at 20× scenario speed: the first marks may precede it.
    let numbers: Vec<u64> = mark_numbers
        .iter()
        .map(|n| n.expect("paired with its mark"))
        .collect();
    assert!(numbers.len() >= 8, "{numbers:?}");
    assert!(numbers.windows(2).all(|w| w[1] == w[0] + 1), "{numbers:?}");
    assert_eq!(numbers.last(), Some(&12));
    // INSPVAS at 20 Hz over more than a minute, INSPVAX at 1 Hz.
    assert!(
        pva > 1200 && short > 1200 && pva - short > 60,
        "{pva} {short}"
    );
    assert_eq!(
        setins,
        [
            (
                "SETINSTRANSLATION ANT1 0 0 0 0.01 0.01 0.01 IMUBODY".to_string(),
                "ok".to_string()
            ),
            (
                "SETINSROTATION RBV 0 0 0 1 1 1".to_string(),
                "ok".to_string()
            ),
        ]
    );
    let mut r = csv::Reader::from_path(out.join("exposures.csv")).expect("exposures.csv");
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.expect("row")).collect();
    assert_eq!(rows.len(), 12);
    let outage: Vec<&str> = rows
        .iter()
        .filter(|r| r[36].contains("ins_outage"))
        .map(|r| &r[0])
        .collect();
    assert_eq!(outage, ["IMG_0005", "IMG_0006", "IMG_0007", "IMG_0008"]);
    assert!(rows.iter().all(|r| &r[29] == "true" && &r[30] == "0.0000"));
    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
            .expect("json");
    let h = summary["horizontal_rmse_m"]
        .as_f64()
        .expect("horizontal RMSE");
    assert!(h <= 0.2, "horizontal RMSE {h} m");
}
