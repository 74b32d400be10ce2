//! `packmap pick --project FILE [--port N]` (cli.md): the image-measurement tool, a local web page
//! on 127.0.0.1 only, with a per-run token in the URL it prints.

use std::net::{Ipv4Addr, SocketAddr};
use std::path::PathBuf;

use anyhow::Context as _;

use crate::pick::server::{self, state::AppState, state::Settings};

/// Measure image points in a browser: serves the point picker on 127.0.0.1 and prints its URL.
///
/// Example: `packmap simulate --images -o /tmp/demo && packmap pick --project /tmp/demo/project.toml`,
/// then open the printed `http://127.0.0.1:PORT/?token=…` URL; Export writes `measurements.csv` for
/// `packmap adjust`. After `packmap adjust --project /tmp/demo/project.toml -o /tmp/demo/adjusted`,
/// `packmap pick --project /tmp/demo/project.toml --adjusted /tmp/demo/adjusted` shows the residuals.
#[derive(Debug, clap::Args)]
pub struct PickArgs {
    /// The project file (TOML, as `packmap adjust` reads it); the database `NAME.pick.sqlite` is kept
    /// beside it.
    #[arg(long)]
    pub(crate) project: PathBuf,
    /// TCP port on 127.0.0.1 (0 = any free port).
    #[arg(long, default_value_t = 8765)]
    pub(crate) port: u16,
    /// The photos: a directory or a list file (default: the project's `[postprocess] images`).
    #[arg(long)]
    pub(crate) images: Option<PathBuf>,
    /// Exterior orientations for epipolar lines and back-projection: `--from DIR` (a `packmap
    /// postprocess -o DIR`) or `--exposures FILE`; default `[inputs] exposures`, else the newest
    /// post-processing output beside the project.
    #[command(flatten)]
    pub(crate) exposures: super::adjust::ExposuresSource,
    /// Adjusted orientations, e.g. `packmap adjust`'s `orientations.csv` (replace the exposures').
    #[arg(long)]
    pub(crate) orientations: Option<PathBuf>,
    /// Object points to back-project, e.g. an adjustment's `points.csv` (default: `[inputs] control`).
    #[arg(long)]
    pub(crate) points: Option<PathBuf>,
    /// An adjustment's output directory (`packmap adjust -o DIR`): the page shows each measurement's
    /// residual and each point's σ from its residuals.csv and points.csv, and back-projects with its
    /// orientations.csv and points.csv (unless --orientations or --points name others). Default:
    /// the newest adjustment of this project beside it (`--no-adjusted` opens none).
    #[arg(long, value_name = "DIR")]
    pub(crate) adjusted: Option<PathBuf>,
    /// Open no adjustment, though one lies beside the project.
    #[arg(long, conflicts_with = "adjusted")]
    pub(crate) no_adjusted: bool,
    /// The database (default: beside the project file).
    #[arg(long)]
    pub(crate) database: Option<PathBuf>,
    /// Smallest σ (px) given to an automatically centred measurement.
    #[arg(long, default_value_t = 0.1)]
    pub(crate) sigma_floor_px: f64,
}

pub fn run(args: PickArgs) -> anyhow::Result<()> {
    if !(args.sigma_floor_px.is_finite() && args.sigma_floor_px > 0.0) {
        anyhow::bail!(
            "--sigma-floor-px {}: expected a positive number of pixels",
            args.sigma_floor_px
        );
    }
    let (exposures, adjusted) = defaults(&args)?;
    let settings = Settings {
        project: args.project.clone(),
        images: args.images,
        exposures,
        orientations: args.orientations,
        points: args.points,
        database: args.database,
        adjusted,
        sigma_floor_px: args.sigma_floor_px,
    };
    let state = AppState::load(&settings)
        .with_context(|| format!("opening project {}", args.project.display()))?;
    let photos = state.photos.len();
    let export_path = state.export_path.clone();
    let oriented = state.orientations.len();
    let addr = SocketAddr::from((Ipv4Addr::LOCALHOST, args.port));
    let database = state.database_path.clone();
    let adjustment = state.adjusted.as_ref().map(|a| a.dir.clone());
    let running = server::spawn_until_interrupted(state, addr).context("starting the picker")?;
    println!(
        "packmap pick: {photos} photos ({oriented} oriented) of {}",
        args.project.display()
    );
    println!("open {}", running.url());
    match &adjustment {
        Some(dir) => println!(
            "residuals and point σ from the adjustment in {}",
            dir.display()
        ),
        None => println!(
            "no adjustment loaded (--adjusted DIR, the -o directory of packmap adjust, shows residuals and σ)"
        ),
    }
    println!(
        "Export in the page writes {}; Stop in the page or Ctrl-C here stops the server (measurements stay in {})",
        export_path.display(),
        database.display()
    );
    use std::io::Write as _;
    let _ = std::io::stdout().flush();
    running.wait().context("serving the picker")?;
    println!(
        "packmap pick: stopped; measurements are in {}",
        database.display()
    );
    Ok(())
}

/// The exposures and adjustment to open: the flags', else the project's exposures, else the newest
/// of each beside the project (said on stdout, with the flag that chooses another).
fn defaults(args: &PickArgs) -> anyhow::Result<(Option<PathBuf>, Option<PathBuf>)> {
    use super::pick_discover::{latest_adjustment, latest_exposures};
    let text = crate::input::read_to_string(&args.project)
        .with_context(|| format!("{}: cannot read", args.project.display()))?;
    let file = crate::project::schema::ProjectFile::parse(&text)
        .with_context(|| format!("{}", args.project.display()))?;
    let dir = args.project.parent().unwrap_or(std::path::Path::new("."));
    let mut exposures = args.exposures.file(&args.project)?;
    let project_has_exposures = file
        .inputs
        .exposures
        .as_ref()
        .is_some_and(|e| dir.join(e).is_file());
    if exposures.is_none()
        && !project_has_exposures
        && let Some(found) = latest_exposures(&args.project)
    {
        println!(
            "exposures from {} ({} beside the project; --from DIR chooses another)",
            found.dir.display(),
            which(found.of, "post-processing outputs")
        );
        exposures = Some(found.dir.join("exposures.csv"));
    }
    let mut adjusted = args.adjusted.clone();
    if adjusted.is_none()
        && !args.no_adjusted
        && let Some(found) = latest_adjustment(&args.project, &file.name(&args.project))
    {
        println!(
            "adjustment from {} ({} beside the project; --adjusted DIR chooses another, --no-adjusted none)",
            found.dir.display(),
            which(found.of, "adjustments")
        );
        adjusted = Some(found.dir);
    }
    Ok((exposures, adjusted))
}

fn which(of: usize, kind: &str) -> String {
    if of == 1 {
        "the only one".into()
    } else {
        format!("the newest of {of} {kind}")
    }
}
