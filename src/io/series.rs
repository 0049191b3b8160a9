//! `series.csv`: one row per time step (time, step, Δt, energies, volume, PPE iterations,
//! probes), appended as the run goes and flushed at every frame.

use crate::{Error, Result};
use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};

/// A CSV value: a whole number as an integer, any other value in the shortest scientific form
/// that reads back to the same f64.
pub fn format_value(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A CSV time series being written.
#[derive(Debug)]
pub struct SeriesWriter {
    path: PathBuf,
    out: BufWriter<std::fs::File>,
}

impl SeriesWriter {
    fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
        move |source| Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Starts a new file with the header `columns`.
    pub fn create(path: &Path, columns: &[String]) -> Result<Self> {
        let f = std::fs::File::create(path).map_err(Self::io(path))?;
        let mut out = BufWriter::new(f);
        writeln!(out, "{}", columns.join(",")).map_err(Self::io(path))?;
        Ok(SeriesWriter {
            path: path.to_path_buf(),
            out,
        })
    }

    /// Continues an existing file after a restart: keeps its header (which must be `columns`)
    /// and the rows whose `step` column (the second) is at most `step`, drops the rest.
    pub fn resume(path: &Path, columns: &[String], step: usize) -> Result<Self> {
        let header = columns.join(",");
        let mut kept = vec![header.clone()];
        if let Ok(f) = std::fs::File::open(path) {
            let mut lines = std::io::BufReader::new(f).lines();
            match lines.next() {
                Some(Ok(h)) if h == header => {}
                _ => {
                    return Err(Error::invalid(
                        format!("{}: a header other than this case's", path.display()),
                        "the series.csv of the run the checkpoint came from",
                    ));
                }
            }
            for line in lines {
                let line = line.map_err(Self::io(path))?;
                let s: Option<usize> = line.split(',').nth(1).and_then(|v| v.parse().ok());
                if s.is_some_and(|s| s <= step) {
                    kept.push(line);
                }
            }
        }
        let mut text = kept.join("\n");
        text.push('\n');
        super::atomic::write_atomic(path, text.as_bytes())?;
        let f = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(Self::io(path))?;
        Ok(SeriesWriter {
            path: path.to_path_buf(),
            out: BufWriter::new(f),
        })
    }

    /// Appends one row (values in column order: whole numbers as integers, others in the
    /// shortest scientific form that reads back to the same f64).
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        let mut line = String::with_capacity(values.len() * 20);
        for (k, v) in values.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            line.push_str(&format_value(*v));
        }
        writeln!(self.out, "{line}").map_err(Self::io(&self.path))
    }

    /// Writes buffered rows to the file.
    pub fn flush(&mut self) -> Result<()> {
        self.out.flush().map_err(Self::io(&self.path))
    }
}
