//! What `packmap pick --project FILE` opens when no flag names it: the newest post-processing and
//! adjustment of this project in the folders beside it, so that a crew that ran `postprocess -o
//! out` and `adjust -o adjusted` sees orientations and residuals without knowing the flags.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// An output folder found beside the project, and how many of its kind there were.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Found {
    pub(crate) dir: PathBuf,
    pub(crate) of: usize,
}

/// Folders beside the project (its own folder's subfolders) that hold `file`, newest first by that
/// file's modification time; `accept` filters on the folder.
fn candidates(project: &Path, file: &str, accept: &dyn Fn(&Path) -> bool) -> Vec<PathBuf> {
    let dir = match project.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<(SystemTime, PathBuf)> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir() && p.join(file).is_file() && accept(p))
        .filter_map(|p| {
            let t = std::fs::metadata(p.join(file)).ok()?.modified().ok()?;
            Some((t, p))
        })
        .collect();
    found.sort_by(|a, b| b.cmp(a));
    found.into_iter().map(|(_, p)| p).collect()
}

fn newest(all: Vec<PathBuf>) -> Option<Found> {
    let of = all.len();
    all.into_iter().next().map(|dir| Found { dir, of })
}

/// The newest adjustment of the project named `name`: a folder with `orientations.csv` and a
/// `summary.json` whose `project` is this one (another project's adjustment in a shared folder is
/// not taken).
pub(crate) fn latest_adjustment(project: &Path, name: &str) -> Option<Found> {
    let ours = |dir: &Path| {
        crate::input::read_to_string(dir.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .is_some_and(|s| s["project"] == name && dir.join("orientations.csv").is_file())
    };
    newest(candidates(project, "summary.json", &ours))
}

/// The newest post-processing output beside the project: a folder with `exposures.csv`.
pub(crate) fn latest_exposures(project: &Path) -> Option<Found> {
    newest(candidates(project, "exposures.csv", &|_| true))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_newest_adjustment_of_this_project_is_found() {
        let tmp = tempfile::tempdir().expect("tmp");
        let project = tmp.path().join("project.toml");
        std::fs::write(&project, "").expect("project");
        for (dir, name) in [("old", "demo"), ("other", "another"), ("new", "demo")] {
            let d = tmp.path().join(dir);
            std::fs::create_dir(&d).expect("dir");
            std::fs::write(d.join("orientations.csv"), "").expect("orientations");
            std::fs::write(
                d.join("summary.json"),
                format!("{{\"project\":\"{name}\"}}"),
            )
            .expect("summary");
            // Modification times one second apart, in the order written.
            let t = SystemTime::UNIX_EPOCH
                + std::time::Duration::from_secs(match dir {
                    "old" => 1_000,
                    "other" => 3_000,
                    _ => 2_000,
                });
            std::fs::File::options()
                .write(true)
                .open(d.join("summary.json"))
                .and_then(|f| f.set_modified(t))
                .expect("mtime");
        }
        let found = latest_adjustment(&project, "demo").expect("found");
        assert_eq!(found.dir, tmp.path().join("new"));
        assert_eq!(found.of, 2);
        assert_eq!(latest_adjustment(&project, "none"), None);
        assert_eq!(latest_exposures(&project), None);
    }
}
