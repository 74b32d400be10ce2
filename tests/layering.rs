//! The layers of architecture.md, enforced: every `crate::` import outside `#[cfg(test)]` in `src/`
//! runs downward. In the two foundation layers (2 and 3) modules of one layer may use each other; no
//! two modules ever import each other. A failure names the file and the edge.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// architecture.md "Layout": the top-level modules of `src/` and their layers. Layer 1 are the two
/// crates of their own, below everything in `src/`: the drivers (`packmap_drivers`) and the engine
/// (`packmap_bundle`, which `src/lib.rs` re-exports as `crate::bundle`, so it is imported by that name).
const LAYERS: &[(&str, u32)] = &[
    ("bundle", 1),
    ("record", 2),
    ("geodesy", 2),
    ("imaging", 2),
    ("config", 2),
    ("decode", 3),
    ("records_from_logs", 3),
    ("replay", 4),
    ("report", 4),
    ("project", 5),
    ("recorder", 5),
    ("postprocess", 6),
    ("sim", 6),
    ("pick", 6),
    ("calibrate", 7),
    ("measure", 7),
    ("demo", 8),
    ("cli", 9),
];

/// Layers whose modules may use each other.
const FOUNDATIONS: [u32; 2] = [2, 3];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read src") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file belongs to (`src/bundle/adjust.rs` → `bundle`); `None` for the crate
/// roots `lib.rs` and `main.rs`.
fn top_module(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).expect("under src");
    let first = rel.components().next()?.as_os_str().to_string_lossy();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib" && name != "main").then_some(name)
}

/// The source with comments and string and char literals blanked, so that braces and `crate::` in
/// them are not read as code. Lifetimes (`'a`) stay.
fn blank_literals(text: &str) -> Vec<char> {
    let c: Vec<char> = text.chars().collect();
    let mut out = c.clone();
    let mut i = 0;
    let blank = |out: &mut Vec<char>, from: usize, to: usize| {
        for ch in out.iter_mut().take(to.min(c.len())).skip(from) {
            if *ch != '\n' {
                *ch = ' ';
            }
        }
    };
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            let end = (i..c.len()).find(|&k| c[k] == '\n').unwrap_or(c.len());
            blank(&mut out, i, end);
            i = end;
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            let mut k = i;
            while k < c.len() {
                if c[k] == '/' && c.get(k + 1) == Some(&'*') {
                    depth += 1;
                    k += 2;
                } else if c[k] == '*' && c.get(k + 1) == Some(&'/') {
                    depth -= 1;
                    k += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    k += 1;
                }
            }
            blank(&mut out, i, k);
            i = k;
        } else if c[i] == '"' {
            // A raw string: `r` then hashes right before the quote.
            let mut hashes = 0;
            let mut k = i;
            while k > 0 && c[k - 1] == '#' {
                hashes += 1;
                k -= 1;
            }
            let raw = k > 0 && c[k - 1] == 'r';
            let mut j = i + 1;
            while j < c.len() {
                if !raw && c[j] == '\\' {
                    j += 2;
                    continue;
                }
                if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
                    break;
                }
                j += 1;
            }
            blank(&mut out, i, j + 1);
            i = j + 1 + if raw { hashes } else { 0 };
        } else if c[i] == '\'' {
            // A char literal ('x', '\n', '\u{..}'), not a lifetime.
            if next == Some('\\') {
                let end = (i + 2..c.len()).find(|&k| c[k] == '\'').unwrap_or(c.len());
                blank(&mut out, i, end + 1);
                i = end + 1;
            } else if c.get(i + 2) == Some(&'\'') {
                blank(&mut out, i, i + 3);
                i += 3;
            } else {
                i += 1;
            }
        } else {
            i += 1;
        }
    }
    out
}

/// The code outside `#[cfg(test)]` items: each such attribute drops the item after it (to its `;`
/// or through its balanced `{ … }` block).
fn outside_tests(code: &[char]) -> String {
    let text: String = code.iter().collect();
    let marker = "#[cfg(test)]";
    let mut out = String::new();
    let mut rest = text.as_str();
    while let Some(at) = rest.find(marker) {
        out.push_str(&rest[..at]);
        let item = &rest[at + marker.len()..];
        let mut depth = 0usize;
        let mut end = item.len();
        for (k, ch) in item.char_indices() {
            match ch {
                ';' if depth == 0 => {
                    end = k + 1;
                    break;
                }
                '{' => depth += 1,
                '}' => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        end = k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

/// The top-level modules named by `crate::…` paths, including each entry of `crate::{a, b::c}`.
fn crate_imports(code: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|ch| ch.is_alphanumeric() || *ch == '_')
            .collect()
    };
    let mut rest = code;
    while let Some(at) = rest.find("crate::") {
        // `packmap_crate::` or `my_crate::` are other names.
        let before = rest[..at].chars().next_back();
        let after = &rest[at + "crate::".len()..];
        rest = after;
        if before.is_some_and(|b| b.is_alphanumeric() || b == '_') {
            continue;
        }
        let trimmed = after.trim_start();
        if let Some(group) = trimmed.strip_prefix('{') {
            let mut depth = 1;
            let mut entry_start = true;
            for (k, ch) in group.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ',' if depth == 1 => entry_start = true,
                    ch if entry_start && depth == 1 && !ch.is_whitespace() => {
                        entry_start = false;
                        let name = ident(&group[k..]);
                        if !name.is_empty() && name != "self" {
                            found.insert(name);
                        }
                    }
                    _ => {}
                }
            }
        } else {
            let name = ident(trimmed);
            if !name.is_empty() {
                found.insert(name);
            }
        }
    }
    found
}

#[test]
fn every_import_runs_downward() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let layer: BTreeMap<&str, u32> = LAYERS.iter().copied().collect();
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut edges: BTreeMap<(String, String), BTreeSet<String>> = BTreeMap::new();
    let mut problems = Vec::new();
    for file in &files {
        let Some(from) = top_module(&src, file) else {
            continue;
        };
        let rel = file.strip_prefix(src.parent().expect("root")).expect("rel");
        let Some(&from_layer) = layer.get(from.as_str()) else {
            problems.push(format!(
                "{}: module {from} has no layer; add it to architecture.md and to LAYERS here",
                rel.display()
            ));
            continue;
        };
        let text = std::fs::read_to_string(file).expect("read");
        let code = outside_tests(&blank_literals(&text));
        for to in crate_imports(&code) {
            if to == from {
                continue;
            }
            let Some(&to_layer) = layer.get(to.as_str()) else {
                problems.push(format!(
                    "{}: imports crate::{to}, which is not a top-level module with a layer",
                    rel.display()
                ));
                continue;
            };
            edges
                .entry((from.clone(), to.clone()))
                .or_default()
                .insert(rel.display().to_string());
            let same_foundation = to_layer == from_layer && FOUNDATIONS.contains(&from_layer);
            if !(to_layer < from_layer || same_foundation) {
                problems.push(format!(
                    "{}: {from} (layer {from_layer}) imports {to} (layer {to_layer}), which is not below it",
                    rel.display()
                ));
            }
        }
    }
    for ((a, b), files_ab) in &edges {
        if a < b
            && let Some(files_ba) = edges.get(&(b.clone(), a.clone()))
        {
            problems.push(format!(
                "{a} and {b} import each other: {a} → {b} in {}; {b} → {a} in {}",
                files_ab.iter().cloned().collect::<Vec<_>>().join(", "),
                files_ba.iter().cloned().collect::<Vec<_>>().join(", ")
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "architecture.md layering broken:\n{}",
        problems.join("\n")
    );
    // The scan reads real code: the engine's own imports are found.
    assert!(edges.contains_key(&("project".to_string(), "bundle".to_string())));
}

#[test]
fn the_scanner_sees_through_literals_comments_and_test_modules() {
    let text = r##"
use crate::record::{self, Topic};
use crate::{geodesy::gpstime, imaging};
// use crate::sim;
/* crate::pick */
const S: &str = "crate::demo { ";
const R: &str = r#"crate::cli"#;
fn f<'a>(x: &'a str) -> char { let _ = x; '{' }
#[cfg(test)]
mod tests {
    use crate::calibrate;
    fn g() { let _ = "}"; }
}
#[cfg(test)]
use crate::report;
fn h() { crate::bundle::adjust(); }
"##;
    let found = crate_imports(&outside_tests(&blank_literals(text)));
    let names: Vec<&str> = found.iter().map(String::as_str).collect();
    assert_eq!(names, ["bundle", "geodesy", "imaging", "record"]);
}

/// The longest function bodies allowed in `src/` (architecture.md "functions under 150 lines").
const MAX_FUNCTION_LINES: usize = 150;

/// `(first line, line count)` of every `fn` item in `code`: from the line of `fn` to the line of its
/// closing brace, found by brace depth in code whose comments and literals are blanked.
fn function_lengths(code: &[char]) -> Vec<(usize, usize, String)> {
    let text: String = code.iter().collect();
    let bytes: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while i + 3 < bytes.len() {
        let starts_fn = bytes[i] == 'f'
            && bytes[i + 1] == 'n'
            && bytes[i + 2] == ' '
            && (i == 0 || !is_ident(bytes[i - 1]));
        if !starts_fn {
            i += 1;
            continue;
        }
        let name: String = bytes[i + 3..]
            .iter()
            .take_while(|c| is_ident(**c))
            .collect();
        // The body opens at the first `{` before any `;` (a declaration without body has none).
        let mut k = i;
        while k < bytes.len() && bytes[k] != '{' && bytes[k] != ';' {
            k += 1;
        }
        if k >= bytes.len() || bytes[k] == ';' || name.is_empty() {
            i += 3;
            continue;
        }
        let mut depth = 0usize;
        let mut end = k;
        while end < bytes.len() {
            match bytes[end] {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            end += 1;
        }
        let line_of = |pos: usize| 1 + bytes[..pos].iter().filter(|c| **c == '\n').count();
        let (first, last) = (line_of(i), line_of(end.min(bytes.len() - 1)));
        out.push((first, last - first + 1, name));
        i += 3;
    }
    out
}

#[test]
fn no_function_in_src_is_over_150_lines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = root.join("src");
    let mut files = Vec::new();
    // The engine's crate is held to the same rule as `src/`, where it was.
    rust_files(&src, &mut files);
    rust_files(&root.join("bundle/src"), &mut files);
    files.sort();
    let mut long = Vec::new();
    let mut seen = 0;
    for file in &files {
        let text = std::fs::read_to_string(file).expect("read");
        for (line, count, name) in function_lengths(&blank_literals(&text)) {
            seen += 1;
            if count > MAX_FUNCTION_LINES {
                let rel = file.strip_prefix(src.parent().expect("root")).expect("rel");
                long.push(format!(
                    "{}:{line}: fn {name} is {count} lines",
                    rel.display()
                ));
            }
        }
    }
    assert!(seen > 1000, "the scan found only {seen} functions");
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines (split them into read → validate → compute):\n{}",
        long.join("\n")
    );
}

#[test]
fn function_lengths_count_from_fn_to_the_closing_brace() {
    let text =
        "fn a() {\n    let s = \"}\";\n}\n\nfn b(x: u8) -> u8 { x }\ntrait T { fn c(&self); }\n";
    let found = function_lengths(&blank_literals(text));
    assert_eq!(
        found,
        vec![(1, 3, "a".to_string()), (5, 1, "b".to_string())]
    );
}

/// The engine is a crate of its own (`bundle/`): it replaces `src/bundle/`, and it depends on
/// nalgebra, faer, serde and thiserror only, so it builds without libudev, PROJ, SQLite or axum.
#[test]
fn the_engine_is_a_crate_of_its_own() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    assert!(
        !root.join("src/bundle").exists(),
        "src/bundle/ is back; the engine lives in bundle/ (the crate packmap-bundle)"
    );
    let manifest =
        std::fs::read_to_string(root.join("bundle/Cargo.toml")).expect("bundle/Cargo.toml");
    let mut section = String::new();
    let mut dependencies = Vec::new();
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            section = line.to_string();
        } else if section == "[dependencies]"
            && let Some((name, _)) = line.split_once('=')
            && !line.starts_with('#')
        {
            dependencies.push(name.trim().to_string());
        }
    }
    dependencies.sort();
    assert_eq!(dependencies, ["faer", "nalgebra", "serde", "thiserror"]);
}
