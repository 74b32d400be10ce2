//! GPS − UTC for a session (postprocess.md §1.1): the receiver's own report when it has one, else the
//! built-in table with a warning.

use crate::geodesy::gpstime::{builtin_leap_seconds, leap_seconds_from_utc_offset};
use crate::record::session::Session;

/// GPS − UTC and where it came from (postprocess.md §1.1).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LeapSeconds {
    pub(crate) seconds: i64,
    pub(crate) source: String,
    pub(crate) warning: Option<String>,
}

/// Leap seconds in order of preference: `/receiver/time` with UTC status VALID; a mark's
/// `utc_offset_s`; the built-in table (13 s in 2001, 18 s since 2017) with a warning.
pub(crate) fn leap_seconds(session: &Session) -> LeapSeconds {
    if let Some(r) = session
        .receiver_times
        .iter()
        .find(|r| r.utc_status == "VALID" && r.utc_offset_s.is_finite())
    {
        return LeapSeconds {
            seconds: leap_seconds_from_utc_offset(r.utc_offset_s),
            source: "/receiver/time (UTC status VALID)".into(),
            warning: None,
        };
    }
    if let Some(m) = session
        .marks
        .iter()
        .find(|m| m.utc_offset_s.is_finite() && m.utc_offset_s != 0.0)
    {
        return LeapSeconds {
            seconds: leap_seconds_from_utc_offset(m.utc_offset_s),
            source: format!("mark {} utc_offset_s", m.mark_number),
            warning: None,
        };
    }
    let (week, tow) = session
        .marks
        .first()
        .and_then(|m| Some((m.time.gps_week?, m.time.gps_seconds?)))
        .unwrap_or((0, 0.0));
    let seconds = builtin_leap_seconds(week, tow);
    LeapSeconds {
        seconds,
        source: "built-in table".into(),
        warning: Some(format!(
            "no receiver UTC offset in the session: {seconds} leap seconds from the built-in table"
        )),
    }
}
