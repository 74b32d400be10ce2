//! `packmap status [--state-dir DIR] [--json]` (cli.md; recording.md §3.4): the running or last
//! session at a glance. A dead daemon's `recording` shows as `killed`, other states as `stopped`.
//! Exit 1 only when there is neither a status file nor a session.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

use anyhow::bail;

use crate::config::Config;
use crate::recorder::session::SessionFile;
use crate::recorder::status_file::{self, StatusFile};

/// Show the recorder's state: receiver, fix, marks, compass rate, bytes, errors, file.
///
/// Examples: `packmap status --state-dir /var/lib/packmap --json`; `packmap status --watch` (refreshes
/// every second until Ctrl-C)
#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    /// The daemon's state directory; default as `packmap log` resolves it.
    #[arg(long)]
    pub(crate) state_dir: Option<PathBuf>,
    /// One JSON object instead of text.
    #[arg(long)]
    pub(crate) json: bool,
    /// Refresh in place every SECONDS (default 1) until interrupted.
    #[arg(long, value_name = "SECONDS", num_args = 0..=1, default_missing_value = "1",
          value_parser = watch_interval)]
    pub(crate) watch: Option<f64>,
}

fn watch_interval(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && (0.1..=3600.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "{text:?}: the refresh interval is seconds from 0.1 to 3600"
        )),
    }
}

pub fn run(args: StatusArgs) -> anyhow::Result<()> {
    let state_dir = match &args.state_dir {
        Some(d) => d.clone(),
        None => Config::load_for_daemon(None)?.0.resolved_state_dir(),
    };
    let Some(interval) = args.watch else {
        return quietly_closed(write!(
            std::io::stdout(),
            "{}",
            snapshot(&state_dir, args.json)?
        ));
    };
    let terminal = std::io::stdout().is_terminal();
    loop {
        let text = snapshot(&state_dir, args.json)?;
        let mut out = std::io::stdout().lock();
        let written = if terminal {
            // Home and clear to the end: the block is redrawn in place.
            write!(out, "\x1b[H\x1b[J{text}")
        } else {
            writeln!(out, "{text}")
        }
        .and_then(|()| out.flush());
        drop(out);
        // A reader that went away (`status --watch | head`) ends the watch, as a pager's quit does.
        if let Err(e) = written {
            return quietly_closed(Err(e));
        }
        std::thread::sleep(std::time::Duration::from_secs_f64(interval));
    }
}

/// A closed stdout (broken pipe) ends the command quietly with exit 0; any other write error is one.
fn quietly_closed(r: std::io::Result<()>) -> anyhow::Result<()> {
    match r {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

/// One rendering of the state (text or JSON), as of now.
fn snapshot(state_dir: &Path, json: bool) -> anyhow::Result<String> {
    let status = match StatusFile::read(state_dir) {
        Ok(s) => s,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            match status_file::last_session_dir(state_dir) {
                Some(dir) => {
                    let session = SessionFile::read(&dir)?;
                    status_file::from_session(&session, &dir)
                }
                None => bail!(
                    "{}: no status.json and no session: the recorder has not run here",
                    state_dir.display()
                ),
            }
        }
        Err(e) => return Err(e.into()),
    };
    let now = crate::record::clock::now_unix_ns();
    let shown = status.shown_state();
    // The daemon rewrites status.json every status_interval_ms (1 s by default); a live daemon's
    // file 10 s old means it cannot write there (a full disk, say), and `recording` would be
    // wrong.
    let stale = status.stale_s(now, 10.0);
    if json {
        let live = status_file::is_live_state(&shown);
        let mut value = serde_json::to_value(&status)?;
        value["state"] = serde_json::Value::String(shown);
        value["stale_s"] = serde_json::json!(stale);
        value["last_fix_age_s"] = serde_json::json!(status_file::fix_age_s(&status, now, live));
        value["attitude_window_s"] = serde_json::json!(crate::recorder::live::RATE_WINDOW_S);
        return Ok(format!("{}\n", serde_json::to_string_pretty(&value)?));
    }
    let mut text = status_file::render(&status, &shown, now);
    if let Some(s) = stale {
        text.push_str(&format!(
            "{:<10} status.json not updated for {s:.0} s although the daemon (pid {}) runs: the disk of {} may be full, or the daemon is stuck; this state may be out of date\n",
            "warning",
            status.pid,
            state_dir.display()
        ));
    }
    Ok(text)
}
