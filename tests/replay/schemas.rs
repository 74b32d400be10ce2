//! recording.md §1.4 tests `schemas_golden` (the schema constants equal the reviewed copies in
//! `tests/golden/schemas/`, with only the allowed keywords and no `$ref`) and `records_validate`
//! (samples of every record type pass their schema: a simulated session's records, plus hand-made
//! samples of the daemon-only types).

use std::collections::BTreeMap;
use std::path::PathBuf;

use packmap::record::{
    self, CommandResponse, FoxgloveTime, LogRecord, Record, Stats, TOPICS, TimeFields,
};
use serde_json::Value;

const ALLOWED: &[&str] = &[
    "title",
    "description",
    "type",
    "properties",
    "required",
    "items",
    "enum",
    "minItems",
    "maxItems",
    "additionalProperties",
];

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/schemas")
}

/// Every keyword used is in the §1.4 list (property names are not keywords).
fn check_keywords(schema: &Value, path: &str) {
    let Value::Object(map) = schema else { return };
    for (k, v) in map {
        assert!(
            ALLOWED.contains(&k.as_str()),
            "{path}: keyword {k:?} is not allowed by recording.md §1.4"
        );
        match k.as_str() {
            "properties" => {
                for (name, sub) in v.as_object().expect("properties is an object") {
                    check_keywords(sub, &format!("{path}.{name}"));
                }
            }
            "items" | "additionalProperties" => check_keywords(v, &format!("{path}[{k}]")),
            _ => {}
        }
    }
}

#[test]
fn schemas_golden() {
    let update = std::env::var_os("PACKMAP_UPDATE_GOLDEN").is_some();
    for topic in TOPICS.iter() {
        let (Some(name), Some(text)) = (topic.schema_name, topic.schema) else {
            continue;
        };
        assert!(
            !text.contains("$ref") && !text.contains("$defs"),
            "{name}: $ref/$defs"
        );
        let schema: Value =
            serde_json::from_str(text).unwrap_or_else(|e| panic!("{name}: not JSON: {e}"));
        check_keywords(&schema, name);
        assert_eq!(schema["title"], Value::String(name.to_string()));
        let path = golden_dir().join(format!("{name}.json"));
        if update {
            std::fs::create_dir_all(golden_dir()).expect("golden dir");
            let pretty = serde_json::to_string_pretty(&schema).expect("pretty") + "\n";
            std::fs::write(&path, pretty).expect("write golden");
            continue;
        }
        let golden = std::fs::read_to_string(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e} (PACKMAP_UPDATE_GOLDEN=1 writes it)",
                path.display()
            )
        });
        let golden: Value = serde_json::from_str(&golden).expect("golden JSON");
        assert_eq!(
            schema,
            golden,
            "{name} differs from {}: a schema change needs review",
            path.display()
        );
    }
}

/// A validator for exactly the keywords §1.4 allows (Draft 2020-12 semantics for them).
fn validate(schema: &Value, value: &Value, path: &str) -> Result<(), String> {
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => return Err(format!("{path}: bad type keyword")),
        };
        let ok = types.iter().any(|t| match *t {
            "object" => value.is_object(),
            "array" => value.is_array(),
            "string" => value.is_string(),
            "boolean" => value.is_boolean(),
            "null" => value.is_null(),
            "number" => value.is_number(),
            "integer" => {
                value.is_i64() || value.is_u64() || value.as_f64().is_some_and(|f| f.fract() == 0.0)
            }
            _ => false,
        });
        if !ok {
            return Err(format!("{path}: {value} is not of type {t}"));
        }
    }
    if let Some(Value::Array(options)) = schema.get("enum") {
        if !options.contains(value) {
            return Err(format!("{path}: {value} not in {options:?}"));
        }
    }
    if let Value::Object(obj) = value {
        let props = schema.get("properties").and_then(Value::as_object);
        if let Some(Value::Array(req)) = schema.get("required") {
            for r in req.iter().filter_map(Value::as_str) {
                if !obj.contains_key(r) {
                    return Err(format!("{path}: missing required {r:?}"));
                }
            }
        }
        for (k, v) in obj {
            match props.and_then(|p| p.get(k)) {
                Some(sub) => validate(sub, v, &format!("{path}.{k}"))?,
                None => match schema.get("additionalProperties") {
                    Some(Value::Bool(false)) => {
                        return Err(format!("{path}: extra property {k:?}"));
                    }
                    Some(sub @ Value::Object(_)) => validate(sub, v, &format!("{path}.{k}"))?,
                    _ => {}
                },
            }
        }
    }
    if let Value::Array(items) = value {
        if let Some(n) = schema.get("minItems").and_then(Value::as_u64) {
            if (items.len() as u64) < n {
                return Err(format!("{path}: fewer than {n} items"));
            }
        }
        if let Some(n) = schema.get("maxItems").and_then(Value::as_u64) {
            if (items.len() as u64) > n {
                return Err(format!("{path}: more than {n} items"));
            }
        }
        if let Some(sub) = schema.get("items") {
            for (i, v) in items.iter().enumerate() {
                validate(sub, v, &format!("{path}[{i}]"))?;
            }
        }
    }
    Ok(())
}

fn schema_of(topic: &str) -> Value {
    let t = record::topic_by_name(topic).expect("topic");
    serde_json::from_str(t.schema.expect("schema")).expect("schema JSON")
}

#[test]
fn records_validate() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("sim");
    let scenario = packmap::sim::scenario::Scenario::demo().expect("demo");
    packmap::sim::output::simulate_to_dir(&scenario, &dir).expect("simulate");
    let data = std::fs::read(dir.join("session.mcap")).expect("session.mcap");
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for m in mcap::MessageStream::new(&data).expect("mcap") {
        let m = m.expect("message");
        if m.channel.topic == record::RAW.topic {
            continue;
        }
        let value: Value = serde_json::from_slice(&m.data).expect("JSON payload");
        let schema = schema_of(&m.channel.topic);
        validate(&schema, &value, &m.channel.topic).unwrap_or_else(|e| panic!("{e}\n{value}"));
        *seen.entry(m.channel.topic.clone()).or_insert(0) += 1;
    }
    for topic in [
        "/gnss/fix",
        "/gnss/bestpos",
        "/gnss/markpos",
        "/camera/mark",
        "/attitude/record",
        "/receiver/time",
        "/receiver/status",
        "/receiver/version",
    ] {
        assert!(
            seen.get(topic).copied().unwrap_or(0) > 0,
            "no {topic} record in the simulated session: {seen:?}"
        );
    }
    // The daemon-only types, as the daemon fills them.
    let samples = [
        Record::Response(CommandResponse {
            time: TimeFields::host(1_766_687_401_512_334_000),
            phase: "setup".into(),
            index: 7,
            command: "LOG COM1 MARK1TIMEB ONNEW".into(),
            attempt: 1,
            sent_host_time_ns: 1_766_687_401_500_510_000,
            outcome: "ok".into(),
            response: Some("<OK".into()),
            prompt: Some("[COM1]".into()),
            latency_ms: Some(11.8),
            baud: 115_200,
        }),
        Record::Log(LogRecord {
            timestamp: FoxgloveTime::from_unix_ns(1_766_687_530_125_000_000),
            level: 3,
            message: "serial link lost".into(),
            name: "packmap::recorder::serial".into(),
            file: "src/recorder/serial.rs".into(),
            line: 212,
            time: TimeFields::host(1_766_687_530_125_000_000),
        }),
        Record::Stats(Stats {
            time: TimeFields::host(1),
            uptime_s: 3610.2,
            segment: "0002.mcap.part".into(),
            link_up: true,
            baud: 115_200,
            reconnects: 0,
            bytes_total: 9_384_112,
            bytes_interval: 26_140,
            frames_ok: 48_211,
            crc_errors: 0,
            unknown_bytes: 412,
            responses: 23,
            by_message: BTreeMap::from([("BESTPOS".into(), 10)]),
            marks: 212,
            attitude_hz: 29.9,
            queue_bytes: 0,
            queue_peak_bytes: 3120,
            decode_suspended: false,
            undecoded_bytes: 0,
            durable_lag_max_ms: 812.4,
            fsync_max_ms: 9.1,
            durability_overruns: 0,
            disk_free_bytes: 51_234_567_168,
            host_minus_gps_ms: Some(41.7),
            cpu_s: 1.82,
            rss_bytes: 14_200_000,
        }),
    ];
    for rec in samples {
        let value: Value = serde_json::from_slice(&rec.to_json()).expect("JSON");
        validate(&schema_of(rec.topic().topic), &value, rec.topic().topic)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    // And the validator does reject: a missing field and an extra one.
    let mut bad: Value = serde_json::from_slice(
        &Record::Response(CommandResponse {
            time: TimeFields::host(0),
            phase: "setup".into(),
            index: 0,
            command: String::new(),
            attempt: 1,
            sent_host_time_ns: 0,
            outcome: "ok".into(),
            response: None,
            prompt: None,
            latency_ms: None,
            baud: 9600,
        })
        .to_json(),
    )
    .expect("JSON");
    let schema = schema_of("/receiver/response");
    bad["extra"] = Value::Bool(true);
    assert!(validate(&schema, &bad, "x").is_err());
    bad.as_object_mut().expect("object").remove("extra");
    bad.as_object_mut().expect("object").remove("baud");
    assert!(validate(&schema, &bad, "x").is_err());
    let _ = std::fs::remove_dir_all(&dir);
}
