//! `packmap import colmap MODEL_DIR --project FILE -o FILE` (cli.md): a COLMAP sparse model's
//! tracks as tie-point measurements. `packmap import photomodeler EXPORT [--control FILE] -o DIR`: a
//! complete project from a PhotoModeler "Bundle Soln" text export (`import/photomodeler.rs`).

mod photomodeler;

use std::path::PathBuf;

use crate::project::colmap::{ImportRequest, import_tracks};

/// Bring measurements and projects made by other tools into packmap.
///
/// Example: `packmap import colmap sparse/0 --project survey/project.toml --from
/// survey/out -o survey/measurements_colmap.csv`, `packmap import photomodeler
/// export.txt --control ctrlpts.txt -o project/`
#[derive(Debug, clap::Args)]
pub struct ImportArgs {
    #[command(subcommand)]
    pub(crate) what: ImportKind,
}

#[derive(Debug, clap::Subcommand)]
pub(crate) enum ImportKind {
    /// A COLMAP sparse model's tracks (text or binary model) as tie points: writes the project's
    /// measurements followed by one row per observation of a COLMAP point (`source` = colmap, point
    /// ids PREFIX + POINT3D_ID, σ from the model's reprojection error). Point the project's
    /// `[inputs] measurements` at the output to adjust with them; data snooping deals with blunders.
    ///
    /// Example: `packmap import colmap sparse/0 --project survey/project.toml --from
    /// survey/out -o survey/measurements_colmap.csv`
    Colmap {
        /// The model directory (cameras, images and points3D as .bin or .txt; binary first).
        model: PathBuf,
        /// The project whose photos the images are and whose measurements are merged.
        #[arg(long)]
        project: PathBuf,
        #[command(flatten)]
        exposures: super::adjust::ExposuresSource,
        /// The measurements file to write (never one of the inputs).
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
        /// Point ids are this prefix followed by COLMAP's POINT3D_ID.
        #[arg(long, default_value = "colmap_")]
        prefix: String,
        /// σ of the imported image points [px] (default: from the model's mean reprojection error,
        /// at least 0.1 px).
        #[arg(long)]
        sigma_px: Option<f64>,
        /// Leave out images that are no photo of the project (else an error).
        #[arg(long)]
        drop_unknown_images: bool,
        /// Replace the output when it exists (inputs are never replaced).
        #[arg(long)]
        force: bool,
        /// Print one JSON object: form, points, rows, project_rows, short_tracks, repeated,
        /// unknown_images, sigma_px, mean_error_px, output.
        #[arg(long)]
        json: bool,
    },
    /// A complete project from a PhotoModeler "Bundle Soln" text export (DBAT's input): the camera
    /// (converted to packmap's interior orientation), exposures.csv with the export's orientations,
    /// the marks as measurements.csv, control.csv (from the export, or from a DBAT control file with
    /// σ), PhotoModeler's 3-D points for reference, and a project.toml that `packmap adjust` runs.
    ///
    /// Example: `packmap import photomodeler w-op0-with-orient-pmexport.txt --control
    /// ctrlpts-weighted.txt -o sxb`
    Photomodeler(photomodeler::PhotoModelerArgs),
}

pub fn run(args: ImportArgs) -> anyhow::Result<()> {
    let colmap = match args.what {
        ImportKind::Photomodeler(a) => return photomodeler::run(a),
        colmap @ ImportKind::Colmap { .. } => colmap,
    };
    let ImportKind::Colmap {
        model,
        project,
        exposures,
        output,
        prefix,
        sigma_px,
        drop_unknown_images,
        force,
        json,
    } = colmap
    else {
        anyhow::bail!("packmap import: no such import")
    };
    let exposures = exposures.file(&project)?;
    let done = import_tracks(&ImportRequest {
        model_dir: &model,
        project: &project,
        exposures: exposures.as_deref(),
        output: &output,
        prefix: &prefix,
        sigma_px,
        drop_unknown_images,
        force,
    })?;
    for name in &done.unknown_images {
        eprintln!(
            "packmap: warning: {}: image {name:?} is no photo of the project; left out",
            model.display()
        );
    }
    if json {
        let j = serde_json::json!({
            "form": done.form,
            "points": done.points,
            "rows": done.rows,
            "project_rows": done.project_rows,
            "short_tracks": done.short_tracks,
            "repeated": done.repeated,
            "unknown_images": done.unknown_images,
            "sigma_px": done.sigma_px,
            "mean_error_px": done.mean_error_px,
            "output": output.display().to_string(),
        });
        println!("{j}");
        return Ok(());
    }
    println!(
        "{} model: {} points, {} observations at σ = {:.3} px (mean reprojection error {:.3} px); {} points with fewer than 2 photos left out, {} repeated observations left out",
        done.form,
        done.points,
        done.rows,
        done.sigma_px,
        done.mean_error_px,
        done.short_tracks,
        done.repeated
    );
    println!(
        "{} rows of {} and {} COLMAP rows → {}",
        done.project_rows,
        done.measurements.display(),
        done.rows,
        output.display()
    );
    println!(
        "next: set [inputs] measurements = {:?} in {}, then packmap adjust --project {} [--from OUT] -o DIR",
        relative_to_project(&output, &project),
        project.display(),
        project.display()
    );
    Ok(())
}

/// `output` as the project file would name it: relative to the project's folder when inside it, else
/// absolute (paths in a project are relative to it).
fn relative_to_project(output: &std::path::Path, project: &std::path::Path) -> String {
    let dir = project.parent().filter(|d| !d.as_os_str().is_empty());
    let (Ok(out), Ok(dir)) = (
        std::fs::canonicalize(output),
        std::fs::canonicalize(dir.unwrap_or(std::path::Path::new("."))),
    ) else {
        return output.display().to_string();
    };
    out.strip_prefix(&dir)
        .map_or_else(|_| out.display().to_string(), |p| p.display().to_string())
}
