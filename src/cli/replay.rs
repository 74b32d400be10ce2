//! `packmap replay FILE -o OUT.mcap [--config FILE]` (cli.md): a recorded byte stream (or an MCAP
//! session's raw channel) → MCAP through the daemon's own decode path (`crate::replay`).

use std::path::PathBuf;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use crate::config::Config;

/// Replay a recorded byte stream into an MCAP session file through the daemon's decode path.
///
/// Example: `packmap simulate -o /tmp/s && packmap replay /tmp/s/stream.gps -o /tmp/s.mcap`
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// A raw receiver byte stream (`.gps`, `packmap export raw` output) or an `.mcap` session.
    pub(crate) file: PathBuf,
    /// The MCAP file to write.
    #[arg(short = 'o', long = "output")]
    pub(crate) output: PathBuf,
    /// The daemon configuration the stream was recorded with (compass port, mark exposure offset…);
    /// default: the built-in defaults.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// Files above this size get a progress bar: a long file would otherwise replay in silence.
const PROGRESS_MIN_BYTES: u64 = 8 << 20;

pub fn run(args: ReplayArgs) -> anyhow::Result<()> {
    let (config, text) = match &args.config {
        Some(path) => {
            let text = crate::input::read_to_string(path)
                .with_context(|| format!("{}: cannot read", path.display()))?;
            (Config::parse(&text, &path.display().to_string())?, text)
        }
        None => (Config::default(), crate::config::DEFAULT_TOML.to_string()),
    };
    super::overwrite::refuse_output_over_input(&args.output, [&args.file])?;
    let size = std::fs::metadata(&args.file).map(|m| m.len()).unwrap_or(0);
    let bar = (!args.quiet && size >= PROGRESS_MIN_BYTES).then(|| {
        let bar = ProgressBar::new(size);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {bytes}/{total_bytes} {bytes_per_sec} eta {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    });
    let mut progress = |done: u64, _total: u64| {
        if let Some(bar) = &bar {
            bar.set_position(done);
        }
    };
    let summary =
        crate::replay::replay_file(&args.file, &args.output, &config, &text, &mut progress)?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    if summary.leap_seconds_from_table {
        eprintln!(
            "packmap: warning: {}: the receiver reported no leap seconds (TIME, MARKTIME); the built-in table was used",
            args.file.display()
        );
    }
    let counts: Vec<String> = summary
        .by_topic
        .iter()
        .filter(|(_, n)| **n > 0)
        .map(|(t, n)| format!("{t} {n}"))
        .collect();
    println!(
        "{} → {}: {} bytes in {} raw blocks; {}",
        args.file.display(),
        args.output.display(),
        summary.bytes,
        summary.raw_blocks,
        counts.join(", ")
    );
    Ok(())
}
