//! Tracing for the daemon (recording.md §3.4): journald when `JOURNAL_STREAM` is set or the journal
//! socket exists, `fmt` to stderr otherwise, and always a layer that records events on
//! `/packmap/log` (foxglove.Log) — at or above `daemon.mcap_log_level`, plus the recorder's INFO
//! lifecycle events (start, set-up done, rotation, link down/up, disk full, shutdown).

use std::fmt::Write as _;
use std::path::Path;
use std::sync::{Arc, OnceLock};

use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::layer::{Context, SubscriberExt};
use tracing_subscriber::util::SubscriberInitExt;
use tracing_subscriber::{EnvFilter, Layer as _};

use crate::record::{FoxgloveTime, LogRecord, PACKMAP_LOG, TimeFields};

use super::queue::{Item, QueueSender};
use crate::record::clock::now_unix_ns;

const JOURNAL_SOCKET: &str = "/run/systemd/journal/socket";

/// Where `/packmap/log` records go once a session exists (before that, only journald/stderr).
#[derive(Clone, Default)]
pub(crate) struct McapLogTarget(Arc<OnceLock<QueueSender>>);

impl McapLogTarget {
    pub(crate) fn attach(&self, queue: QueueSender) {
        let _ = self.0.set(queue);
    }
}

struct McapLayer {
    target: McapLogTarget,
    min_level: Level,
}

#[derive(Default)]
struct MessageVisitor {
    message: String,
    fields: String,
}

impl Visit for MessageVisitor {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        if field.name() == "message" {
            let _ = write!(self.message, "{value:?}");
        } else {
            let _ = write!(self.fields, " {}={value:?}", field.name());
        }
    }

    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "message" {
            self.message.push_str(value);
        } else {
            let _ = write!(self.fields, " {}={value}", field.name());
        }
    }
}

/// foxglove.Log levels: 1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL.
fn foxglove_level(level: &Level) -> u8 {
    match *level {
        Level::TRACE | Level::DEBUG => 1,
        Level::INFO => 2,
        Level::WARN => 3,
        Level::ERROR => 4,
    }
}

impl<S: Subscriber> tracing_subscriber::Layer<S> for McapLayer {
    fn on_event(&self, event: &Event<'_>, _ctx: Context<'_, S>) {
        let meta = event.metadata();
        let lifecycle =
            *meta.level() == Level::INFO && meta.target().starts_with("packmap::recorder");
        // Level ordering in tracing: ERROR < WARN < … < TRACE.
        if !(*meta.level() <= self.min_level || lifecycle) {
            return;
        }
        let Some(queue) = self.target.0.get() else {
            return;
        };
        let mut visitor = MessageVisitor::default();
        event.record(&mut visitor);
        let host_ns = now_unix_ns();
        let record = LogRecord {
            timestamp: FoxgloveTime::from_unix_ns(host_ns),
            level: foxglove_level(meta.level()),
            message: visitor.message + &visitor.fields,
            name: meta.target().to_string(),
            file: meta.file().unwrap_or("").to_string(),
            line: meta.line().unwrap_or(0),
            time: TimeFields::host(host_ns),
        };
        let json = serde_json::to_vec(&record).unwrap_or_default();
        let _ = queue.send(Item::Record {
            channel: PACKMAP_LOG.id,
            log_time: host_ns,
            publish_time: host_ns,
            json,
            flush_after: false,
        });
    }
}

fn parse_level(text: &str) -> Level {
    match text {
        "trace" => Level::TRACE,
        "debug" => Level::DEBUG,
        "info" => Level::INFO,
        "error" => Level::ERROR,
        _ => Level::WARN,
    }
}

/// Install the global subscriber. `RUST_LOG` wins over `daemon.log_level`.
pub(crate) fn init(log_level: &str, mcap_log_level: &str) -> McapLogTarget {
    let target = McapLogTarget::default();
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(log_level));
    let mcap = McapLayer {
        target: target.clone(),
        min_level: parse_level(mcap_log_level),
    };
    let journald =
        if std::env::var_os("JOURNAL_STREAM").is_some() || Path::new(JOURNAL_SOCKET).exists() {
            // The constructor fails without the socket: then fall back to stderr.
            tracing_journald::layer().ok()
        } else {
            None
        };
    let registry = tracing_subscriber::registry().with(mcap);
    let result = match journald {
        Some(journald) => registry.with(journald.with_filter(filter)).try_init(),
        None => registry
            .with(
                tracing_subscriber::fmt::layer()
                    .with_writer(std::io::stderr)
                    // Colour only for a person at a terminal: a file or a pipe gets plain text,
                    // so daemon.stderr holds no escape codes.
                    .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
                    .with_target(false)
                    .with_filter(filter),
            )
            .try_init(),
    };
    let _ = result;
    target
}
