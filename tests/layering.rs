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
    ("input", 2),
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
    ("planning", 7),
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

/// A Rust file in the graph of one crate: its module path (`report/html.rs` → `report::html`,
/// `report/mod.rs` → `report`, `lib.rs` → the empty path).
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).expect("under src");
    let mut path: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if let Some(last) = path.last_mut() {
        *last = last.trim_end_matches(".rs").to_string();
    }
    if path
        .last()
        .is_some_and(|l| l == "mod" || l == "lib" || l == "main")
    {
        path.pop();
    }
    path
}

/// The paths that start with `crate::`, `super::` or `self::` in `code`, as segments after that
/// start (`super` segments kept); each entry of a `{…}` group is a path of its own. Returns
/// `(start, segments)`.
fn module_paths(code: &str) -> Vec<(&'static str, Vec<String>)> {
    let chars: Vec<char> = code.chars().collect();
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let start = ["crate::", "super::", "self::"].into_iter().find(|s| {
            chars[i..].iter().take(s.len()).copied().eq(s.chars())
                && (i == 0 || !(is_ident(chars[i - 1]) || chars[i - 1] == ':'))
        });
        let Some(start) = start else {
            i += 1;
            continue;
        };
        let mut prefixes = vec![(i + start.len(), Vec::new())];
        while let Some((mut k, mut segments)) = prefixes.pop() {
            loop {
                while k < chars.len() && chars[k].is_whitespace() {
                    k += 1;
                }
                let ident: String = chars[k..].iter().take_while(|c| is_ident(**c)).collect();
                if !ident.is_empty() {
                    k += ident.chars().count();
                    if ident != "self" {
                        segments.push(ident);
                    }
                    if chars[k..].starts_with(&[':', ':']) {
                        k += 2;
                        continue;
                    }
                    break;
                }
                if chars.get(k) == Some(&'{') {
                    // Each entry of the group continues this path.
                    let mut depth = 0;
                    let mut entry = k + 1;
                    for (j, &c) in chars.iter().enumerate().skip(k) {
                        match c {
                            '{' => depth += 1,
                            '}' | ',' if depth == 1 => {
                                prefixes.push((entry, segments.clone()));
                                entry = j + 1;
                                if c == '}' {
                                    break;
                                }
                            }
                            '}' => depth -= 1,
                            _ => {}
                        }
                    }
                }
                break;
            }
            if !segments.is_empty() {
                out.push((start, segments));
            }
        }
        i += start.len();
    }
    out.sort();
    out.dedup();
    out
}

/// The file-level import graph of one crate's `src`: an edge from each file to every other file of
/// the same group whose module a `crate::`, `super::` or `self::` path outside `#[cfg(test)]` names
/// (the longest prefix of the path that is a file). `group` maps a module path to the part of the
/// crate the cycles are looked for in (the top-level module in `src/`, the whole crate elsewhere).
fn file_graph(
    src: &Path,
    group: fn(&[String]) -> Option<String>,
) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeMap<Vec<String>, String> = files
        .iter()
        .map(|f| {
            let rel = f
                .strip_prefix(env!("CARGO_MANIFEST_DIR"))
                .expect("in the repository");
            (module_path(src, f), rel.display().to_string())
        })
        .collect();
    let mut graph = BTreeMap::new();
    for file in &files {
        let at = module_path(src, file);
        let name = &modules[&at];
        let text = std::fs::read_to_string(file).expect("read");
        let code = outside_tests(&blank_literals(&text));
        let mut targets = BTreeSet::new();
        for (start, segments) in module_paths(&code) {
            let mut path = match start {
                "crate::" => Vec::new(),
                "super::" => at[..at.len().saturating_sub(1)].to_vec(),
                _ => at.clone(),
            };
            for s in segments {
                if s == "super" {
                    path.pop();
                } else {
                    path.push(s);
                }
            }
            let target = (0..=path.len())
                .rev()
                .find_map(|k| modules.get_key_value(&path[..k]));
            if let Some((module, target)) = target
                && target != name
                && group(module).is_some()
                && group(module) == group(&at)
            {
                targets.insert(target.clone());
            }
        }
        graph.insert(name.clone(), targets);
    }
    graph
}

/// Every directed cycle's files, one cycle per strongly connected component of more than one file
/// (Tarjan), each as the files in order with the first repeated at the end.
fn file_cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct Tarjan<'a> {
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        components: Vec<Vec<&'a str>>,
    }
    impl<'a> Tarjan<'a> {
        fn visit(&mut self, v: &'a str) {
            let n = self.index.len();
            self.index.insert(v, n);
            self.low.insert(v, n);
            self.stack.push(v);
            for w in self.graph.get(v).into_iter().flatten() {
                if !self.index.contains_key(w.as_str()) {
                    self.visit(w);
                    let lw = self.low[w.as_str()];
                    let lv = self.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(lw);
                } else if self.stack.contains(&w.as_str()) {
                    let iw = self.index[w.as_str()];
                    let lv = self.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[v] == self.index[v] {
                let at = self.stack.iter().rposition(|x| *x == v).expect("on stack");
                let component = self.stack.split_off(at);
                if component.len() > 1 {
                    self.components.push(component);
                }
            }
        }
    }
    let mut t = Tarjan {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        components: Vec::new(),
    };
    for v in graph.keys() {
        if !t.index.contains_key(v.as_str()) {
            t.visit(v);
        }
    }
    // In each component, the shortest way from its first file back to itself.
    t.components
        .iter()
        .map(|component| {
            let inside: BTreeSet<&str> = component.iter().copied().collect();
            let first = *inside.iter().next().expect("not empty");
            let mut came_from: BTreeMap<&str, &str> = BTreeMap::new();
            let mut queue = std::collections::VecDeque::from([first]);
            'search: while let Some(v) = queue.pop_front() {
                for w in graph.get(v).into_iter().flatten().map(String::as_str) {
                    if w == first {
                        came_from.insert(first, v);
                        break 'search;
                    }
                    if inside.contains(w) && !came_from.contains_key(w) {
                        came_from.insert(w, v);
                        queue.push_back(w);
                    }
                }
            }
            let mut cycle = vec![first.to_string()];
            let mut v = came_from[first];
            while v != first {
                cycle.push(v.to_string());
                v = came_from[v];
            }
            cycle.push(first.to_string());
            cycle.reverse();
            cycle
        })
        .collect()
}

/// No two files inside one module import each other, directly or around a longer cycle: shared
/// constants and types live in the lower file. In `src/` per top-level module; in the drivers' and
/// the engine's crates across the crate.
#[test]
fn no_import_cycle_between_files_inside_a_module() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let top: fn(&[String]) -> Option<String> = |m| m.first().cloned();
    let whole: fn(&[String]) -> Option<String> = |_| Some(String::new());
    let mut cycles = Vec::new();
    let mut edges = 0;
    for (src, group) in [
        (root.join("src"), top),
        (root.join("drivers/src"), whole),
        (root.join("bundle/src"), whole),
    ] {
        let graph = file_graph(&src, group);
        edges += graph.values().map(BTreeSet::len).sum::<usize>();
        cycles.extend(file_cycles(&graph));
    }
    // The scan reads real code.
    assert!(edges > 100, "the scan found only {edges} file imports");
    let lines: Vec<String> = cycles.iter().map(|c| c.join(" → ")).collect();
    assert!(
        cycles.is_empty(),
        "import cycles between files (move what both need into the lower file):\n{}",
        lines.join("\n")
    );
}

#[test]
fn the_file_graph_resolves_paths_and_the_cycle_finder_names_the_files() {
    let text = r##"
use super::svg::{Plot, extent};
use super::{html::{self, PLOT_W}, ReportData};
use crate::report::grid::Listing;
use self::inner::Thing;
fn f() { super::super::geodesy::f(); let _ = Self::new(); let _ = myself::x; }
"##;
    let found = module_paths(&outside_tests(&blank_literals(text)));
    let show: Vec<String> = found
        .iter()
        .map(|(s, p)| format!("{s}{}", p.join("::")))
        .collect();
    assert_eq!(
        show,
        [
            "crate::report::grid::Listing",
            "self::inner::Thing",
            "super::ReportData",
            "super::html",
            "super::html::PLOT_W",
            "super::super::geodesy::f",
            "super::svg",
            "super::svg::Plot",
            "super::svg::extent",
        ]
    );
    let graph = |edges: &[(&str, &str)]| {
        let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (a, b) in edges {
            g.entry(a.to_string()).or_default().insert(b.to_string());
            g.entry(b.to_string()).or_default();
        }
        g
    };
    // a → b → c → a is one cycle; d → a and c → e are not part of it; f ↔ g is another.
    let cycles = file_cycles(&graph(&[
        ("a.rs", "b.rs"),
        ("b.rs", "c.rs"),
        ("c.rs", "a.rs"),
        ("d.rs", "a.rs"),
        ("c.rs", "e.rs"),
        ("f.rs", "g.rs"),
        ("g.rs", "f.rs"),
    ]));
    assert_eq!(
        cycles,
        [
            vec!["a.rs", "b.rs", "c.rs", "a.rs"],
            vec!["f.rs", "g.rs", "f.rs"]
        ]
    );
    // A graph that only runs down has none.
    assert!(
        file_cycles(&graph(&[
            ("a.rs", "b.rs"),
            ("b.rs", "c.rs"),
            ("a.rs", "c.rs")
        ]))
        .is_empty()
    );
}
