//! The per-run access token (as Jupyter does): 128 random bits from the kernel, printed in
//! the URL and required on every request, so that other pages in the same browser cannot drive the
//! picker. Read from `/dev/urandom` through std rather than another crate.

use std::io::Read as _;

/// A fresh token: 32 lowercase hex digits.
pub(crate) fn generate() -> std::io::Result<String> {
    let mut bytes = [0u8; 16];
    std::fs::File::open("/dev/urandom")?.read_exact(&mut bytes)?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

/// Compares without an early exit, so the time taken does not tell how much of a guess was right.
pub(crate) fn matches(expected: &str, given: &str) -> bool {
    let (a, b) = (expected.as_bytes(), given.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_random_hex() {
        let (a, b) = (generate().expect("urandom"), generate().expect("urandom"));
        assert_eq!(a.len(), 32);
        assert!(a.chars().all(|c| c.is_ascii_hexdigit()));
        assert_ne!(a, b);
        assert!(matches(&a, &a) && !matches(&a, &b) && !matches(&a, &a[..31]));
    }
}
