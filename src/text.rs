//! Numbers in text reports: one formatter for every layer that prints them.

/// Formats a float for tables: fixed decimals, no negative zero; `n/a` for NaN or ±inf.
pub fn fmt_f(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        // A rate over an empty denominator, or a value that could not be computed.
        return "n/a".to_string();
    }
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}
