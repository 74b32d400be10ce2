//! Every design-document reference in the code points into the repository: a `NAME.md §N` (or a
//! bare `NAME.md`) in `src/`, `drivers/src/`, `tests/`, `benches/`, `config/`, `README.md` or
//! `docs/` itself must name `docs/NAME.md` (or a file at the repository's root, such as
//! `README.md`), and every section number cited must be a heading of that file. A name inside a path
//! (`nliaudat/…/docs/algorithm.md`) is another project's file and is not looked up. The heading convention is the one docs/README.md
//! states: a Markdown heading whose first word is the number, `## 5. Solver` or `### 5.6 Datum`.
//! References to the design as it was asked (outside the repository) and to the thesis' tables kept
//! beside it are refused: cite `docs/` and the thesis itself. A failure names file:line.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Spelt in two pieces so that this file does not cite them itself.
const REFUSED: [&str; 2] = [concat!("thesis", "-results.md"), concat!("shared", "/spec")];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            files(&path, out);
        } else {
            out.push(path);
        }
    }
}

/// The section numbers of one document: `#…# [§]N[.M…][.] title`.
fn headings(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let rest = line.trim_start_matches('#');
        if rest.len() == line.len() || !rest.starts_with(' ') {
            continue;
        }
        let word = rest.split_whitespace().next().unwrap_or("");
        let word = word.trim_start_matches('§').trim_end_matches('.');
        if is_number(word) {
            out.insert(word.to_string());
        }
    }
    out
}

fn is_number(s: &str) -> bool {
    !s.is_empty()
        && s.split('.')
            .all(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
}

fn name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '-'
}

/// A section number at the start of `s`: digits and single dots, the trailing dot not included.
fn number(s: &str) -> Option<(&str, &str)> {
    let end = s
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(s.len());
    let n = s[..end].trim_end_matches('.');
    is_number(n).then(|| (n, &s[n.len()..]))
}

/// After `NAME.md`: `[`][,] §A[, §B][ and §C][ / §D][–§E | –E]…`.
fn sections(after: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let s = after.strip_prefix('`').unwrap_or(after);
    let s = s.strip_prefix(',').unwrap_or(s).trim_start_matches(' ');
    let Some(mut s) = s.strip_prefix('§') else {
        return out;
    };
    while let Some((n, rest)) = number(s) {
        out.push(n);
        let next = [", §", " and §", " / §", "–§", "–", "-§"]
            .iter()
            .find_map(|sep| rest.strip_prefix(sep));
        match next {
            Some(r) => s = r,
            None => break,
        }
    }
    out
}

/// Every `NAME.md` in a line with what follows it.
fn references(line: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = line[from..].find(".md") {
        let at = from + i;
        from = at + 3;
        let after = &line[at + 3..];
        if after.chars().next().is_some_and(name_char) {
            continue; // `q.mdb`, `x.mdx`
        }
        let start = line[..at]
            .rfind(|c: char| !name_char(c))
            .map_or(0, |j| j + 1);
        if start == at || line[..start].ends_with('.') || line[..start].ends_with('/') {
            continue;
        }
        out.push((&line[start..at], after));
    }
    out
}

#[test]
fn design_references_point_into_docs() {
    let root = root();
    let docs_dir = root.join("docs");
    let mut docs: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for entry in std::fs::read_dir(&docs_dir)
        .expect("docs/ exists")
        .flatten()
    {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "md") {
            let text = std::fs::read_to_string(&path).expect("read docs file");
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            docs.insert(name, headings(&text));
        }
    }

    let mut scanned = Vec::new();
    for dir in ["src", "drivers/src", "tests", "benches", "config", "docs"] {
        files(&root.join(dir), &mut scanned);
    }
    scanned.push(root.join("README.md"));

    let mut failures = Vec::new();
    let mut checked = 0usize;
    let this_file = root.join(file!());
    for path in scanned.iter().filter(|p| **p != this_file) {
        let Ok(text) = std::fs::read_to_string(path) else {
            continue; // binary
        };
        let shown = path
            .strip_prefix(&root)
            .unwrap_or(path)
            .display()
            .to_string();
        for (i, line) in text.lines().enumerate() {
            let at = format!("{shown}:{}", i + 1);
            for refused in REFUSED {
                if line.contains(refused) {
                    failures.push(format!(
                        "{at}: cites {refused}; cite docs/ or the thesis itself"
                    ));
                }
            }
            for (name, after) in references(line) {
                checked += 1;
                let Some(heads) = docs.get(name) else {
                    if !root.join(format!("{name}.md")).is_file() {
                        failures.push(format!("{at}: {name}.md is not in docs/"));
                    }
                    continue;
                };
                for n in sections(after) {
                    if !heads.contains(n) {
                        failures.push(format!("{at}: docs/{name}.md has no section §{n}"));
                    }
                }
            }
        }
    }
    assert!(
        checked > 100,
        "only {checked} references found: is the scan broken?"
    );
    assert!(
        failures.is_empty(),
        "{} broken references:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_reference_grammar() {
    let refs =
        references("see bundle.md §5.6, §7.2 and §10.1–10.3; q.mdb, a/b.md are not (cli.md)");
    let names: Vec<_> = refs.iter().map(|r| r.0).collect();
    assert_eq!(names, ["bundle", "cli"]);
    assert_eq!(sections(refs[0].1), ["5.6", "7.2", "10.1", "10.3"]);
    assert!(sections(refs[1].1).is_empty());
    assert_eq!(sections("` §8: project"), ["8"]);
    assert_eq!(sections(" §3–§5."), ["3", "5"]);
    let heads = headings("# T\n## 5. Solver\n### 5.6 Datum (3.6)\n### §7.1 Old\n#no\n1. item\n");
    assert_eq!(heads.into_iter().collect::<Vec<_>>(), ["5", "5.6", "7.1"]);
}
