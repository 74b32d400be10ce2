//! How many digits a report prints, so that a close-range project's point σ of 0.04–0.09 mm does
//! not show as 0.0000 or 0.0001 m. Lengths print in m or mm, with enough decimals to show the
//! smallest σ to two significant figures, never fewer than 0.1 mm; the CSV files carry every digit.

/// The unit and decimals of one report's lengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LengthFormat {
    unit: &'static str,
    scale: f64,
    decimals: usize,
}

/// The coarsest resolution a report prints in metres: 0.1 mm, as it always did.
const MIN_DECIMALS_M: usize = 4;

impl LengthFormat {
    /// The format for a report whose smallest positive, finite σ among `sigmas_m` [m] it is;
    /// metres to 4 decimals when there is none.
    pub(crate) fn for_sigmas(sigmas_m: impl IntoIterator<Item = f64>) -> LengthFormat {
        let decimals = decimals_for(sigmas_m, MIN_DECIMALS_M);
        if decimals > MIN_DECIMALS_M {
            LengthFormat {
                unit: "mm",
                scale: 1e3,
                decimals: decimals - 3,
            }
        } else {
            LengthFormat {
                unit: "m",
                scale: 1.0,
                decimals,
            }
        }
    }

    pub(crate) fn unit(&self) -> &'static str {
        self.unit
    }

    /// `v` [m] in the format's unit, without the unit.
    pub(crate) fn value(&self, v: f64) -> String {
        format!("{:.*}", self.decimals, v * self.scale)
    }

    /// `v` [m] right-aligned in `width` characters.
    pub(crate) fn cell(&self, v: f64, width: usize) -> String {
        format!("{:>width$.*}", self.decimals, v * self.scale)
    }
}

/// Decimals that show the smallest positive finite `sigmas` (any unit) to two significant figures,
/// at least `min`.
pub(crate) fn decimals_for(sigmas: impl IntoIterator<Item = f64>, min: usize) -> usize {
    let smallest = sigmas
        .into_iter()
        .filter(|s| s.is_finite() && *s > 0.0)
        .fold(f64::INFINITY, f64::min);
    if smallest.is_finite() {
        // Two significant figures of σ: its first digit is at 10^floor(log10 σ).
        ((1.0 - smallest.log10().floor()).max(0.0) as usize).max(min)
    } else {
        min
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_backpack_survey_stays_in_metres_and_a_lab_wall_goes_to_millimetres() {
        // The demo: σ 0.1 m. Four decimals in metres, as before.
        let f = LengthFormat::for_sigmas([0.1019, 0.1468, 0.1101]);
        assert_eq!((f.unit(), f.value(40.61279)), ("m", "40.6128".to_string()));
        // σ 1.2 mm still shows to two figures in metres.
        assert_eq!(LengthFormat::for_sigmas([0.0012]).value(0.0012), "0.0012");
        // A close-range calibration: σ 0.04–0.09 mm, in mm to 3 decimals.
        let f = LengthFormat::for_sigmas([0.00004, 0.00009]);
        assert_eq!(f.unit(), "mm");
        assert_eq!(f.value(0.000042), "0.042");
        assert_eq!(f.value(1.234567), "1234.567");
        // No σ at all (a fixed network): metres to 4 decimals.
        assert_eq!(LengthFormat::for_sigmas([f64::NAN, 0.0]).unit(), "m");
        assert_eq!(decimals_for([0.0042], 3), 4);
        assert_eq!(decimals_for([0.5], 3), 3);
    }
}
