//! `packmap simulate [--scenario FILE] -o DIR` and `packmap simulate --serve …` (cli.md): a simulated
//! survey written to files, or a fake NovAtel receiver on a pseudo-terminal (recording.md §5).

use std::path::PathBuf;

use anyhow::{Context, bail};

use crate::sim::scenario::Scenario;

/// Simulate a survey: write its files, or serve it as a fake receiver on a pseudo-terminal.
///
/// Examples: `packmap simulate -o /tmp/s` (the embedded demo scenario);
/// `packmap simulate --serve --link /tmp/novatel --speed 10 --tee /tmp/sent.gps`
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Scenario TOML (default: the embedded `demo`, config/scenarios/demo.toml).
    #[arg(long)]
    pub(crate) scenario: Option<PathBuf>,
    /// Output directory (file mode).
    #[arg(short = 'o', long = "output", required_unless_present = "serve")]
    pub(crate) output: Option<PathBuf>,
    /// Act as a receiver on a pseudo-terminal instead of writing files.
    #[arg(long)]
    pub(crate) serve: bool,
    /// With --serve: create a symlink to the pseudo-terminal's slave here (else its path is printed).
    #[arg(long, requires = "serve")]
    pub(crate) link: Option<PathBuf>,
    /// With --serve: time factor (2 = twice real time).
    #[arg(long, default_value_t = 1.0, requires = "serve")]
    pub(crate) speed: f64,
    /// With --serve: write every byte sent to this file.
    #[arg(long, requires = "serve")]
    pub(crate) tee: Option<PathBuf>,
    /// With --serve: NDJSON `{"offset":…,"mono_ns":…}` per write (offset into the tee, CLOCK_MONOTONIC).
    #[arg(long, requires = "serve")]
    pub(crate) tee_times: Option<PathBuf>,
    /// With --serve: send this byte file (a capture) at the line rate instead of the scenario's logs.
    #[arg(long, requires = "serve")]
    pub(crate) stream: Option<PathBuf>,
    /// With --serve: the receiver's baud rate (default: the scenario's `receiver.baud`); a client at
    /// another rate gets noise and is not answered.
    #[arg(long, requires = "serve")]
    pub(crate) baud: Option<u32>,
    /// With --serve: misbehave (repeatable): `error-on=PAT`, `silent`, `drop-after=S`,
    /// `reappear-after=S`, `pause=S+D`, `stall-after=S`, `corrupt=RATE`.
    #[arg(long = "fault", requires = "serve")]
    pub(crate) faults: Vec<String>,
    /// With --serve: close the line and exit this many seconds after the scenario is sent (else the
    /// line idles until SIGTERM or Ctrl-C).
    #[arg(long, requires = "serve", value_name = "SECONDS")]
    pub(crate) exit_after_end: Option<f64>,
    /// File mode: replace the files of a folder that is not empty (an earlier simulation); without
    /// it such a folder is refused, as it may hold files a project points to.
    #[arg(long, conflicts_with = "serve")]
    pub(crate) force: bool,
    /// File mode: also render the photos (circular targets; blur, noise, uneven exposure) as
    /// DIR/images/PHOTO.png, with their exact target centres in DIR/images/targets.csv.
    #[arg(long, conflicts_with = "serve")]
    pub(crate) images: bool,
    /// With --images: draw dark discs on light cards (printed targets) instead of light discs on dark
    /// cards.
    #[arg(long, requires = "images")]
    pub(crate) dark_targets: bool,
    /// With --images: the σ of the photos' blur (px).
    #[arg(long, requires = "images", default_value_t = 0.8)]
    pub(crate) blur_px: f64,
    /// With --images: the σ of the photos' noise (share of full scale).
    #[arg(long, requires = "images", default_value_t = 0.015)]
    pub(crate) noise: f64,
    /// With --images: light blobs that are no target (a lamp, a reflection), placed anew in every
    /// photo.
    #[arg(long, requires = "images", default_value_t = 0)]
    pub(crate) distractors: usize,
    /// With --images: poles in front of the facade per photo, hiding part of what is behind them
    /// (the targets they hide in part are listed in DIR/images/occluded.csv).
    #[arg(long, requires = "images", default_value_t = 0)]
    pub(crate) occluders: usize,
    /// With --images: the seed of the photos' noise and clutter (default: the scenario's seed).
    #[arg(long, requires = "images")]
    pub(crate) image_seed: Option<u64>,
}

pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    let scenario = match &args.scenario {
        Some(path) => Scenario::load(path)?,
        None => Scenario::demo()?,
    };
    if args.serve {
        if !(args.speed.is_finite() && args.speed > 0.0) {
            bail!("--speed {}: expected a positive number", args.speed);
        }
        let faults = crate::sim::serve::Faults::parse(&args.faults)?;
        if let Some(s) = args.exit_after_end
            && !(s.is_finite() && (0.0..=86_400.0).contains(&s))
        {
            bail!("--exit-after-end {s}: expected 0 … 86400 seconds");
        }
        let options = crate::sim::serve::ServeOptions {
            link: args.link.clone(),
            speed: args.speed,
            tee: args.tee.clone(),
            tee_times: args.tee_times.clone(),
            stream: match &args.stream {
                Some(path) => Some(
                    crate::input::read(path)
                        .with_context(|| format!("{}: cannot read", path.display()))?,
                ),
                None => None,
            },
            baud: args.baud,
            faults,
            exit_after_end: args.exit_after_end,
        };
        crate::sim::serve::serve(&scenario, &options)?;
        return Ok(());
    }
    let Some(dir) = args.output else {
        bail!("simulate: -o DIR is required without --serve");
    };
    refuse_non_empty(&dir, args.force)?;
    let done = crate::sim::output::simulate_to_dir(&scenario, &dir).with_context(|| {
        format!(
            "simulating scenario {:?} into {}",
            scenario.scenario.name,
            dir.display()
        )
    })?;
    println!(
        "scenario {:?} (seed {}): {} exposures, {} points, {} image measurements, {} compass records; \
         stream.gps {} bytes; session.mcap {} messages → {}",
        scenario.scenario.name,
        scenario.scenario.seed,
        done.survey.exposures.len(),
        done.survey.points.len(),
        done.survey.measurements.len(),
        done.survey.compass.len(),
        done.stream_bytes,
        done.replay.by_topic.values().sum::<u64>(),
        dir.display()
    );
    if args.images {
        if !(args.blur_px.is_finite() && (0.0..=20.0).contains(&args.blur_px)) {
            bail!("--blur-px {}: expected 0 … 20 px", args.blur_px);
        }
        if !(args.noise.is_finite() && (0.0..=0.5).contains(&args.noise)) {
            bail!("--noise {}: expected 0 … 0.5 of full scale", args.noise);
        }
        if args.distractors > 1000 || args.occluders > 100 {
            bail!(
                "--distractors {} / --occluders {}: expected at most 1000 and 100 per photo",
                args.distractors,
                args.occluders
            );
        }
        let images = dir.join("images");
        let n = crate::sim::render::write_photos(
            &done.survey,
            &images,
            crate::sim::render::TARGET_DIAMETER_M,
            &crate::sim::render::Degradation {
                polarity: if args.dark_targets {
                    crate::imaging::centring::Polarity::Dark
                } else {
                    crate::imaging::centring::Polarity::Light
                },
                blur_px: args.blur_px,
                noise: args.noise,
                seed: args.image_seed.unwrap_or(scenario.scenario.seed),
                clutter: crate::sim::render::Clutter {
                    distractors: args.distractors,
                    occluders: args.occluders,
                },
                ..crate::sim::render::Degradation::default()
            },
        )?;
        println!("rendered {n} photos → {}", images.display());
    }
    Ok(())
}

/// An earlier simulation's folder holds files a project may point to (its trajectory, photos,
/// measurements): replacing them takes `--force`.
fn refuse_non_empty(dir: &std::path::Path, force: bool) -> anyhow::Result<()> {
    if force {
        return Ok(());
    }
    let meta = match std::fs::symlink_metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => bail!("{}: {e}", dir.display()),
    };
    if !meta.is_dir() {
        bail!("-o {}: exists and is not a folder", dir.display());
    }
    let mut entries = std::fs::read_dir(dir).with_context(|| format!("{}", dir.display()))?;
    if let Some(first) = entries.next() {
        let first = first.with_context(|| format!("{}", dir.display()))?;
        bail!(
            "-o {}: not empty (it holds {}, …); simulate does not write over it without --force, \
             as a project may point to its files",
            dir.display(),
            first.file_name().to_string_lossy()
        );
    }
    Ok(())
}
