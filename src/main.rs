//! `packmap`: one binary, one subcommand per job (the CLI contract, cli.md). This file only parses and
//! dispatches; each job lives in the library.

use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "packmap",
    version,
    about = "Backpack mobile mapping: log, replay, post-process, adjust",
    after_help = "Examples:\n  packmap demo -o /tmp/demo                      the whole chain on a simulated survey\n  packmap log --port /dev/ttyUSB0 --state-dir /tmp/packmap   record a receiver\n  packmap postprocess --project survey/project.toml -o out   session → coordinates\n\n`packmap COMMAND --help` gives each command's options and an example."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
/// One subcommand per job; each one's help (first line, description, example) is the doc comment of
/// its arguments struct in `cli/`.
enum Command {
    Adjust(packmap::cli::adjust::AdjustArgs),
    Bal(packmap::cli::bal::BalArgs),
    Calibrate(packmap::cli::calibrate::CalibrateArgs),
    Decode(packmap::cli::decode::DecodeArgs),
    Postprocess(packmap::cli::postprocess::PostprocessArgs),
    Log(packmap::cli::log::LogArgs),
    Status(packmap::cli::status::StatusArgs),
    Recover(packmap::cli::recover::RecoverArgs),
    Export(packmap::cli::export::ExportArgs),
    Gnss(packmap::cli::gnss::GnssArgs),
    Import(packmap::cli::import::ImportArgs),
    Replay(packmap::cli::replay::ReplayArgs),
    Simulate(packmap::cli::simulate::SimulateArgs),
    Demo(packmap::cli::demo::DemoArgs),
    Plan(packmap::cli::plan::PlanArgs),
    Measure(packmap::cli::measure::MeasureArgs),
    Pick(packmap::cli::pick::PickArgs),
    #[command(hide = true)]
    GenerateDocs(packmap::cli::generate::GenerateArgs),
    Project(packmap::cli::project::ProjectArgs),
}

fn main() -> ExitCode {
    // args_os: a file name that is not UTF-8 is clap's to refuse, not a panic here.
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let cli = match Cli::try_parse_from(&args) {
        Ok(cli) => cli,
        Err(error) => {
            let words: Vec<String> = args
                .iter()
                .map(|a| a.to_string_lossy().into_owned())
                .collect();
            let hint = packmap::cli::bare_project_hint(&error, &Cli::command(), &words);
            let _ = error.print();
            if let Some(hint) = hint {
                eprintln!("\n{hint}");
            }
            return ExitCode::from(u8::try_from(error.exit_code()).unwrap_or(2));
        }
    };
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
        Command::Gnss(args) => packmap::cli::gnss::run(args),
        Command::Import(args) => packmap::cli::import::run(args),
        Command::Replay(args) => packmap::cli::replay::run(args),
        Command::Simulate(args) => packmap::cli::simulate::run(args),
        Command::Pick(args) => packmap::cli::pick::run(args),
        Command::GenerateDocs(args) => packmap::cli::generate::run(args, Cli::command()),
        Command::Demo(args) => packmap::cli::demo::run(args),
        Command::Plan(args) => packmap::cli::plan::run(args),
        Command::Measure(args) => packmap::cli::measure::run(args),
        Command::Project(args) => packmap::cli::project::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("packmap: {}", packmap::cli::error_line(&err));
            ExitCode::FAILURE
        }
    }
}
