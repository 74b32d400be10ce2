//! One module per subcommand; `main.rs` only parses arguments and dispatches here.

pub mod adjust;
pub mod bal;
pub mod calibrate;
pub mod decode;
pub mod demo;
pub mod export;
pub mod generate;
pub mod import;
pub mod log;
pub(crate) mod overwrite;
pub mod pick;
pub mod plan;
pub mod postprocess;
pub mod project;
pub mod recover;
pub mod replay;
pub mod simulate;
pub mod status;

/// The adjustment's global test (bundle.md §7.1) in words when it failed, for the terminal: a
/// check-point RMSE that "meets" its target says nothing about whether the residuals fit the σ.
pub(crate) fn global_test_warning(summary: &serde_json::Value) -> Option<String> {
    let t = &summary["chi2_test"];
    if t["passed"].as_bool() != Some(false) {
        return None;
    }
    let num = |k: &str| t[k].as_f64().unwrap_or(f64::NAN);
    let (v, lo, hi) = (num("statistic"), num("lower"), num("upper"));
    let why = if v < lo {
        "the residuals are smaller than the σ predict: the input σ may be pessimistic"
    } else {
        "the residuals are larger than the σ predict: a blunder, a σ too small, or a model error"
    };
    Some(format!(
        "global test failed: vᵀPv = {v:.1} outside [{lo:.1}, {hi:.1}]; {why} (report.txt, \"Global test\")"
    ))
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

    #[test]
    fn a_failed_global_test_is_said_in_words() {
        let summary = |v: f64, passed: bool| serde_json::json!({"chi2_test": {"statistic": v, "lower": 229.1, "upper": 320.7, "passed": passed}});
        assert_eq!(super::global_test_warning(&summary(250.0, true)), None);
        let low = super::global_test_warning(&summary(220.0, false)).expect("low");
        assert!(
            low.starts_with("global test failed: vᵀPv = 220.0 outside [229.1, 320.7]"),
            "{low}"
        );
        assert!(low.contains("pessimistic"), "{low}");
        let high = super::global_test_warning(&summary(400.0, false)).expect("high");
        assert!(high.contains("a blunder"), "{high}");
        assert_eq!(super::global_test_warning(&serde_json::json!({})), None);
    }
}
