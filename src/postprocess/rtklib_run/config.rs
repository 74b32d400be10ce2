//! The `rnx2rtkp` configuration for a walking antenna (RTKLIB 2.4.3 manual, Appendix C "Configuration
//! parameters"; option names as `rnx2rtkp -k` reads them). Every choice is written with its reason
//! into the file itself, so the configuration that made a trajectory documents itself.

use std::fmt::Write;
use std::path::PathBuf;

/// Integer ambiguity strategy (`pos2-armode`): `Continuous` estimates the ambiguities as floats
/// every epoch and validates a fix each time, never feeding a fix back; `FixAndHold` feeds a fix
/// back as a tight constraint, which re-fixes faster but holds a wrong fix until the satellite's
/// lock breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ArMode {
    Continuous,
    FixAndHold,
}

impl ArMode {
    fn rtklib(self) -> &'static str {
        match self {
            ArMode::Continuous => "continuous",
            ArMode::FixAndHold => "fix-and-hold",
        }
    }
}

/// What the user chooses; the rest is fixed by the walking-antenna use.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RtkConfig {
    pub(crate) ar_mode: ArMode,
    pub(crate) elevation_mask_deg: f64,
    pub(crate) ratio_threshold: f64,
    /// Rover antenna reference point above the point to be positioned, m (0: the .pos is the antenna
    /// reference point itself, which the camera file's lever arm refers to).
    pub(crate) rover_antenna_height_m: f64,
    /// ANTEX file for receiver antenna phase-centre models (`*`: antenna types from the RINEX headers).
    pub(crate) antex: Option<PathBuf>,
}

impl RtkConfig {
    /// The configuration file's text.
    pub(crate) fn text(&self) -> String {
        let mut o = String::new();
        let mut opt = |key: &str, value: &str, why: &str| {
            let _ = writeln!(o, "{key:<19}={value:<14} # {why}");
        };
        opt(
            "pos1-posmode",
            "kinematic",
            "the antenna moves: a position every epoch, no static constraint",
        );
        opt(
            "pos1-frequency",
            "l1+2",
            "L1 C/A and L2: wide-lane ambiguities fix fast on short baselines",
        );
        opt(
            "pos1-soltype",
            "forward",
            "causal, as a field check would be; float stretches stay visible",
        );
        opt(
            "pos1-elmask",
            &format!("{}", self.elevation_mask_deg),
            "degrees; low satellites carry the most multipath and troposphere",
        );
        opt(
            "pos1-dynamics",
            "off",
            "a walker's accelerations are not a vehicle's; no process model",
        );
        opt(
            "pos1-tidecorr",
            "off",
            "solid Earth tides cancel over a few km",
        );
        opt(
            "pos1-ionoopt",
            "brdc",
            "Klobuchar from the navigation file; residuals cancel in double differences",
        );
        opt(
            "pos1-tropopt",
            "saas",
            "Saastamoinen; the base and rover heights may differ",
        );
        opt(
            "pos1-sateph",
            "brdc",
            "broadcast ephemerides from the navigation file",
        );
        opt("pos1-navsys", "1", "GPS");
        opt(
            "pos2-armode",
            self.ar_mode.rtklib(),
            match self.ar_mode {
                ArMode::Continuous => {
                    "a wrong fix is never fed back, and a walk under trees breaks lock often"
                }
                ArMode::FixAndHold => "chosen by --ar-mode: faster re-fix, but a wrong fix is held",
            },
        );
        opt("pos2-gloarmode", "off", "GPS only");
        opt(
            "pos2-arthres",
            &format!("{}", self.ratio_threshold),
            "ratio test: second-best over best integer residuals (3 is RTKLIB's and common practice)",
        );
        opt(
            "pos2-arlockcnt",
            "0",
            "fix as soon as the ratio test passes",
        );
        opt(
            "pos2-arelmask",
            "0",
            "degrees; every satellite above pos1-elmask helps to fix",
        );
        opt(
            "pos2-arminfix",
            "10",
            "epochs of fix before fix-and-hold holds",
        );
        opt(
            "pos2-aroutcnt",
            "5",
            "epochs without a satellite before its ambiguity is reset",
        );
        opt(
            "pos2-slipthres",
            "0.05",
            "m; geometry-free jump that marks a cycle slip",
        );
        opt("pos2-maxage", "30", "s; largest rover-base time difference");
        opt(
            "pos2-rejionno",
            "30",
            "m; innovation threshold for outliers",
        );
        opt("stats-eratio1", "100", "code/phase σ ratio on L1");
        opt("stats-eratio2", "100", "code/phase σ ratio on L2");
        opt("stats-errphase", "0.003", "m; phase σ at zenith");
        opt(
            "stats-errphaseel",
            "0.003",
            "m; phase σ growth with 1/sin(elevation)",
        );
        self.antennas_and_output(&mut opt);
        o
    }

    /// The antennas' options and the solution file's format.
    fn antennas_and_output(&self, opt: &mut dyn FnMut(&str, &str, &str)) {
        opt("ant1-postype", "llh", "rover: solved every epoch");
        opt(
            "ant1-antdelu",
            &format!("{}", self.rover_antenna_height_m),
            "m; antenna reference point above the positioned point",
        );
        opt(
            "ant2-postype",
            "rinexhead",
            "base: APPROX POSITION XYZ of its RINEX header plus its ANTENNA: DELTA H/E/N",
        );
        opt(
            "ant2-antdelu",
            "0",
            "m; the base header's DELTA H is already applied",
        );
        match &self.antex {
            Some(path) => {
                opt(
                    "ant1-anttype",
                    "*",
                    "phase-centre model of the rover header's antenna type",
                );
                opt(
                    "ant2-anttype",
                    "*",
                    "phase-centre model of the base header's antenna type",
                );
                opt(
                    "file-rcvantfile",
                    &path.display().to_string(),
                    "ANTEX with both antenna types",
                );
            }
            None => {
                opt(
                    "ant1-anttype",
                    "",
                    "no phase-centre model: the .pos is the antenna reference point",
                );
                opt("ant2-anttype", "", "no phase-centre model");
            }
        }
        opt(
            "out-solformat",
            "llh",
            "latitude, longitude, ellipsoidal height: postprocess.md §1.2",
        );
        opt("out-outhead", "on", "the header names the columns");
        opt("out-outopt", "on", "options in the header, for the record");
        opt(
            "out-timesys",
            "gpst",
            "GPS time: the marks' time scale, no leap seconds",
        );
        opt("out-timeform", "tow", "GPS week and seconds of week");
        opt("out-timendec", "3", "ms");
        opt(
            "out-height",
            "ellipsoidal",
            "postprocess refuses geodetic heights",
        );
        opt("out-solstatic", "all", "every epoch");
        opt("out-outstat", "off", "no residual file");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value<'a>(text: &'a str, key: &str) -> Option<&'a str> {
        text.lines().find_map(|l| {
            let (k, rest) = l.split_once('=')?;
            (k.trim() == key).then(|| rest.split('#').next().unwrap_or("").trim())
        })
    }

    #[test]
    fn every_line_is_key_value_reason_and_the_choices_land() {
        let config = RtkConfig {
            ar_mode: ArMode::FixAndHold,
            elevation_mask_deg: 12.5,
            ratio_threshold: 3.0,
            rover_antenna_height_m: 1.8,
            antex: Some(PathBuf::from("/data/igs20.atx")),
        };
        let text = config.text();
        for line in text.lines() {
            assert!(line.contains('=') && line.contains(" # "), "{line}");
        }
        assert_eq!(value(&text, "pos2-armode"), Some("fix-and-hold"));
        assert_eq!(value(&text, "pos1-elmask"), Some("12.5"));
        assert_eq!(value(&text, "pos2-arthres"), Some("3"));
        assert_eq!(value(&text, "ant1-antdelu"), Some("1.8"));
        assert_eq!(value(&text, "file-rcvantfile"), Some("/data/igs20.atx"));
        assert_eq!(value(&text, "out-timesys"), Some("gpst"));
        let plain = RtkConfig {
            ar_mode: ArMode::Continuous,
            antex: None,
            ..config
        }
        .text();
        assert_eq!(value(&plain, "pos2-armode"), Some("continuous"));
        assert_eq!(value(&plain, "ant1-anttype"), Some(""));
        assert_eq!(value(&plain, "file-rcvantfile"), None);
    }
}
