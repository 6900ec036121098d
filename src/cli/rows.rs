//! The rows of `fk --batch` and `ik --batch`: numbers separated by commas or white
//! space, one configuration or pose per line.
//!
//! Rules, so that no row is skipped or cut silently: blank lines and `#` comments are
//! skipped; line 1 may be a header (its first field is not a number; a UTF-8 byte-order
//! mark before it is dropped); every other line has exactly one of the allowed numbers
//! of fields, each a finite number. Errors give `LINE:COLUMN` (1-based, the column of
//! the offending field) and what is allowed.

use std::fmt;

/// Why a batch line was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RowError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (characters) of the offending field; 1 for a whole-line error.
    pub column: usize,
    /// What was wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for RowError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.column, self.message)
    }
}

impl std::error::Error for RowError {}

/// The UTF-8 byte-order mark some spreadsheet programs write at the start of a CSV.
const BOM: char = '\u{feff}';

/// Parses line `line_no` (1-based). `Ok(None)`: nothing to do (blank, comment, header).
pub fn parse_line(
    line_no: usize,
    line: &str,
    widths: &[usize],
) -> Result<Option<Vec<f64>>, RowError> {
    let line = if line_no == 1 {
        line.strip_prefix(BOM).unwrap_or(line)
    } else {
        line
    };
    let line = line.trim_end_matches(['\n', '\r']);
    let t = line.trim();
    if t.is_empty() || t.starts_with('#') {
        return Ok(None);
    }
    // Fields with their byte offsets: comma-separated when the line has a comma (an
    // empty field is an error, not skipped), else separated by white space.
    let mut fields: Vec<(usize, &str)> = Vec::new();
    if line.contains(',') {
        let mut at = 0;
        for part in line.split(',') {
            let lead = part.len() - part.trim_start().len();
            fields.push((at + lead, part.trim()));
            at += part.len() + 1;
        }
    } else {
        let mut start: Option<usize> = None;
        for (i, c) in line.char_indices() {
            match (c.is_whitespace(), start) {
                (true, Some(s)) => {
                    fields.push((s, &line[s..i]));
                    start = None;
                }
                (false, None) => start = Some(i),
                _ => {}
            }
        }
        if let Some(s) = start {
            fields.push((s, &line[s..]));
        }
    }
    let column = |byte: usize| line[..byte].chars().count() + 1;
    if line_no == 1
        && let Some((_, first)) = fields.first()
        && first.parse::<f64>().is_err()
    {
        return Ok(None);
    }
    let allowed = widths
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(" or ");
    if !widths.contains(&fields.len()) {
        return Err(RowError {
            line: line_no,
            column: 1,
            message: format!(
                "expected {allowed} numbers separated by commas or spaces, found {} fields \
                 (only line 1 may be a header)",
                fields.len()
            ),
        });
    }
    let mut values = Vec::with_capacity(fields.len());
    for (k, (at, f)) in fields.iter().enumerate() {
        if f.is_empty() {
            return Err(RowError {
                line: line_no,
                column: column(*at),
                message: format!("field {} is empty", k + 1),
            });
        }
        match f.parse::<f64>() {
            Ok(x) if x.is_finite() => values.push(x),
            Ok(_) => {
                return Err(RowError {
                    line: line_no,
                    column: column(*at),
                    message: format!("field {} `{f}` is not a finite number", k + 1),
                });
            }
            Err(_) => {
                return Err(RowError {
                    line: line_no,
                    column: column(*at),
                    message: format!(
                        "field {} `{f}` is not a number (only line 1 may be a header)",
                        k + 1
                    ),
                });
            }
        }
    }
    Ok(Some(values))
}

/// Tolerance of [`check_rotation`]: `max |RᵀR − I|`.
pub const ROTATION_TOL: f64 = 1e-6;

/// Checks that the 3×3 part of a pose row `r11 r12 r13 px r21 … pz` is a rotation:
/// orthonormal to [`ROTATION_TOL`] with determinant +1.
pub fn check_rotation(row12: &[f64; 12]) -> Result<(), String> {
    let r = |i: usize, j: usize| row12[4 * i + j];
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| r(k, i) * r(k, j)).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            worst = worst.max((dot - want).abs());
        }
    }
    let det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1))
        - r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0))
        + r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
    if worst.is_nan() || worst > ROTATION_TOL {
        return Err(format!(
            "r11..r33 is not a rotation matrix: max |RᵀR − I| = {worst:.3e} (allowed: ≤ {ROTATION_TOL:e})"
        ));
    }
    if det.is_nan() || det <= 0.0 {
        return Err(format!(
            "r11..r33 is a reflection (determinant {det:.6}), not a rotation (allowed: determinant +1)"
        ));
    }
    Ok(())
}

/// Bound on a pose row's position (m): a target 100 m away is a typo, and 1e308 would
/// overflow the solver's arithmetic.
pub const POSITION_LIMIT_M: f64 = 100.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_is_allowed_on_line_1_only() {
        assert_eq!(parse_line(1, "q1,q2,q3,q4,q5,q6\n", &[6]), Ok(None));
        let e = parse_line(2, "q1,q2,q3,q4,q5,q6", &[6]).unwrap_err();
        assert_eq!((e.line, e.column), (2, 1));
        assert!(e.message.contains("field 1 `q1` is not a number"), "{e}");
    }

    #[test]
    fn a_bom_is_dropped_and_columns_count_characters() {
        assert_eq!(parse_line(1, "\u{feff}q1,q2", &[6]), Ok(None));
        let v = parse_line(1, "\u{feff}1 2 3 4 5 6", &[6]).unwrap().unwrap();
        assert_eq!(v, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let e = parse_line(3, "0, 0, 0, abc, 0, 0", &[6]).unwrap_err();
        assert_eq!(e.column, 10, "{e}");
    }

    #[test]
    fn nan_and_wrong_widths_are_refused() {
        let e = parse_line(1, "nan,0,0,0,0,0", &[6]).unwrap_err();
        assert!(e.message.contains("not a finite number"), "{e}");
        let e = parse_line(2, "0,0,0,0,0,0,7", &[6, 18]).unwrap_err();
        assert!(e.message.contains("expected 6 or 18 numbers"), "{e}");
        assert!(e.message.contains("found 7"), "{e}");
        let e = parse_line(2, "0,0,,0,0,0", &[6]).unwrap_err();
        assert_eq!(e.column, 5, "{e}");
        assert!(e.message.contains("field 3 is empty"), "{e}");
    }

    #[test]
    fn rotations_must_be_orthonormal_and_proper() {
        let mut id = [0.0; 12];
        id[0] = 1.0;
        id[5] = 1.0;
        id[10] = 1.0;
        assert!(check_rotation(&id).is_ok());
        let mut scaled = id;
        scaled[0] = 1.0 + 2e-6;
        assert!(
            check_rotation(&scaled)
                .unwrap_err()
                .contains("not a rotation")
        );
        let mut mirror = id;
        mirror[10] = -1.0;
        assert!(check_rotation(&mirror).unwrap_err().contains("reflection"));
        let mut nan = id;
        nan[1] = f64::NAN;
        assert!(check_rotation(&nan).is_err());
    }
}
