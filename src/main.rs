//! `packmap`: one binary, one subcommand per job (see the CLI contract). This file only parses and
//! dispatches; each job lives in the library.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "packmap",
    version,
    about = "Backpack mobile mapping: log, replay, post-process, adjust"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The bundle adjustment alone, from an exposures file.
    Adjust(packmap::cli::adjust::AdjustArgs),
    /// Solve a Bundle Adjustment in the Large problem; print costs, iterations, time.
    Bal(packmap::cli::bal::BalArgs),
    /// Calibrations: accelerometers (six-position), boresight and lever arm, camera.
    Calibrate(packmap::cli::calibrate::CalibrateArgs),
    /// Decode a raw receiver byte stream; summary per message; `--records` prints NDJSON.
    Decode(packmap::cli::decode::DecodeArgs),
    /// Session(s) + trajectory + images → exposures.csv (and the adjustment's outputs).
    Postprocess(packmap::cli::postprocess::PostprocessArgs),
    /// The recording daemon in the foreground (what systemd runs).
    Log(packmap::cli::log::LogArgs),
    /// The running (or last) session: receiver, fix, marks, compass rate, bytes, errors, file.
    Status(packmap::cli::status::StatusArgs),
    /// Turn unfinished `*.mcap.part` segments into valid `.mcap` files.
    Recover(packmap::cli::recover::RecoverArgs),
    /// Export a session: the receiver byte stream (`raw`) or one CSV per topic (`csv`).
    Export(packmap::cli::export::ExportArgs),
    /// A recorded byte stream → MCAP through the daemon's own decode path.
    Replay(packmap::cli::replay::ReplayArgs),
    /// A simulated survey written to files, or a fake receiver on a pseudo-terminal (`--serve`).
    Simulate(packmap::cli::simulate::SimulateArgs),
    /// The whole chain on the embedded demo scenario: fake receiver → daemon → post-process → report.
    Demo(packmap::cli::demo::DemoArgs),
    /// Pre-analysis: the check-point σ a planned survey will have, from geometry and sensor σ alone.
    Plan(packmap::cli::plan::PlanArgs),
    /// Measure image points in a browser (a local point picker on 127.0.0.1).
    Pick(packmap::cli::pick::PickArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<()> = match cli.command {
        Command::Adjust(args) => packmap::cli::adjust::run(args),
        Command::Bal(args) => packmap::cli::bal::run(args),
        Command::Calibrate(args) => packmap::cli::calibrate::run(args),
        Command::Decode(args) => packmap::cli::decode::run(args),
        Command::Postprocess(args) => packmap::cli::postprocess::run(args),
        Command::Log(args) => packmap::cli::log::run(args),
        Command::Status(args) => packmap::cli::status::run(args),
        Command::Recover(args) => packmap::cli::recover::run(args),
        Command::Export(args) => packmap::cli::export::run(args),
        Command::Replay(args) => packmap::cli::replay::run(args),
        Command::Simulate(args) => packmap::cli::simulate::run(args),
        Command::Pick(args) => packmap::cli::pick::run(args),
        Command::Demo(args) => packmap::cli::demo::run(args),
        Command::Plan(args) => packmap::cli::plan::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("packmap: {}", packmap::cli::error_line(&err));
            ExitCode::FAILURE
        }
    }
}
