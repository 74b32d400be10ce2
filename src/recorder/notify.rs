//! systemd notification (recording.md §3.3): `READY=1` once the daemon owns its state directory,
//! before it waits for the port (a backpack without its receiver must not hold
//! `systemctl start` or the package's install), with `STATUS=waiting for /dev/novatel`; the set-up
//! and then the recording are told by `STATUS=` lines (and the journal); `STOPPING=1`; and the
//! watchdog, pinged only while the writer loops and bytes arrive — so a reader hung on an open port
//! gets the daemon restarted, while waiting for the port, an unplugged cable (open attempts count as
//! progress) or a long set-up (each step counts) costs no session. A no-op without `NOTIFY_SOCKET`.

use std::time::Duration;

use sd_notify::NotifyState;

#[derive(Debug, Clone)]
pub(crate) struct Notifier {
    enabled: bool,
    watchdog: Option<Duration>,
    last_status: String,
}

/// `WATCHDOG_USEC`, honoured unless `WATCHDOG_PID` names another process (sd_watchdog_enabled(3)).
fn watchdog_period() -> Option<Duration> {
    let usec: u64 = std::env::var("WATCHDOG_USEC").ok()?.parse().ok()?;
    if let Ok(pid) = std::env::var("WATCHDOG_PID") {
        if pid.parse::<u32>().ok() != Some(std::process::id()) {
            return None;
        }
    }
    (usec > 0).then(|| Duration::from_micros(usec))
}

impl Notifier {
    pub(crate) fn from_env(watchdog_wanted: bool) -> Notifier {
        let enabled = std::env::var_os("NOTIFY_SOCKET").is_some();
        Notifier {
            enabled,
            watchdog: if enabled && watchdog_wanted {
                watchdog_period()
            } else {
                None
            },
            last_status: String::new(),
        }
    }

    /// The watchdog period (`WatchdogSec=`), when systemd asked for pings.
    pub(crate) fn watchdog(&self) -> Option<Duration> {
        self.watchdog
    }

    fn send(&self, state: &[NotifyState]) {
        if self.enabled {
            if let Err(e) = sd_notify::notify(false, state) {
                tracing::debug!("sd_notify failed: {e}");
            }
        }
    }

    /// `READY=1` with its `STATUS=` in the same message, so that `systemctl status` never shows a
    /// started unit without saying what it does.
    pub(crate) fn ready(&mut self, status: &str) {
        self.send(&[NotifyState::Ready, NotifyState::Status(status)]);
        self.last_status = status.to_string();
    }

    /// `EXTEND_TIMEOUT_USEC=` with a `STATUS=` naming the work, before READY=1: start-up work that
    /// may outlast `TimeoutStartSec=` (recovering a leftover segment) gets `allowance` more.
    pub(crate) fn extend_start(&mut self, allowance: Duration, what: &std::path::Path) {
        let usec = u32::try_from(allowance.as_micros()).unwrap_or(u32::MAX);
        let status = format!("recovering {}", what.display());
        self.send(&[
            NotifyState::ExtendTimeoutUsec(usec),
            NotifyState::Status(&status),
        ]);
        self.last_status = status;
    }

    pub(crate) fn stopping(&self) {
        self.send(&[NotifyState::Stopping]);
    }

    /// `STATUS=…`, sent when it changes (and by the caller on each status interval).
    pub(crate) fn status(&mut self, text: &str, force: bool) {
        if force || text != self.last_status {
            self.send(&[NotifyState::Status(text)]);
            self.last_status = text.to_string();
        }
    }

    pub(crate) fn ping(&self) {
        self.send(&[NotifyState::Watchdog]);
    }
}

/// The §3.3 rule: ping only while the writer looped, and bytes (or a reopen attempt or a set-up
/// step) arrived, within half the period.
pub(crate) fn watchdog_healthy(
    period: Duration,
    now_ms: u64,
    writer_heartbeat_ms: u64,
    progress_ms: u64,
) -> bool {
    let half = (period / 2).as_millis() as u64;
    now_ms.saturating_sub(writer_heartbeat_ms) <= half && now_ms.saturating_sub(progress_ms) <= half
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_watchdog_needs_both_a_live_writer_and_arriving_bytes() {
        let p = Duration::from_secs(20);
        assert!(watchdog_healthy(p, 100_000, 99_000, 95_000));
        assert!(
            !watchdog_healthy(p, 100_000, 99_000, 89_000),
            "no bytes for 11 s"
        );
        assert!(
            !watchdog_healthy(p, 100_000, 80_000, 99_000),
            "writer stuck"
        );
    }
}
