//! CSV time series: a header line of column names (with units), then one row per sample,
//! written with the `csv` crate (fields quoted and escaped where they need it).

use std::io::{self, Write};

/// A CSV writer over any `Write`, with a fixed set of columns.
pub struct CsvSeries<W: Write> {
    out: csv::Writer<W>,
    columns: usize,
}

fn io_error(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

impl<W: Write> CsvSeries<W> {
    /// Start a series with `columns` as the header (e.g. `"time_s"`, `"force_x_N"`).
    pub fn new(out: W, columns: &[String]) -> io::Result<Self> {
        let mut s = Self::headerless(out, columns.len());
        s.out.write_record(columns).map_err(io_error)?;
        Ok(s)
    }

    /// Continue a series whose header is already written (after a restart).
    pub fn headerless(out: W, columns: usize) -> Self {
        Self { out: csv::WriterBuilder::new().has_headers(false).from_writer(out), columns }
    }

    /// Append one row; its length must match the header.
    pub fn row(&mut self, values: &[f64]) -> io::Result<()> {
        if values.len() != self.columns {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("row has {} values, header has {} columns", values.len(), self.columns),
            ));
        }
        self.out.write_record(values.iter().map(|v| format!("{v:.9e}"))).map_err(io_error)
    }

    /// Flush the underlying writer.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_rows_are_comma_separated_and_labels_escaped() {
        let mut buf = Vec::new();
        {
            let mut s = CsvSeries::new(&mut buf, &["time_s".to_string(), "p, \"gauge\" (Pa)".to_string()]).expect("header");
            s.row(&[0.5, -1.0]).expect("row");
            assert!(s.row(&[1.0]).is_err(), "a short row is refused");
            s.flush().expect("flush");
        }
        let text = String::from_utf8(buf).expect("utf8");
        assert_eq!(text, "time_s,\"p, \"\"gauge\"\" (Pa)\"\n5.000000000e-1,-1.000000000e0\n");
    }
}
