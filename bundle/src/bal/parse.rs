//! Reader of the Bundle Adjustment in the Large text format (bundle.md §9; Agarwal et al. 2010).
//!
//! The format is whitespace-separated tokens with free line structure, so the reader tracks the line of
//! every token to name it in errors.

use super::{BalObservation, BalProblem};

/// A malformed BAL file: what was expected, which token and where.
#[derive(Debug, thiserror::Error)]
pub enum BalParseError {
    #[error("line {line}: expected {expected}, found end of file")]
    UnexpectedEof { line: usize, expected: String },
    #[error("line {line}: expected {expected}, found {token:?}")]
    BadToken {
        line: usize,
        expected: String,
        token: String,
    },
    #[error("line {line}: {what} {value} out of range (0..{limit})")]
    OutOfRange {
        line: usize,
        what: &'static str,
        value: u64,
        limit: usize,
    },
    #[error("line {line}: {what} is not finite ({token:?})")]
    NotFinite {
        line: usize,
        what: String,
        token: String,
    },
    #[error("line {line}: unexpected trailing token {token:?} after the last point")]
    Trailing { line: usize, token: String },
    #[error("header: {0}")]
    Header(String),
}

struct Tokens<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn next(&mut self) -> Option<(&'a str, usize)> {
        let bytes = self.text.as_bytes();
        while self.pos < bytes.len() && bytes[self.pos].is_ascii_whitespace() {
            if bytes[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        if self.pos >= bytes.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < bytes.len() && !bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        Some((&self.text[start..self.pos], self.line))
    }

    fn expect(&mut self, expected: &str) -> Result<(&'a str, usize), BalParseError> {
        self.next().ok_or_else(|| BalParseError::UnexpectedEof {
            line: self.line,
            expected: expected.to_string(),
        })
    }

    fn count(&mut self, expected: &str) -> Result<(u64, usize), BalParseError> {
        let (t, line) = self.expect(expected)?;
        t.parse::<u64>()
            .map(|v| (v, line))
            .map_err(|_| BalParseError::BadToken {
                line,
                expected: expected.to_string(),
                token: t.to_string(),
            })
    }

    fn real(&mut self, expected: &str) -> Result<f64, BalParseError> {
        let (t, line) = self.expect(expected)?;
        let v = t.parse::<f64>().map_err(|_| BalParseError::BadToken {
            line,
            expected: format!("a number ({expected})"),
            token: t.to_string(),
        })?;
        if !v.is_finite() {
            return Err(BalParseError::NotFinite {
                line,
                what: expected.to_string(),
                token: t.to_string(),
            });
        }
        Ok(v)
    }
}

/// Parse a BAL problem from its text.
pub fn parse(text: &str) -> Result<BalProblem, BalParseError> {
    let mut tk = Tokens {
        text,
        pos: 0,
        line: 1,
    };
    let (nc, _) = tk.count("the number of cameras")?;
    let (np, _) = tk.count("the number of points")?;
    let (no, _) = tk.count("the number of observations")?;
    if nc == 0 || np == 0 || no == 0 {
        return Err(BalParseError::Header(format!(
            "cameras {nc}, points {np}, observations {no}: all must be positive"
        )));
    }
    let (nc, np, no) = (nc as usize, np as usize, no as usize);
    let mut observations = Vec::with_capacity(no.min(text.len() / 8));
    for k in 0..no {
        let (c, line) = tk.count(&format!("observation {k}: camera index"))?;
        if c as usize >= nc {
            return Err(BalParseError::OutOfRange {
                line,
                what: "camera index",
                value: c,
                limit: nc,
            });
        }
        let (p, line) = tk.count(&format!("observation {k}: point index"))?;
        if p as usize >= np {
            return Err(BalParseError::OutOfRange {
                line,
                what: "point index",
                value: p,
                limit: np,
            });
        }
        let x = tk.real(&format!("observation {k}: x"))?;
        let y = tk.real(&format!("observation {k}: y"))?;
        observations.push(BalObservation {
            camera: c as usize,
            point: p as usize,
            xy: [x, y],
        });
    }
    const NAMES: [&str; 9] = ["ω1", "ω2", "ω3", "t1", "t2", "t3", "f", "k1", "k2"];
    let mut cameras = Vec::with_capacity(nc.min(text.len() / 8));
    for c in 0..nc {
        let mut cam = [0.0; 9];
        for (i, v) in cam.iter_mut().enumerate() {
            *v = tk.real(&format!("camera {c} {}", NAMES[i]))?;
        }
        cameras.push(cam);
    }
    let mut points = Vec::with_capacity(np.min(text.len() / 8));
    for p in 0..np {
        let mut x = [0.0; 3];
        for (i, v) in x.iter_mut().enumerate() {
            *v = tk.real(&format!("point {p} {}", ["X", "Y", "Z"][i]))?;
        }
        points.push(x);
    }
    if let Some((t, line)) = tk.next() {
        return Err(BalParseError::Trailing {
            line,
            token: t.to_string(),
        });
    }
    Ok(BalProblem {
        cameras,
        points,
        observations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_names_bad_tokens() {
        let ok = "1 1 1\n0 0 1.5 -2\n0\n0\n0\n0\n0\n-5\n500\n0\n0\n1\n2\n3\n";
        let p = parse(ok).expect("valid");
        assert_eq!(p.observations[0].xy, [1.5, -2.0]);
        assert_eq!(p.cameras[0][6], 500.0);
        let bad = "1 1 1\n0 3 1.5 -2\n";
        let e = parse(bad).expect_err("index").to_string();
        assert!(e.contains("line 2") && e.contains("point index"), "{e}");
        let bad = ok.replace("500", "5x0");
        let e = parse(&bad).expect_err("token").to_string();
        assert!(e.contains("line 9") && e.contains("camera 0 f"), "{e}");
        let e = parse("1 1 1\n0 0 1 2\n").expect_err("eof").to_string();
        assert!(e.contains("end of file"), "{e}");
        let e = parse(&ok.replace("-2", "nan"))
            .expect_err("nan")
            .to_string();
        assert!(e.contains("not finite"), "{e}");
    }
}
