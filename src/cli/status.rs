//! `packmap status [--state-dir DIR] [--json]` (cli.md; recording.md §3.4): the running or last
//! session at a glance. A dead daemon's `recording` shows as `killed`, other states as `stopped`.
//! Exit 1 only when there is neither a status file nor a session.

use std::path::PathBuf;

use anyhow::bail;

use crate::config::Config;
use crate::recorder::session::SessionFile;
use crate::recorder::status_file::{self, StatusFile};

/// Show the recorder's state: receiver, fix, marks, compass rate, bytes, errors, file.
///
/// Example: `packmap status --state-dir /var/lib/packmap --json`
#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    /// The daemon's state directory; default as `packmap log` resolves it.
    #[arg(long)]
    pub(crate) state_dir: Option<PathBuf>,
    /// One JSON object instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

pub fn run(args: StatusArgs) -> anyhow::Result<()> {
    let state_dir = match args.state_dir {
        Some(d) => d,
        None => Config::load_for_daemon(None)?.0.resolved_state_dir(),
    };
    let status = match StatusFile::read(&state_dir) {
        Ok(s) => s,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            match status_file::last_session_dir(&state_dir) {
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
    let shown = status.shown_state();
    // The daemon rewrites status.json every status_interval_ms (1 s by default); a live daemon's
    // file 10 s old means it cannot write there (issue 15: `recording` was shown while the disk
    // was full).
    let stale = status.stale_s(crate::record::clock::now_unix_ns(), 10.0);
    let stale_note = stale.map(|s| {
        format!(
            "status.json not updated for {s:.0} s although the daemon (pid {}) runs: the disk of {} may be full, or the daemon is stuck; this state may be out of date",
            status.pid,
            state_dir.display()
        )
    });
    if args.json {
        let mut value = serde_json::to_value(&status)?;
        value["state"] = serde_json::Value::String(shown);
        value["stale_s"] = serde_json::json!(stale);
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print!("{}", status_file::render(&status, &shown));
        if let Some(note) = stale_note {
            println!("{:<10} {note}", "warning");
        }
    }
    Ok(())
}
