//! A value of a project file outside its domain, and the one check every reader of the project file
//! uses (`schema.rs`, `schema_postprocess.rs`), below both so that neither imports the other.

/// A value of the project file outside its domain: the key and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} = {value}: {rule}")]
pub(crate) struct DomainError {
    pub(crate) key: std::borrow::Cow<'static, str>,
    pub(crate) value: String,
    pub(crate) rule: std::borrow::Cow<'static, str>,
}

/// A number as a message shows it: 1e300 as `1e300`, not as its 301 digits.
pub(crate) fn compact(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// `Err` naming `key` unless `ok(v)`.
pub(crate) fn check(
    key: &'static str,
    v: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), DomainError> {
    if ok && v.is_finite() {
        Ok(())
    } else {
        Err(DomainError {
            key: key.into(),
            value: compact(v),
            rule: rule.into(),
        })
    }
}
