//! A small RFC 4180 reader with line numbers, for exposures.csv, measurements.csv and control.csv.

/// One parsed table: header and rows, each row with its 1-based line number.
#[derive(Debug, Clone)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<(usize, Vec<String>)>,
}

/// Split one line into fields (double quotes, `""` as an escaped quote).
fn split(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    let mut was_quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') if field.is_empty() && !was_quoted => {
                quoted = true;
                was_quoted = true;
            }
            (false, ',') => {
                out.push(std::mem::take(&mut field));
                was_quoted = false;
            }
            (false, c) => field.push(c),
        }
    }
    if quoted {
        return Err("unterminated quoted field".into());
    }
    out.push(field);
    Ok(out.into_iter().map(|f| f.trim().to_string()).collect())
}

/// Parse a CSV text; errors are `line N: what`.
pub fn parse(text: &str) -> Result<Table, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((hl, header)) = lines.next() else {
        return Err("line 1: expected a header row, found an empty file".into());
    };
    let header = split(header.trim_start_matches('\u{feff}'))
        .map_err(|e| format!("line {}: {e}", hl + 1))?;
    let mut rows = Vec::new();
    for (i, line) in lines {
        let fields = split(line).map_err(|e| format!("line {}: {e}", i + 1))?;
        if fields.len() != header.len() {
            return Err(format!(
                "line {}: expected {} fields (as the header), found {}",
                i + 1,
                header.len(),
                fields.len()
            ));
        }
        rows.push((i + 1, fields));
    }
    Ok(Table { header, rows })
}

impl Table {
    /// Check every header name is one of `known`; `required` must all be present.
    pub fn check_columns(&self, known: &[&str], required: &[&str]) -> Result<(), String> {
        for h in &self.header {
            if !known.contains(&h.as_str()) {
                return Err(format!(
                    "line 1: unknown column {h:?} (expected one of {})",
                    known.join(", ")
                ));
            }
        }
        for r in required {
            if !self.header.iter().any(|h| h == r) {
                return Err(format!("line 1: missing column {r:?}"));
            }
        }
        Ok(())
    }

    pub fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// A field of a row: `Ok(None)` when blank or the column is absent.
pub fn number(
    row: &(usize, Vec<String>),
    col: Option<usize>,
    name: &str,
) -> Result<Option<f64>, String> {
    let Some(c) = col else { return Ok(None) };
    let f = &row.1[c];
    if f.is_empty() {
        return Ok(None);
    }
    let v: f64 = f.parse().map_err(|_| {
        format!(
            "line {}: field {name}: expected a number, found {f:?}",
            row.0
        )
    })?;
    if !v.is_finite() {
        return Err(format!("line {}: field {name}: not finite ({f:?})", row.0));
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
        let e = parse("a,b\n1\n").expect_err("short row");
        assert!(
            e.contains("line 2") && e.contains("expected 2 fields"),
            "{e}"
        );
        let e = number(&(3, vec!["x".into()]), Some(0), "sx").expect_err("not a number");
        assert!(e.contains("line 3") && e.contains("sx"), "{e}");
    }
}
