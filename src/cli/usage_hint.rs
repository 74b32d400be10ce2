//! A hint after clap's refusal of a bare project path: `packmap postprocess survey/project.toml`
//! is what a user types first, and "unexpected argument" alone does not say that every command
//! takes its project as `--project FILE`.

use clap::error::{ContextKind, ContextValue, ErrorKind};

/// "Did you mean `--project`?" when clap refused a positional argument and the command it was
/// given to takes `--project`.
pub fn bare_project_hint(
    error: &clap::Error,
    root: &clap::Command,
    args: &[String],
) -> Option<String> {
    if error.kind() != ErrorKind::UnknownArgument {
        return None;
    }
    let Some(ContextValue::String(value)) = error.get(ContextKind::InvalidArg) else {
        return None;
    };
    if value.starts_with('-') {
        return None;
    }
    let mut command = root;
    let mut path = Vec::new();
    for a in args.iter().skip(1) {
        match command.find_subcommand(a) {
            Some(sub) => {
                command = sub;
                path.push(a.as_str());
            }
            None => break,
        }
    }
    let takes_project = command
        .get_arguments()
        .any(|a| a.get_long() == Some("project"));
    (takes_project && !path.is_empty()).then(|| {
        format!(
            "Did you mean `--project`? The project file is named with it: packmap {} --project {value}",
            path.join(" ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{Arg, Command};

    fn cli() -> Command {
        Command::new("packmap")
            .subcommand(Command::new("postprocess").arg(Arg::new("project").long("project")))
            .subcommand(Command::new("simulate").arg(Arg::new("output").long("output")))
    }

    fn hint(args: &[&str]) -> Option<String> {
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        let error = cli().try_get_matches_from(&args).expect_err("refused");
        bare_project_hint(&error, &cli(), &args)
    }

    #[test]
    fn a_bare_project_path_gets_the_flag_named() {
        assert_eq!(
            hint(&["packmap", "postprocess", "survey/project.toml"]).as_deref(),
            Some(
                "Did you mean `--project`? The project file is named with it: packmap postprocess --project survey/project.toml"
            )
        );
        // A command without --project, and an unknown flag, get no such hint.
        assert_eq!(hint(&["packmap", "simulate", "x.toml"]), None);
        assert_eq!(hint(&["packmap", "postprocess", "--projcet", "x"]), None);
    }
}
