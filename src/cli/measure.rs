//! `packmap measure --project FILE [-o measurements.csv]` (cli.md): automatic image
//! measurement. Detects the targets in every photo, identifies known points through the navigation,
//! matches new ones across photos, verifies everything by an adjustment with data snooping, and writes
//! a `measurements.csv` whose automatic rows say `source = auto`, plus a report beside it.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use super::adjust::ExposuresSource;
use crate::measure::{Options, measure};

/// Measure the photos of a project automatically: targets found, identified and matched with the
/// GPS and compass orientations, verified by the adjustment.
///
/// Earlier measurements in the output file that `packmap measure` did not make are kept (their values
/// bit for bit) and never measured over; the rows of an earlier automatic run are measured again. The
/// automatic rows carry `source = auto`, which `packmap pick` shows as "auto, review".
///
/// Example: `packmap measure --project survey/project.toml --from survey/out`, then
/// `packmap adjust --project survey/project.toml --from survey/out -o survey/adjusted`
#[derive(Debug, clap::Args)]
pub struct MeasureArgs {
    /// The project file: [postprocess] images, [inputs] cameras, control and measurements.
    #[arg(long)]
    pub(crate) project: PathBuf,
    /// The measurements file to write (default: the project's [inputs] measurements). Its report is
    /// written beside it as NAME.report.txt.
    #[arg(short = 'o', long = "output")]
    pub(crate) output: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) exposures: ExposuresSource,
    /// Threads for the detection (default: the cores).
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Smallest σ (px) given to an automatic measurement.
    #[arg(long, default_value_t = 0.1)]
    pub(crate) sigma_floor_px: f64,
    /// The largest target diameter to look for (px).
    #[arg(long, default_value_t = 60.0)]
    pub(crate) max_target_px: f64,
    /// Also write new points seen in two photos only. Their check is weaker (two rays have one
    /// redundant coordinate: two blobs on each other's epipolar line pass it); without this flag they
    /// are listed in the report for a person to look at.
    #[arg(long)]
    pub(crate) two_photo: bool,
    /// Skip the verifying adjustment (the rows are written unverified, and the report says so).
    #[arg(long)]
    pub(crate) no_verify: bool,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub(crate) json: bool,
}

/// The report beside the measurements file: `NAME.report.txt` for `NAME.csv`.
fn report_path(output: &Path) -> PathBuf {
    let stem = output.file_stem().map_or_else(
        || "measurements".into(),
        |s| s.to_string_lossy().into_owned(),
    );
    output.with_file_name(format!("{stem}.report.txt"))
}

/// A hidden working file beside `output`: `.NAME.SUFFIX` (the file written before it is renamed over
/// the output).
fn hidden_beside(output: &Path, suffix: &str) -> PathBuf {
    let name = output.file_name().map_or_else(
        || "measurements".into(),
        |s| s.to_string_lossy().into_owned(),
    );
    output.with_file_name(format!(".{name}.{suffix}"))
}

/// The file `-o` names, or the project's `[inputs] measurements` (else `measurements.csv` beside the
/// project); and the project's measurements file when it names one.
fn output_paths(args: &MeasureArgs) -> anyhow::Result<(PathBuf, Option<PathBuf>)> {
    let project = crate::project::read::Project::load(&args.project)?;
    let output = match (&args.output, &project.measurements) {
        (Some(o), _) => o.clone(),
        (None, Some(m)) => m.clone(),
        (None, None) => project.dir.join("measurements.csv"),
    };
    Ok((output, project.measurements))
}

pub fn run(args: MeasureArgs) -> anyhow::Result<()> {
    if !(args.sigma_floor_px.is_finite() && (1e-6..=1000.0).contains(&args.sigma_floor_px)) {
        bail!(
            "--sigma-floor-px {}: expected 1e-6 … 1000 px",
            args.sigma_floor_px
        );
    }
    if !(args.max_target_px.is_finite() && (8.0..=1000.0).contains(&args.max_target_px)) {
        bail!(
            "--max-target-px {}: expected 8 … 1000 px",
            args.max_target_px
        );
    }
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let threads = match args.threads {
        Some(0) => bail!("--threads 0: expected at least 1"),
        Some(n) => n.min(cores),
        None => cores,
    };
    let exposures = args.exposures.file(&args.project)?;
    let (output, own) = output_paths(&args)?;
    let report = report_path(&output);
    // Every file the project names (and the exposures given) must survive, but for the project's
    // measurements file, which is rewritten with every row it had that measure did not make.
    let own = own.filter(|m| m.exists());
    let mut inputs = super::overwrite::project_inputs(&args.project);
    inputs.extend(exposures.clone());
    inputs.retain(|p| {
        own.as_ref()
            .is_none_or(|m| !super::overwrite::same_file(p, m))
    });
    super::overwrite::refuse_output_over_input(&output, &inputs)?;
    super::overwrite::refuse_output_over_input(&report, &inputs)?;
    // Earlier rows are kept from the project's measurements file only: another existing file would
    // lose its rows.
    if output.exists()
        && own
            .as_ref()
            .is_none_or(|m| !super::overwrite::same_file(&output, m))
    {
        bail!(
            "{}: exists and is not the project's measurements file{}; measure keeps the earlier rows of that file only, so writing here would drop this file's rows. Give a new file, or point [inputs] measurements at it",
            output.display(),
            own.as_ref()
                .map(|m| format!(" ({})", m.display()))
                .unwrap_or_default()
        );
    }
    let opt = Options {
        sigma_floor_px: args.sigma_floor_px,
        threads,
        verify: !args.no_verify,
        ..Options::default()
    }
    .with_max_target_px(args.max_target_px)
    .with_two_photo_points(args.two_photo);
    let outcome = measure(&args.project, exposures.as_deref(), &output, &opt)?;
    let text = crate::project::measurements_csv::format(&outcome.rows, outcome.image_sigma_px);
    // Written beside the target and renamed over it, so that a crash never leaves half a file.
    let tmp = hidden_beside(&output, "part");
    std::fs::write(&tmp, text).with_context(|| format!("{}: cannot write", tmp.display()))?;
    std::fs::rename(&tmp, &output).with_context(|| {
        format!(
            "{}: cannot replace with {}",
            output.display(),
            tmp.display()
        )
    })?;
    std::fs::write(&report, &outcome.report)
        .with_context(|| format!("{}: cannot write", report.display()))?;
    let s = &outcome.summary;
    if args.json {
        println!("{}", serde_json::to_string(s)?);
    } else {
        println!(
            "{} photos, {} detections: {} known points ({} measurements), {} new points ({} in two photos only), {} rejected by the adjustment",
            s.photos,
            s.detections,
            s.known_points,
            s.known_measurements,
            s.new_points,
            s.weak_points,
            s.rejected.len()
        );
        println!(
            "{} automatic measurements and {} earlier rows → {}",
            s.auto_measurements,
            s.earlier_rows,
            output.display()
        );
        println!("report → {}", report.display());
        println!(
            "review them with: packmap pick --project {}",
            args.project.display()
        );
    }
    Ok(())
}
