//! An output path that names one of the command's inputs is refused before anything is written
//! (`packmap replay stream.gps -o stream.gps` would replace the capture with an MCAP file).

use std::path::Path;

pub(crate) use crate::input::same_file;

/// A project file and every file or folder it names (`ProjectFile::named_files`): the inputs no
/// command may write over. A project that does not parse still protects itself.
pub(crate) fn project_inputs(project: &Path) -> Vec<std::path::PathBuf> {
    let mut inputs = vec![project.to_path_buf()];
    let dir = project.parent().unwrap_or(Path::new("."));
    if let Ok(text) = crate::input::read_to_string(project)
        && let Ok(pf) = crate::project::schema::ProjectFile::parse(&text)
    {
        inputs.extend(pf.named_files(dir));
    }
    inputs
}

/// Err when `output` is the same file as one of `inputs`, or as a file directly inside an input
/// directory (a segment of an input session).
pub(crate) fn refuse_output_over_input<P: AsRef<Path>>(
    output: &Path,
    inputs: impl IntoIterator<Item = P>,
) -> anyhow::Result<()> {
    if !output.exists() {
        return Ok(());
    }
    for input in inputs {
        let input = input.as_ref();
        if same_file(input, output) {
            anyhow::bail!(
                "{}: the output is the input {}; writing it would destroy the input. Give -o another path",
                output.display(),
                input.display()
            );
        }
        // A session directory's segments are inputs too.
        if input.is_dir()
            && let Ok(entries) = std::fs::read_dir(input)
        {
            for entry in entries.flatten() {
                if same_file(&entry.path(), output) {
                    anyhow::bail!(
                        "{}: the output is {}, a segment of the input session {}; writing it would \
                         destroy the input. Give -o another path",
                        output.display(),
                        entry.path().display(),
                        input.display()
                    );
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_file_by_any_name_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("stream.gps");
        std::fs::write(&a, b"capture").unwrap();
        let link = dir.path().join("link.gps");
        std::fs::hard_link(&a, &link).unwrap();
        let other = dir.path().join("out.mcap");
        assert!(refuse_output_over_input(&other, [&a]).is_ok());
        let e = refuse_output_over_input(&a, [&a]).unwrap_err().to_string();
        assert!(e.contains("the output is the input"), "{e}");
        assert!(refuse_output_over_input(&link, [&a]).is_err());
        let dotted = dir.path().join(".").join("stream.gps");
        assert!(refuse_output_over_input(&dotted, [&a]).is_err());
        let seg = dir.path().join("0001.mcap");
        std::fs::write(&seg, b"x").unwrap();
        let e = refuse_output_over_input(&seg, [dir.path()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("a segment of the input session"), "{e}");
        // The bytes are still there.
        assert_eq!(std::fs::read(&a).unwrap(), b"capture");
    }
}
