//! A small, strict reader for two-column numeric text files (digitised validation data).
//!
//! Accepted format, line by line:
//! - blank lines and lines whose first non-blank character is `#` are skipped; text after a
//!   `#` on a data line is an inline comment;
//! - fields are separated by any mix of spaces, tabs, commas or semicolons;
//! - *header* lines (the first field is not a number) are skipped, but only before the first
//!   data row; after data has started a non-numeric line is an error;
//! - every data row must hold exactly two finite numbers.
//!
//! Bytes that are not valid UTF-8 (e.g. the cp1252 en dash in the DualSPHysics Koshizuka & Oka
//! file header) are replaced, not rejected. Errors name the source and the 1-based line.

use std::fmt;
use std::path::Path;

/// Error from [`parse_two_columns`] / [`read_two_columns`].
#[derive(Debug, Clone, PartialEq)]
pub enum ReadError {
    /// The file could not be read.
    Io { source: String, message: String },
    /// A data row that is not two finite numbers.
    BadRow {
        source: String,
        line: usize,
        content: String,
        reason: String,
    },
    /// No data row at all.
    NoData { source: String },
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReadError::Io { source, message } => write!(f, "{source}: cannot read: {message}"),
            ReadError::BadRow {
                source,
                line,
                content,
                reason,
            } => {
                write!(f, "{source}:{line}: {reason}: {content:?}")
            }
            ReadError::NoData { source } => write!(f, "{source}: no numeric data rows"),
        }
    }
}

impl std::error::Error for ReadError {}

fn split_fields(s: &str) -> impl Iterator<Item = &str> {
    s.split(|c: char| c.is_whitespace() || c == ',' || c == ';')
        .filter(|f| !f.is_empty())
}

/// Parse two-column numeric text. `source` is only used in error messages.
pub fn parse_two_columns(text: &str, source: &str) -> Result<Vec<(f64, f64)>, ReadError> {
    let mut rows = Vec::new();
    for (idx, raw) in text.lines().enumerate() {
        let line_no = idx + 1;
        let body = match raw.find('#') {
            Some(pos) => &raw[..pos],
            None => raw,
        };
        let body = body.trim();
        if body.is_empty() {
            continue;
        }
        let fields: Vec<&str> = split_fields(body).collect();
        let bad = |reason: &str| ReadError::BadRow {
            source: source.to_string(),
            line: line_no,
            content: raw.to_string(),
            reason: reason.to_string(),
        };
        let first_is_number = fields.first().is_some_and(|f| f.parse::<f64>().is_ok());
        if !first_is_number {
            if rows.is_empty() {
                continue; // header line before the data
            }
            return Err(bad("non-numeric row after data started"));
        }
        if fields.len() != 2 {
            return Err(bad(&format!("expected 2 columns, found {}", fields.len())));
        }
        let a: f64 = fields[0]
            .parse()
            .map_err(|_| bad("first column is not a number"))?;
        let b: f64 = fields[1]
            .parse()
            .map_err(|_| bad("second column is not a number"))?;
        if !a.is_finite() || !b.is_finite() {
            return Err(bad("non-finite value"));
        }
        rows.push((a, b));
    }
    if rows.is_empty() {
        return Err(ReadError::NoData {
            source: source.to_string(),
        });
    }
    Ok(rows)
}

/// Read and parse a two-column file (see the module documentation for the format).
pub fn read_two_columns(path: impl AsRef<Path>) -> Result<Vec<(f64, f64)>, ReadError> {
    let path = path.as_ref();
    let source = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| ReadError::Io {
        source: source.clone(),
        message: e.to_string(),
    })?;
    parse_two_columns(&String::from_utf8_lossy(&bytes), &source)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn parses_mixed_separators_comments_and_headers() {
        let text = "# comment\ntime,value\n\n0.0 1.0\n1.0\t\t2.5 # inline\n2e-1, -3E0\n";
        let rows = parse_two_columns(text, "mem").unwrap();
        assert_eq!(rows, vec![(0.0, 1.0), (1.0, 2.5), (0.2, -3.0)]);
    }

    #[test]
    fn non_numeric_row_after_data_is_an_error_with_line() {
        let err = parse_two_columns("1 2\n3 4\nfoo bar\n", "f.txt").unwrap_err();
        match err {
            ReadError::BadRow {
                line, ref source, ..
            } => {
                assert_eq!(line, 3);
                assert_eq!(source, "f.txt");
            }
            other => panic!("unexpected {other:?}"),
        }
        assert!(err.to_string().starts_with("f.txt:3:"));
    }

    #[test]
    fn wrong_column_count_and_bad_number_are_errors() {
        assert!(matches!(
            parse_two_columns("1 2 3\n", "x"),
            Err(ReadError::BadRow { line: 1, .. })
        ));
        assert!(matches!(
            parse_two_columns("1 2\n3 x4\n", "x"),
            Err(ReadError::BadRow { line: 2, .. })
        ));
        assert!(matches!(
            parse_two_columns("1\n", "x"),
            Err(ReadError::BadRow { .. })
        ));
        assert!(matches!(
            parse_two_columns("1 nan\n", "x"),
            Err(ReadError::BadRow { .. })
        ));
    }

    #[test]
    fn empty_input_is_no_data_and_missing_file_is_io() {
        assert!(matches!(
            parse_two_columns("", "x"),
            Err(ReadError::NoData { .. })
        ));
        assert!(matches!(
            parse_two_columns("# only\nhead er\n", "x"),
            Err(ReadError::NoData { .. })
        ));
        assert!(matches!(
            read_two_columns("/nonexistent/definitely/missing.txt"),
            Err(ReadError::Io { .. })
        ));
    }

    #[test]
    fn non_utf8_header_is_tolerated() {
        let dir = std::env::temp_dir().join(format!("pumpsph_ts_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("latin1.txt");
        std::fs::write(&p, b"Title \x96 cp1252 dash\ntime\tX\n0.1\t1.5\n").unwrap();
        let rows = read_two_columns(&p).unwrap();
        assert_eq!(rows, vec![(0.1, 1.5)]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
