//! `packmap import photomodeler EXPORT [--control FILE] -o DIR` (cli.md): reads the export (and the
//! control file), converts PhotoModeler's camera with `calibrate::photomodeler::to_packmap`, and has
//! `project::photomodeler` write and check the project.

use std::path::PathBuf;

use crate::calibrate::photomodeler::{PhotoModeler, to_packmap};
use crate::project::photomodeler::{
    FILES, ImportRequest, image_size_from_files, read_control_file, read_export, write_project,
};

#[derive(Debug, clap::Args)]
pub(crate) struct PhotoModelerArgs {
    /// The PhotoModeler "Bundle Soln" text export.
    export: PathBuf,
    /// A DBAT control point file (`ID, NAME, X, Y, Z[, SX, SY, SZ]`, m; five fields: fixed). The
    /// project is then in its frame; without it, the export's control block is the control.
    #[arg(long)]
    control: Option<PathBuf>,
    /// The image size when the export's header has none (else read from the image files).
    #[arg(long, value_name = "W,H", value_parser = image_size)]
    image_size: Option<(u32, u32)>,
    /// Where the image files are, when the export's header gives no image size.
    #[arg(long, value_name = "DIR")]
    images: Option<PathBuf>,
    /// Leave the photos' positions and rotations blank: `packmap adjust` initialises them from the
    /// control points (DLT, or the planar homography for nearly planar control).
    #[arg(long)]
    no_orientation: bool,
    /// The project directory to write (new or empty).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Write into an existing non-empty directory, replacing the project's files there (the export
    /// and the control file are never replaced).
    #[arg(long)]
    force: bool,
    /// Print one JSON object: project, photos, oriented_photos, marks, control_points,
    /// fixed_control_points, tie_points, image_size, image_size_from, pixel_mm, sigma_px,
    /// camera_worst_px, offset_m, offset_spread_m, drops, warnings.
    #[arg(long)]
    json: bool,
}

fn image_size(text: &str) -> Result<(u32, u32), String> {
    use crate::project::photomodeler::export::{
        MAX_IMAGE_SIDE_PX as MAX, MIN_IMAGE_SIDE_PX as MIN,
    };
    let side = |t: &str| {
        t.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (MIN..=MAX).contains(v))
    };
    match text.split_once(',') {
        Some((w, h)) => match (side(w), side(h)) {
            (Some(w), Some(h)) => Ok((w, h)),
            _ => Err(format!("{text:?}: expected W,H in px, each {MIN} … {MAX}")),
        },
        None => Err(format!("{text:?}: expected W,H in px, each {MIN} … {MAX}")),
    }
}

pub(crate) fn run(a: PhotoModelerArgs) -> anyhow::Result<()> {
    let inputs: Vec<&PathBuf> = std::iter::once(&a.export).chain(&a.control).collect();
    for name in FILES {
        super::super::overwrite::refuse_output_over_input(&a.output.join(name), &inputs)?;
    }
    let export = read_export(&a.export)?;
    let control = match &a.control {
        Some(p) => Some((p.as_path(), read_control_file(p)?)),
        None => None,
    };
    let (size, from) = match (a.image_size, export.image_size) {
        (Some(s), _) => (s, "--image-size"),
        (None, Some(s)) => (s, "the export's header"),
        (None, None) => (
            image_size_from_files(&export, &a.export, a.images.as_deref())?,
            "the image files",
        ),
    };
    let c = export.camera;
    let pm = PhotoModeler {
        width_px: size.0,
        height_px: size.1,
        focal_mm: c[0],
        xp_mm: c[1],
        yp_mm: c[2],
        fw_mm: c[3],
        fh_mm: c[4],
        k1: c[5],
        k2: c[6],
        k3: c[7],
        p1: c[8],
        p2: c[9],
    };
    let converted = to_packmap(&pm)
        .map_err(|e| anyhow::anyhow!("{}: line 4 (the default camera): {e}", a.export.display()))?;
    let pixel_mm = pm.fw_mm / f64::from(size.0);
    let done = write_project(&ImportRequest {
        export_path: &a.export,
        export: &export,
        control: control.as_ref().map(|(p, c)| (*p, c.as_slice())),
        interior: &converted.result,
        image_size: size,
        pixel_mm,
        out_dir: &a.output,
        force: a.force,
        without_orientation: a.no_orientation,
    })?;
    let mut warnings = done.warnings.clone();
    if converted.worst_px > 0.01 {
        warnings.push(format!(
            "the camera conversion reproduces PhotoModeler's model to {:.3} px at worst (rms {:.3} px): an aspect before the distortion is only approximated",
            converted.worst_px, converted.rms_px
        ));
    }
    if a.json {
        let j = serde_json::json!({
            "project": done.project.display().to_string(),
            "photos": done.photos,
            "oriented_photos": done.oriented_photos,
            "marks": done.marks,
            "control_points": done.control_points,
            "fixed_control_points": done.fixed_control_points,
            "tie_points": done.tie_points,
            "image_size": [size.0, size.1],
            "image_size_from": from,
            "pixel_mm": pixel_mm,
            "sigma_px": done.sigma_px,
            "camera_worst_px": converted.worst_px,
            "offset_m": done.offset_m,
            "offset_spread_m": done.offset_spread_m,
            "drops": done.drops,
            "warnings": warnings,
        });
        println!("{j}");
        return Ok(());
    }
    for w in &warnings {
        eprintln!("packmap: warning: {w}");
    }
    println!(
        "{}: {} photos ({} with the export's orientation), {} marks at σ = {} px, {} control points ({} fixed), {} tie points",
        a.export.display(),
        done.photos,
        done.oriented_photos,
        done.marks,
        done.sigma_px,
        done.control_points,
        done.fixed_control_points,
        done.tie_points
    );
    println!(
        "camera: {} × {} px from {from}, pixel {:.6} mm, c = {:.3} px (conversion worst {:.2e} px)",
        size.0, size.1, pixel_mm, converted.result.values[0], converted.worst_px
    );
    if let Some(o) = done.offset_m {
        println!(
            "frame: the control file's = the export's + ({:.4}, {:.4}, {:.4}) m",
            -o[0], -o[1], -o[2]
        );
    }
    for d in &done.drops {
        println!("adjust will drop {d}");
    }
    println!("wrote {}", a.output.display());
    println!(
        "next: packmap adjust --project {} -o ADJUSTED",
        done.project.display()
    );
    Ok(())
}
