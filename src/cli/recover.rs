//! `packmap recover PATH...` (cli.md; recording.md §2.4): unfinished `*.mcap.part` segments → valid
//! `.mcap` files, one report line each. Directories are searched recursively; a segment a running
//! daemon holds is skipped. Exit 1 if any file is unreadable.

use std::path::PathBuf;

use anyhow::bail;

use crate::recorder::recover::{find_parts, recover_segment};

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
    let mut found = 0;
    for path in &args.paths {
        let parts = match find_parts(path) {
            Ok(p) => p,
            Err(e) => {
                failures.push(format!("{}: {e}", path.display()));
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
                }
                Err(e) => {
                    eprintln!("packmap: {e}");
                    failures.push(e.to_string());
                }
            }
        }
    }
    if !failures.is_empty() {
        bail!("{} of {found} files could not be recovered", failures.len());
    }
    if found == 0 {
        println!("no .mcap.part files found");
    }
    Ok(())
}
