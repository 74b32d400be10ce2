//! The adjustment's tests as verdicts a reader can act on: each with its result, whether it
//! passed, and one line of what it means and what to do. `report.html` shows them beside the numbers;
//! `demo`, `postprocess` and `adjust` print the same lines, one per test.

/// How a verdict is shown: a test that fails because the σ are too large (the precisions are
/// conservative) is a caution, not the alarm of one whose σ are too small.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Tone {
    Good,
    Caution,
    Bad,
}

/// One test of the adjustment, read from `summary.json`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Verdict {
    pub(crate) test: &'static str,
    pub(crate) passed: bool,
    pub(crate) tone: Tone,
    /// The numbers and the outcome, e.g. `vᵀPv = 219.6 outside [229.1, 320.7]: fails low`.
    pub(crate) result: String,
    /// What it means and what to do.
    pub(crate) meaning: &'static str,
}

impl Verdict {
    /// `test: result — meaning`, for a terminal.
    pub(crate) fn line(&self) -> String {
        format!("{}: {} — {}", self.test, self.result, self.meaning)
    }
}

/// The thesis' accuracy target for check points (Ellum 2001, §1.3): 0.2 m horizontal, 0.3 m vertical.
pub(crate) const TARGET_H_M: f64 = 0.2;
pub(crate) const TARGET_V_M: f64 = 0.3;

/// An RMSE further than this above what the σ predict says the model lacks something: with ten-odd
/// check points the RMSE itself scatters by about ±25 %.
const PREDICTED_FACTOR: f64 = 1.5;

fn global_test(s: &serde_json::Value) -> Option<Verdict> {
    let g = &s["chi2_test"];
    let (v, lo, hi) = (
        g["statistic"].as_f64()?,
        g["lower"].as_f64()?,
        g["upper"].as_f64()?,
    );
    let passed = g["passed"].as_bool()?;
    let (outcome, tone, meaning) = if passed {
        (
            "passes",
            Tone::Good,
            "the residuals agree with the σ given for the observations, so the precisions \
             reported are the data's",
        )
    } else if v < lo {
        (
            "fails low: σ conservative",
            Tone::Caution,
            "the residuals are smaller than the σ expect: the σ given for the observations \
             (image.sigma_px, the trajectory's and the compass' σ) may be too large, and the \
             precisions reported are then pessimistic; rerun with smaller σ, or accept",
        )
    } else {
        (
            "fails high",
            Tone::Bad,
            "the residuals are larger than the σ expect: a blunder data snooping did not remove, \
             σ that are too small, or a model error (lever arm, boresight); look at the largest |w| \
             and the rejected observations, re-measure in the picker or loosen the σ",
        )
    };
    let bounds = if passed { "in" } else { "outside" };
    Some(Verdict {
        test: "global test",
        passed,
        tone,
        result: format!("vᵀPv = {v:.1} {bounds} [{lo:.1}, {hi:.1}]: {outcome}"),
        meaning,
    })
}

/// How a check-point RMSE compares with the RMSE the σ predict.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Agreement {
    AsPredicted,
    Smaller,
    Larger,
    Unknown,
}

fn check_rmse(
    s: &serde_json::Value,
    test: &'static str,
    key: &str,
    predicted_key: &str,
    target: f64,
) -> Option<Verdict> {
    let rmse = s[key].as_f64().filter(|v| v.is_finite())?;
    let predicted = s[predicted_key].as_f64().filter(|v| v.is_finite());
    let meets = rmse <= target;
    let agreement = match predicted {
        Some(p) if rmse > PREDICTED_FACTOR * p => Agreement::Larger,
        Some(p) if rmse * PREDICTED_FACTOR < p => Agreement::Smaller,
        Some(_) => Agreement::AsPredicted,
        None => Agreement::Unknown,
    };
    let meaning = match (meets, agreement) {
        (true, Agreement::AsPredicted) => {
            "the check points meet the thesis' target, and their errors are as large as the σ predict"
        }
        (true, Agreement::Unknown) => "the check points meet the thesis' target",
        (true, Agreement::Smaller) => {
            "the check points meet the thesis' target with errors well below what the σ predict: the σ are pessimistic here (with few check points this can be luck)"
        }
        (true, Agreement::Larger) => {
            "the check points meet the thesis' target, but their errors exceed what the σ predict: an error the adjustment does not model (a GNSS offset, a knocked camera) or σ that are too optimistic"
        }
        (false, Agreement::Larger) => {
            "the check points miss the thesis' target and exceed what the σ predict: look for the worst check points in the points table, then for a GNSS offset, a boresight change or a blunder"
        }
        (false, _) => {
            "the check points miss the thesis' target as the σ predicted: the geometry or the sensors cannot do better; add control points, photos or a better trajectory"
        }
    };
    let beyond_prediction = agreement == Agreement::Larger;
    let predicted_text = predicted.map_or_else(String::new, |p| format!(", σ predict {p:.3} m"));
    let passed = meets && !beyond_prediction;
    Some(Verdict {
        test,
        passed,
        tone: if passed { Tone::Good } else { Tone::Bad },
        result: format!(
            "RMSE {rmse:.3} m{predicted_text}: {} the {target} m target",
            if meets { "meets" } else { "misses" }
        ),
        meaning,
    })
}

fn data_snooping(s: &serde_json::Value) -> Option<Verdict> {
    let n = s["rejected_observations"].as_array()?.len();
    Some(if n == 0 {
        Verdict {
            test: "data snooping",
            passed: true,
            tone: Tone::Good,
            result: "no observation rejected".into(),
            meaning: "no blunder was found among the observations",
        }
    } else {
        Verdict {
            test: "data snooping",
            passed: false,
            tone: Tone::Bad,
            result: format!("{n} observation{} rejected", if n == 1 { "" } else { "s" }),
            meaning: "they are listed in report.txt (\"Rejected observations\") and left out of \
                      the coordinates; re-measure them in the picker, or accept",
        }
    })
}

/// Every test the summary has the numbers for, in the report's order.
pub(crate) fn verdicts(summary: &serde_json::Value) -> Vec<Verdict> {
    [
        global_test(summary),
        check_rmse(
            summary,
            "check points, horizontal",
            "horizontal_rmse_m",
            "predicted_horizontal_rmse_m",
            TARGET_H_M,
        ),
        check_rmse(
            summary,
            "check points, vertical",
            "vertical_rmse_m",
            "predicted_vertical_rmse_m",
            TARGET_V_M,
        ),
        data_snooping(summary),
    ]
    .into_iter()
    .flatten()
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(statistic: f64, passed: bool, h: f64) -> serde_json::Value {
        serde_json::json!({
            "chi2_test": {"statistic": statistic, "lower": 229.1, "upper": 320.7, "passed": passed},
            "horizontal_rmse_m": h, "predicted_horizontal_rmse_m": 0.185,
            "vertical_rmse_m": 0.019, "predicted_vertical_rmse_m": 0.113,
            "rejected_observations": [],
        })
    }

    #[test]
    fn each_outcome_has_its_meaning() {
        let v = verdicts(&summary(219.6, false, 0.182));
        assert_eq!(v.len(), 4);
        assert_eq!(
            v[0].result,
            "vᵀPv = 219.6 outside [229.1, 320.7]: fails low: σ conservative"
        );
        assert!(v[0].meaning.contains("too large"));
        assert!(!v[0].passed);
        assert_eq!(v[0].tone, Tone::Caution);
        assert!(v[1].passed && v[1].result.contains("meets the 0.2 m target"));
        assert!(v[2].passed && v[2].meaning.contains("pessimistic"));
        assert!(v[3].passed);
        let high = verdicts(&summary(400.0, false, 0.35));
        assert!(high[0].result.ends_with("fails high"));
        assert_eq!(high[0].tone, Tone::Bad);
        assert!(high[1].result.contains("misses"));
        assert!(high[1].meaning.contains("exceed what the σ predict"));
        let ok = verdicts(&summary(250.0, true, 0.1));
        assert!(ok[0].passed && ok[0].result.contains(" in ["));
        assert_eq!(
            ok[0].line(),
            format!(
                "global test: vᵀPv = 250.0 in [229.1, 320.7]: passes — {}",
                ok[0].meaning
            )
        );
    }

    #[test]
    fn missing_numbers_give_no_verdict() {
        assert!(verdicts(&serde_json::json!({})).is_empty());
        let no_check = serde_json::json!({"horizontal_rmse_m": null, "rejected_observations": [1]});
        let v = verdicts(&no_check);
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].result, "1 observation rejected");
    }
}
