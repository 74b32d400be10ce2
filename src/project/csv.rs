//! The project's CSV files (exposures.csv, measurements.csv, control.csv, terrestrial.csv, points.csv)
//! read and written through the `csv` crate, with the line of each record for errors.

/// One parsed table: header and rows, each row with its 1-based line number.
#[derive(Debug, Clone)]
pub(crate) struct Table {
    pub(crate) header: Vec<String>,
    pub(crate) rows: Vec<(usize, Vec<String>)>,
}

/// The reader every project CSV goes through (RFC 4180 by the `csv` crate: quoted fields may hold
/// commas, quotes and line breaks; a UTF-8 BOM is dropped). `#` at the start of a line is a comment;
/// blank lines are skipped; fields are trimmed.
pub(crate) fn reader(text: &str) -> ::csv::Reader<&[u8]> {
    ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes())
}

/// The writer every project CSV is written with: quotes a field only when it must, including one
/// that starts like a comment (`#`), so that the reader above gives back the same fields.
pub(crate) fn writer<W: std::io::Write>(out: W) -> ::csv::Writer<W> {
    ::csv::WriterBuilder::new()
        .comment(Some(b'#'))
        .from_writer(out)
}

/// A whole CSV text: the header (column names joined by commas), then the rows, each field quoted
/// only where it must be.
pub(crate) fn to_text(header: &str, rows: impl IntoIterator<Item = Vec<String>>) -> String {
    let mut w = writer(Vec::new());
    // Writing to memory cannot fail.
    let _ = w.write_record(header.split(','));
    for row in rows {
        let _ = w.write_record(&row);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// The 1-based lines records start on, from the bytes where the `csv` crate began reading them: that
/// is before any comment and blank lines it skipped, so those are stepped over here. Records come in
/// file order, so the newlines are counted once, from the previous record on (counting from the
/// start for every record made a 250,000-row file take minutes).
struct Lines<'a> {
    bytes: &'a [u8],
    /// A byte offset already counted, and the line it is on.
    at: usize,
    line: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines {
            bytes: text.as_bytes(),
            at: 0,
            line: 1,
        }
    }

    fn of(&mut self, offset: u64) -> usize {
        let bytes = self.bytes;
        let mut at = usize::try_from(offset)
            .unwrap_or(usize::MAX)
            .min(bytes.len());
        loop {
            let end = bytes[at..]
                .iter()
                .position(|b| *b == b'\n')
                .map_or(bytes.len(), |k| at + k);
            let line = String::from_utf8_lossy(&bytes[at..end]);
            let line = line.trim_start_matches('\u{feff}');
            let skipped = line.trim().is_empty() || line.starts_with('#');
            if !skipped || end >= bytes.len() {
                break;
            }
            at = end + 1;
        }
        if at < self.at {
            // Not in file order (never from `records`): count from the start.
            self.at = 0;
            self.line = 1;
        }
        self.line += bytes[self.at..at].iter().filter(|b| **b == b'\n').count();
        self.at = at;
        self.line
    }
}

/// A CSV file that cannot be used: the line (1-based) and what is wrong there.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub(crate) struct CsvError {
    pub(crate) line: usize,
    pub(crate) message: String,
}

/// Every non-blank record of a CSV text with the line it starts on (header included).
pub(crate) fn records(text: &str) -> Result<Vec<(usize, Vec<String>)>, CsvError> {
    let mut out = Vec::new();
    let mut lines = Lines::new(text);
    for record in reader(text).records() {
        let record = record.map_err(|e| CsvError {
            line: e.position().map_or(1, |p| lines.of(p.byte())),
            message: e.to_string(),
        })?;
        if record.iter().all(str::is_empty) {
            continue;
        }
        let line = record.position().map_or(1, |p| lines.of(p.byte()));
        out.push((line, record.iter().map(str::to_string).collect()));
    }
    Ok(out)
}

/// Parse a CSV text; errors are `line N: what`, N the line the record starts on.
pub(crate) fn parse(text: &str) -> Result<Table, CsvError> {
    let records = records(text)?;
    let mut records = records.into_iter();
    let Some((header_line, header)) = records.next() else {
        return Err(CsvError {
            line: 1,
            message: "expected a header row, found an empty file".into(),
        });
    };
    if let Some((k, h)) = header
        .iter()
        .enumerate()
        .find(|(k, h)| header[..*k].contains(h))
    {
        return Err(CsvError {
            line: header_line,
            message: format!(
                "column {h:?} appears twice (column {} and {})",
                header.iter().position(|x| x == h).map_or(0, |p| p + 1),
                k + 1
            ),
        });
    }
    let mut rows = Vec::new();
    for (line, fields) in records {
        if fields.len() != header.len() {
            return Err(CsvError {
                line,
                message: format!(
                    "expected {} fields (as the header), found {}",
                    header.len(),
                    fields.len()
                ),
            });
        }
        rows.push((line, fields));
    }
    Ok(Table { header, rows })
}

impl Table {
    /// Check every header name is one of `known`; `required` must all be present.
    pub(crate) fn check_columns(&self, known: &[&str], required: &[&str]) -> Result<(), CsvError> {
        let header_error = |message: String| CsvError { line: 1, message };
        for h in &self.header {
            if !known.contains(&h.as_str()) {
                return Err(header_error(format!(
                    "unknown column {h:?} (expected one of {})",
                    known.join(", ")
                )));
            }
        }
        for r in required {
            if !self.header.iter().any(|h| h == r) {
                return Err(header_error(format!("missing column {r:?}")));
            }
        }
        Ok(())
    }

    pub(crate) fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// A field of a row: `Ok(None)` when blank or the column is absent.
pub(crate) fn number(
    row: &(usize, Vec<String>),
    col: Option<usize>,
    name: &str,
) -> Result<Option<f64>, CsvError> {
    let Some(c) = col else { return Ok(None) };
    let f = &row.1[c];
    if f.is_empty() {
        return Ok(None);
    }
    let v: f64 = f.parse().map_err(|_| CsvError {
        line: row.0,
        message: format!("field {name}: expected a number, found {f:?}"),
    })?;
    if !v.is_finite() {
        return Err(CsvError {
            line: row.0,
            message: format!("field {name}: not finite ({f:?})"),
        });
    }
    Ok(Some(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_and_errors() {
        let t = parse("a,b\n\"x,1\",2\n").expect("valid");
        assert_eq!(t.rows[0].1, vec!["x,1".to_string(), "2".to_string()]);
        // A quoted field across lines, a comment, a blank line and a BOM; lines count from the file.
        let t = parse("\u{feff}a,b\n# note\n\n\"two\nlines\", 3 \n4,5\n").expect("valid");
        assert_eq!(t.header, vec!["a", "b"]);
        assert_eq!(
            t.rows[0],
            (4, vec!["two\nlines".to_string(), "3".to_string()])
        );
        assert_eq!(t.rows[1].0, 6);
        let e = parse("a,b\n\"open,1\n").expect_err("unterminated quote");
        assert_eq!(e.line, 2, "{e}");
        let e = parse("a,b\n1\n").expect_err("short row").to_string();
        assert!(
            e.contains("line 2") && e.contains("expected 2 fields"),
            "{e}"
        );
        let e = number(&(3, vec!["x".into()]), Some(0), "sx")
            .expect_err("not a number")
            .to_string();
        assert!(e.contains("line 3") && e.contains("sx"), "{e}");
    }

    #[test]
    fn written_fields_read_back_the_same() {
        let mut w = writer(Vec::new());
        w.write_record(["#photo", "a,b", "say \"x\"", "two\nlines"])
            .unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        let t = parse(&format!("h1,h2,h3,h4\n{text}")).expect("valid");
        assert_eq!(t.rows[0].1, ["#photo", "a,b", "say \"x\"", "two\nlines"]);
    }
}
