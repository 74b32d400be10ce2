//! Every command's `--help` carries an example (cli.md), every option a description, and no help
//! text sends the user to a spec file that does not ship with the binary (issue 18).

use crate::support;

const COMMANDS: &[&[&str]] = &[
    &[],
    &["adjust"],
    &["bal"],
    &["calibrate"],
    &["calibrate", "accel"],
    &["calibrate", "boresight"],
    &["calibrate", "camera"],
    &["decode"],
    &["postprocess"],
    &["log"],
    &["status"],
    &["recover"],
    &["export"],
    &["export", "raw"],
    &["export", "csv"],
    &["export", "colmap"],
    &["gnss"],
    &["import"],
    &["import", "colmap"],
    &["import", "photomodeler"],
    &["replay"],
    &["simulate"],
    &["demo"],
    &["plan"],
    &["pick"],
    &["measure"],
];

fn help(args: &[&str]) -> String {
    let out = support::cli::command()
        .args(args)
        .arg("--help")
        .output()
        .expect("run packmap --help");
    assert!(out.status.success(), "{args:?}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn every_help_page_has_an_example_and_described_options() {
    let mut problems = Vec::new();
    for args in COMMANDS {
        let text = help(args);
        if !text.contains("Example") {
            problems.push(format!("{args:?}: no example"));
        }
        // The specs (bundle.md, attitude.md, …) stay in the source tree; help points to the README
        // or the thesis instead.
        if text.contains(".md §") || text.contains("(cli.md)") {
            problems.push(format!("{args:?}: cites a spec file that does not ship"));
        }
        // In the long form an option's description follows its line; an empty one is a blank line
        // right after an option line.
        let lines: Vec<&str> = text.lines().collect();
        for w in lines.windows(2) {
            let first = w[0].trim();
            let option = first.starts_with('-') && !first.contains("  ");
            if option && w[1].trim().is_empty() {
                problems.push(format!("{args:?}: {} has no description", w[0].trim()));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
