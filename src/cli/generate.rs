//! `packmap generate-docs --out DIR` (hidden): the man pages and shell completions that the Debian
//! package ships (`packaging/build-deb.sh` runs it after the release build). They are generated from
//! the same clap definitions as `--help`, so they cannot drift from the binary.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap_complete::Shell;

use crate::record::clock::{now_unix_ns, utc_text};

/// Write the man pages (one per subcommand) and the bash, zsh and fish completions.
///
/// Example: `packmap generate-docs --out target/packaging`
#[derive(Debug, clap::Args)]
pub struct GenerateArgs {
    /// Directory to write into: `man1/packmap.1`, `man1/packmap-log.1`, …, and
    /// `completions/packmap.bash`, `completions/_packmap`, `completions/packmap.fish`.
    #[arg(long, value_name = "DIR")]
    pub(crate) out: PathBuf,
}

/// The completion files, by shell, as `completions/` holds them (the package renames them to the
/// names each shell looks up).
const COMPLETIONS: [(Shell, &str); 3] = [
    (Shell::Bash, "packmap.bash"),
    (Shell::Zsh, "_packmap"),
    (Shell::Fish, "packmap.fish"),
];

/// `command` is the whole command line (`Cli::command()` of the binary), which only `main.rs` knows.
pub fn run(args: GenerateArgs, command: clap::Command) -> anyhow::Result<()> {
    let man_dir = args.out.join("man1");
    create_dir(&man_dir)?;
    let mut command = command.disable_help_subcommand(true);
    // From the definitions as written: a built command already holds clap's generated --help and
    // --version, and a copy of them beside the new command's own fails clap's debug assertions.
    let mut visible = without_hidden_subcommands(&command);
    // Gives every subcommand its display name (`packmap-log`), the page's title.
    command.build();
    let title = PageTitle {
        date: page_date()?,
        source: format!("packmap {}", env!("CARGO_PKG_VERSION")),
    };
    let pages = write_man_pages(&command, &man_dir, &title)?;
    let completion_dir = args.out.join("completions");
    create_dir(&completion_dir)?;
    for (shell, name) in COMPLETIONS {
        let path = completion_dir.join(name);
        let mut text = Vec::new();
        clap_complete::generate(shell, &mut visible, "packmap", &mut text);
        std::fs::write(&path, text)
            .with_context(|| format!("{}: cannot write the {shell} completion", path.display()))?;
    }
    println!(
        "wrote {pages} man pages to {} and the bash, zsh and fish completions to {}",
        man_dir.display(),
        completion_dir.display()
    );
    Ok(())
}

/// The `.TH` fields every page shares.
struct PageTitle {
    date: String,
    source: String,
}

/// `SOURCE_DATE_EPOCH` (reproducible builds; `packaging/build-deb.sh` sets the last commit's) or
/// today, as `YYYY-MM-DD`. Never empty: clap_mangen writes an empty date unquoted, and `.TH` then
/// takes the source for the date and the manual for the source.
fn page_date() -> anyhow::Result<String> {
    let unix_ns = match std::env::var("SOURCE_DATE_EPOCH") {
        Ok(text) => {
            let seconds: u64 = text.trim().parse().with_context(|| {
                format!("SOURCE_DATE_EPOCH={text:?}: expected whole seconds since 1970")
            })?;
            seconds.saturating_mul(1_000_000_000)
        }
        Err(_) => now_unix_ns(),
    };
    Ok(utc_text(unix_ns)[..10].to_string())
}

/// One page for `command` and one for each visible subcommand, nested ones included
/// (`packmap-export-raw.1`); every page says which packmap it describes (`.TH … "packmap 0.1.0"`).
fn write_man_pages(
    command: &clap::Command,
    dir: &Path,
    title: &PageTitle,
) -> anyhow::Result<usize> {
    let mut pages = 0;
    for sub in command.get_subcommands().filter(|s| !s.is_hide_set()) {
        pages += write_man_pages(sub, dir, title)?;
    }
    let page = clap_mangen::Man::new(command.clone())
        .date(&title.date)
        .source(&title.source)
        .manual("packmap manual");
    let path = dir.join(page.get_filename());
    page.generate_to(dir)
        .with_context(|| format!("{}: cannot write the man page", path.display()))?;
    Ok(pages + 1)
}

/// The command line as a user may type it: clap's completions list hidden subcommands too.
fn without_hidden_subcommands(command: &clap::Command) -> clap::Command {
    // The binary and this library are one package: the same version.
    clap::Command::new("packmap")
        .version(env!("CARGO_PKG_VERSION"))
        .args(
            command
                .get_arguments()
                .filter(|a| !a.is_hide_set())
                .cloned(),
        )
        .subcommands(
            command
                .get_subcommands()
                .filter(|s| !s.is_hide_set())
                .cloned(),
        )
        .disable_help_subcommand(true)
}

fn create_dir(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))
}
