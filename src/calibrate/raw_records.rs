//! Raw DMC records → accelerometer samples (attitude.md §2.1 "Raw-data mode").
//!
//! Two sources, both through the project's one decode path:
//! - a receiver byte stream (`.gps`): NovAtel framing (`decode.rs`) → pass-through chunks of the compass
//!   port → re-assembly and timing (`records_from_logs`, the drivers' `CompassPort`) with a DMC decoder
//!   that knows the raw layout;
//! - MCAP segments or session directories: the `/attitude/record` messages' `record_text`, re-decoded
//!   with the layout (records keep their raw frames for exactly this, §2 "Re-decoding").
//!
//! Only records that decode under the layout and carry a receiver time are used.

use std::path::{Path, PathBuf};

use packmap_drivers::attitude::config::{DecoderConfig, PortConfig};
use packmap_drivers::attitude::dmc::DmcConfig;
use packmap_drivers::attitude::dmc_table::{RecordLayout, Unit};
use packmap_drivers::attitude::reassembly::PassFamily;
use packmap_drivers::attitude::record::unescape;
use serde::Deserialize;

use super::error::{CalibrateError, Result};
use super::static_periods::AccelSample;
use crate::geodesy::gravity::STANDARD_GRAVITY;
use crate::record::{self, Record};
use crate::records_from_logs::RecordsConfig;
use crate::records_from_logs::stream::RecordStream;

/// Where the accelerometer fields sit in a layout, and their unit in m/s².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelFields {
    pub index: [usize; 3],
    pub to_m_s2: [f64; 3],
}

impl AccelFields {
    /// The fields named `ax`, `ay`, `az` (attitude.md §2.1's names) in a unit of acceleration.
    pub fn of(layout: &RecordLayout) -> Result<Self> {
        let mut index = [0; 3];
        let mut to_m_s2 = [0.0; 3];
        for (k, name) in ["ax", "ay", "az"].iter().enumerate() {
            let Some(i) = layout.fields.iter().position(|f| f.name == *name) else {
                return Err(CalibrateError::Data(format!(
                    "record layout {:?} has no field {name:?}; expected accelerometer fields ax, ay, az",
                    layout.name
                )));
            };
            index[k] = i;
            to_m_s2[k] = match layout.fields[i].unit {
                // The unit g is standard gravity, not the local value (which the calibration needs as g).
                Unit::G => STANDARD_GRAVITY,
                Unit::MetresPerSecondSquared => 1.0,
                Unit::MilliGal => 1e-5,
                other => {
                    return Err(CalibrateError::Data(format!(
                        "record layout {:?}, field {name:?}: unit {:?} is not an acceleration; expected g, m/s2 or mGal",
                        layout.name,
                        other.name()
                    )));
                }
            };
        }
        Ok(AccelFields { index, to_m_s2 })
    }
}

/// What reading found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RawRead {
    pub samples: Vec<AccelSample>,
    /// Compass records and fragments seen on the port.
    pub(crate) records: u64,
    /// Records of other layouts (angle records, replies) and fragments.
    pub(crate) skipped: u64,
    /// Raw records without a receiver time.
    pub untimed: u64,
}

/// The specific force of one frame, if it is a raw record of `layout`.
fn accel_of_frame(frame: &[u8], layout: &RecordLayout, fields: &AccelFields) -> Option<[f64; 3]> {
    if frame.first() != Some(&layout.header) || frame.len() != layout.length {
        return None;
    }
    let decoded = layout.decode(frame).ok()?;
    let mut f = [0.0; 3];
    for (k, out) in f.iter_mut().enumerate() {
        *out = decoded.values.get(fields.index[k])?.value * fields.to_m_s2[k];
    }
    f.iter().all(|v| v.is_finite()).then_some(f)
}

fn sort(read: &mut RawRead) {
    read.samples.sort_by(|a, b| a.t.total_cmp(&b.t));
}

/// Samples from a receiver byte stream whose `port` (e.g. `COM2`) carries raw DMC records.
pub fn samples_from_stream(
    bytes: &[u8],
    port: &str,
    layout: &RecordLayout,
    family: PassFamily,
    max_idle_s: f64,
) -> Result<RawRead> {
    let fields = AccelFields::of(layout)?;
    let mut port_config = PortConfig::leica_dmc(family);
    port_config.decoder = DecoderConfig::LeicaDmc(DmcConfig {
        layouts: vec![layout.clone()],
        ..DmcConfig::default()
    });
    port_config.reassembly.max_idle_s = max_idle_s;
    let mut stream = RecordStream::new(RecordsConfig {
        exposure_offset_s: 0.0,
        compass: Some((port.to_string(), port_config)),
        gps_week_era: None,
        ins_expected: None,
    })
    .map_err(|e| CalibrateError::Data(format!("record layout {:?}: {e}", layout.name)))?;
    let mut records = Vec::new();
    // A file has no host receive times: 0 (unknown).
    stream.push(bytes, 0, &mut records);
    stream.finish(0, &mut records);
    let mut read = RawRead::default();
    for r in records {
        if let Record::Attitude(a) = r {
            take(
                &mut read,
                a.time.gps_week,
                a.time.gps_seconds,
                &a.record_text,
                layout,
                &fields,
            );
        }
    }
    sort(&mut read);
    Ok(read)
}

fn take(
    read: &mut RawRead,
    week: Option<u32>,
    seconds: Option<f64>,
    record_text: &str,
    layout: &RecordLayout,
    fields: &AccelFields,
) {
    read.records += 1;
    let Some(f) = unescape(record_text).and_then(|b| accel_of_frame(&b, layout, fields)) else {
        read.skipped += 1;
        return;
    };
    match (week, seconds) {
        (Some(w), Some(s)) if w > 0 => read.samples.push(AccelSample {
            t: f64::from(w) * 604_800.0 + s,
            f,
        }),
        _ => read.untimed += 1,
    }
}

/// The fields of `/attitude/record` this reader needs.
#[derive(Debug, Deserialize)]
struct AttitudeText {
    gps_week: Option<u32>,
    gps_seconds: Option<f64>,
    record_text: String,
}

/// Samples from MCAP segments (already expanded to files, in order).
pub(crate) fn samples_from_mcap(segments: &[PathBuf], layout: &RecordLayout) -> Result<RawRead> {
    let fields = AccelFields::of(layout)?;
    let mut read = RawRead::default();
    for path in segments {
        let visit = |m: crate::record::session::SegmentMessage<'_>| {
            if m.topic == record::ATTITUDE_RECORD.topic {
                let a: AttitudeText = serde_json::from_slice(m.data).map_err(|e| {
                    CalibrateError::Data(format!(
                        "{}: {} message {}: not a valid record: {e}",
                        path.display(),
                        m.topic,
                        m.sequence
                    ))
                })?;
                take(
                    &mut read,
                    a.gps_week,
                    a.gps_seconds,
                    &a.record_text,
                    layout,
                    &fields,
                );
            }
            Ok(())
        };
        crate::record::session::for_each_message::<CalibrateError, _>(path, visit)?;
    }
    sort(&mut read);
    Ok(read)
}

/// Samples from one input: a `.gps` byte stream, or MCAP segments / session directories.
pub(crate) fn samples_from_path(
    path: &Path,
    port: &str,
    layout: &RecordLayout,
    family: PassFamily,
    max_idle_s: f64,
) -> Result<RawRead> {
    if path.extension().is_some_and(|e| e == "gps") {
        let bytes = crate::input::read(path).map_err(|e| CalibrateError::read(path, e))?;
        return samples_from_stream(&bytes, port, layout, family, max_idle_s);
    }
    let segments = crate::record::session::expand_session_paths(&[path.to_path_buf()])?;
    samples_from_mcap(&segments, layout)
}

#[cfg(test)]
mod tests {
    use super::*;
    use packmap_drivers::attitude::dmc_table_encode::encode_table_record;

    #[test]
    fn frame_to_specific_force() {
        let layout = RecordLayout::placeholder_raw();
        let fields = AccelFields::of(&layout).expect("fields");
        let frame = encode_table_record(&layout, &[0.01, -0.02, 1.0, 100.0, 200.0, -300.0, 22.0])
            .expect("enc");
        let f = accel_of_frame(&frame, &layout, &fields).expect("raw");
        assert!((f[0] - 0.01 * STANDARD_GRAVITY).abs() < 1e-12);
        assert!((f[2] - STANDARD_GRAVITY).abs() < 1e-12);
        // An angle record is not a raw record.
        assert!(accel_of_frame(b"S0320FFF60014E5\r", &layout, &fields).is_none());
    }

    #[test]
    fn layout_without_accelerometers_is_refused() {
        let mut layout = RecordLayout::placeholder_raw();
        layout.fields[1].name = "a_y".into();
        let err = AccelFields::of(&layout).unwrap_err().to_string();
        assert!(err.contains("no field \"ay\""), "{err}");
    }
}
