//! The time fields every record carries (recording.md §1.3); the GPS → Unix conversion they use is
//! `geodesy::gpstime`'s.

use serde::{Deserialize, Serialize};

use crate::geodesy::gpstime::gps_to_unix_ns;

/// `time_source` values (recording.md §1.3).
pub(crate) const SOURCE_RECEIVER: &str = "receiver";
pub(crate) const SOURCE_HOST: &str = "host";
/// `time_status` for a time without a status (short header, OEM3).
pub(crate) const STATUS_UNREPORTED: &str = "UNREPORTED";
/// `time_status` when there is no receiver time at all.
pub(crate) const STATUS_NONE: &str = "NONE";

/// The §1.3 fields, flattened into every JSON record (`T` in recording.md §1.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeFields {
    pub(crate) gps_week: Option<u32>,
    pub gps_seconds: Option<f64>,
    pub(crate) time_status: String,
    pub(crate) time_status_code: Option<u32>,
    pub(crate) host_time_ns: u64,
    pub time_source: String,
}

impl TimeFields {
    /// A record that has only host time (responses, daemon logs, stats).
    pub fn host(host_time_ns: u64) -> Self {
        TimeFields {
            gps_week: None,
            gps_seconds: None,
            time_status: STATUS_NONE.to_string(),
            time_status_code: None,
            host_time_ns,
            time_source: SOURCE_HOST.to_string(),
        }
    }

    /// A record timed by the receiver. `time_source` follows the validity rule of §1.3.
    pub fn receiver(
        week: u32,
        seconds: f64,
        status: &str,
        status_code: Option<u32>,
        host_time_ns: u64,
    ) -> Self {
        let mut t = TimeFields {
            gps_week: Some(week),
            gps_seconds: Some(seconds),
            time_status: status.to_string(),
            time_status_code: status_code,
            host_time_ns,
            time_source: SOURCE_HOST.to_string(),
        };
        if t.receiver_time_valid() {
            t.time_source = SOURCE_RECEIVER.to_string();
        }
        t
    }

    /// §1.3: valid means status code ≥ 100 (COARSE or better), or UNREPORTED with a week other than 0.
    pub(crate) fn receiver_time_valid(&self) -> bool {
        let Some(week) = self.gps_week else {
            return false;
        };
        if self.gps_seconds.is_none() {
            return false;
        }
        match self.time_status_code {
            Some(code) => code >= 100,
            None => self.time_status == STATUS_UNREPORTED && week != 0,
        }
    }

    /// The MCAP `log_time`: receiver time when valid, else host time (§1.3).
    pub(crate) fn log_time_ns(&self, leap_s: i64) -> u64 {
        match (self.receiver_time_valid(), self.gps_week, self.gps_seconds) {
            (true, Some(week), Some(seconds)) => {
                gps_to_unix_ns(week, seconds, leap_s).unwrap_or(self.host_time_ns)
            }
            _ => self.host_time_ns,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validity_rule() {
        let t = TimeFields::receiver(2398, 1.0, "FINESTEERING", Some(180), 5);
        assert_eq!(t.time_source, SOURCE_RECEIVER);
        let t = TimeFields::receiver(0, 1.0, "UNKNOWN", Some(20), 5);
        assert_eq!(t.time_source, SOURCE_HOST);
        assert_eq!(t.log_time_ns(18), 5);
        let t = TimeFields::receiver(653, 1.0, STATUS_UNREPORTED, None, 5);
        assert!(t.receiver_time_valid());
        let t = TimeFields::receiver(0, 1.0, STATUS_UNREPORTED, None, 5);
        assert!(!t.receiver_time_valid());
    }
}
