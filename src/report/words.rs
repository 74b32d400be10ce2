//! Counts in words: "1 observation", "2 observations". Summary lines are read by people.

/// `n` and the noun in the number it takes.
pub(crate) fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

#[cfg(test)]
mod tests {
    #[test]
    fn one_is_singular() {
        assert_eq!(super::count(1, "photo", "photos"), "1 photo");
        assert_eq!(super::count(0, "photo", "photos"), "0 photos");
        assert_eq!(super::count(12, "photo", "photos"), "12 photos");
    }
}
