//! Benchmark (not a test): an 8-hour simulated session — compass at 30 Hz, 1 Hz trajectory, 2000
//! exposures — processed to `exposures.csv` (issue 6: target under 5 s). The session is written first
//! (not timed), then `postprocess::pipeline::run` is timed end to end: MCAP read and decode, `.pos`
//! parse, matching, interpolation, attitude averaging, WMM, CSV and report.
//!
//! Run: `cargo bench --bench postprocess_8h` (prints the figure).

#[path = "support/cpu_time.rs"]
mod cpu_time;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::time::Instant;

use packmap::geodesy::{Geodetic, LocalLevel};
use packmap::record::sink::{McapSink, RawChannelInfo};
use packmap::record::{self, AttitudeRecord, CameraMark, Header, TimeFields};

const WEEK: u32 = 2421;
const START: f64 = 100_000.0;
const HOURS: f64 = 8.0;
const COMPASS_HZ: f64 = 30.0;
const EXPOSURES: usize = 2000;

fn header(message: &str) -> Header {
    Header {
        message: message.into(),
        message_id: 1130,
        format: "binary".into(),
        port: "COM1".into(),
        sequence: Some(0),
        idle_time_pct: Some(80.0),
        receiver_status: Some(0),
        sw_version: Some(17007),
    }
}

fn main() {
    let dir = tempfile::tempdir().expect("tmp");
    let duration = HOURS * 3600.0;
    let frame = LocalLevel::new(Geodetic {
        lat_deg: 51.08,
        lon_deg: -114.13,
        h_m: 1100.0,
    });
    let position = |t: f64| {
        let a = t / 600.0;
        frame.to_ecef(&nalgebra::Vector3::new(
            50.0 * a.cos(),
            50.0 * a.sin(),
            0.2 * (t / 97.0).sin(),
        ))
    };

    // trajectory.pos, 1 Hz, llh.
    let mut pos = String::from(
        "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n\
         %  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n",
    );
    for k in 0..=(duration as usize) {
        let t = k as f64;
        let g = packmap::geodesy::ecef_to_geodetic(&position(t));
        let _ = writeln!(
            pos,
            "{WEEK} {:10.3} {:14.9} {:14.9} {:10.4}   1  14   0.0100   0.0100   0.0200   0.0000   0.0000   0.0000   1.00  999.9",
            START + t,
            g.lat_deg,
            g.lon_deg,
            g.h_m
        );
    }
    std::fs::write(dir.path().join("trajectory.pos"), pos).expect("pos");

    // session.mcap: compass records and marks, in arrival order, through the recorder's sink.
    let session = dir.path().join("session.mcap");
    let file = File::create(&session).expect("create");
    let mut sink = McapSink::open(
        "bench",
        BufWriter::new(file),
        None,
        true,
        &RawChannelInfo::default(),
    )
    .expect("sink");
    let n_compass = (duration * COMPASS_HZ) as u64;
    let interval = duration / (EXPOSURES as f64 + 1.0);
    let mut next_mark = 1u64;
    for i in 0..n_compass {
        let t = i as f64 / COMPASS_HZ;
        let mut raw = BTreeMap::new();
        raw.insert("azimuth_counts".to_string(), serde_json::json!(800));
        raw.insert("elevation_counts".to_string(), serde_json::json!(-10));
        raw.insert("bank_counts".to_string(), serde_json::json!(20));
        raw.insert("trailer".to_string(), serde_json::json!("5B"));
        let r = AttitudeRecord {
            time: TimeFields::receiver(
                WEEK,
                START + t,
                "FINESTEERING",
                Some(180),
                1_780_000_000_000_000_000 + i,
            ),
            decoder: "leica_dmc".into(),
            source_port: "COM2".into(),
            record_number: i,
            record_text: "S0320FFF600145B\\x0d".into(),
            valid: true,
            status: "ok".into(),
            warning: false,
            provisional: false,
            azimuth_deg: Some((t * 0.01).rem_euclid(360.0)),
            pitch_deg: Some(-0.5625),
            roll_deg: Some(1.125),
            raw,
            last_byte_gps_seconds: Some(START + t + 0.004),
            timing: "anchor".into(),
            timing_uncertainty_s: Some(0.0),
            chunks: 1,
            first_chunk_offset: 64,
            chunk_tags: vec![record::ChunkTag {
                gps_week: Some(WEEK),
                gps_seconds: Some(START + t + 0.004),
                chunk_bytes: 80,
                record_bytes: 16,
            }],
        };
        let json = serde_json::to_vec(&r).expect("json");
        sink.write_message(record::ATTITUDE_RECORD.id, i as u32, 1, 1, &json)
            .expect("write");
        if next_mark as usize <= EXPOSURES && t >= interval * next_mark as f64 {
            let s = START + t;
            let m = CameraMark {
                time: TimeFields::receiver(WEEK, s, "FINESTEERING", Some(180), 1),
                header: header("MARK1TIME"),
                mark_input: "MARK1".into(),
                mark_number: next_mark,
                receiver_week: WEEK,
                receiver_seconds: s,
                clock_offset_s: 0.0,
                clock_offset_sigma_s: 1e-8,
                utc_offset_s: -18.0,
                clock_status: "VALID".into(),
                clock_status_code: 0,
                exposure_offset_s: 0.0,
                exposure_gps_seconds: s,
            };
            let json = serde_json::to_vec(&m).expect("json");
            sink.write_message(record::CAMERA_MARK.id, next_mark as u32 - 1, 1, 1, &json)
                .expect("write");
            next_mark += 1;
        }
    }
    sink.finish().expect("finish");
    let project = dir.path().join("project.toml");
    std::fs::write(
        &project,
        "[postprocess]\nsessions = [\"session.mcap\"]\nexposure_offset = 0.0\n\n[postprocess.trajectory]\nsource = \"rtklib\"\nfile = \"trajectory.pos\"\n",
    )
    .expect("project");
    let size = std::fs::metadata(&session).expect("len").len();

    let out = dir.path().join("out");
    let cpu_before = cpu_time::cpu_seconds();
    let started = Instant::now();
    let run = packmap::postprocess::pipeline::run(&project, &out, &mut |_, _, _| {})
        .expect("postprocess");
    let seconds = started.elapsed().as_secs_f64();
    let cpu = cpu_before.zip(cpu_time::cpu_seconds()).map(|(a, b)| b - a);
    assert_eq!(run.rows.len(), EXPOSURES);
    println!(
        "postprocess_8h: {:.0} h, {} compass records, {} trajectory epochs, {} exposures, session {:.1} MiB → exposures.csv in {seconds:.2} s wall, {} s CPU (target < 5 s)",
        HOURS,
        run.session.compass.len(),
        run.trajectory.as_ref().map_or(0, |t| t.epochs.len()),
        run.rows.len(),
        size as f64 / 1_048_576.0,
        cpu.map_or("?".to_string(), |c| format!("{c:.2}"))
    );
}
