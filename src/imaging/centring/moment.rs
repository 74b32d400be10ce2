//! The moment-preserving edge detector of Tabatabai & Mitchell (1984, "Edge location to subpixel
//! values in digital imagery", IEEE PAMI 6(2)), in its one-dimensional form: the ideal step with levels
//! h1 < h2 whose first three sample moments equal those of the profile puts the edge where the step's
//! share p2 of the high level ends. It needs no derivative, so it is far less noise-sensitive than a
//! gradient maximum. It is exact for a step between samples; a mixed sample at the edge moves the
//! estimate by a fraction of one sample, which is why the centring samples its profiles at ¼ px.

/// A located step edge on a profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepEdge {
    /// Distance of the edge from the start of the profile, in samples (0 = the first sample's lower
    /// boundary, n = the last one's upper boundary).
    pub(crate) position: f64,
    /// The low and high levels of the moment-preserving step.
    pub(crate) low: f64,
    pub(crate) high: f64,
}

/// The edge of a profile that starts on the bright side (high level first). `None` when the profile
/// has no contrast or the edge sits at one end.
pub(crate) fn bright_to_dark(samples: &[f64]) -> Option<StepEdge> {
    let n = samples.len();
    if n < 4 {
        return None;
    }
    let nf = n as f64;
    let m1 = samples.iter().sum::<f64>() / nf;
    let m2 = samples.iter().map(|f| f * f).sum::<f64>() / nf;
    let m3 = samples.iter().map(|f| f * f * f).sum::<f64>() / nf;
    let var = m2 - m1 * m1;
    if var.is_nan() || var <= 1e-12 {
        return None;
    }
    let sigma = var.sqrt();
    // Tabatabai & Mitchell (1984), eqs. 9–12: skewness, the share p1 of the low level, the levels.
    let s = (m3 + 2.0 * m1 * m1 * m1 - 3.0 * m1 * m2) / (sigma * sigma * sigma);
    let p1 = 0.5 * (1.0 + s / (4.0 + s * s).sqrt());
    let p2 = 1.0 - p1;
    if !(p1 > 0.0 && p2 > 0.0) {
        return None;
    }
    let low = m1 - sigma * (p2 / p1).sqrt();
    let high = m1 + sigma * (p1 / p2).sqrt();
    // The high level comes first, so the edge lies after p2·n samples.
    Some(StepEdge {
        position: p2 * nf,
        low,
        high,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_an_ideal_step_close_with_a_mixed_sample() {
        let mut p = vec![0.9; 5];
        p.extend(vec![0.1; 7]);
        let e = bright_to_dark(&p).expect("edge");
        assert!((e.position - 5.0).abs() < 1e-9, "{e:?}");
        assert!((e.low - 0.1).abs() < 1e-9 && (e.high - 0.9).abs() < 1e-9);
        // 5 bright samples, one 30 % bright, 6 dark: the edge is at 5.3, found to 0.15 samples.
        let mut p = vec![0.9; 5];
        p.push(0.1 + 0.8 * 0.3);
        p.extend(vec![0.1; 6]);
        let e = bright_to_dark(&p).expect("edge");
        assert!((e.position - 5.3).abs() < 0.15, "{e:?}");
    }

    #[test]
    fn no_contrast_no_edge() {
        assert!(bright_to_dark(&[0.5; 10]).is_none());
        assert!(bright_to_dark(&[0.5, 0.6]).is_none());
    }
}
