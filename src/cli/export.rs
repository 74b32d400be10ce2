//! `packmap export raw SESSION... -o FILE` and `packmap export csv SESSION... -o DIR` (cli.md,
//! postprocess.md §6, recording.md §6.1).

use std::io::BufWriter;
use std::path::PathBuf;

use anyhow::Context;

use crate::postprocess::export::{export_csv, export_raw};
use crate::record::session::expand_session_paths;

/// Export a session: the receiver byte stream, or one CSV per decoded topic.
///
/// Example: `packmap export raw sessions/20260612T081500Z -o stream.gps`
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    #[command(subcommand)]
    pub(crate) what: ExportKind,
}

#[derive(Debug, clap::Subcommand)]
pub(crate) enum ExportKind {
    /// The receiver byte stream of one or more segments, byte-exact (for RTKLIB `convbin -r nov`).
    ///
    /// Example: `packmap export raw sessions/20260612T081500Z -o stream.gps`
    Raw {
        /// `.mcap` segments or session directories (all segments, `.part` included).
        #[arg(required = true)]
        sessions: Vec<PathBuf>,
        /// The byte stream to write (created or replaced; never one of the inputs).
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// One CSV per decoded topic (`camera_mark.csv`, `gnss_bestpos.csv`, …).
    ///
    /// Example: `packmap export csv session.mcap -o csv/`
    Csv {
        /// `.mcap` segments or session directories (all segments, `.part` included).
        #[arg(required = true)]
        sessions: Vec<PathBuf>,
        /// The directory for the CSV files (created if missing).
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
}

pub fn run(args: ExportArgs) -> anyhow::Result<()> {
    match args.what {
        ExportKind::Raw { sessions, output } => {
            super::overwrite::refuse_output_over_input(&output, &sessions)?;
            let segments = expand_session_paths(&sessions)?;
            let file = std::fs::File::create(&output)
                .with_context(|| format!("{}: cannot create", output.display()))?;
            let mut out = BufWriter::new(file);
            let (reports, bytes) = match export_raw(&segments, &mut out, &output) {
                Ok(done) => done,
                Err(e) => {
                    // This run created the output; an export that failed leaves no partial stream
                    // behind that RTKLIB would read as a complete one.
                    drop(out);
                    let _ = std::fs::remove_file(&output);
                    return Err(e.into());
                }
            };
            warn_truncated(&reports);
            println!(
                "{bytes} bytes from {} segments → {}",
                reports.len(),
                output.display()
            );
        }
        ExportKind::Csv { sessions, output } => {
            let segments = expand_session_paths(&sessions)?;
            super::overwrite::refuse_output_over_input(&output, &sessions)?;
            let (reports, written) = export_csv(&segments, &output)?;
            warn_truncated(&reports);
            for (path, rows) in &written {
                println!("{rows:>8} rows → {}", path.display());
            }
        }
    }
    Ok(())
}

/// A segment whose tail could not be read (a `.part` cut by power loss) is exported up to the cut.
fn warn_truncated(reports: &[crate::record::session::SegmentReport]) {
    for r in reports {
        if let Some(why) = &r.truncated {
            eprintln!(
                "{}: tail truncated ({why}) after {} messages; everything before it exported",
                r.path.display(),
                r.messages
            );
        }
    }
}
