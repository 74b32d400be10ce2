//! One set-up command and what its `<ERROR` means, and the encoders of its text (recording.md §3.2 step 5):
//! shared by the OEM4+ plan (`setup_plan`) and its SPAN part (`setup_ins`).

use std::time::Duration;

use packmap_drivers::novatel::command::{Command, LogMessage};
use packmap_drivers::novatel::enums::{CommPort, LogTrigger, PortAddress};

use crate::config::Trigger;

/// What an `<ERROR` on the primary command leads to (novatel.md §4.4 last column).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum OnError {
    /// Stop start-up (exit 1, session `failed`).
    Fail,
    /// Record, log a warning, show in status, continue.
    Warn,
    /// Send this variant next; its own `<ERROR` then fails (or warns, when `warn_after`).
    Fallback { command: String, warn_after: bool },
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Step {
    /// The abbreviated ASCII line, without CR LF.
    pub(crate) command: String,
    pub(crate) on_error: OnError,
    pub(crate) timeout: Duration,
}

#[derive(Debug, thiserror::Error)]
pub(crate) enum PlanError {
    #[error("{key}: {value:?} cannot be encoded as a receiver command: {why}")]
    Encode {
        key: &'static str,
        value: String,
        why: String,
    },
}

pub(crate) fn encode(key: &'static str, command: &Command) -> Result<String, PlanError> {
    command
        .to_abbreviated_ascii()
        .map(|line| line.trim_end().to_string())
        .map_err(|e| PlanError::Encode {
            key,
            value: format!("{command:?}"),
            why: e.to_string(),
        })
}

pub(crate) fn port_address(key: &'static str, name: &str) -> Result<PortAddress, PlanError> {
    PortAddress::from_name(&name.to_ascii_uppercase()).ok_or_else(|| PlanError::Encode {
        key,
        value: name.into(),
        why: "not a receiver port name".into(),
    })
}

pub(crate) fn comm_port(key: &'static str, name: &str) -> Result<CommPort, PlanError> {
    CommPort::from_name(&name.to_ascii_uppercase()).ok_or_else(|| PlanError::Encode {
        key,
        value: name.into(),
        why: "not a serial port name".into(),
    })
}

fn trigger(t: Trigger) -> LogTrigger {
    match t {
        Trigger::Ontime => LogTrigger::ONTIME,
        Trigger::Onnew => LogTrigger::ONNEW,
        Trigger::Onchanged => LogTrigger::ONCHANGED,
        Trigger::Once => LogTrigger::ONCE,
        Trigger::Onmark => LogTrigger::ONMARK,
    }
}

pub(crate) fn log_line(
    port: PortAddress,
    name: &str,
    t: Trigger,
    period: Option<f64>,
    offset: Option<f64>,
) -> Result<String, PlanError> {
    let message = LogMessage::from_name(name).ok_or_else(|| PlanError::Encode {
        key: "logs.message",
        value: name.into(),
        why: "not a log this receiver table knows".into(),
    })?;
    encode(
        "logs",
        &Command::Log {
            port: Some(port),
            message,
            trigger: trigger(t),
            period,
            offset,
            hold: None,
        },
    )
}
