//! Host time as the recorder stamps it: Unix nanoseconds from `CLOCK_REALTIME` (recording.md §1.2),
//! and the UTC text forms of `session.json` and the session directory name (§2.4, §2.6).

use std::time::{SystemTime, UNIX_EPOCH};

use crate::geodesy::gpstime::{civil_from_days, utc_iso_unix_ns};

/// Host receive time, Unix ns (`CLOCK_REALTIME`). A clock before 1970 reads as 0 rather than panic.
pub(crate) fn now_unix_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

struct Parts {
    year: i32,
    month: u32,
    day: u32,
    hour: u64,
    minute: u64,
    second: u64,
}

fn parts(unix_ns: u64) -> Parts {
    let secs = unix_ns / 1_000_000_000;
    let (year, month, day) = civil_from_days((secs / 86_400) as i64);
    let rem = secs % 86_400;
    Parts {
        year,
        month,
        day,
        hour: rem / 3600,
        minute: rem % 3600 / 60,
        second: rem % 60,
    }
}

/// `2025-12-25T18:30:00.123Z` (§2.6 `started_utc`).
pub(crate) fn utc_text(unix_ns: u64) -> String {
    utc_iso_unix_ns(unix_ns as i64)
}

/// `20251225T183000Z`: the session directory name (§2.4).
pub(crate) fn session_name(unix_ns: u64) -> String {
    let p = parts(unix_ns);
    format!(
        "{:04}{:02}{:02}T{:02}{:02}{:02}Z",
        p.year, p.month, p.day, p.hour, p.minute, p.second
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spec_example_date_formats() {
        // recording.md §1.3: 1766687527 s is 2025-12-25T18:32:07Z.
        let ns = 1_766_687_527_123_000_000;
        assert_eq!(utc_text(ns), "2025-12-25T18:32:07.123Z");
        assert_eq!(session_name(ns), "20251225T183207Z");
        assert_eq!(utc_text(0), "1970-01-01T00:00:00.000Z");
        // a leap day
        assert_eq!(session_name(951_782_400_000_000_000), "20000229T000000Z");
    }
}
