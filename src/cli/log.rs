//! `packmap log [--config FILE] [--port PATH] [--baud N] [--state-dir DIR] [--check]` (cli.md;
//! recording.md §3): the recording daemon in the foreground — exactly what systemd runs.

use std::path::PathBuf;

use anyhow::Context;

use crate::config::Config;
use crate::recorder::daemon::{self, DaemonOptions};
use crate::recorder::setup_plan;

/// Record the receiver: set it up, write every byte and decoded record to MCAP segments.
///
/// Example: `packmap log --port /dev/ttyUSB0 --state-dir /tmp/packmap`
#[derive(Debug, clap::Args)]
pub struct LogArgs {
    /// The configuration; default `/etc/packmap/packmap.toml` when it exists, else built-in defaults.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// The receiver's serial device (overrides `serial.path`).
    #[arg(long)]
    pub(crate) port: Option<String>,
    /// The baud rate (overrides `serial.baud`).
    #[arg(long)]
    pub(crate) baud: Option<u32>,
    /// Where sessions, `status.json` and the lock live (overrides `state_dir`).
    #[arg(long)]
    pub(crate) state_dir: Option<PathBuf>,
    /// Validate the configuration, print the set-up sequence and the bandwidth estimate, and exit.
    #[arg(long)]
    pub(crate) check: bool,
    /// End the session and exit once the receiver has sent nothing for this many seconds (a
    /// one-off recording; the service records until stopped).
    #[arg(long, value_name = "SECONDS")]
    pub(crate) stop_after_idle: Option<f64>,
}

/// Bytes per second of a log at 1 Hz (novatel.md §4.5; OEM3 frame sizes §6.2 with 24 observations
/// and a 30 Hz DMC in one COM2B per record), for the `--check` estimate.
fn log_bytes(name: &str) -> f64 {
    match name {
        "RGEB" => return 32.0 + 44.0 * 24.0,
        "POSB" | "MKPB" => return 88.0,
        "MKTB" => return 52.0,
        "COM1B" | "COM2B" => return 30.0 * (24.0 + 16.0),
        _ => {}
    }
    match name.trim_end_matches('B') {
        "RANGECMP" => 996.0,
        "RANGE" => 1796.0,
        "BESTPOS" | "MARKPOS" | "MARK2POS" => 104.0,
        "TIME" | "MARKTIME" | "MARK1TIME" | "MARK2TIME" => 76.0,
        // SPAN (novatel.md §4.6): INSPVAS has the 12-byte short header.
        "INSPVAS" => 104.0,
        "INSPVAX" => 158.0,
        "INSSTDEV" => 84.0,
        "MARK1PVA" | "MARK2PVA" => 120.0,
        n if n.starts_with("PASSCOM") => 1980.0,
        _ => 140.0,
    }
}

fn check(config: &Config, origin: &str) -> anyhow::Result<()> {
    let steps = setup_plan::plan(config).context("the set-up sequence")?;
    println!("{origin}: valid");
    println!("set-up sequence ({} commands):", steps.len());
    let mut bytes_per_s = 0.0;
    for (i, s) in steps.iter().enumerate() {
        println!("{:>3}  {}", i + 1, s.command);
        let t: Vec<&str> = s.command.split_whitespace().collect();
        if t.first() == Some(&"LOG") && t.len() >= 4 {
            let rate = match t[3] {
                "ONTIME" => t
                    .get(4)
                    .and_then(|p| p.parse::<f64>().ok())
                    .map_or(1.0, |p| 1.0 / p),
                // Marks at ≤ 2 Hz (novatel.md §4.5); pass-through counted at its full rate.
                "ONNEW" if t[2].contains("MARK") || t[2].starts_with("MK") => 2.0,
                "ONCHANGED" if t[2].starts_with("PASSCOM") || t[2].starts_with("COM") => 1.0,
                _ => 0.0,
            };
            bytes_per_s += rate * log_bytes(t[2]);
        }
    }
    let capacity = f64::from(config.serial.baud) / 10.0;
    println!(
        "estimated load: {bytes_per_s:.0} B/s of {capacity:.0} B/s at {} baud ({:.0} %)",
        config.serial.baud,
        100.0 * bytes_per_s / capacity
    );
    if bytes_per_s > 0.8 * capacity {
        eprintln!(
            "warning: the logs need more than 80 % of serial.baud {}; raise the rate or log less",
            config.serial.baud
        );
    }
    Ok(())
}

pub fn run(args: LogArgs) -> anyhow::Result<()> {
    let (mut config, text, origin) = Config::load_for_daemon(args.config.as_deref())?;
    if let Some(port) = args.port {
        config.serial.path = port;
    }
    if let Some(baud) = args.baud {
        config.serial.baud = baud;
    }
    if let Some(dir) = args.state_dir {
        config.state_dir = dir.display().to_string();
    }
    // The overrides obey the same domains as the file (`--baud 7` is refused like `baud = 7`).
    config.validate(&format!("{origin} with the command-line options"))?;
    if args.check {
        return check(&config, &origin);
    }
    let stop_after_idle = match args.stop_after_idle {
        None => None,
        Some(s) if s.is_finite() && (0.5..=86_400.0).contains(&s) => {
            Some(std::time::Duration::from_secs_f64(s))
        }
        Some(s) => anyhow::bail!("--stop-after-idle {s}: expected 0.5 … 86400 seconds"),
    };
    daemon::run(DaemonOptions {
        config,
        config_text: text,
        config_origin: origin,
        stop_after_idle,
    })?;
    Ok(())
}
