//! What the operator sees at a glance (recording.md §3.4): counters the reader keeps as records go
//! by, read by the ticker for `status.json`, `STATUS=` and `/packmap/stats`.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::record::Record;

/// The last BESTPOS (cli.md `last_fix`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct LastFix {
    #[serde(rename = "type")]
    pub(crate) position_type: String,
    pub(crate) sats: Option<u32>,
    pub(crate) solution_status: String,
    pub(crate) latitude_deg: f64,
    pub(crate) longitude_deg: f64,
    pub(crate) height_msl_m: f64,
    pub(crate) gps_week: Option<u32>,
    pub(crate) gps_seconds: Option<f64>,
    pub(crate) host_time_ns: u64,
}

impl LastFix {
    /// A usable fix: SOL_COMPUTED with a position type other than NONE.
    pub(crate) fn is_fix(&self) -> bool {
        self.solution_status == "SOL_COMPUTED" && self.position_type != "NONE"
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct LastMark {
    pub(crate) mark_input: String,
    pub(crate) mark_number: u64,
    pub(crate) gps_week: Option<u32>,
    pub(crate) gps_seconds: Option<f64>,
    pub(crate) host_time_ns: u64,
    /// The fix at the time was usable (a mark without a fix is warned about).
    pub(crate) with_fix: bool,
}

/// Compass records within this window of receiver time give the rate (`status` states it).
pub(crate) const RATE_WINDOW_S: f64 = 5.0;
/// No compass record released for this long is a silent compass. Longer than the window by the
/// ≈2 s the compass timing fit holds records back (attitude.md §2), so a steady compass never
/// looks silent.
const SILENT_AFTER_NS: u64 = 8_000_000_000;

#[derive(Debug, Default)]
pub(crate) struct Live {
    pub(crate) bytes_total: u64,
    pub(crate) marks: u64,
    pub(crate) marks_without_fix: u64,
    pub(crate) last_mark: Option<LastMark>,
    pub(crate) last_fix: Option<LastFix>,
    pub(crate) fixes: u64,
    pub(crate) attitude_records: u64,
    pub(crate) responses: u64,
    pub(crate) model: Option<String>,
    pub(crate) last_bytes_ns: u64,
    /// Receiver time (GPS seconds of week, or host seconds where the record has none) of the
    /// valid compass records in the last `RATE_WINDOW_S`.
    attitude_times: VecDeque<f64>,
    /// Host time at which the newest valid compass record was released.
    last_attitude_release_ns: u64,
    host_minus_gps: VecDeque<f64>,
}

/// TIME logs over which `host_minus_gps_ms` is the median (§1.3).
const HOST_MINUS_GPS_SAMPLES: usize = 60;

impl Live {
    pub(crate) fn bytes(&mut self, n: usize, host_ns: u64) {
        self.bytes_total += n as u64;
        if n > 0 {
            self.last_bytes_ns = host_ns;
        }
    }

    pub(crate) fn observe(&mut self, record: &Record) {
        match record {
            Record::BestPos(b) => {
                self.last_fix = Some(LastFix {
                    position_type: b.position_type.clone(),
                    sats: b.sats_in_solution,
                    solution_status: b.solution_status.clone(),
                    latitude_deg: b.latitude_deg,
                    longitude_deg: b.longitude_deg,
                    height_msl_m: b.height_msl_m,
                    gps_week: b.time.gps_week,
                    gps_seconds: b.time.gps_seconds,
                    host_time_ns: b.time.host_time_ns,
                });
            }
            Record::Fix(_) => self.fixes += 1,
            Record::CameraMark(m) => {
                self.marks += 1;
                let with_fix = self.last_fix.as_ref().is_some_and(LastFix::is_fix);
                if !with_fix {
                    self.marks_without_fix += 1;
                }
                self.last_mark = Some(LastMark {
                    mark_input: m.mark_input.clone(),
                    mark_number: m.mark_number,
                    gps_week: m.time.gps_week,
                    gps_seconds: m.time.gps_seconds,
                    host_time_ns: m.time.host_time_ns,
                    with_fix,
                });
            }
            Record::Attitude(a) => {
                self.attitude_records += 1;
                if a.valid {
                    self.attitude_valid(&a.time, crate::record::clock::now_unix_ns());
                }
            }
            Record::ReceiverVersion(v) => {
                self.model = v.components.first().map(|c| c.model.clone());
            }
            Record::Response(_) => self.responses += 1,
            _ => {}
        }
    }

    /// Host time minus the TIME log's receiver time, ms (a wrong host clock shows here, §1.3).
    pub(crate) fn host_minus_gps(&mut self, ms: f64) {
        if self.host_minus_gps.len() == HOST_MINUS_GPS_SAMPLES {
            self.host_minus_gps.pop_front();
        }
        self.host_minus_gps.push_back(ms);
    }

    pub(crate) fn host_minus_gps_median(&self) -> Option<f64> {
        let mut v: Vec<f64> = self.host_minus_gps.iter().copied().collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(v[v.len() / 2])
    }

    /// A valid compass record released at host time `now_ns`. The rate is taken on the records'
    /// own receiver time: the timing fit releases them up to ≈2 s late and in bunches, so
    /// counting them against the wall clock shows 18 Hz for a 30 Hz compass.
    fn attitude_valid(&mut self, time: &crate::record::TimeFields, now_ns: u64) {
        let t = match (time.gps_week, time.gps_seconds) {
            (Some(week), Some(s)) if time.receiver_time_valid() => f64::from(week) * 604_800.0 + s,
            _ => time.host_time_ns as f64 * 1e-9,
        };
        if self
            .attitude_times
            .back()
            .is_some_and(|&last| t < last - 1.0)
        {
            // Time went back (a new session clock, a week roll misread): start the window again.
            self.attitude_times.clear();
        }
        let newest = self.attitude_times.back().map_or(t, |&b| b.max(t));
        self.attitude_times.push_back(t);
        while self
            .attitude_times
            .front()
            .is_some_and(|&f| f <= newest - RATE_WINDOW_S)
        {
            self.attitude_times.pop_front();
        }
        self.last_attitude_release_ns = now_ns;
    }

    /// Valid compass records per second of receiver time over the last `RATE_WINDOW_S` of
    /// records: (n − 1) intervals over the span they cover; 0 when none was released for 8 s.
    pub(crate) fn attitude_hz(&mut self, now_ns: u64) -> f64 {
        if now_ns.saturating_sub(self.last_attitude_release_ns) > SILENT_AFTER_NS {
            self.attitude_times.clear();
        }
        let n = self.attitude_times.len();
        let (Some(first), Some(last)) = (self.attitude_times.front(), self.attitude_times.back())
        else {
            return 0.0;
        };
        let span = last - first;
        if n < 2 || span <= 0.0 {
            return 0.0;
        }
        (n - 1) as f64 / span
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::TimeFields;

    fn at(s: f64) -> TimeFields {
        TimeFields::receiver(2421, s, "FINESTEERING", Some(180), 0)
    }

    #[test]
    fn rate_is_measured_on_receiver_time_not_release_time() {
        let mut live = Live::default();
        let now = 1_000_000_000_000;
        // 30 Hz for 10 s, released in bunches of 30 at one host instant, 2 s late.
        for i in 0..300 {
            live.attitude_valid(
                &at(100.0 + f64::from(i) / 30.0),
                now + (i / 30) as u64 * 1_000_000_000,
            );
        }
        let hz = live.attitude_hz(now + 10_000_000_000);
        assert!((hz - 30.0).abs() < 1e-3, "{hz}");
        // Nothing for 8 s: silent.
        assert_eq!(live.attitude_hz(now + 18_000_000_001), 0.0);
    }
}
