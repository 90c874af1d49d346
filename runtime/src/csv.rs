//! Streaming CSV output of trajectories, written atomically.
//!
//! [`CsvWriter`] writes each [`Row`] as it arrives, so memory stays bounded on
//! long runs. Rows go to a temporary file beside the target, which is renamed
//! into place only by [`CsvWriter::finish`]; a failed or dropped run leaves
//! nothing under the final name, and the temporary file is removed on drop.
//! [`CsvSink`] pairs a writer with a [`RowBuilder`] so it can be handed
//! straight to an integrator as its sink.
//!
//! Columns: `t`, each coordinate, each `{coordinate}_dot`, each input,
//! `kinetic, potential, energy, input_power, energy_balance`, then
//! `momentum_{coordinate}` for the chosen coordinates, then any extra columns
//! given to [`CsvWriter::with_columns`] (a system's outputs through
//! [`OutputColumns`]: rod tips, a tool position). Numbers are written in
//! Rust's shortest round-trip form (plain for 1e-5 ≤ |x| < 1e16, scientific
//! otherwise), so parsing them gives back the same `f64` bits.

use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::trajectory::{Row, RowBuilder};
use crate::{Sample, System, input::Input};

/// Why a CSV file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// The temporary file could not be created in the target's directory.
    #[error("cannot create a temporary file in directory {dir} for {path}: {source}")]
    Create {
        /// The final path.
        path: PathBuf,
        /// The directory the temporary file was to go into.
        dir: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Writing or flushing the temporary file failed.
    #[error("cannot write {temp} (for {path}): {source}")]
    Write {
        /// The final path.
        path: PathBuf,
        /// The temporary file.
        temp: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Renaming the finished temporary file into place failed.
    #[error("cannot rename {temp} to {path}: {source}")]
    Rename {
        /// The final path.
        path: PathBuf,
        /// The temporary file.
        temp: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The path has no file name to write to.
    #[error("{path} is not a file path")]
    NotAFile {
        /// The path given.
        path: PathBuf,
    },
    /// A row was written with a number of extra values other than the
    /// extra columns of the header ([`CsvWriter::with_columns`]).
    #[error("{path}: a row with {got} extra values for {expected} extra columns")]
    ExtraColumns {
        /// The final path.
        path: PathBuf,
        /// The extra columns of the header.
        expected: usize,
        /// The extra values given.
        got: usize,
    },
    /// An output column could not be named or evaluated.
    #[error(transparent)]
    Output(#[from] crate::kinematics::OutputError),
    /// A momentum column names a coordinate the system does not have.
    #[error("no coordinate `{name}` for a momentum column (coordinates: {available})")]
    UnknownCoordinate {
        /// The name asked for.
        name: String,
        /// The system's coordinates, comma-separated.
        available: String,
    },
}

/// Most bytes of the final name that a temporary name repeats (a hint of
/// what it is for, cut at a character boundary).
const TEMP_HINT_BYTES: usize = 16;

/// A temporary file beside `path`, created exclusively; `(file, temp path)`.
///
/// Its name is short whatever the final name: `.`, at most
/// [`TEMP_HINT_BYTES`] bytes of the final name, `.{pid}-{n}.tmp` and
/// `extension`, at most 62 bytes with a 4-byte extension, so any final name
/// the file system accepts (up to 255 bytes) has a temporary name it
/// accepts too, and a long name cannot fail only at the end.
pub(crate) fn create_temp(path: &Path, extension: &str) -> Result<(File, PathBuf), CsvError> {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let name = path.file_name().ok_or_else(|| CsvError::NotAFile {
        path: path.to_path_buf(),
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = name.to_string_lossy();
    let mut cut = name.len().min(TEMP_HINT_BYTES);
    while !name.is_char_boundary(cut) {
        cut -= 1;
    }
    let temp = dir.join(format!(
        ".{}.{}-{n}.tmp{extension}",
        &name[..cut],
        std::process::id()
    ));
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temp)
        .map_err(|source| CsvError::Create {
            path: path.to_path_buf(),
            dir,
            source,
        })?;
    Ok((file, temp))
}

/// Appends `x` in shortest round-trip form.
fn push_number(out: &mut String, x: f64) {
    let a = x.abs();
    // Writing to a String cannot fail.
    let _ = if x == 0.0 || (1e-5..1e16).contains(&a) {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}

/// Streams [`Row`]s to a CSV file, renamed into place on [`finish`](Self::finish).
pub struct CsvWriter<const N: usize, const M: usize> {
    path: PathBuf,
    temp: PathBuf,
    file: Option<BufWriter<File>>,
    momenta: Vec<usize>,
    extra: usize,
    line: String,
    rows: usize,
}

impl<const N: usize, const M: usize> CsvWriter<N, M> {
    /// Creates the temporary file and writes the header. `momenta` names the
    /// coordinates that get a `momentum_{name}` column, in that order.
    pub fn create(
        path: impl AsRef<Path>,
        coordinates: [&str; N],
        inputs: [&str; M],
        momenta: &[&str],
    ) -> Result<Self, CsvError> {
        Self::with_columns(path, coordinates, inputs, momenta, &[])
    }

    /// [`create`](Self::create) with `extra` columns after all the others,
    /// whose values each row then gives to
    /// [`write_row_with`](Self::write_row_with).
    pub fn with_columns(
        path: impl AsRef<Path>,
        coordinates: [&str; N],
        inputs: [&str; M],
        momenta: &[&str],
        extra: &[String],
    ) -> Result<Self, CsvError> {
        let path = path.as_ref().to_path_buf();
        let momenta = momenta
            .iter()
            .map(|name| {
                coordinates.iter().position(|c| c == name).ok_or_else(|| {
                    CsvError::UnknownCoordinate {
                        name: name.to_string(),
                        available: coordinates.join(", "),
                    }
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let (file, temp) = create_temp(&path, "")?;
        let mut writer = Self {
            path,
            temp,
            file: Some(BufWriter::new(file)),
            momenta,
            extra: extra.len(),
            line: String::new(),
            rows: 0,
        };
        let mut header: Vec<String> = vec!["t".into()];
        header.extend(coordinates.iter().map(|c| c.to_string()));
        header.extend(coordinates.iter().map(|c| format!("{c}_dot")));
        header.extend(inputs.iter().map(|u| u.to_string()));
        header.extend(
            [
                "kinetic",
                "potential",
                "energy",
                "input_power",
                "energy_balance",
            ]
            .map(String::from),
        );
        header.extend(
            writer
                .momenta
                .iter()
                .map(|&i| format!("momentum_{}", coordinates[i])),
        );
        header.extend(extra.iter().cloned());
        writer.line = header.join(",");
        writer.line.push('\n');
        writer.flush_line()?;
        Ok(writer)
    }

    /// [`create`](Self::create) with the names of `S`.
    pub fn for_system<S>(path: impl AsRef<Path>, momenta: &[&str]) -> Result<Self, CsvError>
    where
        S: System<N, M> + ?Sized,
    {
        Self::create(path, S::COORDINATES, S::INPUTS, momenta)
    }

    fn write_error(&self, source: std::io::Error) -> CsvError {
        CsvError::Write {
            path: self.path.clone(),
            temp: self.temp.clone(),
            source,
        }
    }

    fn flush_line(&mut self) -> Result<(), CsvError> {
        let file = self.file.as_mut().expect("open until finish");
        let result = file.write_all(self.line.as_bytes());
        self.line.clear();
        result.map_err(|e| self.write_error(e))
    }

    /// Writes one row (of a writer without extra columns).
    pub fn write_row(&mut self, row: &Row<N, M>) -> Result<(), CsvError> {
        self.write_row_with(row, &[])
    }

    /// Writes one row with the values of the extra columns, as many as the
    /// header has ([`CsvError::ExtraColumns`] otherwise, nothing written).
    pub fn write_row_with(&mut self, row: &Row<N, M>, extra: &[f64]) -> Result<(), CsvError> {
        if extra.len() != self.extra {
            return Err(CsvError::ExtraColumns {
                path: self.path.clone(),
                expected: self.extra,
                got: extra.len(),
            });
        }
        let line = &mut self.line;
        push_number(line, row.t);
        let values = row
            .q
            .iter()
            .chain(row.v.iter())
            .chain(row.u.iter())
            .chain([
                &row.kinetic,
                &row.potential,
                &row.energy,
                &row.input_power,
                &row.energy_balance,
            ])
            .chain(self.momenta.iter().map(|&i| &row.momenta[i]))
            .chain(extra);
        for &x in values {
            line.push(',');
            push_number(line, x);
        }
        line.push('\n');
        self.flush_line()?;
        self.rows += 1;
        Ok(())
    }

    /// Rows written so far (not counting the header).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes, syncs and renames the file into place; returns the final path.
    pub fn finish(mut self) -> Result<PathBuf, CsvError> {
        let file = self.file.take().expect("open until finish");
        let file = file
            .into_inner()
            .map_err(|e| self.write_error(e.into_error()))?;
        file.sync_all().map_err(|e| self.write_error(e))?;
        drop(file);
        std::fs::rename(&self.temp, &self.path).map_err(|source| CsvError::Rename {
            path: self.path.clone(),
            temp: self.temp.clone(),
            source,
        })?;
        // Renamed: nothing left for Drop to clean up.
        self.temp = PathBuf::new();
        Ok(std::mem::take(&mut self.path))
    }
}

impl<const N: usize, const M: usize> Drop for CsvWriter<N, M> {
    fn drop(&mut self) {
        drop(self.file.take());
        if !self.temp.as_os_str().is_empty() {
            // Best effort: the run failed or was abandoned; leave no temp file.
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Columns of a system's outputs (by name, through
/// [`Outputs`](crate::kinematics::Outputs)) for
/// [`CsvWriter::with_columns`]: their labels
/// ([`Shape::labels`](crate::kinematics::Shape::labels): `tip1[0]`,
/// `tool.p[2]`, …) and, at each sample, their values.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputColumns {
    indices: Vec<usize>,
    labels: Vec<String>,
}

impl OutputColumns {
    /// The columns of the outputs named `names` of `S`, in that order; an
    /// error for a name `S` lacks.
    pub fn new<S, const N: usize>(names: &[&str]) -> Result<Self, CsvError>
    where
        S: crate::kinematics::Outputs<N> + ?Sized,
    {
        let mut indices = Vec::with_capacity(names.len());
        let mut labels = Vec::new();
        for name in names {
            let index = S::output_index(name)?;
            labels.extend(S::output_spec(index)?.shape.labels(name));
            indices.push(index);
        }
        Ok(OutputColumns { indices, labels })
    }

    /// The column names.
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// The outputs' values at (t, q, q̇), flat in the order of
    /// [`labels`](Self::labels), into `out` (cleared first); an error when
    /// one is not finite.
    pub fn values_into<S, const N: usize>(
        &self,
        system: &S,
        t: f64,
        q: &nalgebra::SVector<f64, N>,
        v: &nalgebra::SVector<f64, N>,
        out: &mut Vec<f64>,
    ) -> Result<(), CsvError>
    where
        S: crate::kinematics::Outputs<N> + ?Sized,
    {
        out.clear();
        for &index in &self.indices {
            let len = S::output_spec(index)?.shape.len();
            let start = out.len();
            out.resize(start + len, 0.0);
            system.output_into(
                index,
                crate::kinematics::Quantity::Value,
                t,
                q,
                v,
                &mut out[start..],
            )?;
        }
        Ok(())
    }
}

/// A [`CsvWriter`] with its [`RowBuilder`]: give [`CsvSink::record`] to an
/// integrator as the sink, then call [`CsvSink::finish`].
pub struct CsvSink<'a, S: ?Sized, I: ?Sized, const N: usize, const M: usize> {
    rows: RowBuilder<'a, S, I, N, M>,
    writer: CsvWriter<N, M>,
}

impl<'a, S, I, const N: usize, const M: usize> CsvSink<'a, S, I, N, M>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    /// Opens a CSV for `system` driven by `input`, with momentum columns for `momenta`.
    pub fn create(
        path: impl AsRef<Path>,
        system: &'a S,
        input: &'a I,
        momenta: &[&str],
    ) -> Result<Self, CsvError> {
        Ok(Self {
            rows: RowBuilder::new(system, input),
            writer: CsvWriter::for_system::<S>(path, momenta)?,
        })
    }

    /// Computes and writes the row for `sample`.
    pub fn record(&mut self, sample: &Sample<N>) -> Result<(), CsvError> {
        let row = self.rows.row(sample);
        self.writer.write_row(&row)
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.writer.rows()
    }

    /// Renames the file into place; returns the final path.
    pub fn finish(self) -> Result<PathBuf, CsvError> {
        self.writer.finish()
    }
}

impl<S, I, const N: usize, const M: usize> crate::sink::Sink<N> for CsvSink<'_, S, I, N, M>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    type Error = CsvError;

    fn record(&mut self, sample: &Sample<N>) -> Result<(), CsvError> {
        CsvSink::record(self, sample)
    }
}

/// Through `&mut`, so the caller keeps the sink to [`CsvSink::finish`] it.
impl<S, I, const N: usize, const M: usize> crate::sink::Sink<N> for &mut CsvSink<'_, S, I, N, M>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    type Error = CsvError;

    fn record(&mut self, sample: &Sample<N>) -> Result<(), CsvError> {
        CsvSink::record(self, sample)
    }
}
