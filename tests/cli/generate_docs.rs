//! `packmap generate-docs --out DIR` (hidden; the Debian package's man pages and completions, issue
//! 17): one man page per visible command, nested ones included, with its own `.TH`; bash, zsh and
//! fish completions that know the commands; and the command itself kept out of `--help` and the
//! man pages.

use crate::support;

use std::ffi::OsStr;
use std::path::Path;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn man_pages_and_completions_for_every_visible_command() {
    let tmp = support::external::temp_dir("generate-docs");
    let out = tmp.path().join("docs");
    // 2026-12-22T00:00:00Z
    let run = support::cli::command()
        .args(["generate-docs", "--out"])
        .arg(&out)
        .env("SOURCE_DATE_EPOCH", "1797897600")
        .output()
        .expect("run packmap");
    assert!(
        run.status.success(),
        "generate-docs failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let man = out.join("man1");
    for (file, title) in [
        ("packmap.1", ".TH packmap 1 "),
        ("packmap-log.1", ".TH packmap-log 1 "),
        ("packmap-status.1", ".TH packmap-status 1 "),
        ("packmap-postprocess.1", ".TH packmap-postprocess 1 "),
        ("packmap-export-raw.1", ".TH packmap-export-raw 1 "),
    ] {
        let version = format!(
            " 1 2026-12-22 \"packmap {}\" \"packmap manual\"",
            env!("CARGO_PKG_VERSION")
        );
        let page = read(&man.join(file));
        assert!(
            page.lines()
                .any(|l| l.starts_with(title) && l.ends_with(&version)),
            "{file}: no `{title}… {version}` line in:\n{page}"
        );
    }
    let log = read(&man.join("packmap-log.1"));
    assert!(
        log.contains("state\\-dir"),
        "packmap-log.1 lacks --state-dir"
    );
    assert!(
        !man.join("packmap-generate-docs.1").exists(),
        "the hidden command got a man page"
    );
    let top = read(&man.join("packmap.1"));
    assert!(
        !top.contains("generate\\-docs"),
        "packmap.1 lists the hidden command"
    );

    let completions = out.join("completions");
    let bash = read(&completions.join("packmap.bash"));
    assert!(bash.contains("postprocess"), "bash completion: {bash}");
    assert!(bash.contains("complete -F"), "bash completion: {bash}");
    assert!(
        !bash.contains("generate-docs"),
        "packmap.bash offers the hidden command"
    );
    let zsh = read(&completions.join("_packmap"));
    assert!(zsh.starts_with("#compdef packmap"), "zsh completion: {zsh}");
    assert!(zsh.contains("postprocess"), "zsh completion: {zsh}");
    let fish = read(&completions.join("packmap.fish"));
    assert!(
        fish.contains("complete -c packmap") && fish.contains("postprocess"),
        "fish completion: {fish}"
    );
    for (file, text) in [("_packmap", &zsh), ("packmap.fish", &fish)] {
        assert!(
            !text.contains("generate-docs"),
            "{file} offers the hidden command"
        );
    }

    let help = support::cli::command()
        .arg("--help")
        .output()
        .expect("packmap --help");
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(help.contains("postprocess"), "{help}");
    assert!(
        !help.contains("generate-docs"),
        "--help shows the hidden command: {help}"
    );
}

#[test]
fn an_unwritable_out_directory_is_named() {
    let tmp = support::external::temp_dir("generate-docs-bad");
    let file = tmp.path().join("a-file");
    std::fs::write(&file, "not a directory").unwrap();
    let run = support::cli::run([
        OsStr::new("generate-docs"),
        "--out".as_ref(),
        file.as_os_str(),
    ]);
    assert_eq!(run.status.code(), Some(1), "{run:?}");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains(&file.join("man1").display().to_string()),
        "the message does not name the directory: {stderr}"
    );
}
