//! `packmap simulate --serve`: the fake receiver on a pseudo-terminal (recording.md §5). It answers
//! commands as a receiver does (`<OK` / `<ERROR:…` and the `[COM1]` prompt, novatel.md §4.3; a
//! MiLLennium with its `Com1>` prompt, §6.1), then
//! streams the requested logs at real time × `--speed`; after the scenario it keeps the line open,
//! idle. Faults make it misbehave for tests.
//!
//! The scenario clock starts with the first command received, so a client that takes a while to open
//! the port still sees the whole survey. Fault times count from the start of serving, in wall seconds.

use std::fs::File;
use std::io::Write as _;
use std::os::fd::{AsRawFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use nix::fcntl::{FcntlArg, OFlag, fcntl};
use nix::sys::termios::{SetArg, cfmakeraw, tcgetattr, tcsetattr};
use tokio::io::unix::AsyncFd;

use super::receiver::FakeReceiver;
use super::rng::{self, Rng};
use super::scenario::Scenario;
use super::survey::{GpsSeconds, Survey};

#[derive(Debug, thiserror::Error)]
pub(crate) enum ServeError {
    #[error(
        "--fault {0:?}: expected error-on=PAT, silent, drop-after=S, reappear-after=S, pause=S+D, stall-after=S or corrupt=RATE"
    )]
    Fault(String),
    #[error("scenario {0}")]
    Survey(String),
    #[error("pseudo-terminal: {0}")]
    Pty(String),
    #[error("{path}: {what}")]
    File {
        path: PathBuf,
        what: &'static str,
        source: std::io::Error,
    },
    #[error("encoding a log: {0}")]
    Encode(String),
    #[error("runtime: {0}")]
    Runtime(std::io::Error),
}

/// Misbehaviour for tests (`--fault`, repeatable).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Faults {
    /// Commands containing these are answered `<ERROR:`.
    pub(crate) error_on: Vec<String>,
    /// Never answer and never send.
    pub(crate) silent: bool,
    /// Close the pseudo-terminal after S seconds (the client reads end of file).
    pub(crate) drop_after: Option<f64>,
    /// Open a new pseudo-terminal (and re-point the link) after S seconds.
    pub(crate) reappear_after: Option<f64>,
    /// Hold all output from S for D seconds, then send it.
    pub(crate) pauses: Vec<(f64, f64)>,
    /// Stop answering and sending after S seconds, the line staying open.
    pub(crate) stall_after: Option<f64>,
    /// Probability that a sent byte is corrupted (bits flipped); the tee keeps what was sent.
    pub(crate) corrupt: f64,
}

impl Faults {
    pub(crate) fn parse(specs: &[String]) -> Result<Faults, ServeError> {
        let mut f = Faults::default();
        for spec in specs {
            let bad = || ServeError::Fault(spec.clone());
            let seconds = |v: &str| {
                v.parse::<f64>()
                    .ok()
                    .filter(|s| s.is_finite() && *s >= 0.0)
                    .ok_or_else(bad)
            };
            let (key, value) = spec
                .split_once('=')
                .map_or((spec.as_str(), ""), |(k, v)| (k, v));
            match key {
                "silent" if value.is_empty() => f.silent = true,
                "error-on" if !value.is_empty() => f.error_on.push(value.to_string()),
                "drop-after" => f.drop_after = Some(seconds(value)?),
                "reappear-after" => f.reappear_after = Some(seconds(value)?),
                "stall-after" => f.stall_after = Some(seconds(value)?),
                "pause" => {
                    let (s, d) = value.split_once('+').ok_or_else(bad)?;
                    f.pauses.push((seconds(s)?, seconds(d)?));
                }
                "corrupt" => {
                    let rate = seconds(value)?;
                    if rate > 1.0 {
                        return Err(bad());
                    }
                    f.corrupt = rate;
                }
                _ => return Err(bad()),
            }
        }
        Ok(f)
    }
}

#[derive(Debug, Clone)]
pub(crate) struct ServeOptions {
    pub(crate) link: Option<PathBuf>,
    pub(crate) speed: f64,
    pub(crate) tee: Option<PathBuf>,
    /// NDJSON `{"offset":…,"mono_ns":…}` per write: where in the tee each write began and when
    /// (CLOCK_MONOTONIC), for loss-bound tests (recording.md §2.3).
    pub(crate) tee_times: Option<PathBuf>,
    /// Send this byte file (a capture) instead of the scenario's logs, paced at the line rate.
    pub(crate) stream: Option<Vec<u8>>,
    /// The receiver's line rate; a client whose termios speed differs gets noise, and its commands
    /// are ignored (recording.md §5 "Baud check"). Default: the scenario's `receiver.baud`.
    pub(crate) baud: Option<u32>,
    pub(crate) faults: Faults,
    /// `--exit-after-end S`: close the line and exit S seconds after everything is sent, so that a
    /// tutorial or script needs no Ctrl-C. `None`: idle until stopped.
    pub(crate) exit_after_end: Option<f64>,
}

/// One open pseudo-terminal: our master end, and a slave fd kept open so that a client closing its
/// end never turns our reads into errors.
struct Pty {
    master: AsyncFd<OwnedFd>,
    slave: OwnedFd,
    path: PathBuf,
}

fn open_pty(link: Option<&Path>, baud: u32) -> Result<Pty, ServeError> {
    let pty =
        nix::pty::openpty(None, None).map_err(|e| ServeError::Pty(format!("openpty: {e}")))?;
    // Raw mode on the slave: no echo, no CR/LF translation, so binary frames pass unchanged (§5).
    let mut t = tcgetattr(&pty.slave).map_err(|e| ServeError::Pty(format!("tcgetattr: {e}")))?;
    cfmakeraw(&mut t);
    // The line starts at the receiver's rate; a client that sets another one fails the baud check.
    if let Some(rate) = baud_rate(baud) {
        nix::sys::termios::cfsetspeed(&mut t, rate)
            .map_err(|e| ServeError::Pty(format!("cfsetspeed: {e}")))?;
    }
    tcsetattr(&pty.slave, SetArg::TCSANOW, &t)
        .map_err(|e| ServeError::Pty(format!("tcsetattr: {e}")))?;
    let path =
        nix::unistd::ttyname(&pty.slave).map_err(|e| ServeError::Pty(format!("ttyname: {e}")))?;
    let flags = fcntl(pty.master.as_raw_fd(), FcntlArg::F_GETFL)
        .map_err(|e| ServeError::Pty(format!("fcntl: {e}")))?;
    fcntl(
        pty.master.as_raw_fd(),
        FcntlArg::F_SETFL(OFlag::from_bits_truncate(flags) | OFlag::O_NONBLOCK),
    )
    .map_err(|e| ServeError::Pty(format!("fcntl: {e}")))?;
    if let Some(link) = link {
        let _ = std::fs::remove_file(link);
        std::os::unix::fs::symlink(&path, link).map_err(|source| ServeError::File {
            path: link.to_path_buf(),
            what: "cannot create the link",
            source,
        })?;
    }
    // SAFETY: `register` requires the fd to stay open and not be closed elsewhere while registered:
    // the AsyncFd owns the OwnedFd, so the fd lives exactly as long as the registration.
    let master = unsafe { AsyncFd::register(pty.master) }
        .map_err(|e| ServeError::Pty(format!("register: {e}")))?;
    Ok(Pty {
        master,
        slave: pty.slave,
        path,
    })
}

/// Serves until killed (SIGINT/SIGTERM remove the link).
pub(crate) fn serve(scenario: &Scenario, options: &ServeOptions) -> Result<(), ServeError> {
    let survey = Survey::generate(scenario)
        .map_err(|e| ServeError::Survey(format!("{}: {e}", scenario.scenario.name)))?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(ServeError::Runtime)?;
    runtime.block_on(serve_async(&survey, options))
}

struct Session<'a> {
    rx: FakeReceiver<'a>,
    options: &'a ServeOptions,
    started: Instant,
    clock_start: Option<Instant>,
    line: Vec<u8>,
    last_was_cr: bool,
    pending: Vec<u8>,
    tee: Option<File>,
    tee_times: Option<File>,
    /// Bytes written to the line so far (the tee's length).
    written: u64,
    /// `--stream`: bytes of the file already queued.
    stream_sent: usize,
    corrupt_rng: Rng,
    /// The end of the scenario has been announced.
    ended: bool,
    /// When it was announced (for `exit_after_end`).
    ended_at: Option<std::time::Instant>,
}

impl Session<'_> {
    fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    fn sim_now(&self) -> GpsSeconds {
        let start = self.rx.survey().start;
        self.clock_start.map_or(start, |c| {
            start + c.elapsed().as_secs_f64() * self.options.speed
        })
    }

    fn stalled(&self) -> bool {
        self.options.faults.silent
            || self
                .options
                .faults
                .stall_after
                .is_some_and(|s| self.elapsed() >= s)
    }

    fn paused(&self) -> bool {
        let e = self.elapsed();
        self.options
            .faults
            .pauses
            .iter()
            .any(|(s, d)| e >= *s && e < s + d)
    }

    fn queue(&mut self, bytes: &[u8]) -> Result<(), ServeError> {
        let mut out = bytes.to_vec();
        if self.options.faults.corrupt > 0.0 {
            for b in &mut out {
                if self.corrupt_rng.uniform() < self.options.faults.corrupt {
                    *b ^= 1 << (self.corrupt_rng.next_u64() % 8);
                }
            }
        }
        self.pending.extend_from_slice(&out);
        Ok(())
    }

    /// Bytes the line accepted: the tee gets exactly these, the tee-times file where they began.
    fn sent(&mut self, n: usize) -> Result<(), ServeError> {
        let bytes: Vec<u8> = self.pending.drain(..n).collect();
        let file_err = |path: &Option<PathBuf>, what: &'static str| {
            let path = path.clone().unwrap_or_default();
            move |source| ServeError::File { path, what, source }
        };
        if let Some(tee) = &mut self.tee {
            tee.write_all(&bytes)
                .and_then(|()| tee.flush())
                .map_err(file_err(&self.options.tee, "cannot write the tee"))?;
        }
        if let Some(times) = &mut self.tee_times {
            let mono_ns = nix::time::clock_gettime(nix::time::ClockId::CLOCK_MONOTONIC)
                .map(|t| t.tv_sec() as i128 * 1_000_000_000 + i128::from(t.tv_nsec()))
                .unwrap_or(0);
            writeln!(
                times,
                "{{\"offset\":{},\"mono_ns\":{mono_ns}}}",
                self.written
            )
            .and_then(|()| times.flush())
            .map_err(file_err(
                &self.options.tee_times,
                "cannot write the tee times",
            ))?;
        }
        self.written += bytes.len() as u64;
        Ok(())
    }

    /// Bytes read from the line: complete commands are answered.
    fn received(&mut self, data: &[u8], line_baud: Option<u32>) -> Result<(), ServeError> {
        if line_baud.is_some_and(|b| b != self.baud()) {
            // At the wrong rate the receiver reads garbage and its answers arrive as garbage.
            if !self.stalled() {
                let noise: Vec<u8> = (0..data.len().max(1))
                    .map(|_| self.corrupt_rng.next_u64() as u8 | 0x80)
                    .collect();
                self.queue(&noise)?;
            }
            return Ok(());
        }
        for &b in data {
            let end = b == b'\r' || b == b'\n';
            if b == b'\n' && self.last_was_cr {
                self.last_was_cr = false;
                continue;
            }
            self.last_was_cr = b == b'\r';
            if !end {
                self.line.push(b);
                continue;
            }
            let line = String::from_utf8_lossy(&std::mem::take(&mut self.line)).into_owned();
            if self.stalled() {
                continue;
            }
            if self.clock_start.is_none() {
                self.clock_start = Some(Instant::now());
            }
            let now = self.sim_now();
            let answer = self
                .rx
                .command(&line, now)
                .map_err(|e| ServeError::Encode(e.to_string()))?;
            self.queue(&answer.bytes)?;
        }
        Ok(())
    }

    /// Logs due by now.
    fn due(&mut self) -> Result<(), ServeError> {
        if self.clock_start.is_none() || self.stalled() {
            return Ok(());
        }
        if let (Some(stream), Some(c)) = (&self.options.stream, self.clock_start) {
            // A capture at the line rate (8N1: baud/10 bytes per second), sped up like the clock.
            let rate = f64::from(self.baud()) / 10.0 * self.options.speed;
            let allowed = ((c.elapsed().as_secs_f64() * rate) as usize).min(stream.len());
            if allowed > self.stream_sent {
                let chunk = stream[self.stream_sent..allowed].to_vec();
                self.stream_sent = allowed;
                self.queue(&chunk)?;
            }
            return Ok(());
        }
        let now = self.sim_now();
        for e in self.rx.take_until(now) {
            self.queue(&e.bytes)?;
        }
        Ok(())
    }

    /// Say once, on stderr, that everything is sent and the line now idles, so that a user can tell
    /// a finished scenario from a stuck one.
    fn announce_end(&mut self) {
        let over = match &self.options.stream {
            Some(stream) => self.clock_start.is_some() && self.stream_sent == stream.len(),
            None => self.rx.scenario_over(),
        };
        if self.ended || !over || !self.pending.is_empty() {
            return;
        }
        self.ended = true;
        self.ended_at = Some(std::time::Instant::now());
        let sim_s = self
            .clock_start
            .map_or(0.0, |c| c.elapsed().as_secs_f64() * self.options.speed);
        match self.options.exit_after_end {
            Some(s) => eprintln!(
                "scenario ended: {} bytes sent over {sim_s:.1} s of receiver time; the line closes in {s} s",
                self.written
            ),
            None => eprintln!(
                "scenario ended: {} bytes sent over {sim_s:.1} s of receiver time; the line stays open, \
                 idle (SIGTERM or Ctrl-C stops the fake receiver)",
                self.written
            ),
        }
    }

    fn baud(&self) -> u32 {
        self.options
            .baud
            .unwrap_or(self.rx.survey().scenario.receiver.baud)
    }

    /// Wall time until the next thing to do: a log due or a fault changing state.
    fn next_wakeup(&self) -> Duration {
        let mut next = f64::INFINITY;
        if let Some(stream) = &self.options.stream {
            if self.clock_start.is_some() && self.stream_sent < stream.len() {
                next = 0.01;
            }
        }
        if let (Some(c), Some(due)) = (self.clock_start, self.rx.next_due()) {
            let wall = c.elapsed().as_secs_f64();
            let at = (due - self.rx.survey().start) / self.options.speed;
            next = next.min((at - wall).max(0.0));
        }
        let e = self.elapsed();
        let f = &self.options.faults;
        let mut moments: Vec<f64> = [f.drop_after, f.reappear_after, f.stall_after]
            .into_iter()
            .flatten()
            .collect();
        for (s, d) in &f.pauses {
            moments.push(*s);
            moments.push(s + d);
        }
        for m in moments {
            if m > e {
                next = next.min(m - e);
            }
        }
        Duration::from_secs_f64(next.min(3600.0))
    }
}

async fn serve_async(survey: &Survey, options: &ServeOptions) -> Result<(), ServeError> {
    let mut rx = FakeReceiver::new(survey);
    for pattern in &options.faults.error_on {
        rx.reject_commands_containing(pattern);
    }
    let tee = match &options.tee {
        Some(path) => Some(File::create(path).map_err(|source| ServeError::File {
            path: path.clone(),
            what: "cannot create the tee",
            source,
        })?),
        None => None,
    };
    let tee_times = match &options.tee_times {
        Some(path) => Some(File::create(path).map_err(|source| ServeError::File {
            path: path.clone(),
            what: "cannot create the tee times",
            source,
        })?),
        None => None,
    };
    let mut session = Session {
        rx,
        options,
        started: Instant::now(),
        clock_start: None,
        line: Vec::new(),
        last_was_cr: false,
        pending: Vec::new(),
        tee,
        tee_times,
        written: 0,
        stream_sent: 0,
        corrupt_rng: Rng::new(survey.scenario.scenario.seed, rng::STREAM_CORRUPT),
        ended: false,
        ended_at: None,
    };
    let mut pty = Some(open_pty(options.link.as_deref(), session.baud())?);
    announce(pty.as_ref(), options.link.as_deref());
    let mut dropped = false;
    let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
        .map_err(ServeError::Runtime)?;
    let mut buf = vec![0u8; 4096];
    loop {
        // Faults that change the line itself.
        let e = session.elapsed();
        if !dropped && options.faults.drop_after.is_some_and(|s| e >= s) {
            pty = None;
            dropped = true;
            session.pending.clear();
        }
        if pty.is_none() && options.faults.reappear_after.is_some_and(|s| e >= s) {
            pty = Some(open_pty(options.link.as_deref(), session.baud())?);
            announce(pty.as_ref(), options.link.as_deref());
        }
        session.due()?;
        session.announce_end();
        let exit_in = match (options.exit_after_end, session.ended_at) {
            (Some(s), Some(at)) => Some(s - at.elapsed().as_secs_f64()),
            _ => None,
        };
        if exit_in.is_some_and(|left| left <= 0.0) {
            break;
        }
        if pty.is_none() {
            // Unplugged: whatever the receiver sends meanwhile goes nowhere.
            session.pending.clear();
        }
        let wake = match exit_in {
            Some(left) => session.next_wakeup().min(Duration::from_secs_f64(left)),
            None => session.next_wakeup(),
        };
        let writable = !session.pending.is_empty() && !session.paused();
        let Some(p) = pty.as_ref() else {
            tokio::select! {
                _ = tokio::time::sleep(wake) => {}
                _ = term.recv() => break,
                _ = tokio::signal::ctrl_c() => break,
            }
            continue;
        };
        tokio::select! {
            guard = p.master.readable() => {
                let mut guard = guard.map_err(ServeError::Runtime)?;
                match guard.try_io(|fd| nix::unistd::read(fd.get_ref().as_raw_fd(), &mut buf).map_err(std::io::Error::from)) {
                    Ok(Ok(n)) => {
                        let data = buf[..n].to_vec();
                        session.received(&data, line_baud(&p.slave))?;
                    }
                    Ok(Err(e)) if e.raw_os_error() == Some(nix::libc::EIO) => {
                        // No slave open at the moment (cannot happen while we hold it); try again later.
                        tokio::time::sleep(Duration::from_millis(50)).await;
                    }
                    Ok(Err(e)) => return Err(ServeError::Pty(format!("read: {e}"))),
                    Err(_would_block) => {}
                }
            }
            guard = p.master.writable(), if writable => {
                let mut guard = guard.map_err(ServeError::Runtime)?;
                let chunk = session.pending.len().min(4096);
                match guard.try_io(|fd| nix::unistd::write(fd.get_ref(), &session.pending[..chunk]).map_err(std::io::Error::from)) {
                    Ok(Ok(n)) => session.sent(n)?,
                    Ok(Err(e)) => return Err(ServeError::Pty(format!("write: {e}"))),
                    Err(_would_block) => {}
                }
            }
            _ = tokio::time::sleep(wake) => {}
            _ = term.recv() => break,
            _ = tokio::signal::ctrl_c() => break,
        }
    }
    if let Some(link) = &options.link {
        let _ = std::fs::remove_file(link);
    }
    Ok(())
}

/// The termios rates the baud check knows.
fn rates() -> [(nix::sys::termios::BaudRate, u32); 11] {
    use nix::sys::termios::BaudRate;
    [
        (BaudRate::B1200, 1200),
        (BaudRate::B2400, 2400),
        (BaudRate::B4800, 4800),
        (BaudRate::B9600, 9600),
        (BaudRate::B19200, 19_200),
        (BaudRate::B38400, 38_400),
        (BaudRate::B57600, 57_600),
        (BaudRate::B115200, 115_200),
        (BaudRate::B230400, 230_400),
        (BaudRate::B460800, 460_800),
        (BaudRate::B921600, 921_600),
    ]
}

fn baud_rate(baud: u32) -> Option<nix::sys::termios::BaudRate> {
    rates().iter().find(|(_, r)| *r == baud).map(|(b, _)| *b)
}

/// The speed the client set on its end of the line (the slave's termios), if it is a known rate.
fn line_baud(slave: &OwnedFd) -> Option<u32> {
    let t = tcgetattr(slave).ok()?;
    let speed = nix::sys::termios::cfgetospeed(&t);
    rates().iter().find(|(b, _)| *b == speed).map(|(_, r)| *r)
}

/// Tells the caller where to connect: one line on stdout, flushed (tests wait for it).
fn announce(pty: Option<&Pty>, link: Option<&Path>) {
    let Some(p) = pty else { return };
    let mut out = std::io::stdout().lock();
    let _ = match link {
        Some(l) => writeln!(
            out,
            "fake receiver on {} (link {})",
            p.path.display(),
            l.display()
        ),
        None => writeln!(out, "fake receiver on {}", p.path.display()),
    };
    let _ = out.flush();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fault_flags_parse() {
        let f = Faults::parse(&[
            "error-on=LOG COM1 TIMEB".into(),
            "pause=5+2.5".into(),
            "corrupt=0.01".into(),
            "drop-after=5".into(),
            "reappear-after=8".into(),
        ])
        .expect("faults");
        assert_eq!(f.error_on, vec!["LOG COM1 TIMEB".to_string()]);
        assert_eq!(f.pauses, vec![(5.0, 2.5)]);
        assert_eq!(f.drop_after, Some(5.0));
        assert!(Faults::parse(&["corrupt=2".into()]).is_err());
        assert!(Faults::parse(&["explode".into()]).is_err());
        assert!(Faults::parse(&["pause=5".into()]).is_err());
    }
}
