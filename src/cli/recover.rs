//! `packmap recover PATH...` (cli.md; recording.md §2.4): unfinished `*.mcap.part` segments → valid
//! `.mcap` files, one report line each. Directories are searched recursively; a segment a running
//! daemon holds is skipped. Exit 1 if any file is unreadable.

use std::path::PathBuf;

use anyhow::bail;

use crate::recorder::recover::{Outcome, find_parts, recover_segment};

/// Turn unfinished `.mcap.part` segments into valid `.mcap` files; report messages kept.
///
/// Example: `packmap recover /var/lib/packmap/sessions/20251225T183000Z`
#[derive(Debug, clap::Args)]
pub struct RecoverArgs {
    /// Segments (`NNNN.mcap.part`) or directories holding them.
    #[arg(required = true)]
    pub(crate) paths: Vec<PathBuf>,
}

pub fn run(args: RecoverArgs) -> anyhow::Result<()> {
    let mut failures = Vec::new();
    let mut unreadable_paths = 0;
    let mut conflicts = 0;
    let mut found = 0;
    for path in &args.paths {
        let parts = match find_parts(path) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("packmap: {}: {e}", path.display());
                unreadable_paths += 1;
                continue;
            }
        };
        for part in parts {
            found += 1;
            match recover_segment(&part) {
                Ok((outcome, session_error)) => {
                    if let Some(e) = session_error {
                        eprintln!("packmap: {e}");
                    }
                    println!("{}", outcome.line());
                    conflicts += matches!(outcome, Outcome::Conflict { .. }) as usize;
                }
                Err(e) => {
                    eprintln!("packmap: {e}");
                    failures.push(e.to_string());
                }
            }
        }
    }
    let mut problems = Vec::new();
    if unreadable_paths > 0 {
        problems.push(format!(
            "{unreadable_paths} of {} paths could not be read",
            args.paths.len()
        ));
    }
    if !failures.is_empty() {
        problems.push(format!(
            "{} of {found} files could not be recovered",
            failures.len()
        ));
    }
    if conflicts > 0 {
        problems.push(format!(
            "{conflicts} of {found} files conflict with a complete .mcap and were kept"
        ));
    }
    if !problems.is_empty() {
        bail!("{}", problems.join("; "));
    }
    if found == 0 {
        println!("no .mcap.part files found");
    }
    Ok(())
}
