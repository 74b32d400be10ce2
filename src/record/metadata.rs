//! The metadata records of a recorded session (recording.md §1.1, §1.6), built the same way by the
//! daemon and by `replay`, the two writers of one format.

use std::collections::BTreeMap;

use super::sink::RawChannelInfo;
use crate::config::Config;

/// The raw channel's metadata of a configuration (recording.md §1.1).
pub(crate) fn raw_channel_info(config: &Config) -> RawChannelInfo {
    RawChannelInfo {
        port: config.serial.path.clone(),
        baud: config.serial.baud,
        receiver_family: format!("{:?}", config.receiver.family).to_lowercase(),
        receiver_port: config.receiver.port.clone(),
    }
}

/// The `sensors` metadata record (recording.md §1.6).
pub(crate) fn sensors_metadata(config: &Config) -> BTreeMap<String, String> {
    let s = &config.sensors;
    let json = |v: &[f64; 3]| serde_json::to_string(v).unwrap_or_default();
    BTreeMap::from([
        ("lever_arm_m".to_string(), json(&s.lever_arm_m)),
        ("lever_arm_sigma_m".to_string(), json(&s.lever_arm_sigma_m)),
        ("boresight_deg".to_string(), json(&s.boresight_deg)),
        (
            "boresight_sigma_deg".to_string(),
            json(&s.boresight_sigma_deg),
        ),
        ("antenna_type".to_string(), s.antenna_type.clone()),
        ("camera".to_string(), s.camera.clone()),
        (
            "compass_decoder".to_string(),
            format!("{:?}", config.compass.decoder),
        ),
        ("compass_port".to_string(), config.compass.port.clone()),
        ("compass_baud".to_string(), config.compass.baud.to_string()),
        (
            "dmc_counts_per_rev".to_string(),
            config.compass.dmc_counts_per_rev.to_string(),
        ),
        ("mark_input".to_string(), config.mark.input.clone()),
        (
            "mark_polarity".to_string(),
            format!("{:?}", config.mark.polarity).to_lowercase(),
        ),
        (
            "mark_time_guard_ms".to_string(),
            config.mark.time_guard_ms.to_string(),
        ),
        (
            "exposure_offset_ms".to_string(),
            config.mark.exposure_offset_ms.to_string(),
        ),
    ])
}

/// The `receiver` metadata record from a decoded VERSION (recording.md §1.6).
pub(crate) fn receiver_metadata(v: &super::ReceiverVersion) -> BTreeMap<String, String> {
    let first = v.components.first();
    let get =
        |f: fn(&super::VersionComponent) -> &String| first.map(f).cloned().unwrap_or_default();
    BTreeMap::from([
        ("model".to_string(), get(|c| &c.model)),
        ("psn".to_string(), get(|c| &c.psn)),
        ("hw_version".to_string(), get(|c| &c.hw_version)),
        ("sw_version".to_string(), get(|c| &c.sw_version)),
        ("boot_version".to_string(), get(|c| &c.boot_version)),
        ("compile_date".to_string(), get(|c| &c.compile_date)),
        ("compile_time".to_string(), get(|c| &c.compile_time)),
        (
            "components".to_string(),
            serde_json::to_string(&v.components).unwrap_or_default(),
        ),
    ])
}
