//! `packmap export raw SESSION... -o FILE` and `packmap export csv SESSION... -o DIR` (cli.md,
//! postprocess.md §6, recording.md §6.1); `packmap export colmap OUT_DIR --project FILE`.

use std::io::BufWriter;
use std::path::PathBuf;

use anyhow::Context;

use crate::postprocess::export::{export_csv, export_raw};
use crate::record::session::expand_session_paths;

/// Export a session (the receiver byte stream, or one CSV per decoded topic) or an adjusted project
/// (a COLMAP sparse model).
///
/// Examples: `packmap export raw sessions/20260612T081500Z -o stream.gps`; `packmap export colmap
/// survey/colmap --project survey/project.toml`
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    #[command(subcommand)]
    pub(crate) what: ExportKind,
}

#[derive(Debug, clap::Subcommand)]
pub(crate) enum ExportKind {
    /// The receiver byte stream of one or more segments, byte-exact (for RTKLIB `convbin -r nov`).
    ///
    /// Example: `packmap export raw sessions/20260612T081500Z -o stream.gps`
    Raw {
        /// `.mcap` segments or session directories (all segments, `.part` included).
        #[arg(required = true)]
        sessions: Vec<PathBuf>,
        /// The byte stream to write (created or replaced; never one of the inputs).
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// One CSV per decoded topic (`camera_mark.csv`, `gnss_bestpos.csv`, …).
    ///
    /// Example: `packmap export csv session.mcap -o csv/`
    Csv {
        /// `.mcap` segments or session directories (all segments, `.part` included).
        #[arg(required = true)]
        sessions: Vec<PathBuf>,
        /// The directory for the CSV files (created if missing).
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// An adjusted project as a COLMAP sparse text model: cameras.txt (COLMAP's OPENCV or FULL_OPENCV
    /// refitted to the interior orientation; the worst misfit is printed), images.txt (world-to-camera
    /// poses), points3D.txt (every adjusted point and its track), in a local ENU frame whose origin
    /// packmap_origin.json gives; packmap_points.csv names each point. The project is adjusted as
    /// `packmap adjust` adjusts it.
    ///
    /// Example: `packmap export colmap survey/colmap --project survey/project.toml --from
    /// survey/out --images survey/images`, then `colmap image_undistorter --image_path survey/images --input_path
    /// survey/colmap --output_path survey/dense`
    Colmap {
        /// The directory for the model (created if missing).
        output: PathBuf,
        /// The project file (as for `packmap adjust`).
        #[arg(long)]
        project: PathBuf,
        #[command(flatten)]
        exposures: super::adjust::ExposuresSource,
        /// The folder of the photos: each image is named by its file there (`IMG_0001.JPG` for photo
        /// IMG_0001), so COLMAP's `--image_path` finds it. Without it the names are the photo ids.
        #[arg(long, value_name = "DIR")]
        images: Option<PathBuf>,
        /// Replace the model files when they exist (inputs are never replaced).
        #[arg(long)]
        force: bool,
        /// Print one JSON object: images, points, observations, worst_refit_px, cameras, files.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(args: ExportArgs) -> anyhow::Result<()> {
    match args.what {
        ExportKind::Raw { sessions, output } => {
            super::overwrite::refuse_output_over_input(&output, &sessions)?;
            let segments = expand_session_paths(&sessions)?;
            let file = std::fs::File::create(&output)
                .with_context(|| format!("{}: cannot create", output.display()))?;
            let mut out = BufWriter::new(file);
            let (reports, bytes) = match export_raw(&segments, &mut out, &output) {
                Ok(done) => done,
                Err(e) => {
                    // This run created the output; an export that failed leaves no partial stream
                    // behind that RTKLIB would read as a complete one.
                    drop(out);
                    let _ = std::fs::remove_file(&output);
                    return Err(e.into());
                }
            };
            warn_truncated(&reports);
            println!(
                "{bytes} bytes from {} segments → {}",
                reports.len(),
                output.display()
            );
        }
        ExportKind::Csv { sessions, output } => {
            let segments = expand_session_paths(&sessions)?;
            super::overwrite::refuse_output_over_input(&output, &sessions)?;
            let (reports, written) = export_csv(&segments, &output)?;
            warn_truncated(&reports);
            for (path, rows) in &written {
                println!("{rows:>8} rows → {}", path.display());
            }
        }
        ExportKind::Colmap {
            output,
            project,
            exposures,
            images,
            force,
            json,
        } => {
            let exposures = exposures.file(&project)?;
            let (done, warnings) = crate::project::colmap::export_project(
                &project,
                exposures.as_deref(),
                &output,
                images.as_deref(),
                force,
            )?;
            for w in &warnings {
                eprintln!("packmap: warning: {w}");
            }
            if json {
                println!("{}", done.json());
            } else {
                for line in done.lines() {
                    println!("{line}");
                }
                println!("COLMAP model → {}", output.display());
            }
        }
    }
    Ok(())
}

/// A segment whose tail could not be read (a `.part` cut by power loss) is exported up to the cut.
fn warn_truncated(reports: &[crate::record::session::SegmentReport]) {
    for r in reports {
        if let Some(why) = &r.truncated {
            eprintln!(
                "{}: tail truncated ({why}) after {} messages; everything before it exported",
                r.path.display(),
                r.messages
            );
        }
    }
}
