//! Mark time → GPS time → mid-exposure time (postprocess.md §2, attitude.md §7).

use crate::geodesy::gpstime::{GpsTime, mark_event_time};
use crate::record::CameraMark;

/// Why a photo has no exposure time; the message names the mark or the setting to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub(crate) struct ExposureTimeError(pub String);

/// NovAtel time status FINE (160): below it a mark gets flag `time_status` (§2 "Checks").
pub(crate) const TIME_STATUS_FINE: u32 = 160;

/// `exposure_offset` (§1.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ExposureOffset {
    /// exposure_s/2 from the image's EXIF ExposureTime.
    Exif,
    /// The recorder's `exposure_gps_seconds`.
    Recorded,
    /// A fixed offset added to the mark time, seconds.
    Seconds(f64),
}

/// One camera mark on the GPS time line.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkEvent {
    pub number: u64,
    /// GPS event time: receiver seconds − clock offset.
    pub(crate) t: GpsTime,
    /// The recorder's mid-exposure time (`exposure_gps_seconds`).
    pub(crate) recorded_exposure: Option<GpsTime>,
    pub(crate) utc_offset_s: f64,
    pub(crate) clock_valid: bool,
    /// `clock_status`, `time_status`, `bounce`.
    pub flags: Vec<&'static str>,
}

/// The marks of one input (`mark_input`, e.g. MARK1), GPS-sorted, with the §2 checks and the bounce rule
/// of §1.3 (a mark closer than `min_interval_s` to its predecessor).
pub(crate) fn mark_events(
    marks: &[CameraMark],
    input: &str,
    min_interval_s: f64,
) -> Vec<MarkEvent> {
    let mut out: Vec<MarkEvent> = Vec::new();
    for m in marks.iter().filter(|m| m.mark_input == input) {
        let t = match (m.time.gps_week, m.time.gps_seconds) {
            (Some(w), Some(s)) => GpsTime::from_week_seconds(w, s),
            _ => mark_event_time(m.receiver_week, m.receiver_seconds, m.clock_offset_s),
        };
        let Some(t) = t else { continue };
        let oem3 = m.header.format == "oem3";
        // OEM7 VALID; OEM3 status 0 (−20…−1 means stabilising).
        let clock_valid = m.clock_status == "VALID" || (oem3 && m.clock_status_code == 0);
        let mut flags = Vec::new();
        if !clock_valid {
            flags.push("clock_status");
        }
        if m.time
            .time_status_code
            .is_some_and(|c| c < TIME_STATUS_FINE)
        {
            flags.push("time_status");
        }
        if out
            .last()
            .is_some_and(|p| t.seconds_since(p.t) < min_interval_s)
        {
            flags.push("bounce");
        }
        out.push(MarkEvent {
            number: m.mark_number,
            t,
            recorded_exposure: m
                .time
                .gps_week
                .and_then(|w| GpsTime::from_week_seconds(w, m.exposure_gps_seconds)),
            utc_offset_s: m.utc_offset_s,
            clock_valid,
            flags,
        });
    }
    out
}

/// Mid-exposure: t = t_mark + exposure_s/2 + camera_delay_s (§2), or the recorded exposure time plus the
/// camera delay. `exif_exposure_s` is the image's ExposureTime when known.
pub(crate) fn exposure_time(
    mark: &MarkEvent,
    offset: ExposureOffset,
    exif_exposure_s: Option<f64>,
    camera_delay_s: f64,
) -> Result<GpsTime, ExposureTimeError> {
    let base = match offset {
        ExposureOffset::Exif => {
            let e = exif_exposure_s.ok_or_else(|| {
                ExposureTimeError(
                    "exposure_offset = \"exif\" needs the image's EXIF ExposureTime, which it lacks; \
                     set exposure_offset to \"recorded\" or to seconds"
                        .to_string(),
                )
            })?;
            mark.t.add_seconds(e / 2.0)
        }
        ExposureOffset::Recorded => mark.recorded_exposure.ok_or_else(|| {
            ExposureTimeError(format!(
                "mark {} has no recorded exposure time",
                mark.number
            ))
        })?,
        ExposureOffset::Seconds(s) => mark.t.add_seconds(s),
    };
    Ok(base.add_seconds(camera_delay_s))
}
