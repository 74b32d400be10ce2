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

/// Compass records within this window give the rate.
const RATE_WINDOW_NS: u64 = 5_000_000_000;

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
    attitude_times: VecDeque<u64>,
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
                    let t = a.time.host_time_ns;
                    self.attitude_times.push_back(t);
                    while self
                        .attitude_times
                        .front()
                        .is_some_and(|&f| f + RATE_WINDOW_NS < t)
                    {
                        self.attitude_times.pop_front();
                    }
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

    /// Valid compass records per second over the last 5 s, as of `now_ns`.
    pub(crate) fn attitude_hz(&mut self, now_ns: u64) -> f64 {
        while self
            .attitude_times
            .front()
            .is_some_and(|&f| f + RATE_WINDOW_NS < now_ns)
        {
            self.attitude_times.pop_front();
        }
        self.attitude_times.len() as f64 / (RATE_WINDOW_NS as f64 / 1e9)
    }
}
