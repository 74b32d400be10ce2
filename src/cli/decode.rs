//! `packmap decode FILE [--json] [--records]` (cli.md): a raw receiver byte stream through the one decode
//! path, then the summary of novatel.md §1.11 (frames, responses, unknown bytes, CRC errors, per message).

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use std::collections::BTreeMap;

use anyhow::Context;
use packmap_drivers::attitude::config::PortConfig;
use packmap_drivers::attitude::reassembly::PassFamily;
use packmap_drivers::novatel::frame::{Format, ResponseForm};
use packmap_drivers::novatel::response::decode_response;
use serde::Serialize;
use serde_json::json;

use crate::decode::{Item, Summary};
use crate::record::Record;
use crate::records_from_logs::RecordsConfig;
use crate::records_from_logs::stream::RecordStream;

/// Decode a raw receiver byte stream; summary per message; `--records` prints NDJSON.
///
/// Example: `packmap decode ../shared/data/novatel/oemv_200911218.gps --json`
#[derive(Debug, clap::Args)]
pub struct DecodeArgs {
    /// The byte stream as the receiver sent it (e.g. a `.gps` capture or `packmap export raw` output).
    pub(crate) file: PathBuf,
    /// Print the summary as one JSON object (for scripts) instead of text.
    #[arg(long)]
    pub(crate) json: bool,
    /// Print one JSON object per item (frame, response, prompt, unknown run) on stdout, in stream
    /// order; the summary follows as the last line with `--json`, else goes to stderr.
    #[arg(long)]
    pub(crate) records: bool,
    /// The receiver port the compass is plugged into: its PASSCOM<n> chunks are re-assembled and
    /// decoded into compass records (counted under `attitude`; printed with `--records`).
    #[arg(long, default_value = "COM2")]
    pub(crate) compass_port: String,
    /// The compass decoder for that port.
    #[arg(long, value_enum, default_value = "leica-dmc")]
    pub(crate) compass_decoder: CompassChoice,
    /// The compass port's baud rate (it times the bytes inside a pass-through chunk).
    #[arg(long, default_value_t = 9600)]
    pub(crate) compass_baud: u32,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub(crate) enum CompassChoice {
    LeicaDmc,
    Hmr3000,
    /// No compass re-assembly.
    None,
}

/// Compass records decoded per source port: the `attitude` object of cli.md.
#[derive(Debug, Default, Clone, Copy, Serialize, PartialEq, Eq)]
pub(crate) struct AttitudeCount {
    /// Records that decoded.
    pub(crate) records: u64,
    /// Fragments: gaps, bad hex, checksums, truncated or over-long frames (attitude.md §1.4).
    pub(crate) errors: u64,
}

/// What `packmap decode` reports: the framing summary plus the compass records per port.
#[derive(Debug)]
pub(crate) struct DecodeReport {
    pub(crate) summary: Summary,
    pub(crate) attitude: BTreeMap<String, AttitudeCount>,
}

impl DecodeReport {
    fn to_json(&self) -> serde_json::Value {
        let mut value = serde_json::to_value(&self.summary).unwrap_or_else(|_| json!({}));
        if !self.attitude.is_empty() {
            value["attitude"] = json!(self.attitude);
        }
        value
    }
}

impl std::fmt::Display for DecodeReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.summary)?;
        for (port, count) in &self.attitude {
            writeln!(
                f,
                "compass records from {port}: {} decoded, {} errors",
                count.records, count.errors
            )?;
        }
        Ok(())
    }
}

/// Read size: large blocks amortise the framer's per-push work; memory stays bounded by the block.
const BLOCK: usize = 1 << 20;

pub fn run(args: DecodeArgs) -> anyhow::Result<()> {
    let stdout = std::io::stdout().lock();
    let mut out = BufWriter::new(stdout);
    let compass = compass_config(&args);
    let summary = decode_file(
        &args.file,
        compass,
        args.records.then_some(&mut out as &mut dyn Write),
    )?;
    if args.json {
        serde_json::to_writer(&mut out, &summary.to_json()).context("writing the summary")?;
        writeln!(out).context("writing the summary")?;
    } else if args.records {
        eprint!("{summary}");
    } else {
        write!(out, "{}\n{summary}", args.file.display()).context("writing the summary")?;
    }
    out.flush().context("writing to stdout")?;
    Ok(())
}

fn compass_config(args: &DecodeArgs) -> Option<(String, PortConfig)> {
    let config = match args.compass_decoder {
        CompassChoice::LeicaDmc => {
            let mut config = PortConfig::leica_dmc(PassFamily::Oem4Plus);
            config.reassembly.line.baud = args.compass_baud;
            config
        }
        CompassChoice::Hmr3000 => PortConfig::hmr3000(PassFamily::Oem4Plus, args.compass_baud),
        CompassChoice::None => return None,
    };
    Some((args.compass_port.to_ascii_uppercase(), config))
}

/// Decodes a whole file, writing NDJSON items and records to `records` when given. Typed messages go
/// through the same record conversion as `replay` and the daemon, so compass records here are the
/// ones a recording would hold.
pub(crate) fn decode_file(
    path: &Path,
    compass: Option<(String, PortConfig)>,
    mut records: Option<&mut dyn Write>,
) -> anyhow::Result<DecodeReport> {
    let mut file = File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut stream = RecordStream::new(RecordsConfig {
        compass,
        ..RecordsConfig::default()
    })
    .map_err(|err| anyhow::anyhow!("compass configuration: {err}"))?;
    let mut attitude = BTreeMap::new();
    let mut converted = Vec::new();
    let mut block = vec![0u8; BLOCK];
    // A file has no host receive times; the records' host time is 0 (unknown).
    loop {
        let read = match file.read(&mut block) {
            Ok(0) => break,
            Ok(read) => read,
            Err(err) if err.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(err) => return Err(err).with_context(|| format!("reading {}", path.display())),
        };
        stream.push_with(
            block.get(..read).unwrap_or_default(),
            0,
            &mut converted,
            |item, converted| drain_item(item, converted, &mut attitude, &mut records),
        )?;
    }
    stream.finish_with(0, &mut converted, |item, converted| {
        drain_item(item, converted, &mut attitude, &mut records)
    })?;
    emit(converted, &mut attitude, &mut records)?;
    Ok(DecodeReport {
        summary: stream.summary(),
        attitude,
    })
}

fn drain_item(
    item: &Item<'_>,
    converted: &mut Vec<crate::record::Record>,
    attitude: &mut BTreeMap<String, AttitudeCount>,
    records: &mut Option<&mut dyn Write>,
) -> anyhow::Result<()> {
    if let Some(out) = records {
        serde_json::to_writer(&mut **out, &record(item)).context("writing records")?;
        writeln!(out).context("writing records")?;
    }
    emit(std::mem::take(converted), attitude, records)
}

/// Counts compass records per source port and prints every record (the MCAP contract's JSON) with
/// `--records`.
fn emit(
    converted: Vec<Record>,
    attitude: &mut BTreeMap<String, AttitudeCount>,
    records: &mut Option<&mut dyn Write>,
) -> anyhow::Result<()> {
    for rec in converted {
        if let Record::Attitude(compass) = &rec {
            let count = attitude.entry(compass.source_port.clone()).or_default();
            if compass.valid {
                count.records += 1;
            } else {
                count.errors += 1;
            }
        }
        if let Some(out) = records {
            // The record's payload exactly as MCAP holds it, wrapped without re-parsing.
            let topic = serde_json::to_string(rec.topic().topic).context("writing records")?;
            write!(out, "{{\"kind\":\"record\",\"topic\":{topic},\"record\":")
                .and_then(|()| out.write_all(&rec.to_json()))
                .and_then(|()| writeln!(out, "}}"))
                .context("writing records")?;
        }
    }
    Ok(())
}

/// One NDJSON record: what the item is, where it lies, and the decoded header essentials.
fn record(item: &Item<'_>) -> serde_json::Value {
    let (offset, len) = (item.offset(), item.bytes().len());
    match item {
        Item::Message { frame, message } => {
            let mut value = json!({
                "kind": "frame",
                "offset": offset,
                "len": len,
                "format": format_name(frame.format),
                "message": message.display_name().to_string(),
            });
            if let Some(id) = message.message_id() {
                value["id"] = json!(id);
            }
            if let Some((week, seconds)) = message.gps_time() {
                value["week"] = json!(week);
                value["seconds"] = json!(seconds);
            }
            if let Some(status) = message.time_status() {
                value["time_status"] = json!(format!("{status:?}"));
            }
            value
        }
        Item::Undecodable { frame, error } => json!({
            "kind": "undecodable",
            "offset": offset,
            "len": len,
            "format": format_name(frame.format),
            "error": error.to_string(),
        }),
        Item::Response(response) => {
            let mut value = json!({
                "kind": "response",
                "offset": offset,
                "len": len,
                "form": match response.form {
                    ResponseForm::Abbreviated => "abbreviated",
                    ResponseForm::Ascii => "ascii",
                    ResponseForm::Binary => "binary",
                },
            });
            match decode_response(response) {
                Ok(decoded) => {
                    value["ok"] = json!(decoded.ok);
                    value["text"] = json!(decoded.text);
                    if let Some(command) = decoded.command_name() {
                        value["command"] = json!(command);
                    }
                }
                Err(error) => value["error"] = json!(error.to_string()),
            }
            value
        }
        Item::Prompt(span) => json!({
            "kind": "prompt",
            "offset": offset,
            "len": len,
            "text": String::from_utf8_lossy(span.bytes).trim_end().to_string(),
        }),
        Item::Unknown(_) => json!({ "kind": "unknown", "offset": offset, "len": len }),
    }
}

fn format_name(format: Format) -> &'static str {
    match format {
        Format::Binary => "binary",
        Format::ShortBinary => "short_binary",
        Format::Oem3Binary => "oem3_binary",
        Format::Ascii => "ascii",
        Format::ShortAscii => "short_ascii",
        Format::Nmea => "nmea",
    }
}
