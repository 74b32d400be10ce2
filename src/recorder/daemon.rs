//! `packmap log`: the daemon's lifecycle (recording.md §3.2–§3.4).
//!
//! Prepare (lock, recover), `READY=1`, wait for the port, start the session, find the baud rate and
//! set the receiver up (told by `STATUS=` and the journal), then one task selects over the port, the
//! status ticker and the signals. `READY=1` means "the daemon owns its state directory and is
//! waiting for, or recording from, the receiver": `systemctl start` (and the package's install)
//! returns within the unit's short `TimeoutStartSec=` whether or not a receiver is plugged in, and
//! from then on the watchdog is served while the port is awaited and the receiver set up.
//! A disconnect records a gap and reconnects with backoff into the same session and segment;
//! SIGTERM/SIGINT drain the queue and finish the segment; SIGHUP rotates.

use std::cell::Cell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use sha2::{Digest, Sha256};
use tokio::io::AsyncReadExt;
use tokio::signal::unix::{Signal, SignalKind, signal};
use tokio_serial::SerialStream;

use crate::config::Config;
use crate::record::metadata::{raw_channel_info, sensors_metadata};
use crate::records_from_logs::records_config;

use super::fsutil::hostname;
use super::handshake::SetupError;
use super::link::{self, ConnectError, Connected};
use super::lock::StateLock;
use super::logging::{self, McapLogTarget};
use super::notify::{Notifier, watchdog_healthy};
use super::pipeline::{Limits, Pipeline};
use super::queue::{self, Item};
use super::recover::{find_parts, recover_segment};
use super::serial::{self, Backoff};
use super::session::{self, Gap, ReceiverInfo, SerialInfo, SessionFile, State};
use super::session_handle::SessionHandle;
use super::setup_plan::{self, Step};
use super::status::{Operator, StatusInputs};
use super::writer::{WriterConfig, WriterShared, WriterThread};
use crate::record::clock::{self, now_unix_ns};

const MIB: f64 = (1u64 << 20) as f64;
/// How long shutdown waits for the writer to drain and finish (the 2 s budget, §3.3).
const DRAIN_BUDGET: Duration = Duration::from_millis(1700);
/// Start-up time allowed to recover one leftover segment (`EXTEND_TIMEOUT_USEC=`): a 512 MiB
/// segment at 2 MB/s.
const RECOVERY_ALLOWANCE: Duration = Duration::from_secs(300);

pub(crate) struct DaemonOptions {
    pub(crate) config: Config,
    pub(crate) config_text: String,
    pub(crate) config_origin: String,
    /// `packmap log --stop-after-idle S`: end the session and exit once no byte has come from the
    /// receiver for S, whether the line stays open or is gone (a one-off recording, the tutorial's
    /// fake receiver). `None`: record until stopped, as the service does.
    pub(crate) stop_after_idle: Option<Duration>,
}

/// Recover every `.part` under `STATE_DIR/sessions` (§2.4 "At start"); one report line each.
/// `before_each` is told each segment before its recovery starts.
pub(crate) fn recover_state_dir(
    state_dir: &Path,
    before_each: &mut dyn FnMut(&Path),
) -> Vec<String> {
    let sessions = state_dir.join("sessions");
    let mut lines = Vec::new();
    if !sessions.is_dir() {
        return lines;
    }
    let Ok(parts) = find_parts(&sessions) else {
        return lines;
    };
    for part in parts {
        before_each(&part);
        match recover_segment(&part) {
            Ok((outcome, session_error)) => {
                lines.push(outcome.line());
                lines.extend(session_error);
            }
            Err(err) => lines.push(format!("{err}")),
        }
    }
    lines
}

struct Signals {
    term: Signal,
    int: Signal,
    hup: Signal,
}

impl Signals {
    fn new() -> Result<Signals, DaemonError> {
        Ok(Signals {
            term: signal(SignalKind::terminate()).map_err(io("cannot watch SIGTERM"))?,
            int: signal(SignalKind::interrupt()).map_err(io("cannot watch SIGINT"))?,
            hup: signal(SignalKind::hangup()).map_err(io("cannot watch SIGHUP"))?,
        })
    }

    /// SIGTERM or SIGINT.
    async fn stop(&mut self) {
        tokio::select! {
            _ = self.term.recv() => {}
            _ = self.int.recv() => {}
        }
    }
}

/// Why the daemon stopped with an error (exit status 1, cli.md `packmap log`).
#[derive(Debug, thiserror::Error)]
pub(crate) enum DaemonError {
    // The I/O error is part of the message and not a `#[source]`, so that `{:#}` at the CLI does not
    // print it twice.
    #[error("{what}: {error}")]
    Io { what: String, error: std::io::Error },
    #[error(transparent)]
    Lock(#[from] super::lock::LockError),
    #[error("the set-up sequence: {0}")]
    Plan(setup_plan::PlanError),
    #[error("compass configuration: {0}")]
    Compass(packmap_drivers::attitude::config::PortConfigError),
    /// Set-up failed, or recording could not go on; the message says why.
    #[error("{0}")]
    Fatal(String),
}

impl From<setup_plan::PlanError> for DaemonError {
    fn from(e: setup_plan::PlanError) -> Self {
        DaemonError::Plan(e)
    }
}

/// An I/O failure described by `what`.
fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> DaemonError {
    let what = what.into();
    move |error| DaemonError::Io { what, error }
}

pub(crate) fn run(options: DaemonOptions) -> Result<(), DaemonError> {
    let config = options.config;
    let state_dir = config.resolved_state_dir();
    std::fs::create_dir_all(&state_dir).map_err(io(format!(
        "{}: cannot create the state directory",
        state_dir.display()
    )))?;
    let log_target = logging::init(&config.daemon.log_level, &config.daemon.mcap_log_level);
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(io("cannot start the async runtime"))?;
    // Watch the stop signals before anything else: a SIGTERM that arrives while leftover segments
    // are recovered or the port is awaited must mean "stop cleanly", not the default action
    // (death with a signal status, §3.3).
    let signals = {
        let _context = runtime.enter();
        Signals::new()?
    };
    let mut notifier = Notifier::from_env(config.daemon.watchdog);
    let lock = StateLock::acquire(&state_dir)?;
    // Recovering a large segment after a crash may outlast the unit's short start timeout, which
    // exists for waiting on a port, not for this: each segment gets its own allowance.
    let mut extend = |part: &Path| notifier.extend_start(RECOVERY_ALLOWANCE, part);
    for line in recover_state_dir(&state_dir, &mut extend) {
        println!("{line}");
        tracing::info!("{line}");
    }
    let steps = setup_plan::plan(&config)?;
    let daemon = Daemon {
        config_sha256: hex(&Sha256::digest(options.config_text.as_bytes())),
        config_text: options.config_text,
        config_origin: options.config_origin,
        state_dir,
        steps,
        notifier,
        log_target,
        progress: Rc::new(Cell::new(now_unix_ns() / 1_000_000)),
        config,
        stop_after_idle: options.stop_after_idle,
        last_byte: tokio::time::Instant::now(),
    };
    let result = runtime.block_on(daemon.main(signals));
    drop(lock);
    result
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

struct Daemon {
    config: Config,
    config_text: String,
    config_origin: String,
    config_sha256: String,
    state_dir: PathBuf,
    steps: Vec<Step>,
    notifier: Notifier,
    log_target: McapLogTarget,
    /// Unix ms of the last sign of progress: bytes, a reopen attempt, a set-up step (§3.3).
    progress: Rc<Cell<u64>>,
    stop_after_idle: Option<Duration>,
    /// When the receiver last sent a byte (or the set-up finished), for `stop_after_idle`.
    last_byte: tokio::time::Instant,
}

/// A started session: its files, the writer thread and the reader's pipeline.
struct Running {
    session: SessionHandle,
    writer: WriterThread,
    pipeline: Pipeline,
    operator: Operator,
}

enum Ended {
    Stop,
    Fatal(String),
}

impl Daemon {
    async fn main(mut self, mut signals: Signals) -> Result<(), DaemonError> {
        let path = self.config.serial.path.clone();
        // Ready once the state directory is ours (lock taken, leftovers recovered): waiting for a
        // receiver that may never be plugged in must not hold `systemctl start`.
        self.notifier.ready(&format!("waiting for {path}"));
        let mut ticker = tokio::time::interval(self.tick_interval());
        ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        if !self.wait_for_port(&mut signals, &mut ticker).await {
            tracing::info!("stopped before the port appeared; nothing recorded");
            return Ok(());
        }
        let mut running = self.start_session()?;
        self.set_state(&mut running, State::Configuring);
        self.notifier
            .status(&format!("setting up the receiver on {path}"), false);
        let connected = self
            .connect_serving_watchdog(&mut running, "setup", &mut signals, &mut ticker)
            .await;
        // The cable went (or the port vanished) during start-up: a disconnect (§3.3), not a set-up
        // failure.
        let lost = match &connected {
            Some(Err(ConnectError::Setup(SetupError::LinkLost { what, .. }))) => Some(what.clone()),
            Some(Err(ConnectError::Open(err))) => Some(err.to_string()),
            _ => None,
        };
        let connected = match (connected, lost) {
            (None, _) => {
                self.shutdown(running, State::Stopped).await;
                return Ok(());
            }
            (Some(_), Some(reason)) => {
                match self
                    .reconnect(&mut running, &reason, &mut signals, &mut ticker)
                    .await
                {
                    Some(c) => c,
                    None => {
                        self.shutdown(running, State::Stopped).await;
                        return Ok(());
                    }
                }
            }
            (Some(Err(err)), None) => {
                let message = err.to_string();
                tracing::error!("set-up failed: {message}");
                let _ = running.session.update(|s| s.errors.push(message.clone()));
                self.shutdown(running, State::Failed).await;
                return Err(DaemonError::Fatal(message));
            }
            (Some(Ok(c)), None) => {
                self.on_connected(&mut running, &c, false);
                c
            }
        };
        // The moment the receiver is set up goes to `STATUS=` and the journal; READY=1 was sent
        // before the port was awaited.
        let done = format!(
            "set-up done: recording from {path} at {} baud",
            connected.baud
        );
        self.notifier.status(&done, true);
        tracing::info!("{done}");
        match self.record(&mut running, connected, &mut signals).await {
            Ended::Stop => {
                self.shutdown(running, State::Stopped).await;
                Ok(())
            }
            Ended::Fatal(message) => {
                tracing::error!("FATAL: {message}");
                Err(DaemonError::Fatal(message))
            }
        }
    }

    /// §3.2 step 2: wait while the port is absent or busy, serving the watchdog (each open attempt
    /// is progress). False when stopped meanwhile.
    async fn wait_for_port(
        &mut self,
        signals: &mut Signals,
        ticker: &mut tokio::time::Interval,
    ) -> bool {
        let path = self.config.serial.path.clone();
        let mut backoff = Backoff::new(
            Duration::from_millis(self.config.serial.reopen_min_ms),
            Duration::from_millis(self.config.serial.reopen_max_ms),
        );
        let mut warned = false;
        loop {
            match serial::open(&path, self.config.serial.baud) {
                Ok(port) => {
                    drop(port);
                    return true;
                }
                Err(err) => {
                    if !warned {
                        tracing::warn!("waiting for {path}: {err}");
                        warned = true;
                    }
                    self.notifier
                        .status(&format!("waiting for {path}: {err}"), false);
                }
            }
            self.progress.set(now_unix_ns() / 1_000_000);
            let wake = tokio::time::Instant::now() + backoff.next_delay();
            loop {
                tokio::select! {
                    _ = tokio::time::sleep_until(wake) => break,
                    _ = ticker.tick() => self.ping_during_setup(None),
                    _ = signals.stop() => return false,
                }
            }
        }
    }

    fn start_session(&mut self) -> Result<Running, DaemonError> {
        let started_ns = now_unix_ns();
        let (name, dir) = session::create_session_dir(&self.state_dir, started_ns).map_err(io(
            format!("{}: cannot create a session", self.state_dir.display()),
        ))?;
        let c = &self.config;
        let family = format!("{:?}", c.receiver.family).to_lowercase();
        let file = SessionFile {
            session: name.clone(),
            packmap_version: env!("CARGO_PKG_VERSION").into(),
            hostname: hostname(),
            pid: std::process::id(),
            state: State::Starting,
            started_utc: clock::utc_text(started_ns),
            stopped_utc: None,
            config_sha256: self.config_sha256.clone(),
            serial: SerialInfo {
                path: c.serial.path.clone(),
                baud: c.serial.baud,
            },
            receiver: ReceiverInfo {
                family: family.clone(),
                port: c.receiver.port.clone(),
                model: None,
            },
            segments: Vec::new(),
            gaps: Vec::new(),
            decode_gaps: Vec::new(),
            marks: 0,
            host_minus_gps_ms: None,
            errors: Vec::new(),
        };
        file.write(&dir)
            .map_err(io(format!("{}: cannot write session.json", dir.display())))?;
        let session = SessionHandle::new(&dir, file);
        let session_metadata = BTreeMap::from([
            (
                "packmap_version".to_string(),
                env!("CARGO_PKG_VERSION").to_string(),
            ),
            ("session".to_string(), name.clone()),
            ("hostname".to_string(), hostname()),
            ("started_utc".to_string(), clock::utc_text(started_ns)),
            ("started_unix_ns".to_string(), started_ns.to_string()),
            ("config_path".to_string(), self.config_origin.clone()),
            ("config_toml".to_string(), self.config_text.clone()),
            ("config_sha256".to_string(), self.config_sha256.clone()),
            ("serial_path".to_string(), c.serial.path.clone()),
            ("baud".to_string(), c.serial.baud.to_string()),
            ("receiver_family".to_string(), family),
            ("receiver_port".to_string(), c.receiver.port.clone()),
        ]);
        let r = &c.recording;
        let writer_config = WriterConfig {
            zstd: r.compression == crate::config::Compression::Zstd,
            flush_interval: Duration::from_secs_f64(r.flush_interval_ms / 1000.0),
            rotate_size_bytes: (r.rotate_size_mib * MIB) as u64,
            rotate_duration: Duration::from_secs_f64(r.rotate_duration_min * 60.0),
            min_free_bytes: (r.min_free_mib * MIB) as u64,
            raw: raw_channel_info(c),
            session_metadata,
            sensors_metadata: sensors_metadata(c),
            disk_check_interval: Duration::from_secs_f64(c.daemon.stats_interval_s),
        };
        let (tx, rx) = queue::queue();
        let writer = WriterThread::spawn(writer_config, session.clone(), rx)
            .map_err(io("cannot start the mcap-writer thread"))?;
        let limits = Limits {
            soft_bytes: (r.queue_limit_mib * MIB) as usize,
            hard_bytes: (r.queue_hard_limit_mib * MIB) as usize,
        };
        let pipeline = Pipeline::new(tx.clone(), records_config(c), limits, Some(session.clone()))
            .map_err(DaemonError::Compass)?;
        self.log_target.attach(tx);
        tracing::info!(
            "session {name} started in {} (config {})",
            dir.display(),
            self.config_origin
        );
        let operator = Operator::new(&self.config, &name, &dir);
        Ok(Running {
            session,
            writer,
            pipeline,
            operator,
        })
    }

    fn set_state(&mut self, running: &mut Running, state: State) {
        running.operator.state = state.as_str().to_string();
        let _ = running.session.update(|s| s.state = state);
        self.write_status(running);
    }

    fn on_connected(&mut self, running: &mut Running, connected: &Connected, reconnect: bool) {
        running.operator.link_up = true;
        running.operator.baud = connected.baud;
        running.operator.setup_warnings = connected
            .warnings
            .iter()
            .map(|w| format!("receiver rejected \"{}\": {}", w.command, w.response))
            .collect();
        if reconnect {
            let now = now_unix_ns();
            let _ = running.session.update(|s| {
                if let Some(gap) = s.gaps.last_mut() {
                    gap.host_end_ns.get_or_insert(now);
                }
            });
        }
        running.operator.ready_at = Some(Instant::now());
        self.set_state(running, State::Recording);
    }

    fn write_status(&self, running: &mut Running) {
        let Running {
            operator,
            pipeline,
            writer,
            session,
        } = running;
        let status = operator.status_file(StatusInputs {
            pipeline,
            writer: &writer.shared,
            session,
        });
        if let Err(e) = status.write(&self.state_dir) {
            tracing::debug!("cannot write status.json: {e}");
        }
    }

    /// The status ticker: status file, `STATUS=`, stats, warnings, watchdog (§3.3, §3.4).
    fn tick(&mut self, running: &mut Running) {
        let now_ms = now_unix_ns() / 1_000_000;
        let stats_due = running.operator.stats_due();
        {
            let Running {
                operator,
                pipeline,
                writer,
                session,
            } = running;
            let inputs = StatusInputs {
                pipeline,
                writer: &writer.shared,
                session,
            };
            operator.check_warnings(inputs, self.notifier.watchdog());
        }
        if stats_due {
            let stats = {
                let Running {
                    operator,
                    pipeline,
                    writer,
                    session,
                } = running;
                operator.stats(StatusInputs {
                    pipeline,
                    writer: &writer.shared,
                    session,
                })
            };
            running.pipeline.record(crate::record::Record::Stats(stats));
        }
        self.write_status(running);
        let line = running
            .operator
            .status_line(&mut running.pipeline, &running.writer.shared);
        self.notifier.status(&line, stats_due);
        if let Some(period) = self.notifier.watchdog() {
            let bytes_ms = running.pipeline.live.last_bytes_ns / 1_000_000;
            let progress = self.progress.get().max(bytes_ms);
            let writer_ms = running
                .writer
                .shared
                .heartbeat_ms
                .load(std::sync::atomic::Ordering::Acquire);
            if watchdog_healthy(period, now_ms, writer_ms, progress) {
                self.notifier.ping();
            }
        }
    }

    /// While the port is awaited (no writer yet) or a set-up or reconnect exchange owns the pipeline
    /// only the watchdog is served: each set-up step or reopen attempt counts as progress (§3.3), so
    /// a long reconnect (baud discovery, a slow receiver) is not taken for a hung daemon and
    /// restarted, which would end the session.
    fn ping_during_setup(&self, writer: Option<&WriterShared>) {
        if let Some(period) = self.notifier.watchdog() {
            let now_ms = now_unix_ns() / 1_000_000;
            let writer_ms = writer.map_or(now_ms, |w| {
                w.heartbeat_ms.load(std::sync::atomic::Ordering::Acquire)
            });
            if watchdog_healthy(period, now_ms, writer_ms, self.progress.get()) {
                self.notifier.ping();
            }
        }
    }

    fn tick_interval(&self) -> Duration {
        let status = Duration::from_millis(self.config.daemon.status_interval_ms);
        // The watchdog wants a ping every period/4.
        match self.notifier.watchdog() {
            Some(p) => status.min(p / 4),
            None => status,
        }
    }

    /// `--stop-after-idle`: true (once said in the journal) when the receiver has been silent for
    /// longer than asked.
    fn idle_too_long(&self) -> bool {
        let Some(limit) = self.stop_after_idle else {
            return false;
        };
        let idle = self.last_byte.elapsed();
        if idle < limit {
            return false;
        }
        tracing::info!(
            "no byte from the receiver for {:.1} s (--stop-after-idle {:.1} s): ending the session",
            idle.as_secs_f64(),
            limit.as_secs_f64()
        );
        true
    }

    /// The recording loop. Returns on a stop signal or a fatal condition.
    async fn record(
        &mut self,
        running: &mut Running,
        connected: Connected,
        signals: &mut Signals,
    ) -> Ended {
        let mut port: SerialStream = connected.port;
        let mut buf = vec![0u8; self.config.serial.read_buffer_bytes];
        self.last_byte = tokio::time::Instant::now();
        let mut ticker = tokio::time::interval(self.tick_interval());
        ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        loop {
            let lost = tokio::select! {
                read = port.read(&mut buf) => match read {
                    Ok(0) => Some("read returned 0 bytes".to_string()),
                    Ok(n) => {
                        use super::handshake::LinkSink;
                        self.last_byte = tokio::time::Instant::now();
                        running.pipeline.block(&buf[..n], now_unix_ns());
                        if let Some(fatal) = running.pipeline.fatal.take() {
                            return Ended::Fatal(fatal);
                        }
                        None
                    }
                    Err(e) => Some(format!("read failed: {e}")),
                },
                _ = ticker.tick() => {
                    self.tick(running);
                    if self.idle_too_long() {
                        return Ended::Stop;
                    }
                    None
                }
                _ = signals.term.recv() => return Ended::Stop,
                _ = signals.int.recv() => return Ended::Stop,
                _ = signals.hup.recv() => {
                    tracing::info!("SIGHUP: rotating the segment");
                    let _ = running.pipeline.queue().send(Item::Rotate);
                    None
                }
            };
            if let Some(reason) = lost {
                drop(port);
                match self.reconnect(running, &reason, signals, &mut ticker).await {
                    Some(c) => port = c.port,
                    None => return Ended::Stop,
                }
            }
        }
    }

    /// §3.3 disconnect: WARN, zero-length raw message, a gap, framer reset; reopen with backoff
    /// forever; discovery and set-up again (`phase:"reconnect"`, errors retried). None when stopped.
    async fn reconnect(
        &mut self,
        running: &mut Running,
        reason: &str,
        signals: &mut Signals,
        ticker: &mut tokio::time::Interval,
    ) -> Option<Connected> {
        let path = self.config.serial.path.clone();
        tracing::warn!("serial link lost: {reason}; reopening {path}");
        let now = now_unix_ns();
        running.pipeline.link_lost(now);
        running.operator.link_up = false;
        running.operator.reconnects += 1;
        let _ = running.session.update(|s| {
            s.gaps.push(Gap {
                host_start_ns: now,
                host_end_ns: None,
                reason: reason.to_string(),
            })
        });
        self.set_state(running, State::Reconnecting);
        let mut backoff = Backoff::new(
            Duration::from_millis(self.config.serial.reopen_min_ms),
            Duration::from_millis(self.config.serial.reopen_max_ms),
        );
        loop {
            let wake = tokio::time::Instant::now() + backoff.next_delay();
            loop {
                tokio::select! {
                    _ = tokio::time::sleep_until(wake) => break,
                    _ = ticker.tick() => {
                        self.tick(running);
                        if self.idle_too_long() {
                            return None;
                        }
                    }
                    _ = signals.stop() => return None,
                }
            }
            self.progress.set(now_unix_ns() / 1_000_000);
            if let Err(err) = serial::open(&path, self.config.serial.baud) {
                tracing::debug!("reopen {path}: {err}");
                continue;
            }
            let result = self
                .connect_serving_watchdog(running, "reconnect", signals, ticker)
                .await;
            match result {
                None => return None,
                Some(Ok(connected)) => {
                    tracing::info!(
                        "serial link back on {path} at {} baud; set-up done, recording",
                        connected.baud
                    );
                    self.on_connected(running, &connected, true);
                    return Some(connected);
                }
                Some(Err(err)) => {
                    // The port is closed again: the framer must not join across it.
                    running.pipeline.link_lost(now_unix_ns());
                    match &err {
                        ConnectError::Open(_) => tracing::debug!("reconnect: {err}"),
                        _ => tracing::warn!("reconnect failed: {err}; retrying"),
                    }
                }
            }
        }
    }

    /// Discovery and set-up (`phase` "setup" or "reconnect") with the watchdog served meanwhile.
    /// None when stopped.
    async fn connect_serving_watchdog(
        &self,
        running: &mut Running,
        phase: &'static str,
        signals: &mut Signals,
        ticker: &mut tokio::time::Interval,
    ) -> Option<Result<Connected, ConnectError>> {
        let writer = running.writer.shared.clone();
        let fut = link::connect(
            &self.config,
            &self.steps,
            &mut running.pipeline,
            phase,
            &self.progress,
        );
        tokio::pin!(fut);
        loop {
            tokio::select! {
                r = &mut fut => return Some(r),
                _ = ticker.tick() => self.ping_during_setup(Some(&writer)),
                _ = signals.stop() => return None,
            }
        }
    }

    /// §3.3 SIGTERM: `STOPPING=1`, stop reading (the port is already closed by the caller), drain,
    /// finish the segment, write `session.json` and `status.json`.
    async fn shutdown(&mut self, mut running: Running, state: State) {
        self.notifier.stopping();
        if state == State::Stopped {
            tracing::info!("stopping: draining the queue and finishing the segment");
        }
        running.pipeline.finish(now_unix_ns());
        let (ack_tx, ack_rx) = mpsc::channel();
        let report = match running.pipeline.queue().send(Item::Shutdown(ack_tx)) {
            Ok(()) => ack_rx.recv_timeout(DRAIN_BUDGET).ok(),
            Err(_) => None,
        };
        let marks = running.pipeline.live.marks;
        let host_minus_gps = running.pipeline.live.host_minus_gps_median();
        let model = running.pipeline.live.model.clone();
        let stopped = clock::utc_text(now_unix_ns());
        let _ = running.session.update(|s| {
            s.state = state;
            s.stopped_utc = Some(stopped);
            s.marks = marks;
            s.host_minus_gps_ms = host_minus_gps;
            if model.is_some() {
                s.receiver.model = model;
            }
            match &report {
                None => s
                    .errors
                    .push("the writer did not finish within the shutdown budget".into()),
                Some(r) => {
                    if let Some(e) = &r.error {
                        s.errors.push(e.clone());
                    }
                }
            }
        });
        running.operator.state = state.as_str().to_string();
        running.operator.link_up = false;
        self.write_status(&mut running);
        tracing::info!(
            "{}",
            running
                .operator
                .session_summary(&running.pipeline.live, &running.session)
        );
        if report.is_some() {
            running.writer.join();
        }
    }
}
