//! One module per subcommand; `main.rs` only parses arguments and dispatches here.

pub mod adjust;
pub mod bal;
pub mod calibrate;
mod calibrate_convert;
mod calibrate_report;
pub mod decode;
pub mod demo;
pub mod export;
pub mod generate;
pub mod gnss;
pub mod import;
pub mod log;
pub mod measure;
pub(crate) mod overwrite;
pub mod pick;
mod pick_discover;
pub mod plan;
pub mod postprocess;
pub mod project;
pub mod recover;
pub mod replay;
pub mod simulate;
pub mod status;
mod usage_hint;
pub use usage_hint::bare_project_hint;

/// The adjustment's tests as one line each: what `report.html` shows beside them, so a
/// check-point RMSE that "meets" its target is never read without the global test.
pub(crate) fn print_verdicts(summary: &serde_json::Value) {
    for v in crate::report::verdicts::verdicts(summary) {
        println!("{}", v.line());
    }
}

/// The error as one line: its message, then each cause whose text the line does not already hold
/// (many messages carry their I/O error in the text; `{:#}` would print it twice).
pub fn error_line(err: &anyhow::Error) -> String {
    let mut line = err.to_string();
    for cause in err.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_cause_already_in_the_message_is_not_repeated() {
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        let text = io.to_string();
        let err = anyhow::Error::new(io).context(format!("exposures.csv: {text}"));
        assert_eq!(super::error_line(&err), format!("exposures.csv: {text}"));
        let err = anyhow::anyhow!("inner").context("outer");
        assert_eq!(super::error_line(&err), "outer: inner");
    }
}
