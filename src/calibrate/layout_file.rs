//! A raw-record layout from TOML, in the form of attitude.md §2.1:
//!
//! ```toml
//! [[attitude.dmc.records]]
//! name = "raw"
//! header = "S"
//! length = 30          # 1 + 6·4 + 2 + 2 trailer + 1 CR
//! trailer_chars = 2
//! provisional = true   # default: true (no documented format exists yet)
//! fields = [ { name = "ax", hex = 4, signed = true, scale = 1.0e-4, unit = "g" }, … ]   # sign = -1 flips
//! ```
//!
//! The file may hold other tables (a whole `packmap.toml`); only `attitude.dmc.records` is read. The
//! record whose fields include `ax`, `ay` and `az` is the accelerometer layout. Load-time checks are the
//! drivers' ([`RecordLayout::validate`]).

use std::path::Path;

use packmap_drivers::attitude::dmc_table::{FieldSpec, RecordLayout, Unit};
use serde::Deserialize;

use super::error::{CalibrateError, Result};

#[derive(Debug, Deserialize)]
struct FieldToml {
    name: String,
    hex: usize,
    #[serde(default)]
    signed: bool,
    scale: f64,
    unit: String,
    #[serde(default = "one")]
    sign: f64,
}

fn one() -> f64 {
    1.0
}

fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize)]
struct RecordToml {
    name: String,
    header: String,
    length: usize,
    #[serde(default)]
    trailer_chars: usize,
    #[serde(default = "yes")]
    provisional: bool,
    fields: Vec<FieldToml>,
}

#[derive(Debug, Deserialize, Default)]
struct Dmc {
    #[serde(default)]
    records: Vec<RecordToml>,
}

#[derive(Debug, Deserialize, Default)]
struct Attitude {
    #[serde(default)]
    dmc: Dmc,
}

#[derive(Debug, Deserialize, Default)]
struct Top {
    #[serde(default)]
    attitude: Attitude,
}

/// Every layout of `attitude.dmc.records` in `text`; `path` names the file in errors.
pub(crate) fn parse_layouts(text: &str, path: &Path) -> Result<Vec<RecordLayout>> {
    let top: Top = toml::from_str(text)
        .map_err(|e| CalibrateError::in_file(path, format!("not a record layout file: {e}")))?;
    let mut out = Vec::new();
    for (i, r) in top.attitude.dmc.records.into_iter().enumerate() {
        let at = format!("attitude.dmc.records[{i}] ({:?})", r.name);
        let header = match r.header.as_bytes() {
            [h] => *h,
            _ => {
                return Err(CalibrateError::in_file(
                    path,
                    format!("{at}: header {:?}: expected one ASCII character", r.header),
                ));
            }
        };
        let mut fields = Vec::new();
        for f in r.fields {
            let unit = Unit::parse(&f.unit).ok_or_else(|| {
                CalibrateError::in_file(
                    path,
                    format!(
                        "{at}, field {:?}: unit {:?}: expected one of g, m/s2, mGal, nT, uT, mG, degC, deg, counts",
                        f.name, f.unit
                    ),
                )
            })?;
            let mut spec = FieldSpec::new(&f.name, f.hex, f.signed, f.scale, unit);
            spec.sign = f.sign;
            fields.push(spec);
        }
        let layout = RecordLayout {
            name: r.name,
            header,
            length: r.length,
            trailer_chars: r.trailer_chars,
            fields,
            provisional: r.provisional,
        };
        layout
            .validate()
            .map_err(|e| CalibrateError::in_file(path, format!("{at}: {e}")))?;
        out.push(layout);
    }
    Ok(out)
}

/// The accelerometer layout of a file: the one record with fields `ax`, `ay`, `az`.
pub(crate) fn read_accel_layout(path: &Path) -> Result<RecordLayout> {
    let text = crate::input::read_to_string(path).map_err(|e| CalibrateError::read(path, e))?;
    let layouts = parse_layouts(&text, path)?;
    let has = |l: &RecordLayout, n: &str| l.fields.iter().any(|f| f.name == n);
    let mut with_accel = layouts
        .into_iter()
        .filter(|l| has(l, "ax") && has(l, "ay") && has(l, "az"));
    match (with_accel.next(), with_accel.next()) {
        (Some(l), None) => Ok(l),
        (None, _) => Err(CalibrateError::in_file(
            path,
            "attitude.dmc.records: no record with fields ax, ay and az; expected a raw-mode layout",
        )),
        (Some(a), Some(b)) => Err(CalibrateError::in_file(
            path,
            format!(
                "attitude.dmc.records: both {:?} and {:?} have accelerometer fields; expected one",
                a.name, b.name
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: &str = r#"
[[attitude.dmc.records]]
name = "raw"
header = "S"
length = 30
trailer_chars = 2
fields = [ { name = "ax", hex = 4, signed = true, scale = 1.0e-4, unit = "g" },
           { name = "ay", hex = 4, signed = true, scale = 1.0e-4, unit = "g" },
           { name = "az", hex = 4, signed = true, scale = 1.0e-4, unit = "g", sign = -1.0 },
           { name = "bx", hex = 4, signed = true, scale = 10.0, unit = "nT" },
           { name = "by", hex = 4, signed = true, scale = 10.0, unit = "nT" },
           { name = "bz", hex = 4, signed = true, scale = 10.0, unit = "nT" },
           { name = "t",  hex = 2, signed = true, scale = 1.0, unit = "degC" } ]
"#;

    #[test]
    fn spec_layout_parses() {
        let layouts = parse_layouts(SPEC, Path::new("l.toml")).expect("parses");
        let mut placeholder = RecordLayout::placeholder_raw();
        placeholder.fields[2].sign = -1.0;
        assert_eq!(layouts, vec![placeholder]);
    }

    #[test]
    fn errors_name_the_record() {
        let bad = SPEC.replace("length = 30", "length = 31");
        let err = parse_layouts(&bad, Path::new("l.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("l.toml: attitude.dmc.records[0] (\"raw\")") && err.contains("31"),
            "{err}"
        );
        let bad = SPEC.replace(
            "unit = \"nT\" },\n           { name = \"by\"",
            "unit = \"tesla\" },\n           { name = \"by\"",
        );
        let err = parse_layouts(&bad, Path::new("l.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("unit \"tesla\""), "{err}");
    }
}
