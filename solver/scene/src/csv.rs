//! CSV time series: a header line of column names (with units), then one row per sample.

use std::io::{self, Write};

/// A CSV writer over any `Write`, with a fixed set of columns.
pub struct CsvSeries<W: Write> {
    out: W,
    columns: usize,
}

impl<W: Write> CsvSeries<W> {
    /// Start a series with `columns` as the header (e.g. `"time_s"`, `"force_x_N"`).
    pub fn new(mut out: W, columns: &[String]) -> io::Result<Self> {
        writeln!(out, "{}", columns.join(","))?;
        Ok(Self { out, columns: columns.len() })
    }

    /// Continue a series whose header is already written (after a restart).
    pub fn headerless(out: W, columns: usize) -> Self {
        Self { out, columns }
    }

    /// Append one row; its length must match the header.
    pub fn row(&mut self, values: &[f64]) -> io::Result<()> {
        if values.len() != self.columns {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("row has {} values, header has {} columns", values.len(), self.columns),
            ));
        }
        let mut line = String::with_capacity(values.len() * 14);
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            line.push_str(&format!("{v:.9e}"));
        }
        writeln!(self.out, "{line}")
    }

    /// Flush the underlying writer.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}
